//! Friction-limit tables built at run time for any sole, with the library's own generator and
//! certifier (the code `build.rs` runs), spread over the machine's cores.

use soleguard::limit_table::builder::{
    Budget, Buffers, BuildError, Certificate, ChunkJob, Runner, Sizes, build,
};
use soleguard::limit_table::surface::ExactSurface;
use soleguard::limit_table::{Axis, Segment, Table, TableShape};
use soleguard::{Sole, tables};
use std::sync::Mutex;

/// Runs the pipeline's per-ZMP jobs on `n` threads.
#[derive(Clone, Copy, Debug)]
pub struct Threads(pub usize);

impl Runner for Threads {
    fn chunks<T: Send, E: Send>(
        &self,
        out: &mut [T],
        chunk: usize,
        f: &ChunkJob<'_, T, E>,
    ) -> Result<(), E> {
        let queue = Mutex::new(out.chunks_mut(chunk.max(1)).enumerate());
        let first_err: Mutex<Option<E>> = Mutex::new(None);
        std::thread::scope(|s| {
            for _ in 0..self.0.max(1) {
                s.spawn(|| {
                    loop {
                        let Some((i, c)) = queue.lock().unwrap().next() else {
                            break;
                        };
                        if let Err(e) = f(i, c) {
                            first_err.lock().unwrap().get_or_insert(e);
                            break;
                        }
                    }
                });
            }
        });
        match first_err.into_inner().unwrap() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// A table owned by the host, with its certificate.
#[derive(Clone, Debug)]
pub struct OwnedTable {
    shape: TableShape,
    segments: [Vec<Segment>; 3],
    rotation_sub: u16,
    rotation: Vec<f32>,
    value_scale: f32,
    values: Vec<u16>,
    /// What the certification measured.
    pub certificate: Certificate,
}

impl OwnedTable {
    /// A borrowed view, usable with [`soleguard::LimitTable::for_sole`].
    pub fn table(&self) -> Table<'_> {
        Table {
            shape: self.shape,
            zmp: [Axis::new(&self.segments[0]), Axis::new(&self.segments[1])],
            direction: Axis::new(&self.segments[2]),
            rotation_sub: self.rotation_sub,
            rotation: &self.rotation,
            value_scale: self.value_scale,
            values: &self.values,
        }
    }
}

/// Builds and certifies a table for `shape` on the grid of `template` (e.g. a shipped table).
pub fn build_like(
    template: &Table,
    shape: TableShape,
    budget: &Budget,
) -> Result<OwnedTable, BuildError> {
    let segments = [
        template.zmp[0].segments.to_vec(),
        template.zmp[1].segments.to_vec(),
        template.direction.segments.to_vec(),
    ];
    let geometry = Table {
        shape,
        rotation: &[],
        values: &[],
        ..*template
    };
    let model = ExactSurface::new(shape).ok_or(BuildError::Buffer)?;
    let sz = Sizes::of(&geometry, budget.sub);
    let mut rotation = vec![0.0; sz.rotation];
    let mut values = vec![0; sz.values];
    let mut nodes = vec![0.0; sz.values];
    let mut samples = vec![[0.0; 4]; sz.checks];
    let mut errors = vec![0.0; sz.checks];
    let mut ranges = vec![(0.0, 0.0); sz.cells];
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let certificate = build(
        &geometry,
        &model,
        budget,
        Buffers {
            rotation: &mut rotation,
            values: &mut values,
            nodes: &mut nodes,
            samples: &mut samples,
            errors: &mut errors,
            ranges: &mut ranges,
        },
        &Threads(threads),
    )?;
    Ok(OwnedTable {
        shape,
        segments,
        rotation_sub: template.rotation_sub,
        rotation,
        value_scale: certificate.value_scale,
        values,
        certificate,
    })
}

/// The table family of `sole`: circles share one, a rectangle needs its aspect ratio `w / l`.
pub fn shape_of(sole: Sole) -> TableShape {
    match sole {
        Sole::Circle { .. } => TableShape::Circle,
        Sole::Rectangle { l, w } => TableShape::Rectangle {
            aspect: (w / l) as f32,
        },
    }
}

/// Builds a table for any sole on the grid of the shipped table of its shape.
pub fn build_for(sole: Sole, budget: &Budget) -> Result<OwnedTable, BuildError> {
    let template = match sole {
        Sole::Circle { .. } => &tables::CIRCLE,
        Sole::Rectangle { .. } => &tables::RECT_PAPER,
    };
    build_like(template, shape_of(sole), budget)
}
