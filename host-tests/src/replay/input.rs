//! Where the samples come from: a CSV trace, one foot of an OpenSim storage file, a topic of a
//! ROS 2 bag, or samples in memory. Every source can be read twice (the stance pass and the run), each time as a stream
//! in constant memory; errors name the file and the line.

use crate::trace::{Columns, TraceReader, TraceSample};
use soleguard_logs::mot::{ExternalLoad, FootLoad, StorageReader};
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

/// A stream of samples, or the first error (with the file named).
pub type Samples<'a> = Box<dyn Iterator<Item = Result<TraceSample, String>> + Send + 'a>;

/// A recording the replay can read (twice).
#[derive(Clone, Debug)]
pub enum Source<'a> {
    /// Samples already in memory.
    Memory(&'a [TraceSample]),
    /// A delimited-text trace and the header names of its seven columns.
    Csv {
        /// The file.
        path: PathBuf,
        /// Its columns.
        columns: Columns,
    },
    /// One wrench topic of a ROS 2 bag.
    Bag(super::bag::Bag),
    /// Samples spilled by the first pass ([`Spill`]).
    Spilled(&'a Spill),
    /// One foot of an OpenSim storage file (`.mot`, `.sto`).
    Storage {
        /// The file.
        path: PathBuf,
        /// The foot's identifiers.
        load: ExternalLoad,
    },
}

/// The kind of a recording, by its name and first lines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Delimited text.
    Csv,
    /// An OpenSim storage file: named `*.mot` / `*.sto`, or an `endheader` line in its first
    /// 200 lines.
    Storage,
    /// A ROS 2 bag: a folder with `metadata.yaml`, a `.mcap` or a `.db3`.
    Bag,
}

/// Tells a bag ([`super::bag::is_bag`]), a CSV trace and an OpenSim storage file apart: by the
/// name's ending (`.mot`, `.sto`), else by an `endheader` line among the first 200 lines (at most
/// 1 MiB read).
pub fn kind_of(path: &Path) -> Result<Kind, String> {
    if super::bag::is_bag(path) {
        return Ok(Kind::Bag);
    }
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if matches!(ext.as_deref(), Some("mot" | "sto")) {
        return Ok(Kind::Storage);
    }
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut head = BufReader::new(file.take(1 << 20));
    let mut line = Vec::new();
    for _ in 0..200 {
        line.clear();
        match head.read_until(b'\n', &mut line) {
            Ok(0) | Err(_) => break,
            Ok(_) if line.trim_ascii() == b"endheader" => return Ok(Kind::Storage),
            Ok(_) => {}
        }
    }
    Ok(Kind::Csv)
}

fn open_file(path: &Path) -> Result<std::fs::File, String> {
    std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))
}

impl<'a> Source<'a> {
    /// One foot of the storage file at `path`: the force identifier `force` (needed when the
    /// file has more than one), with the point and torque identifiers (`--point`, `--torque`;
    /// `none`: no torque) defaulting to OpenSim's naming.
    pub fn storage(
        path: &Path,
        force: Option<&str>,
        point: Option<&str>,
        torque: Option<&str>,
    ) -> Result<Self, String> {
        let at = |e: String| format!("{}: {e}", path.display());
        let head = StorageReader::new(open_file(path)?).map_err(|e| at(e.to_string()))?;
        let force = match force {
            Some(f) => f.to_string(),
            None => {
                let ids = head.force_identifiers();
                match &ids[..] {
                    [one] => one.clone(),
                    _ => {
                        let list = if ids.is_empty() {
                            "none (no columns ..._vx, _vy, _vz)".to_string()
                        } else {
                            ids.iter()
                                .map(|i| format!("`{i}`"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        };
                        return Err(at(format!(
                            "choose the foot with --force ID (e.g. --force ground_force_r_v \
                             --point ground_force_r_p --torque ground_torque_r_); the force \
                             identifiers in the file: {list}"
                        )));
                    }
                }
            }
        };
        let mut load = ExternalLoad::from_force(&force);
        if let Some(p) = point {
            load.point = p.to_string();
        }
        if let Some(t) = torque {
            load.torque = if t == "none" {
                String::new()
            } else {
                t.to_string()
            };
        }
        FootLoad::new(&head.columns, &load).map_err(|e| at(e.to_string()))?;
        Ok(Source::Storage {
            path: path.to_path_buf(),
            load,
        })
    }

    /// The file read, if any.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Source::Memory(_) | Source::Spilled(_) => None,
            Source::Bag(b) => Some(&b.given),
            Source::Csv { path, .. } | Source::Storage { path, .. } => Some(path),
        }
    }

    /// Opens the recording for one pass.
    pub fn open(&self) -> Result<Samples<'_>, String> {
        match self {
            Source::Memory(s) => Ok(Box::new(s.iter().map(|s| Ok(*s)))),
            Source::Spilled(s) => s.open(),
            Source::Bag(b) => b.samples(),
            Source::Csv { path, columns } => {
                let at = move |e: String| format!("{}: {e}", path.display());
                let rows =
                    TraceReader::new(open_file(path)?, columns).map_err(|e| at(e.to_string()))?;
                Ok(Box::new(
                    rows.map(move |r| r.map_err(|e| at(e.to_string()))),
                ))
            }
            Source::Storage { path, load } => {
                let at = move |e: String| format!("{}: {e}", path.display());
                let rows = StorageReader::new(open_file(path)?).map_err(|e| at(e.to_string()))?;
                let mut foot = FootLoad::new(&rows.columns, load).map_err(|e| at(e.to_string()))?;
                Ok(Box::new(rows.map(move |r| {
                    r.and_then(|(n, cells)| foot.sample(n, &cells))
                        .map_err(|e| at(e.to_string()))
                })))
            }
        }
    }
}

/// Bytes per spilled sample: the time and the six wrench components, `f64` little-endian.
const SPILL_BYTES: usize = 56;

/// A recording's samples as the first pass read them, kept in a temporary file (created new,
/// owner-only, removed on drop) so the second pass reads them back without parsing text again.
#[derive(Debug)]
pub struct Spill {
    path: PathBuf,
    samples: usize,
}

impl Spill {
    /// Samples in the file.
    pub fn samples(&self) -> usize {
        self.samples
    }

    fn open(&self) -> Result<Samples<'_>, String> {
        let name = self.path.display().to_string();
        let mut file = BufReader::with_capacity(1 << 16, open_file(&self.path)?);
        let mut left = self.samples;
        Ok(Box::new(std::iter::from_fn(move || {
            if left == 0 {
                return None;
            }
            left -= 1;
            let mut b = [0u8; SPILL_BYTES];
            if let Err(e) = file.read_exact(&mut b) {
                left = 0;
                return Some(Err(format!("{name} (the replay's temporary copy): {e}")));
            }
            let x = |k: usize| f64::from_le_bytes(b[8 * k..8 * k + 8].try_into().unwrap_or([0; 8]));
            Some(Ok(TraceSample {
                t: x(0),
                wrench: soleguard::Wrench::new([x(1), x(2), x(3)], [x(4), x(5), x(6)]),
            }))
        })))
    }
}

impl Drop for Spill {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Writes samples into a new [`Spill`] in the system's temporary folder.
pub struct SpillWriter {
    out: std::io::BufWriter<std::fs::File>,
    spill: Spill,
}

impl SpillWriter {
    /// Creates the file (never an existing one: no symlink is followed).
    pub fn new() -> Result<Self, String> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let path = std::env::temp_dir().join(format!(
            "soleguard-replay-{}-{nanos:09}.samples",
            std::process::id()
        ));
        let mut options = std::fs::OpenOptions::new();
        options.write(true).create_new(true);
        #[cfg(unix)]
        std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o600);
        let file = options
            .open(&path)
            .map_err(|e| format!("{} (a temporary copy of the samples): {e}", path.display()))?;
        Ok(SpillWriter {
            out: std::io::BufWriter::with_capacity(1 << 16, file),
            spill: Spill { path, samples: 0 },
        })
    }

    /// Appends one sample.
    pub fn push(&mut self, s: &TraceSample) -> Result<(), String> {
        let mut b = [0u8; SPILL_BYTES];
        let values = [
            s.t,
            s.wrench.force[0],
            s.wrench.force[1],
            s.wrench.force[2],
            s.wrench.moment[0],
            s.wrench.moment[1],
            s.wrench.moment[2],
        ];
        for (k, v) in values.iter().enumerate() {
            b[8 * k..8 * k + 8].copy_from_slice(&v.to_le_bytes());
        }
        std::io::Write::write_all(&mut self.out, &b)
            .map_err(|e| format!("{}: {e}", self.spill.path.display()))?;
        self.spill.samples += 1;
        Ok(())
    }

    /// The finished spill.
    pub fn finish(mut self) -> Result<Spill, String> {
        std::io::Write::flush(&mut self.out)
            .map_err(|e| format!("{}: {e}", self.spill.path.display()))?;
        Ok(self.spill)
    }
}
