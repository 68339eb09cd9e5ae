//! OpenSim storage files (`.mot`, `.sto`): the ground reaction on one foot as OpenSim's
//! `ExternalLoads` describe it, turned into a wrench.
//!
//! A storage file is a header ending with a line `endheader` (keys like `nRows=`, `nColumns=`,
//! `inDegrees=`, `version=`), a row of column names (tab-separated) and rows of numbers. One
//! foot's load is named by three identifiers, as in an `ExternalForce`: the force
//! `ground_force_r_v` (columns `ground_force_r_vx`, `_vy`, `_vz`: N), the point of application
//! `ground_force_r_p` (`_px`, `_py`, `_pz`: the centre of pressure, m) and the torque
//! `ground_torque_r_` (`ground_torque_r_x`, `_y`, `_z`: the free torque about the centre of
//! pressure, N·m), all in OpenSim's ground axes (Y up) on the foot.
//!
//! [`foot_wrenches`] gives, per row, the force and the moment about the point on the floor
//! under the ground origin: `M = (p − (0, p_y, 0)) × F + T`, in OpenSim axes. The floor height
//! `p_y` of each row is taken as the contact surface, so the moment's reference point lies on
//! the contact plane. Turning OpenSim axes (X forward, Y up, Z right) into the sole frame
//! (x forward, y left, z up) is the axes map `x,-z,y` ([`SOLE_AXES`]).

use crate::excerpt::excerpt;
use crate::trace::LineLimit;
use crate::trace::{TraceErrorKind, TraceSample, check_time};
use soleguard::Wrench;
use std::fmt;
use std::io::{BufRead, BufReader, Read};

/// The axes map (as `soleguard-replay --axes` reads it) from OpenSim's ground axes (X forward,
/// Y up, Z to the walker's right) to the sole frame (x forward, y left, z up).
pub const SOLE_AXES: &str = "x,-z,y";

/// A storage file as read: header keys, column names and the data rows as text.
#[derive(Clone, Debug, PartialEq)]
pub struct Storage {
    /// `key=value` lines of the header, in order (a line without `=`, e.g. the name, has an
    /// empty value).
    pub header: Vec<(String, String)>,
    /// Column names.
    pub columns: Vec<String>,
    /// Data rows: 1-based line number and cells.
    pub rows: Vec<(usize, Vec<String>)>,
}

/// The three identifiers of one foot's load, as in an OpenSim `ExternalForce`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExternalLoad {
    /// Force identifier, e.g. `ground_force_r_v` (columns `…x`, `…y`, `…z`).
    pub force: String,
    /// Point identifier, e.g. `ground_force_r_p`.
    pub point: String,
    /// Torque identifier, e.g. `ground_torque_r_`; empty for a file without a free torque (then
    /// zero).
    pub torque: String,
}

impl ExternalLoad {
    /// The identifiers OpenSim's naming gives with `force`: the point replaces its final `v`
    /// with `p`, the torque replaces `force` with `torque` and drops the final `v`
    /// (`ground_force_r_v` → `ground_force_r_p`, `ground_torque_r_`).
    pub fn from_force(force: &str) -> Self {
        let stem = force.strip_suffix('v').unwrap_or(force);
        ExternalLoad {
            force: force.to_string(),
            point: format!("{stem}p"),
            torque: stem.replacen("force", "torque", 1),
        }
    }
}

/// What is wrong with a storage file.
#[derive(Clone, Debug, PartialEq)]
pub enum MotErrorKind {
    /// No `endheader` line.
    NoEndHeader,
    /// A header number (`nRows`, `nColumns`) is not a whole number.
    BadHeaderValue {
        /// The key.
        key: String,
        /// Its text.
        text: String,
    },
    /// No column-name row after `endheader`.
    NoColumnRow,
    /// `nColumns` in the header is not the number of names in the column row.
    ColumnCount {
        /// `nColumns`.
        header: usize,
        /// Names in the column row.
        found: usize,
    },
    /// `nRows` in the header is not the number of data rows.
    RowCount {
        /// `nRows`.
        header: usize,
        /// Data rows read.
        found: usize,
    },
    /// A column the identifiers need is not in the file; `candidates` are the force
    /// identifiers the file has.
    MissingColumn {
        /// Which option the identifier came from (`--force`, `--point`, `--torque`) or `time`.
        role: &'static str,
        /// Force identifiers found in the file (`…vx`, `…vy`, `…vz` present).
        candidates: Vec<String>,
    },
    /// A column name appears twice.
    DuplicateColumn,
    /// A row does not have one cell per column.
    RowLength {
        /// Cells in the row.
        cells: usize,
        /// Columns.
        columns: usize,
    },
    /// A cell is not a finite number (a non-finite point or torque is accepted on a row
    /// whose force is exactly zero).
    NotANumber {
        /// The cell's text.
        text: String,
    },
    /// The time column is out of range or does not increase (as for a CSV trace).
    Time(TraceErrorKind),
    /// The header is fine but no row follows.
    NoSamples,
    /// Reading the file failed.
    Io(String),
}

/// A storage-file error with its place (1-based line, 0 when not tied to one; column name).
#[derive(Clone, Debug, PartialEq)]
pub struct MotError {
    /// 1-based line number (0 when the error is not tied to a line).
    pub line: usize,
    /// Column name when the error is tied to one.
    pub column: Option<String>,
    /// What is wrong.
    pub kind: MotErrorKind,
}

impl fmt::Display for MotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        crate::trace::write_location(f, self.line, self.column.as_deref())?;
        match &self.kind {
            MotErrorKind::NoEndHeader => write!(
                f,
                "no `endheader` line: not an OpenSim storage file (.mot/.sto); a CSV trace \
                 must not be named *.mot or *.sto"
            ),
            MotErrorKind::BadHeaderValue { key, text } => {
                write!(f, "header `{key}={text}`: not a whole number")
            }
            MotErrorKind::NoColumnRow => write!(f, "no row of column names after `endheader`"),
            MotErrorKind::ColumnCount { header, found } => write!(
                f,
                "the header says nColumns={header} but the column row has {found} names"
            ),
            MotErrorKind::RowCount { header, found } => write!(
                f,
                "the header says nRows={header} but {found} data rows follow (a truncated or \
                 edited file?)"
            ),
            MotErrorKind::MissingColumn { role, candidates } => {
                write!(f, "not in the file (from {role})")?;
                if *role == "--torque" {
                    write!(f, "; a file without a free torque takes --torque none")?;
                }
                if candidates.is_empty() {
                    write!(f, "; the file has no force columns `…vx`, `…vy`, `…vz`")
                } else {
                    write!(
                        f,
                        "; the force identifiers in the file are {} (give one with --force)",
                        candidates
                            .iter()
                            .map(|c| format!("`{c}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }
            }
            MotErrorKind::DuplicateColumn => write!(f, "appears twice in the column row"),
            MotErrorKind::RowLength { cells, columns } => {
                write!(f, "{cells} values for {columns} columns")
            }
            MotErrorKind::NotANumber { text } => write!(f, "`{text}` is not a finite number"),
            MotErrorKind::Time(kind) => {
                let e = crate::trace::TraceError {
                    line: 0,
                    column: None,
                    kind: kind.clone(),
                };
                write!(f, "{e}")
            }
            MotErrorKind::NoSamples => write!(f, "header but no data rows"),
            MotErrorKind::Io(e) => write!(f, "read error: {e}"),
        }
    }
}

impl std::error::Error for MotError {}

fn err(line: usize, column: Option<&str>, kind: MotErrorKind) -> MotError {
    MotError {
        line,
        column: column.map(String::from),
        kind,
    }
}

fn split_cells(line: &str) -> Vec<String> {
    if line.contains('\t') {
        line.split('\t').map(|c| c.trim().to_string()).collect()
    } else {
        line.split_whitespace().map(String::from).collect()
    }
}

/// A storage file read row by row, in constant memory: the header and column names at once,
/// the data rows (1-based line number and cells, not yet parsed) from the iterator. At the end
/// `nRows` is checked against the rows read, when the header gives it.
pub struct StorageReader<R: Read> {
    lines: std::io::Lines<BufReader<LineLimit<R>>>,
    /// `key=value` lines of the header, in order (a line without `=` has an empty value).
    pub header: Vec<(String, String)>,
    /// Column names.
    pub columns: Vec<String>,
    line: usize,
    rows: usize,
    expected_rows: Option<usize>,
    done: bool,
}

impl<R: Read> StorageReader<R> {
    /// Reads the header up to `endheader` and the column row; checks `nColumns` and that no
    /// column name repeats.
    pub fn new(reader: R) -> Result<Self, MotError> {
        let mut lines = BufReader::new(LineLimit::new(reader)).lines();
        let mut header = Vec::new();
        let mut columns: Option<Vec<String>> = None;
        let mut n = 0;
        let mut in_header = true;
        for line in lines.by_ref() {
            n += 1;
            let line = line.map_err(|e| err(n, None, MotErrorKind::Io(e.to_string())))?;
            let line = if n == 1 {
                line.trim_start_matches('\u{feff}')
            } else {
                &line
            };
            let line = line.trim_end_matches('\r');
            if in_header {
                if line.trim() == "endheader" {
                    in_header = false;
                } else if let Some((k, v)) = line.split_once('=') {
                    header.push((k.trim().to_string(), v.trim().to_string()));
                } else if !line.trim().is_empty() {
                    header.push((line.trim().to_string(), String::new()));
                }
                continue;
            }
            if line.trim().is_empty() {
                continue;
            }
            columns = Some(split_cells(line));
            break;
        }
        if in_header {
            return Err(err(0, None, MotErrorKind::NoEndHeader));
        }
        let columns = columns.ok_or_else(|| err(0, None, MotErrorKind::NoColumnRow))?;
        let number = |key: &str| -> Result<Option<usize>, MotError> {
            match header.iter().find(|(k, _)| k == key) {
                None => Ok(None),
                Some((_, v)) => v.parse::<usize>().map(Some).map_err(|_| {
                    err(
                        0,
                        None,
                        MotErrorKind::BadHeaderValue {
                            key: key.to_string(),
                            text: excerpt(v),
                        },
                    )
                }),
            }
        };
        if let Some(nc) = number("nColumns")?
            && nc != columns.len()
        {
            return Err(err(
                n,
                None,
                MotErrorKind::ColumnCount {
                    header: nc,
                    found: columns.len(),
                },
            ));
        }
        let expected_rows = number("nRows")?;
        for (k, c) in columns.iter().enumerate() {
            if columns[..k].contains(c) {
                return Err(err(n, Some(c), MotErrorKind::DuplicateColumn));
            }
        }
        Ok(StorageReader {
            lines,
            header,
            columns,
            line: n,
            rows: 0,
            expected_rows,
            done: false,
        })
    }

    /// The force identifiers in the file (see [`Storage::force_identifiers`]).
    pub fn force_identifiers(&self) -> Vec<String> {
        force_identifiers(&self.columns)
    }

    fn next_row(&mut self) -> Result<Option<(usize, Vec<String>)>, MotError> {
        for line in self.lines.by_ref() {
            self.line += 1;
            let n = self.line;
            let line = line.map_err(|e| err(n, None, MotErrorKind::Io(e.to_string())))?;
            let line = line.trim_end_matches('\r');
            if line.trim().is_empty() {
                continue;
            }
            self.rows += 1;
            return Ok(Some((n, split_cells(line))));
        }
        if let Some(nr) = self.expected_rows
            && nr != self.rows
        {
            return Err(err(
                0,
                None,
                MotErrorKind::RowCount {
                    header: nr,
                    found: self.rows,
                },
            ));
        }
        if self.rows == 0 {
            return Err(err(0, None, MotErrorKind::NoSamples));
        }
        Ok(None)
    }
}

impl<R: Read> Iterator for StorageReader<R> {
    type Item = Result<(usize, Vec<String>), MotError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let next = self.next_row().transpose();
        if !matches!(next, Some(Ok(_))) {
            self.done = true;
        }
        next
    }
}

/// Reads a storage file's header, column names and rows (cells not yet parsed) into memory.
/// Checks `nColumns` and `nRows` against what follows when the header gives them.
pub fn read_storage<R: Read>(reader: R) -> Result<Storage, MotError> {
    let mut s = StorageReader::new(reader)?;
    let rows = s.by_ref().collect::<Result<Vec<_>, _>>()?;
    Ok(Storage {
        header: std::mem::take(&mut s.header),
        columns: std::mem::take(&mut s.columns),
        rows,
    })
}

/// The force identifiers among `columns`: each `NAMEx` with `NAMEy` and `NAMEz` beside it whose
/// `NAME` ends in `v` (OpenSim's `…_vx` naming), e.g. `ground_force_r_v`.
fn force_identifiers(columns: &[String]) -> Vec<String> {
    columns
        .iter()
        .filter_map(|c| c.strip_suffix('x'))
        .filter(|stem| stem.ends_with('v'))
        .filter(|stem| {
            ["y", "z"]
                .iter()
                .all(|a| columns.iter().any(|c| *c == format!("{stem}{a}")))
        })
        .map(String::from)
        .collect()
}

/// The place of `name` among `columns`, or the error naming it and the option it came from.
fn column(columns: &[String], name: &str, role: &'static str) -> Result<usize, MotError> {
    columns.iter().position(|c| c == name).ok_or_else(|| {
        err(
            0,
            Some(name),
            MotErrorKind::MissingColumn {
                role,
                candidates: force_identifiers(columns),
            },
        )
    })
}

impl Storage {
    /// The force identifiers in the file: each `NAMEx` with `NAMEy` and `NAMEz` beside it whose
    /// `NAME` ends in `v` (OpenSim's `…_vx` naming), e.g. `ground_force_r_v`.
    pub fn force_identifiers(&self) -> Vec<String> {
        force_identifiers(&self.columns)
    }
}

/// One foot's wrench per row (see [`foot_wrenches`]), as an iterator over rows: the cell places
/// of the time, force, point and torque columns, and the previous row's time.
pub struct FootLoad {
    time: usize,
    idx: [usize; 6],
    torque: Option<[usize; 3]>,
    width: usize,
    names: Vec<String>,
    previous: Option<(f64, usize)>,
}

impl FootLoad {
    /// Finds the columns of `load` among `columns`.
    pub fn new(columns: &[String], load: &ExternalLoad) -> Result<Self, MotError> {
        let time = column(columns, "time", "time")?;
        let mut idx = [0usize; 6];
        let mut torque_idx = [0usize; 3];
        for (a, axis) in ["x", "y", "z"].iter().enumerate() {
            idx[a] = column(columns, &format!("{}{axis}", load.force), "--force")?;
            idx[3 + a] = column(columns, &format!("{}{axis}", load.point), "--point")?;
            if !load.torque.is_empty() {
                torque_idx[a] = column(columns, &format!("{}{axis}", load.torque), "--torque")?;
            }
        }
        Ok(FootLoad {
            time,
            idx,
            torque: (!load.torque.is_empty()).then_some(torque_idx),
            width: columns.len(),
            names: columns.to_vec(),
            previous: None,
        })
    }

    /// The wrench of one row (line `n`): force, and moment about the floor point under the
    /// ground origin.
    pub fn sample(&mut self, n: usize, cells: &[String]) -> Result<TraceSample, MotError> {
        if cells.len() != self.width {
            return Err(err(
                n,
                None,
                MotErrorKind::RowLength {
                    cells: cells.len(),
                    columns: self.width,
                },
            ));
        }
        let names = &self.names;
        let bad = |k: usize| {
            err(
                n,
                Some(&names[k]),
                MotErrorKind::NotANumber {
                    text: excerpt(&cells[k]),
                },
            )
        };
        let value =
            |k: usize| -> Result<f64, MotError> { cells[k].parse::<f64>().map_err(|_| bad(k)) };
        let finite = |k: usize| -> Result<f64, MotError> {
            let x = value(k)?;
            if x.is_finite() { Ok(x) } else { Err(bad(k)) }
        };
        let t = finite(self.time)?;
        check_time(n, t, self.previous, "time").map_err(|e| MotError {
            line: e.line,
            column: e.column,
            kind: MotErrorKind::Time(e.kind),
        })?;
        self.previous = Some((t, n));
        let idx = self.idx;
        let f = [finite(idx[0])?, finite(idx[1])?, finite(idx[2])?];
        let wrench = if f == [0.0; 3] {
            // No load: OpenSim writes any point (often NaN or 0) and no torque.
            for &k in idx[3..].iter().chain(self.torque.iter().flatten()) {
                value(k)?;
            }
            Wrench::new(f, [0.0; 3])
        } else {
            let (px, pz) = (finite(idx[3])?, finite(idx[5])?);
            finite(idx[4])?;
            let mut torque = [0.0; 3];
            if let Some(ti) = self.torque {
                for (j, &k) in ti.iter().enumerate() {
                    torque[j] = finite(k)?;
                }
            }
            // (px, 0, pz) × F + T
            Wrench::new(
                f,
                [
                    -pz * f[1] + torque[0],
                    pz * f[0] - px * f[2] + torque[1],
                    px * f[1] + torque[2],
                ],
            )
        };
        Ok(TraceSample { t, wrench })
    }
}

/// One foot's wrench per row (OpenSim axes, about the floor point under the ground origin; see
/// the module docs), with the times of the `time` column.
pub fn foot_wrenches(s: &Storage, load: &ExternalLoad) -> Result<Vec<TraceSample>, MotError> {
    let mut foot = FootLoad::new(&s.columns, load)?;
    s.rows
        .iter()
        .map(|(n, cells)| foot.sample(*n, cells))
        .collect()
}

/// [`read_storage`] then [`foot_wrenches`].
pub fn read_mot<R: Read>(reader: R, load: &ExternalLoad) -> Result<Vec<TraceSample>, MotError> {
    foot_wrenches(&read_storage(reader)?, load)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mot(rows: &[&str]) -> String {
        let mut s = format!(
            "grf.mot\nversion=1\nnRows={}\nnColumns=10\ninDegrees=yes\nendheader\n\
             time\tground_force_r_vx\tground_force_r_vy\tground_force_r_vz\t\
             ground_force_r_px\tground_force_r_py\tground_force_r_pz\t\
             ground_torque_r_x\tground_torque_r_y\tground_torque_r_z\n",
            rows.len()
        );
        for r in rows {
            s.push_str(&r.replace(' ', "\t"));
            s.push('\n');
        }
        s
    }

    fn load() -> ExternalLoad {
        ExternalLoad::from_force("ground_force_r_v")
    }

    #[test]
    fn identifiers_follow_opensim_naming() {
        let l = load();
        assert_eq!(l.point, "ground_force_r_p");
        assert_eq!(l.torque, "ground_torque_r_");
        let l = ExternalLoad::from_force("1_ground_force_v");
        assert_eq!(
            (l.point.as_str(), l.torque.as_str()),
            ("1_ground_force_p", "1_ground_torque_")
        );
    }

    /// A vertical 700 N load at (0.3, 0, -0.1) with a 2 N·m free torque: moment by hand.
    #[test]
    fn cop_and_free_torque_become_the_moment() {
        let text = mot(&[
            "0 0 0 0 nan nan nan 0 0 0",
            "0.01 10 700 -5 0.3 0.02 -0.1 0 2 0",
        ]);
        let w = read_mot(text.as_bytes(), &load()).unwrap();
        assert_eq!(w.len(), 2);
        assert_eq!(w[0].wrench, Wrench::new([0.0; 3], [0.0; 3]));
        let (f, m) = (w[1].wrench.force, w[1].wrench.moment);
        assert_eq!(f, [10.0, 700.0, -5.0]);
        // r = (0.3, 0, -0.1): r × F = (0·(-5) − (−0.1)·700, (−0.1)·10 − 0.3·(−5), 0.3·700 − 0)
        let want = [70.0, -1.0 + 1.5 + 2.0, 210.0];
        for k in 0..3 {
            assert!((m[k] - want[k]).abs() < 1e-12, "{m:?}");
        }
    }

    /// Without torque columns (`torque` empty) the free torque is zero.
    #[test]
    fn no_torque_columns() {
        let text =
            "f\nendheader\ntime\tF_vx\tF_vy\tF_vz\tF_px\tF_py\tF_pz\n0\t0\t500\t0\t0.2\t0\t0\n";
        let load = ExternalLoad {
            force: "F_v".into(),
            point: "F_p".into(),
            torque: String::new(),
        };
        let w = read_mot(text.as_bytes(), &load).unwrap();
        // (0.2, 0, 0) × (0, 500, 0) = (0, 0, 0.2 · 500)
        assert_eq!(w[0].wrench.moment, [0.0, 0.0, 0.2 * 500.0]);
        let e = read_mot(text.as_bytes(), &ExternalLoad::from_force("F_v")).unwrap_err();
        assert!(e.to_string().contains("(from --torque)"), "{e}");
    }

    #[test]
    fn bad_files_name_the_problem() {
        let row = "0 0 700 0 0.1 0 0 0 0 0";
        let e = read_mot("a\nb\n".as_bytes(), &load()).unwrap_err();
        assert_eq!(e.kind, MotErrorKind::NoEndHeader);
        let e = read_mot("x\nendheader\n".as_bytes(), &load()).unwrap_err();
        assert_eq!(e.kind, MotErrorKind::NoColumnRow);
        let text = mot(&[row]).replace("nRows=1", "nRows=3");
        let e = read_mot(text.as_bytes(), &load()).unwrap_err();
        assert_eq!(
            e.kind,
            MotErrorKind::RowCount {
                header: 3,
                found: 1
            }
        );
        assert!(e.to_string().contains("nRows=3"), "{e}");
        let text = mot(&[row]).replace("nColumns=10", "nColumns=11");
        let e = read_mot(text.as_bytes(), &load()).unwrap_err();
        assert!(matches!(
            e.kind,
            MotErrorKind::ColumnCount {
                header: 11,
                found: 10
            }
        ));
        let text = mot(&[row]).replace("nRows=1", "nRows=one");
        assert!(matches!(
            read_mot(text.as_bytes(), &load()).unwrap_err().kind,
            MotErrorKind::BadHeaderValue { .. }
        ));
        let e = read_mot(
            mot(&[row]).as_bytes(),
            &ExternalLoad::from_force("ground_force_l_v"),
        )
        .unwrap_err();
        assert_eq!(e.column.as_deref(), Some("ground_force_l_vx"));
        assert!(e.to_string().contains("`ground_force_r_v`"), "{e}");
        let e = read_mot(mot(&["0 0 700 0 0.1 0 0 0 0"]).as_bytes(), &load()).unwrap_err();
        assert_eq!(
            (e.line, &e.kind),
            (
                8,
                &MotErrorKind::RowLength {
                    cells: 9,
                    columns: 10
                }
            )
        );
        let e = read_mot(mot(&["0 0 700 0 nan 0 0 0 0 0"]).as_bytes(), &load()).unwrap_err();
        assert_eq!(e.column.as_deref(), Some("ground_force_r_px"));
        let e = read_mot(mot(&["0 0 700 0 0.1 0 0 0 0 x"]).as_bytes(), &load()).unwrap_err();
        assert_eq!(e.column.as_deref(), Some("ground_torque_r_z"));
        let e = read_mot(mot(&[row, row]).as_bytes(), &load()).unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (9, Some("time")));
        assert!(e.to_string().contains("repeats"), "{e}");
        let e = read_mot(mot(&[]).as_bytes(), &load()).unwrap_err();
        assert_eq!(e.kind, MotErrorKind::NoSamples);
    }
}
