//! Where the samples come from: a CSV trace, one foot of an OpenSim storage file, a topic of a
//! ROS 2 bag, or samples in memory. Every source can be read again and again (the stance pass
//! and the run each open it: nothing is copied to a temporary file), each time as a stream in
//! constant memory, times from the first sample; errors name the file and the line.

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
    /// One foot of an OpenSim storage file (`.mot`, `.sto`).
    Storage {
        /// The file.
        path: PathBuf,
        /// The foot's identifiers.
        load: ExternalLoad,
    },
}

/// When a recording starts: its first sample's time as recorded. Every time the replay reports
/// is seconds from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Start {
    /// The first sample's time as the recording gives it (s; a bag's stamp as a Unix time).
    pub t_s: f64,
    /// A bag's first sample time in nanoseconds since the Unix epoch (exact).
    pub epoch_ns: Option<i64>,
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

/// A small text file (a sole, mounting or bag metadata file) read whole: refused beyond `limit`
/// bytes without being read further, and when not UTF-8; `what` names it in the error.
pub fn read_small(path: &Path, limit: u64, what: &str) -> Result<String, String> {
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(limit + 1).read_to_end(&mut bytes))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    if bytes.len() as u64 > limit {
        return Err(format!(
            "{}: longer than {limit} bytes: not a {what}",
            path.display()
        ));
    }
    String::from_utf8(bytes).map_err(|_| format!("{}: not UTF-8: not a {what}", path.display()))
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
            Source::Memory(_) => None,
            Source::Bag(b) => Some(&b.given),
            Source::Csv { path, .. } | Source::Storage { path, .. } => Some(path),
        }
    }

    /// Opens the recording for one pass; times are seconds from its first sample
    /// ([`Self::start`] gives that sample's own time).
    pub fn open(&self) -> Result<Samples<'_>, String> {
        let mut t0 = None;
        // Rounded to whole nanoseconds (times are resolved to microseconds): a bag at Unix time
        // 1766394000.05 reports 0.05 s, as the same data in a CSV from 0 does.
        Ok(Box::new(self.open_as_recorded()?.map(move |s| {
            s.map(|s| TraceSample {
                t: ((s.t - *t0.get_or_insert(s.t)) * 1e9).round() / 1e9,
                ..s
            })
        })))
    }

    /// The first sample's time as the recording gives it, `None` for an empty one (the first
    /// sample is read for it).
    pub fn start(&self) -> Result<Option<Start>, String> {
        let Some(first) = self.open_as_recorded()?.next().transpose()? else {
            return Ok(None);
        };
        let epoch_ns = match self {
            Source::Bag(b) => b.first_ns(),
            _ => None,
        };
        Ok(Some(Start {
            t_s: first.t,
            epoch_ns,
        }))
    }

    /// Opens the recording for one pass, times as recorded.
    fn open_as_recorded(&self) -> Result<Samples<'_>, String> {
        match self {
            Source::Memory(s) => Ok(Box::new(s.iter().map(|s| Ok(*s)))),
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
