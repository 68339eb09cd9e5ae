//! F/T traces as delimited text: by default `t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm` (s, N, N·m),
//! one sample per line.
//!
//! The header names the columns: the seven are found by name ([`Columns`], default [`HEADER`]),
//! in any order, and any other columns are ignored. The delimiter is the header's: a tab, else a
//! semicolon, else a comma (with a tab or semicolon, a decimal comma `1,5` is read as `1.5`). A
//! UTF-8 byte-order mark is skipped. An OpenSim storage file (`.mot`, `.sto`, with its
//! `endheader` line) is recognised and refused with a pointer to [`crate::mot`].
//!
//! Reading names the line (1-based, counting the header and any `#` comment lines) and the column
//! of every problem, so a bad file from a logger can be fixed by hand.
//!
//! Times must be seconds within `±2³² s` (where `f64` still resolves a microsecond, the
//! monitor's clock step) and increase by at least 1 µs from row to row: a repeated or backward
//! time is refused, not given a zero duration.

use crate::excerpt::{excerpt, excerpt_bytes};
use soleguard::Wrench;
use std::fmt;
use std::io::{BufReader, Read, Write};

/// The default column names, in the order [`Columns`] keeps them (and [`write_trace`] writes).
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

/// The header names of the seven quantities, in [`HEADER`] order (time, force x y z, moment
/// x y z).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Columns {
    /// The names, `names[k]` standing for `HEADER[k]`.
    pub names: [String; 7],
}

impl Default for Columns {
    fn default() -> Self {
        Columns {
            names: HEADER.map(String::from),
        }
    }
}

impl Columns {
    /// Parses `--columns` text: either seven names in [`HEADER`] order (`time,Fx,Fy,Fz,Mx,My,Mz`)
    /// or `QUANTITY=NAME` pairs for the ones that differ from the default
    /// (`t_s=time,fz_n=Fz`). Names may not repeat; the error quotes the text.
    pub fn parse(text: &str) -> Result<Self, String> {
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let mut c = Columns::default();
        if parts.iter().all(|p| !p.contains('=')) {
            if parts.len() != HEADER.len() || parts.iter().any(|p| p.is_empty()) {
                return Err(format!(
                    "--columns {text}: expected seven names in the order {} (time, force, \
                     moment), or QUANTITY=NAME pairs like t_s=time,fz_n=Fz",
                    HEADER.join(",")
                ));
            }
            for (k, p) in parts.iter().enumerate() {
                c.names[k] = (*p).to_string();
            }
        } else {
            for p in parts {
                let Some((q, name)) = p.split_once('=') else {
                    return Err(format!(
                        "--columns {text}: `{p}` is not QUANTITY=NAME (do not mix the two forms)"
                    ));
                };
                let (q, name) = (q.trim(), name.trim());
                let Some(k) = HEADER.iter().position(|h| *h == q) else {
                    return Err(format!(
                        "--columns {text}: `{q}` is not a quantity; they are {}",
                        HEADER.join(", ")
                    ));
                };
                if name.is_empty() {
                    return Err(format!("--columns {text}: no column name for `{q}`"));
                }
                c.names[k] = name.to_string();
            }
        }
        for (i, name) in c.names.iter().enumerate() {
            if let Some(j) = c.names[..i].iter().position(|n| n == name) {
                return Err(format!(
                    "--columns {text}: `{name}` is given for both {} and {}",
                    HEADER[j], HEADER[i]
                ));
            }
        }
        Ok(c)
    }
}

/// What is wrong with a trace file.
#[derive(Clone, Debug, PartialEq)]
pub enum TraceErrorKind {
    /// The file has no header line.
    Empty,
    /// A required column is not in the header; `found` lists the header's cells.
    MissingColumn {
        /// The header's cells as read (with the detected delimiter).
        found: Vec<String>,
        /// The delimiter the header was split on.
        delimiter: char,
    },
    /// A column name appears twice in the header.
    DuplicateColumn,
    /// The file is an OpenSim storage file (`endheader` on this line).
    OpenSimStorage,
    /// A row has fewer cells than the columns read need.
    MissingValue,
    /// A row has more cells than the header.
    ExtraValue {
        /// Cells in the row.
        cells: usize,
        /// Cells in the header.
        header: usize,
    },
    /// A cell is not UTF-8 text.
    NotUtf8 {
        /// The cell, escaped.
        text: String,
    },
    /// A cell is not a finite number.
    NotANumber {
        /// The cell's text (an escaped excerpt of a long one).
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
    /// Column name (as in the file's header) when the error is tied to one.
    pub column: Option<String>,
    /// What is wrong.
    pub kind: TraceErrorKind,
}

fn delimiter_name(d: char) -> &'static str {
    match d {
        '\t' => "tab",
        ';' => "semicolon",
        _ => "comma",
    }
}

/// The `line N, column `C`: ` prefix of a file error (`line` 0: none; either part may be absent).
pub(crate) fn write_location(
    f: &mut fmt::Formatter<'_>,
    line: usize,
    column: Option<&str>,
) -> fmt::Result {
    if line > 0 {
        write!(f, "line {line}")?;
    }
    if let Some(c) = column {
        if line > 0 {
            write!(f, ", ")?;
        }
        write!(f, "column `{c}`")?;
    }
    if line > 0 || column.is_some() {
        write!(f, ": ")?;
    }
    Ok(())
}

impl fmt::Display for TraceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_location(f, self.line, self.column.as_deref())?;
        let expected = HEADER.join(",");
        match &self.kind {
            TraceErrorKind::Empty => write!(
                f,
                "empty file: expected a header naming the columns `{expected}`"
            ),
            TraceErrorKind::MissingColumn { found, delimiter } => {
                let found = found
                    .iter()
                    .map(|c| format!("`{c}`"))
                    .collect::<Vec<_>>()
                    .join(" ");
                write!(
                    f,
                    "missing from the header (split on {}: {found}); the columns read are \
                     `{expected}` by default, map other names with --columns",
                    delimiter_name(*delimiter)
                )
            }
            TraceErrorKind::DuplicateColumn => write!(f, "appears twice in the header"),
            TraceErrorKind::OpenSimStorage => write!(
                f,
                "`endheader`: this is an OpenSim storage file (.mot/.sto), not a CSV trace: \
                 read it as one (`soleguard_logs::mot`; soleguard-replay does so by itself, the \
                 foot chosen with --force/--point/--torque)"
            ),
            TraceErrorKind::MissingValue => write!(f, "missing value"),
            TraceErrorKind::ExtraValue { cells, header } => {
                write!(f, "more values ({cells}) than the {header} header columns")
            }
            TraceErrorKind::NotANumber { text } => write!(f, "`{text}` is not a finite number"),
            TraceErrorKind::NotUtf8 { text } => write!(
                f,
                "`{text}` is not UTF-8 text: save the file as UTF-8 (or ASCII) text"
            ),
            TraceErrorKind::TimeOutOfRange { t } => write!(
                f,
                "time {t:e} s is beyond ±{MAX_ABS_TIME_S} s (2^32 s): the time must be seconds \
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

fn err(line: usize, column: Option<&str>, kind: TraceErrorKind) -> TraceError {
    TraceError {
        line,
        column: column.map(String::from),
        kind,
    }
}

/// The delimiter of a header line: a tab, else a semicolon, else a comma.
pub fn detect_delimiter(header: &str) -> char {
    if header.contains('\t') {
        '\t'
    } else if header.contains(';') {
        ';'
    } else {
        ','
    }
}

/// The longest line read (bytes): a longer one is an error, so a file without line ends (or a
/// giant cell) is refused instead of being held in memory.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// How many lines at the top are searched for an OpenSim `endheader` line.
const STORAGE_PROBE_LINES: usize = 200;

/// Reads a whole trace with the default columns ([`HEADER`]); see [`read_trace_with`].
pub fn read_trace<R: Read>(reader: R) -> Result<Vec<TraceSample>, TraceError> {
    read_trace_with(reader, &Columns::default())
}

/// Reads a whole trace into memory, taking the columns named by `columns` from the header
/// ([`TraceReader`] streams it instead).
pub fn read_trace_with<R: Read>(
    reader: R,
    columns: &Columns,
) -> Result<Vec<TraceSample>, TraceError> {
    TraceReader::new(reader, columns)?.collect()
}

/// What the CSV reader reads: the first lines read again, then the rest of the file.
type Input<R> = std::io::Chain<std::io::Cursor<Vec<u8>>, LineLimit<BufReader<R>>>;

/// A trace read row by row, in constant memory: yields one sample per data row, or the first
/// error (then nothing more). Blank lines and lines starting with `#` are skipped (but counted
/// in line numbers); cells may be quoted (`"1,5"`), rows may have any number of cells up to the
/// header's.
pub struct TraceReader<R: Read> {
    rows: csv::Reader<Input<R>>,
    record: csv::ByteRecord,
    delimiter: char,
    width: usize,
    index: [usize; 7],
    columns: Columns,
    previous: Option<(f64, usize)>,
    samples: usize,
    done: bool,
}

impl<R: Read> TraceReader<R> {
    /// Reads the header (its delimiter and the seven columns' places) and checks the file is no
    /// OpenSim storage file; the rows follow from the iterator.
    pub fn new(reader: R, columns: &Columns) -> Result<Self, TraceError> {
        let mut input = LineLimit::new(BufReader::new(reader));
        let mut prefix = Vec::new();
        let mut lines = 0;
        // The first lines, kept to find the header and an `endheader`, then read again by the
        // CSV reader.
        let mut header_line: Option<Vec<u8>> = None;
        // Past the probe, lines are read only until the header.
        while lines < STORAGE_PROBE_LINES || header_line.is_none() {
            let start = prefix.len();
            let n = read_line(&mut input, &mut prefix)
                .map_err(|e| err(lines + 1, None, TraceErrorKind::Io(e.to_string())))?;
            if n == 0 {
                break;
            }
            lines += 1;
            let mut line = trim_line(&prefix[start..]);
            if lines == 1 {
                line = line.strip_prefix("\u{feff}".as_bytes()).unwrap_or(line);
            }
            if lines <= STORAGE_PROBE_LINES && line == b"endheader" {
                return Err(err(lines, None, TraceErrorKind::OpenSimStorage));
            }
            if header_line.is_none() && !line.is_empty() && !line.starts_with(b"#") {
                header_line = Some(line.to_vec());
            }
        }
        if prefix.starts_with("\u{feff}".as_bytes()) {
            prefix.drain(..3);
        }
        let Some(header_line) = header_line else {
            return Err(err(0, None, TraceErrorKind::Empty));
        };
        let delimiter = detect_delimiter(&String::from_utf8_lossy(&header_line));
        let mut rows = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .delimiter(delimiter as u8)
            .comment(Some(b'#'))
            .from_reader(std::io::Cursor::new(prefix).chain(input));
        let mut record = csv::ByteRecord::new();
        loop {
            let line = rows.position().line() as usize;
            match rows.read_byte_record(&mut record) {
                Ok(true) if is_blank(&record) => continue,
                Ok(true) => break,
                Ok(false) => return Err(err(0, None, TraceErrorKind::Empty)),
                Err(e) => return Err(csv_error(line, e)),
            }
        }
        let n = record.position().map_or(1, |p| p.line() as usize);
        let (width, index) = find_columns(n, &record, delimiter, columns)?;
        Ok(TraceReader {
            rows,
            record,
            delimiter,
            width,
            index,
            columns: columns.clone(),
            previous: None,
            samples: 0,
            done: false,
        })
    }

    /// The next sample, `None` at the end of the file.
    fn next_sample(&mut self) -> Result<Option<TraceSample>, TraceError> {
        loop {
            let line = self.rows.position().line() as usize;
            match self.rows.read_byte_record(&mut self.record) {
                Ok(true) if is_blank(&self.record) => continue,
                Ok(true) => break,
                Ok(false) if self.samples == 0 => {
                    return Err(err(0, None, TraceErrorKind::NoSamples));
                }
                Ok(false) => return Ok(None),
                Err(e) => return Err(csv_error(line, e)),
            }
        }
        let n = self.record.position().map_or(0, |p| p.line() as usize);
        let sample = parse_row(
            n,
            &self.record,
            self.delimiter,
            self.width,
            &self.index,
            &self.columns,
        )?;
        check_time(n, sample.t, self.previous, &self.columns.names[0])?;
        self.previous = Some((sample.t, n));
        self.samples += 1;
        Ok(Some(sample))
    }
}

impl<R: Read> Iterator for TraceReader<R> {
    type Item = Result<TraceSample, TraceError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let next = self.next_sample().transpose();
        if !matches!(next, Some(Ok(_))) {
            self.done = true;
        }
        next
    }
}

/// A reader that fails on a line longer than [`MAX_LINE_BYTES`].
pub struct LineLimit<R> {
    inner: R,
    run: usize,
}

impl<R> LineLimit<R> {
    /// Wraps `inner`.
    pub fn new(inner: R) -> Self {
        LineLimit { inner, run: 0 }
    }
}

impl<R: Read> Read for LineLimit<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        let got = &buf[..n];
        self.run = match memchr::memrchr(b'\n', got) {
            Some(i) => n - i - 1,
            None => self.run + n,
        };
        if self.run > MAX_LINE_BYTES {
            return Err(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("a line longer than {MAX_LINE_BYTES} bytes (no line end, or a giant cell)"),
            ));
        }
        Ok(n)
    }
}

/// Appends one line (its `\n` included) to `out`; the number of bytes read, 0 at the end.
fn read_line<R: Read>(input: &mut R, out: &mut Vec<u8>) -> std::io::Result<usize> {
    let mut byte = [0u8; 1];
    let mut n = 0;
    loop {
        match input.read(&mut byte) {
            Ok(0) => return Ok(n),
            Ok(_) => {
                out.push(byte[0]);
                n += 1;
                if byte[0] == b'\n' {
                    return Ok(n);
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
}

/// A line without its line end and surrounding ASCII whitespace (a BOM kept).
fn trim_line(line: &[u8]) -> &[u8] {
    line.trim_ascii()
}

/// `true` for a row that holds nothing: no cells, one empty cell, or an indented `#` comment.
fn is_blank(r: &csv::ByteRecord) -> bool {
    r.iter().all(|c| c.trim_ascii().is_empty())
        || r.get(0).is_some_and(|c| c.trim_ascii().starts_with(b"#"))
}

/// A CSV reader error as a trace error on `line` (where the record began).
fn csv_error(line: usize, e: csv::Error) -> TraceError {
    let line = e.position().map_or(line, |p| p.line() as usize);
    err(line, None, TraceErrorKind::Io(e.to_string()))
}

/// The number of header cells and the cell index of each of the seven columns.
fn find_columns(
    n: usize,
    header: &csv::ByteRecord,
    delimiter: char,
    columns: &Columns,
) -> Result<(usize, [usize; 7]), TraceError> {
    let mut index = [0usize; 7];
    for (k, want) in columns.names.iter().enumerate() {
        let mut hits = header
            .iter()
            .enumerate()
            .filter(|(_, c)| c.trim_ascii() == want.as_bytes());
        match (hits.next(), hits.next()) {
            (Some((i, _)), None) => index[k] = i,
            (Some(_), Some(_)) => {
                return Err(err(n, Some(want), TraceErrorKind::DuplicateColumn));
            }
            (None, _) => {
                return Err(err(
                    n,
                    Some(want),
                    TraceErrorKind::MissingColumn {
                        found: header
                            .iter()
                            .take(MAX_LISTED_CELLS)
                            .map(excerpt_bytes)
                            .collect(),
                        delimiter,
                    },
                ));
            }
        }
    }
    Ok((header.len(), index))
}

/// How many header cells a missing-column error lists.
const MAX_LISTED_CELLS: usize = 24;

/// The time in whole microseconds, as the monitor's clock sees it.
fn micros(t: f64) -> f64 {
    (t * 1e6).round()
}

/// `t` (line `n`) is within [`MAX_ABS_TIME_S`] and at least 1 µs after `previous` (time, line).
/// `column` names the time column in errors.
pub fn check_time(
    n: usize,
    t: f64,
    previous: Option<(f64, usize)>,
    column: &str,
) -> Result<(), TraceError> {
    if t.abs() > MAX_ABS_TIME_S {
        return Err(err(n, Some(column), TraceErrorKind::TimeOutOfRange { t }));
    }
    match previous {
        Some((p, line)) if micros(t) <= micros(p) => Err(err(
            n,
            Some(column),
            TraceErrorKind::TimeNotIncreasing {
                t,
                previous: p,
                previous_line: line,
            },
        )),
        _ => Ok(()),
    }
}

/// Parses one cell as a finite number; with a delimiter other than a comma a decimal comma is
/// accepted.
pub fn parse_number(text: &str, delimiter: char) -> Option<f64> {
    let x = match text.parse::<f64>() {
        Ok(x) => x,
        Err(_) if delimiter != ',' && text.contains(',') => text.replace(',', ".").parse().ok()?,
        Err(_) => return None,
    };
    x.is_finite().then_some(x)
}

fn parse_row(
    n: usize,
    cells: &csv::ByteRecord,
    delimiter: char,
    width: usize,
    index: &[usize; 7],
    columns: &Columns,
) -> Result<TraceSample, TraceError> {
    // A trailing empty cell from a delimiter at the end of the line is not a value.
    let len = if cells.len() > width
        && cells
            .get(cells.len() - 1)
            .is_some_and(|c| c.trim_ascii().is_empty())
    {
        cells.len() - 1
    } else {
        cells.len()
    };
    if len > width {
        return Err(err(
            n,
            None,
            TraceErrorKind::ExtraValue {
                cells: len,
                header: width,
            },
        ));
    }
    let mut v = [0.0f64; 7];
    for (k, name) in columns.names.iter().enumerate() {
        let cell = cells
            .get(index[k])
            .map(<[u8]>::trim_ascii)
            .filter(|c| !c.is_empty())
            .ok_or_else(|| err(n, Some(name), TraceErrorKind::MissingValue))?;
        v[k] = std::str::from_utf8(cell)
            .ok()
            .and_then(|text| parse_number(text, delimiter))
            .ok_or_else(|| {
                let kind = match std::str::from_utf8(cell) {
                    Ok(text) => TraceErrorKind::NotANumber {
                        text: excerpt(text),
                    },
                    Err(_) => TraceErrorKind::NotUtf8 {
                        text: excerpt_bytes(cell),
                    },
                };
                err(n, Some(name), kind)
            })?;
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

    const H: &str = "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n";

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
        let e = read(&format!("{H}0,1,2,3,4,5,6\n0.1,1,2,x,4,5,6\n")).unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (3, Some("fz_n")));
        assert!(e.to_string().contains("line 3, column `fz_n`"), "{e}");
        let e = read(&format!("{H}0,1,2,3,4,5\n")).unwrap_err();
        assert_eq!(
            (e.line, e.column.as_deref(), e.kind),
            (2, Some("mz_nm"), TraceErrorKind::MissingValue)
        );
        let e = read("t_s,fx_n,fy_n,fz_n,mx_nm,my_nm\n0,1,2,3,4,5\n").unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (1, Some("mz_nm")));
        assert!(matches!(e.kind, TraceErrorKind::MissingColumn { .. }));
        assert!(e.to_string().contains("`my_nm`") && e.to_string().contains("--columns"));
        let e = read("").unwrap_err();
        assert_eq!(e.kind, TraceErrorKind::Empty);
        let e = read(H).unwrap_err();
        assert_eq!(e.kind, TraceErrorKind::NoSamples);
        let e = read(&format!("{H}0,1,2,3,4,5,NaN\n")).unwrap_err();
        assert_eq!(e.column.as_deref(), Some("mz_nm"));
        let e = read(&format!("{H}0,1,2,3,4,5,6,7\n")).unwrap_err();
        assert_eq!(
            e.kind,
            TraceErrorKind::ExtraValue {
                cells: 8,
                header: 7
            }
        );
        let e = read("t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm,fz_n\n0,1,2,3,4,5,6,7\n").unwrap_err();
        assert_eq!(
            (e.column.as_deref(), e.kind),
            (Some("fz_n"), TraceErrorKind::DuplicateColumn)
        );
    }

    /// The same three samples in every accepted layout.
    #[test]
    fn delimiters_extra_columns_order_and_bom() {
        let want = read(&format!(
            "{H}0,1,2,100,0.5,-0.25,0.125\n0.001,1.5,2,101,0,0,0\n0.002,0,0,99,1,2,3\n"
        ))
        .unwrap();
        let rows = [
            ["0", "1", "2", "100", "0.5", "-0.25", "0.125"],
            ["0.001", "1.5", "2", "101", "0", "0", "0"],
            ["0.002", "0", "0", "99", "1", "2", "3"],
        ];
        for d in ['\t', ';', ','] {
            // Columns shuffled, two extra (one of them text), a decimal comma unless `,` splits.
            let order = [3usize, 0, 6, 1, 2, 5, 4];
            let mut s = String::from("\u{feff}# logger\n");
            let mut head: Vec<&str> = order.iter().map(|&k| HEADER[k]).collect();
            head.insert(2, "label");
            head.push("cop_x");
            s.push_str(&head.join(&d.to_string()));
            s.push('\n');
            for r in &rows {
                let mut cells: Vec<String> = order
                    .iter()
                    .map(|&k| {
                        if d == ',' {
                            r[k].to_string()
                        } else {
                            r[k].replace('.', ",")
                        }
                    })
                    .collect();
                cells.insert(2, "heel strike".into());
                cells.push("7".into());
                s.push_str(&cells.join(&d.to_string()));
                s.push_str("\r\n");
            }
            assert_eq!(read(&s).unwrap(), want, "delimiter {d:?}");
        }
        // A BOM on a header-first file.
        assert_eq!(
            read(&format!("\u{feff}{H}0,1,2,100,0.5,-0.25,0.125\n"))
                .unwrap()
                .len(),
            1
        );
    }

    #[test]
    fn columns_map_other_names() {
        let text = "Time\tFX\tFY\tFZ\tMX\tMY\tMZ\n0\t1\t2\t3\t4\t5\t6\n";
        let c = Columns::parse("Time,FX,FY,FZ,MX,MY,MZ").unwrap();
        let s = read_trace_with(text.as_bytes(), &c).unwrap();
        assert_eq!(s[0].wrench, Wrench::new([1.0, 2.0, 3.0], [4.0, 5.0, 6.0]));
        let c = Columns::parse("t_s=time,fz_n=Fz").unwrap();
        assert_eq!(c.names[0], "time");
        assert_eq!(c.names[3], "Fz");
        assert_eq!(c.names[1], "fx_n");
        let text = "time,fx_n,fy_n,Fz,mx_nm,my_nm,mz_nm\n0.5,0,0,80,0,0,0\n0.4,0,0,80,0,0,0\n";
        let e = read_trace_with(text.as_bytes(), &c).unwrap_err();
        assert_eq!((e.line, e.column.as_deref()), (3, Some("time")));
        for bad in [
            "a,b",
            "t_s=a,b",
            "speed=v",
            "t_s=",
            "t_s=a,fx_n=a",
            "a,b,c,d,e,f,a",
        ] {
            assert!(Columns::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn opensim_storage_is_recognised() {
        let mot = "walk.mot\nversion=1\nnRows=1\nnColumns=2\ninDegrees=no\nendheader\n\
                   time\tground_force_vy\n0\t700\n";
        let e = read(mot).unwrap_err();
        assert_eq!((e.line, &e.kind), (6, &TraceErrorKind::OpenSimStorage));
        assert!(e.to_string().contains("OpenSim"), "{e}");
    }

    #[test]
    fn times_must_increase_within_range() {
        let rows = |ts: &[&str]| {
            let mut s = H.to_string();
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
            assert_eq!(
                (e.line, e.column.as_deref()),
                (bad_line, Some("t_s")),
                "{ts:?}"
            );
            assert!(
                matches!(e.kind, TraceErrorKind::TimeNotIncreasing { previous_line, .. } if previous_line == bad_line - 1),
                "{e}"
            );
            assert!(e.to_string().contains(how), "{e}");
        }
        for t in ["1e308", "-1e308", "4294967296.5", "1781000000000"] {
            let e = rows(&["0", t]).unwrap_err();
            assert_eq!((e.line, e.column.as_deref()), (3, Some("t_s")), "{t}");
            assert!(
                matches!(e.kind, TraceErrorKind::TimeOutOfRange { .. }),
                "{e}"
            );
        }
        assert_eq!(rows(&["-4294967296", "4294967296"]).unwrap().len(), 2);
    }
}
