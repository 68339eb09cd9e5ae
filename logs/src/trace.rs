//! F/T traces as CSV: `t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm`, one sample per line (s, N, N·m).
//!
//! Reading names the line (1-based, counting the header and any `#` comment lines) and the column
//! of every problem, so a bad file from a logger can be fixed by hand.
//!
//! Times must be seconds within `±2³² s` (where `f64` still resolves a microsecond, the
//! monitor's clock step) and increase by at least 1 µs from row to row: a repeated or backward
//! time is refused, not given a zero duration.

use soleguard::Wrench;
use std::fmt;
use std::io::{BufRead, Write};

/// The header every trace starts with (after optional `#` comment lines).
pub const HEADER: [&str; 7] = ["t_s", "fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"];

/// The largest `|t_s|` accepted (s): `2³²` s (136 years, so a Unix time in seconds fits), where
/// the `f64` spacing is still below the monitor's 1 µs clock step.
pub const MAX_ABS_TIME_S: f64 = 4_294_967_296.0;

/// One F/T sample: time (s) and wrench (N, N·m) in whatever frame the file is in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceSample {
    /// Time stamp (s).
    pub t: f64,
    /// Force (N) and moment (N·m).
    pub wrench: Wrench,
}

/// What is wrong with a trace file.
#[derive(Clone, Debug, PartialEq)]
pub enum TraceErrorKind {
    /// The file has no header line.
    Empty,
    /// The header is not [`HEADER`]; `found` is the offending header cell (or the whole line).
    WrongHeader {
        /// What the header said.
        found: String,
    },
    /// A required column is missing from the header.
    MissingColumn,
    /// A row has fewer cells than the header.
    MissingValue,
    /// A row has more cells than the header.
    ExtraValue,
    /// A cell is not a finite number.
    NotANumber {
        /// The cell's text.
        text: String,
    },
    /// `|t_s|` is above [`MAX_ABS_TIME_S`].
    TimeOutOfRange {
        /// The time (s).
        t: f64,
    },
    /// The time is not at least 1 µs after the previous row's (a repeat or a step back, or two
    /// rows within the same microsecond).
    TimeNotIncreasing {
        /// This row's time (s).
        t: f64,
        /// The previous row's time (s).
        previous: f64,
        /// The previous row's 1-based line.
        previous_line: usize,
    },
    /// The header is fine but no sample follows.
    NoSamples,
    /// Reading the file failed.
    Io(String),
}

/// A trace error with its place: `line` is 1-based, `column` the header name when known.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceError {
    /// 1-based line number (0 when the error is not tied to a line).
    pub line: usize,
    /// Column name when the error is tied to one.
    pub column: Option<&'static str>,
    /// What is wrong.
    pub kind: TraceErrorKind,
}

impl fmt::Display for TraceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.line > 0 {
            write!(f, "line {}", self.line)?;
        }
        if let Some(c) = self.column {
            write!(f, ", column `{c}`")?;
        }
        if self.line > 0 || self.column.is_some() {
            write!(f, ": ")?;
        }
        let expected = HEADER.join(",");
        match &self.kind {
            TraceErrorKind::Empty => write!(f, "empty file: expected the header `{expected}`"),
            TraceErrorKind::WrongHeader { found } => {
                write!(f, "wrong header cell `{found}`: expected `{expected}`")
            }
            TraceErrorKind::MissingColumn => {
                write!(f, "missing column in header: expected `{expected}`")
            }
            TraceErrorKind::MissingValue => write!(f, "missing value"),
            TraceErrorKind::ExtraValue => write!(f, "more values than the 7 header columns"),
            TraceErrorKind::NotANumber { text } => write!(f, "`{text}` is not a finite number"),
            TraceErrorKind::TimeOutOfRange { t } => write!(
                f,
                "time {t:e} s is beyond ±{MAX_ABS_TIME_S} s (2^32 s): `t_s` must be seconds \
                 (a time in ms or µs, e.g. a Unix time, must be divided by 1e3 or 1e6)"
            ),
            TraceErrorKind::TimeNotIncreasing {
                t,
                previous,
                previous_line,
            } => {
                let how = if t < previous {
                    "goes back from"
                } else if t == previous {
                    "repeats"
                } else {
                    "is less than 1 µs after"
                };
                write!(
                    f,
                    "time {t} s {how} {previous} s on line {previous_line}: times must increase \
                     by at least 1 µs (the monitor's clock step), one row per sample in time order"
                )
            }
            TraceErrorKind::NoSamples => write!(f, "header but no samples"),
            TraceErrorKind::Io(e) => write!(f, "read error: {e}"),
        }
    }
}

impl std::error::Error for TraceError {}

fn err(line: usize, column: Option<&'static str>, kind: TraceErrorKind) -> TraceError {
    TraceError { line, column, kind }
}

/// Reads a whole trace. Blank lines and lines starting with `#` are skipped (but counted).
pub fn read_trace<R: BufRead>(reader: R) -> Result<Vec<TraceSample>, TraceError> {
    let mut header_seen = false;
    let mut samples: Vec<TraceSample> = Vec::new();
    let mut previous: Option<(f64, usize)> = None;
    for (i, line) in reader.lines().enumerate() {
        let n = i + 1;
        let line = line.map_err(|e| err(n, None, TraceErrorKind::Io(e.to_string())))?;
        let line = line.trim_end_matches('\r');
        if line.trim().is_empty() || line.trim_start().starts_with('#') {
            continue;
        }
        if !header_seen {
            check_header(n, line)?;
            header_seen = true;
            continue;
        }
        let sample = parse_row(n, line)?;
        check_time(n, sample.t, previous)?;
        previous = Some((sample.t, n));
        samples.push(sample);
    }
    if !header_seen {
        return Err(err(0, None, TraceErrorKind::Empty));
    }
    if samples.is_empty() {
        return Err(err(0, None, TraceErrorKind::NoSamples));
    }
    Ok(samples)
}

fn check_header(n: usize, line: &str) -> Result<(), TraceError> {
    let cells: Vec<&str> = line.split(',').map(str::trim).collect();
    for (k, want) in HEADER.iter().enumerate() {
        match cells.get(k) {
            Some(c) if c == want => {}
            Some(c) if cells.len() >= HEADER.len() => {
                let found = (*c).to_string();
                return Err(err(n, Some(want), TraceErrorKind::WrongHeader { found }));
            }
            _ => return Err(err(n, Some(want), TraceErrorKind::MissingColumn)),
        }
    }
    if cells.len() > HEADER.len() {
        return Err(err(
            n,
            None,
            TraceErrorKind::WrongHeader {
                found: cells[HEADER.len()].to_string(),
            },
        ));
    }
    Ok(())
}

/// The time in whole microseconds, as the monitor's clock sees it.
fn micros(t: f64) -> f64 {
    (t * 1e6).round()
}

/// `t` (line `n`) is within [`MAX_ABS_TIME_S`] and at least 1 µs after `previous` (time, line).
fn check_time(n: usize, t: f64, previous: Option<(f64, usize)>) -> Result<(), TraceError> {
    if t.abs() > MAX_ABS_TIME_S {
        return Err(err(
            n,
            Some(HEADER[0]),
            TraceErrorKind::TimeOutOfRange { t },
        ));
    }
    match previous {
        Some((p, line)) if micros(t) <= micros(p) => Err(err(
            n,
            Some(HEADER[0]),
            TraceErrorKind::TimeNotIncreasing {
                t,
                previous: p,
                previous_line: line,
            },
        )),
        _ => Ok(()),
    }
}

fn parse_row(n: usize, line: &str) -> Result<TraceSample, TraceError> {
    let mut v = [0.0f64; 7];
    let mut cells = line.split(',');
    for (k, name) in HEADER.iter().enumerate() {
        let text = cells
            .next()
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .ok_or_else(|| err(n, Some(name), TraceErrorKind::MissingValue))?;
        v[k] = text
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                err(
                    n,
                    Some(name),
                    TraceErrorKind::NotANumber {
                        text: text.to_string(),
                    },
                )
            })?;
    }
    if cells.next().is_some() {
        return Err(err(n, None, TraceErrorKind::ExtraValue));
    }
    Ok(TraceSample {
        t: v[0],
        wrench: Wrench::new([v[1], v[2], v[3]], [v[4], v[5], v[6]]),
    })
}

/// Writes a trace with fixed precision (time 0.1 ms, force 1 mN, moment 0.1 mN·m), so files are
/// byte-for-byte reproducible. `comments` become leading `# ` lines.
pub fn write_trace<W: Write>(
    mut out: W,
    comments: &[String],
    samples: &[TraceSample],
) -> std::io::Result<()> {
    for c in comments {
        writeln!(out, "# {c}")?;
    }
    writeln!(out, "{}", HEADER.join(","))?;
    for s in samples {
        let f = s.wrench.force;
        let m = s.wrench.moment;
        writeln!(
            out,
            "{:.4},{:.3},{:.3},{:.3},{:.4},{:.4},{:.4}",
            s.t,
            zero(f[0], 3),
            zero(f[1], 3),
            zero(f[2], 3),
            zero(m[0], 4),
            zero(m[1], 4),
            zero(m[2], 4)
        )?;
    }
    Ok(())
}

/// Maps values that print as `-0.000` to `0`, so a sign never flips between runs on rounding.
fn zero(x: f64, decimals: i32) -> f64 {
    if x.abs() < 0.5 * 10f64.powi(-decimals) {
        0.0
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &str) -> Result<Vec<TraceSample>, TraceError> {
        read_trace(s.as_bytes())
    }

    #[test]
    fn round_trip() {
        let s = vec![TraceSample {
            t: 0.001,
            wrench: Wrench::new([1.0, -2.5, 176.4], [0.1, -0.2, 0.0312]),
        }];
        let mut buf = Vec::new();
        write_trace(&mut buf, &["hello".into()], &s).unwrap();
        let back = read(std::str::from_utf8(&buf).unwrap()).unwrap();
        assert_eq!(back, s);
    }

    #[test]
    fn errors_name_line_and_column() {
        let h = "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n";
        let e = read(&format!("{h}0,1,2,3,4,5,6\n0.1,1,2,x,4,5,6\n")).unwrap_err();
        assert_eq!((e.line, e.column), (3, Some("fz_n")));
        assert!(e.to_string().contains("line 3, column `fz_n`"), "{e}");
        let e = read(&format!("{h}0,1,2,3,4,5\n")).unwrap_err();
        assert_eq!(
            (e.line, e.column, e.kind),
            (2, Some("mz_nm"), TraceErrorKind::MissingValue)
        );
        let e = read("t_s,fx_n,fy_n,fz_n,mx_nm,my_nm\n0,1,2,3,4,5\n").unwrap_err();
        assert_eq!((e.line, e.kind), (1, TraceErrorKind::MissingColumn));
        let e = read("").unwrap_err();
        assert_eq!(e.kind, TraceErrorKind::Empty);
        let e = read(h).unwrap_err();
        assert_eq!(e.kind, TraceErrorKind::NoSamples);
        let e = read(&format!("{h}0,1,2,3,4,5,NaN\n")).unwrap_err();
        assert_eq!(e.column, Some("mz_nm"));
    }

    #[test]
    fn times_must_increase_within_range() {
        let h = "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n";
        let rows = |ts: &[&str]| {
            let mut s = h.to_string();
            for t in ts {
                s.push_str(&format!("{t},0,0,100,0,0,0\n"));
            }
            read(&s)
        };
        assert_eq!(rows(&["0", "0.001", "0.002"]).unwrap().len(), 3);
        // A Unix time in seconds at 1 kHz is fine.
        assert_eq!(
            rows(&["1781000000.000", "1781000000.001"]).unwrap().len(),
            2
        );
        for (ts, bad_line, how) in [
            (&["0", "0.001", "0.001"][..], 4, "repeats"),
            (&["0", "0.002", "0.001"][..], 4, "goes back"),
            (&["0", "0.0000004"][..], 3, "less than 1 µs"),
        ] {
            let e = rows(ts).unwrap_err();
            assert_eq!((e.line, e.column), (bad_line, Some("t_s")), "{ts:?}");
            assert!(
                matches!(e.kind, TraceErrorKind::TimeNotIncreasing { previous_line, .. } if previous_line == bad_line - 1),
                "{e}"
            );
            assert!(e.to_string().contains(how), "{e}");
        }
        for t in ["1e308", "-1e308", "4294967296.5", "1781000000000"] {
            let e = rows(&["0", t]).unwrap_err();
            assert_eq!((e.line, e.column), (3, Some("t_s")), "{t}");
            assert!(
                matches!(e.kind, TraceErrorKind::TimeOutOfRange { .. }),
                "{e}"
            );
        }
        assert_eq!(rows(&["-4294967296", "4294967296"]).unwrap().len(), 2);
    }
}
