//! The generator's per-ZMP jobs spread over threads ([`builder::Runner`](crate::builder::Runner)).

use crate::builder::{ChunkJob, Runner};
use std::sync::Mutex;

/// Runs the pipeline's per-ZMP jobs on this many threads (at least one).
#[derive(Clone, Copy, Debug)]
pub struct Threads(pub usize);

impl Threads {
    /// One thread per core the system reports (one if it reports none).
    pub fn all_cores() -> Self {
        Threads(std::thread::available_parallelism().map_or(1, |n| n.get()))
    }
}

impl Runner for Threads {
    fn chunks<T: Send, E: Send>(
        &self,
        out: &mut [T],
        chunk: usize,
        f: &ChunkJob<'_, T, E>,
    ) -> Result<(), E> {
        let queue = Mutex::new(out.chunks_mut(chunk.max(1)).enumerate());
        let first_err: Mutex<Option<E>> = Mutex::new(None);
        // A worker that panicked poisons the locks; the others carry on with the data as is
        // (every chunk is written by exactly one worker), and the scope re-raises the panic.
        std::thread::scope(|s| {
            for _ in 0..self.0.max(1) {
                s.spawn(|| {
                    loop {
                        let next = queue.lock().unwrap_or_else(|p| p.into_inner()).next();
                        let Some((i, c)) = next else {
                            break;
                        };
                        if let Err(e) = f(i, c) {
                            first_err
                                .lock()
                                .unwrap_or_else(|p| p.into_inner())
                                .get_or_insert(e);
                            break;
                        }
                    }
                });
            }
        });
        match first_err.into_inner().unwrap_or_else(|p| p.into_inner()) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}
