//! ROS 2 bags as a replay input: a bag folder (its `metadata.yaml` naming the storage files), an
//! MCAP file (`.mcap`, chunks uncompressed, zstd or lz4) or a sqlite3 file (`.db3`), one topic
//! of `geometry_msgs/msg/WrenchStamped` or `geometry_msgs/msg/Wrench`, streamed message by
//! message.
//!
//! Messages are CDR (either byte order), decoded by [`decode_wrench`]: the two message layouts
//! are fixed (a time, a string, six doubles), so a short reader of our own does it without a
//! ROS or DDS dependency. Times: `header.stamp` of a `WrenchStamped` ([`Clock`]: a stamp that is
//! zero, not after the previous sample's time or more than [`MAX_STAMP_LEAD_S`] ahead of its
//! receive time is replaced, that one stamp only, counted and warned about); the receive time
//! for a `Wrench`.
//!
//! A damaged or foreign bag is an error naming the file and the record: a message on a channel
//! (MCAP) or topic id (`.db3`) that nothing declares, a storage file `metadata.yaml` names
//! outside the bag folder (`..`, an absolute path, a symlink out) or that is not a regular file.

use crate::trace::{TraceSample, check_time};
use soleguard_logs::excerpt::excerpt;
use std::collections::{BTreeMap, HashMap};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The two message types read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WrenchType {
    /// `geometry_msgs/msg/WrenchStamped`: header (stamp, frame id), then the wrench.
    Stamped,
    /// `geometry_msgs/msg/Wrench`: force and torque only.
    Plain,
}

impl WrenchType {
    /// The type of the ROS 2 type name, if it is one of the two.
    pub fn of(name: &str) -> Option<Self> {
        match name {
            "geometry_msgs/msg/WrenchStamped" => Some(WrenchType::Stamped),
            "geometry_msgs/msg/Wrench" => Some(WrenchType::Plain),
            _ => None,
        }
    }
}

/// A decoded message: the header stamp `(sec, nanosec)` when the type has one, and the force
/// and torque `[fx, fy, fz, tx, ty, tz]` (N, N·m).
pub type Decoded = (Option<(i32, u32)>, [f64; 6]);

/// One topic's raw messages in order: `(receive time ns, CDR bytes)`, or the first error.
type Messages = Box<dyn Iterator<Item = Result<(u64, Vec<u8>), String>> + Send>;

/// Decodes one CDR message (4-byte encapsulation header, either byte order): the header stamp
/// `(sec, nanosec)` of a `WrenchStamped` and the force and torque (N, N·m).
pub fn decode_wrench(kind: WrenchType, data: &[u8]) -> Result<Decoded, String> {
    if data.len() < 4 {
        return Err(format!("{} bytes: too short for a CDR message", data.len()));
    }
    let little = match (data[0], data[1]) {
        (0, 1) => true,
        (0, 0) => false,
        (a, b) => {
            return Err(format!(
                "CDR representation 0x{a:02x}{b:02x}: only plain CDR (0x0000 big-endian, 0x0001 \
                 little-endian) is read"
            ));
        }
    };
    let body = &data[4..];
    let mut pos = 0usize;
    let mut take = |n: usize, align: usize| -> Result<&[u8], String> {
        pos = pos.div_ceil(align) * align;
        let end = pos + n;
        let bytes = body
            .get(pos..end)
            .ok_or_else(|| format!("{} bytes: the message ends early", data.len()))?;
        pos = end;
        Ok(bytes)
    };
    let u32_of = |b: &[u8]| {
        let a = [b[0], b[1], b[2], b[3]];
        if little {
            u32::from_le_bytes(a)
        } else {
            u32::from_be_bytes(a)
        }
    };
    let stamp = match kind {
        WrenchType::Stamped => {
            let sec = u32_of(take(4, 4)?) as i32;
            let nanosec = u32_of(take(4, 4)?);
            let len = u32_of(take(4, 4)?) as usize;
            take(len, 1)?;
            Some((sec, nanosec))
        }
        WrenchType::Plain => None,
    };
    let mut v = [0.0f64; 6];
    for x in v.iter_mut() {
        let b = take(8, 8)?;
        let a = [b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]];
        *x = if little {
            f64::from_le_bytes(a)
        } else {
            f64::from_be_bytes(a)
        };
    }
    // CDR may pad a message to its alignment, never by more: longer bytes are another type
    // (a `WrenchStamped` read as a `Wrench` would give numbers from its header).
    if body.len() - pos.min(body.len()) > 7 {
        let name = match kind {
            WrenchType::Stamped => "geometry_msgs/msg/WrenchStamped",
            WrenchType::Plain => "geometry_msgs/msg/Wrench",
        };
        return Err(format!(
            "{} bytes: longer than a {name} ({} bytes): a message of another type?",
            data.len(),
            pos + 4
        ));
    }
    Ok((stamp, v))
}

/// A bag's storage format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Storage {
    Mcap,
    Sqlite,
}

/// One topic of a bag: name, type and message count.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topic {
    /// The topic name.
    pub name: String,
    /// Its ROS 2 type.
    pub type_name: String,
    /// Messages on it.
    pub count: u64,
}

/// One wrench topic of a ROS 2 bag, read as samples.
#[derive(Clone, Debug)]
pub struct Bag {
    /// What was given (file or folder), for messages.
    pub given: PathBuf,
    files: Vec<PathBuf>,
    storage: Storage,
    /// The topic read.
    pub topic: String,
    kind: WrenchType,
    /// What a complete pass replaced of the header stamps ([`Clock`]), and the first sample's
    /// time.
    pub stamps: Arc<Mutex<StampCounts>>,
}

/// How far a header stamp may be ahead of its receive time on the stamps' own clock (s): the
/// previous sample's time plus the receive-time step since it (for the first message, its
/// receive time plus the median stamp − receive offset of the first [`LOOK_AHEAD`]
/// messages). A stamp farther ahead is a glitch and is replaced like a backward one.
pub const MAX_STAMP_LEAD_S: f64 = 1.0;

/// Messages read ahead at the start of a pass to find the stamps' offset from the receive times.
const LOOK_AHEAD: usize = 32;

/// The header stamps a pass replaced, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StampCounts {
    /// Messages read.
    pub messages: usize,
    /// Stamps that were zero.
    pub zero: usize,
    /// Stamps not after the previous sample's time (by at least 1 µs).
    pub backward: usize,
    /// Stamps more than [`MAX_STAMP_LEAD_S`] ahead of their receive time.
    pub ahead: usize,
    /// The first replaced message (1-based).
    pub first: Option<usize>,
    /// The first sample's time (ns since the Unix epoch).
    pub first_ns: Option<i64>,
}

impl StampCounts {
    /// Stamps replaced.
    pub fn replaced(&self) -> usize {
        self.zero + self.backward + self.ahead
    }
}

/// Why a header stamp was not used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Replaced {
    Zero,
    Backward,
    Ahead,
}

/// The times of a stamped topic: each message keeps its header stamp unless that stamp is zero,
/// not after the previous sample's time, or more than [`MAX_STAMP_LEAD_S`] ahead of its receive
/// time; such a stamp alone is replaced, by the previous sample's time plus the last good stamp
/// step (the receive-time step before there is one), so one bad stamp costs one sample's time
/// and never the rest of the bag.
#[derive(Clone, Copy, Debug, Default)]
pub struct Clock {
    /// The previous sample's time and receive time (s).
    previous: Option<(f64, f64)>,
    /// The last step between two kept stamps (s).
    step: Option<f64>,
    /// The median `stamp − receive` of the first messages (s).
    offset: Option<f64>,
}

/// `t` in whole microseconds, as the replay resolves times.
fn micros(t: f64) -> f64 {
    (t * 1e6).round()
}

impl Clock {
    /// A clock whose first message is judged against `offset` (`stamp − receive`, s).
    pub fn new(offset: Option<f64>) -> Self {
        Clock {
            offset,
            ..Clock::default()
        }
    }

    /// The time of a message with header stamp `stamp` (`(sec, nanosec)`, `None` for a type
    /// without a header) received at `received` (s), and why its stamp was replaced.
    fn time(&mut self, stamp: Option<(i32, u32)>, received: f64) -> (f64, Option<Replaced>) {
        let Some((sec, nanosec)) = stamp else {
            self.previous = Some((received, received));
            return (received, None);
        };
        let s = sec as f64 + nanosec as f64 * 1e-9;
        let predicted = match self.previous {
            Some((t, r)) => Some(t + (received - r)),
            None => self.offset.map(|o| received + o),
        };
        let why = if (sec, nanosec) == (0, 0) {
            Some(Replaced::Zero)
        } else if self.previous.is_some_and(|(t, _)| micros(s) <= micros(t)) {
            Some(Replaced::Backward)
        } else if predicted.is_some_and(|p| s - p > MAX_STAMP_LEAD_S) {
            Some(Replaced::Ahead)
        } else {
            None
        };
        let t = match (why, self.previous) {
            (None, previous) => {
                self.step = previous.map(|(t, _)| s - t).or(self.step);
                s
            }
            (Some(_), Some((t, r))) => t + self.step.unwrap_or(received - r).max(1e-6),
            (Some(_), None) => received + self.offset.unwrap_or(0.0),
        };
        self.previous = Some((t, received));
        (t, why)
    }
}

/// `true` for what [`Bag::open`] reads: a folder with `metadata.yaml`, a `.mcap` or a `.db3`.
pub fn is_bag(path: &Path) -> bool {
    path.join("metadata.yaml").is_file()
        || matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("mcap" | "db3")
        )
}

/// The most bytes of a `metadata.yaml` read (rosbag2 writes a few kB).
const MAX_METADATA_BYTES: u64 = 1 << 20;

/// The storage files a `metadata.yaml` names (`relative_file_paths`, block or flow list) and its
/// `storage_identifier`. Each must be a plain name or relative path inside the bag folder (no
/// `..`, not absolute, no symlink leading out) naming a regular file.
fn read_metadata(dir: &Path) -> Result<(Vec<PathBuf>, Option<String>), String> {
    let meta = dir.join("metadata.yaml");
    let text = super::input::read_small(&meta, MAX_METADATA_BYTES, "rosbag2 metadata file")?;
    let unquote = |s: &str| s.trim().trim_matches(|c| c == '"' || c == '\'').to_string();
    let mut files = Vec::new();
    let mut storage = None;
    let mut lines = text.lines().enumerate().peekable();
    while let Some((n, line)) = lines.next() {
        let t = line.trim();
        if let Some(v) = t.strip_prefix("storage_identifier:") {
            storage = Some(unquote(v));
        } else if let Some(v) = t.strip_prefix("relative_file_paths:") {
            let v = v.trim();
            if let Some(list) = v.strip_prefix('[').and_then(|v| v.strip_suffix(']')) {
                files.extend(list.split(',').map(unquote).filter(|s| !s.is_empty()));
            } else if !v.is_empty() {
                return Err(format!(
                    "{}: line {}: `relative_file_paths` is `{}`, not a list of the bag's \
                     storage files",
                    meta.display(),
                    n + 1,
                    excerpt(v)
                ));
            } else {
                while let Some(item) = lines.peek().and_then(|(_, l)| l.trim().strip_prefix("- ")) {
                    files.push(unquote(item));
                    lines.next();
                }
            }
        }
    }
    if files.is_empty() {
        return Err(format!(
            "{}: no `relative_file_paths` (the bag's storage files)",
            meta.display()
        ));
    }
    let canonical_dir =
        std::fs::canonicalize(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut paths = Vec::new();
    for f in files {
        let shown = excerpt(&f);
        let rel = Path::new(&f);
        let plain = rel
            .components()
            .all(|c| matches!(c, std::path::Component::Normal(_)));
        if !plain {
            return Err(format!(
                "{}: names the storage file `{shown}`, which is not a path inside the bag \
                 folder (absolute, or with `..`): refused",
                meta.display()
            ));
        }
        let p = dir.join(rel);
        let real = match std::fs::canonicalize(&p) {
            Ok(real) => real,
            Err(_) => {
                return Err(format!(
                    "{}: names the storage file `{shown}`, which is not in {}",
                    meta.display(),
                    dir.display()
                ));
            }
        };
        if !real.starts_with(&canonical_dir) {
            return Err(format!(
                "{}: names the storage file `{shown}`, a symlink leading out of the bag folder \
                 {}: refused",
                meta.display(),
                dir.display()
            ));
        }
        if !real.is_file() {
            return Err(format!(
                "{}: names the storage file `{shown}`, which is not a regular file",
                meta.display()
            ));
        }
        paths.push(p);
    }
    Ok((paths, storage))
}

/// At most this many topics are listed in an error.
const LISTED_TOPICS: usize = 20;

impl Bag {
    /// Opens the bag at `path` (folder, `.mcap` or `.db3`) and chooses `topic`; without it the
    /// bag's only topic. A missing, unknown or wrongly typed topic is an error listing the
    /// bag's topics with their types and message counts.
    pub fn open(path: &Path, topic: Option<&str>) -> Result<Self, String> {
        let (files, declared) = if path.is_dir() {
            read_metadata(path)?
        } else {
            (vec![path.to_path_buf()], None)
        };
        let ext = files[0].extension().and_then(|e| e.to_str());
        let storage = match (declared.as_deref(), ext) {
            (Some("sqlite3"), _) | (None, Some("db3")) => Storage::Sqlite,
            (Some("mcap"), _) | (None, Some("mcap")) => Storage::Mcap,
            (Some(other), _) => {
                return Err(format!(
                    "{}: storage `{}` is not read (mcap or sqlite3)",
                    path.display(),
                    excerpt(other)
                ));
            }
            (None, _) => Storage::Mcap,
        };
        let mut topics: BTreeMap<String, Topic> = BTreeMap::new();
        for f in &files {
            let found = match storage {
                Storage::Mcap => mcap_topics(f)?,
                Storage::Sqlite => sqlite_topics(f)?,
            };
            for t in found {
                topics
                    .entry(t.name.clone())
                    .and_modify(|e| e.count += t.count)
                    .or_insert(t);
            }
        }
        let list = || {
            if topics.is_empty() {
                "the bag has no topics".to_string()
            } else {
                let mut rows: Vec<String> = topics
                    .values()
                    .take(LISTED_TOPICS)
                    .map(|t| {
                        format!(
                            "  {} ({}, {} messages)",
                            excerpt(&t.name),
                            excerpt(&t.type_name),
                            t.count
                        )
                    })
                    .collect();
                if topics.len() > LISTED_TOPICS {
                    rows.push(format!("  … and {} more", topics.len() - LISTED_TOPICS));
                }
                format!("the bag's topics:\n{}", rows.join("\n"))
            }
        };
        let at = path.display();
        let chosen = match topic {
            Some(name) => topics
                .get(name)
                .ok_or_else(|| format!("{at}: no topic `{}`; {}", excerpt(name), list()))?,
            None if topics.len() == 1 => topics.values().next().ok_or_else(list)?,
            None => {
                return Err(format!(
                    "{at}: choose the wrench topic with --topic NAME; {}",
                    list()
                ));
            }
        };
        let kind = WrenchType::of(&chosen.type_name).ok_or_else(|| {
            format!(
                "{at}: topic {} has type {}: the replay reads geometry_msgs/msg/WrenchStamped or \
                 geometry_msgs/msg/Wrench; {}",
                excerpt(&chosen.name),
                excerpt(&chosen.type_name),
                list()
            )
        })?;
        if chosen.count == 0 {
            return Err(format!(
                "{at}: topic {} has no messages (an empty bag)",
                excerpt(&chosen.name)
            ));
        }
        Ok(Bag {
            given: path.to_path_buf(),
            files,
            storage,
            topic: chosen.name.clone(),
            kind,
            stamps: Arc::new(Mutex::new(StampCounts::default())),
        })
    }

    /// The topic's raw messages, in order, as one stream over the storage files.
    fn messages(&self) -> Messages {
        let mut files = self.files.clone().into_iter();
        let topic = self.topic.clone();
        let storage = self.storage;
        let mut current: Option<Messages> = None;
        let mut failed = false;
        Box::new(std::iter::from_fn(move || {
            loop {
                if failed {
                    return None;
                }
                if current.is_none() {
                    let f = files.next()?;
                    let opened = match storage {
                        Storage::Mcap => {
                            McapMessages::open(&f, &topic).map(|m| Box::new(m) as Messages)
                        }
                        Storage::Sqlite => sqlite_messages(&f, &topic),
                    };
                    match opened {
                        Ok(m) => current = Some(m),
                        Err(e) => {
                            failed = true;
                            return Some(Err(e));
                        }
                    }
                }
                match current.as_mut().and_then(Iterator::next) {
                    None => current = None,
                    Some(m) => {
                        failed = m.is_err();
                        return Some(m);
                    }
                }
            }
        }))
    }

    /// The topic's samples, in order, as one stream over the storage files (times as the bag
    /// gives them, s; [`Clock`]).
    pub fn samples(&self) -> Result<super::Samples<'_>, String> {
        let mut messages = self.messages();
        // The first messages, read ahead: their median stamp − receive offset judges the first
        // stamp (a first stamp far ahead is replaced like any other).
        let ahead: Vec<_> = messages.by_ref().take(LOOK_AHEAD).collect();
        let mut offsets: Vec<f64> = ahead
            .iter()
            .filter_map(|m| {
                let (log_time, data) = m.as_ref().ok()?;
                let ((sec, nanosec), _) = match decode_wrench(self.kind, data).ok()? {
                    (Some(st), v) if st != (0, 0) => (st, v),
                    _ => return None,
                };
                Some(sec as f64 + nanosec as f64 * 1e-9 - *log_time as f64 * 1e-9)
            })
            .collect();
        offsets.sort_by(f64::total_cmp);
        let mut clock = Clock::new(offsets.get(offsets.len() / 2).copied());
        // This pass's counts, published when it has read every message (two passes may run at
        // once: the same bag gives both the same counts).
        let mut counts = StampCounts::default();
        let mut previous: Option<(f64, usize)> = None;
        let mut index = 0usize;
        let mut failed = false;
        let mut messages = ahead.into_iter().chain(messages);
        Ok(Box::new(std::iter::from_fn(move || {
            if failed {
                return None;
            }
            let Some(next) = messages.next() else {
                *self.lock_stamps() = counts;
                return None;
            };
            index += 1;
            let sample = next.and_then(|(log_time, data)| {
                self.sample(
                    index,
                    log_time,
                    &data,
                    &mut clock,
                    &mut previous,
                    &mut counts,
                )
            });
            failed = sample.is_err();
            Some(sample)
        })))
    }

    fn lock_stamps(&self) -> std::sync::MutexGuard<'_, StampCounts> {
        self.stamps.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Message `index` (1-based) received at `log_time` (ns) as a sample.
    fn sample(
        &self,
        index: usize,
        log_time: u64,
        data: &[u8],
        clock: &mut Clock,
        previous: &mut Option<(f64, usize)>,
        c: &mut StampCounts,
    ) -> Result<TraceSample, String> {
        let at = || {
            format!(
                "{}: topic {}, message {index} (received at {log_time} ns)",
                self.given.display(),
                excerpt(&self.topic)
            )
        };
        let (stamp, v) = decode_wrench(self.kind, data).map_err(|e| format!("{}: {e}", at()))?;
        let (t, why) = clock.time(stamp, log_time as f64 * 1e-9);
        {
            c.messages += 1;
            match why {
                Some(Replaced::Zero) => c.zero += 1,
                Some(Replaced::Backward) => c.backward += 1,
                Some(Replaced::Ahead) => c.ahead += 1,
                None => {}
            }
            if why.is_some() {
                c.first.get_or_insert(index);
            }
            if index == 1 {
                c.first_ns = Some(match (stamp, why) {
                    (Some((sec, nanosec)), None) => sec as i64 * 1_000_000_000 + nanosec as i64,
                    (None, _) => log_time.min(i64::MAX as u64) as i64,
                    (Some(_), Some(_)) => (t * 1e9).round() as i64,
                });
                // The same in every pass: known at once (`Source::start` reads one sample).
                self.lock_stamps().first_ns = c.first_ns;
            }
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            return Err(format!("{}: {x} is not a finite number", at()));
        }
        check_time(index, t, *previous, "time")
            .map_err(|e| format!("{}: {}", at(), e.to_string().replace("line ", "message ")))?;
        *previous = Some((t, index));
        Ok(TraceSample {
            t,
            wrench: soleguard::Wrench::new([v[0], v[1], v[2]], [v[3], v[4], v[5]]),
        })
    }

    /// The first sample's time of the last pass (ns since the Unix epoch).
    pub fn first_ns(&self) -> Option<i64> {
        self.lock_stamps().first_ns
    }

    /// The warning about replaced header stamps of the last pass, if any.
    pub fn note(&self) -> Option<String> {
        let c = *self.lock_stamps();
        let n = c.replaced();
        (n > 0).then(|| {
            format!(
                "{n} of {} messages on {} had a header stamp that was zero ({}), not after the \
                 previous sample's time ({}) or more than {MAX_STAMP_LEAD_S} s ahead of its \
                 receive time ({}), the first message {}: each of these samples was timed by \
                 the previous sample's time plus the stamp step; the other messages keep their \
                 stamps",
                c.messages,
                excerpt(&self.topic),
                c.zero,
                c.backward,
                c.ahead,
                c.first.unwrap_or(0)
            )
        })
    }
}

/// A file error as text, naming the file and how far reading got.
fn mcap_error(path: &Path, records: usize, e: mcap::McapError) -> String {
    let what = match e {
        mcap::McapError::UnexpectedEof => "truncated: the file ends inside a record".to_string(),
        // The crate's text for these hides the cause ("I/O error from writing, or reading a
        // compression stream"): name it.
        mcap::McapError::Io(e) => format!("a chunk does not decompress ({e})"),
        mcap::McapError::Parse(e) => {
            format!("a record does not parse ({})", excerpt(&e.to_string()))
        }
        e => excerpt(&e.to_string()),
    };
    format!(
        "{}: corrupt or truncated MCAP after {records} records: {what}",
        path.display()
    )
}

/// The messages of one topic of an MCAP file, streamed: `(log time ns, data)`.
struct McapMessages {
    path: PathBuf,
    file: std::fs::File,
    reader: mcap::sans_io::LinearReader,
    topic: String,
    schemas: HashMap<u16, String>,
    wanted: HashMap<u16, ()>,
    /// Every channel id declared so far.
    declared: std::collections::HashSet<u16>,
    records: usize,
    done: bool,
}

/// The record length limit of a small file (bytes): the size of any honest record header.
const MIN_RECORD_LIMIT: usize = 1 << 20;

/// One step of an MCAP file: a record's opcode and bytes (copied), or the end.
enum Step {
    Record(u8, Vec<u8>),
    End,
}

impl McapMessages {
    fn open(path: &Path, topic: &str) -> Result<Self, String> {
        let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        // No record is longer than the file holding it: a corrupt length field is an error,
        // not an allocation of what it claims (compressed chunks are buffered up to this too).
        let len = file.metadata().map_or(0, |m| m.len());
        let limit = usize::try_from(len)
            .unwrap_or(usize::MAX)
            .max(MIN_RECORD_LIMIT);
        Ok(McapMessages {
            path: path.to_path_buf(),
            file,
            reader: mcap::sans_io::LinearReader::new_with_options(
                mcap::sans_io::LinearReaderOptions::default()
                    .with_validate_chunk_crcs(true)
                    .with_record_length_limit(limit),
            ),
            topic: topic.to_string(),
            schemas: HashMap::new(),
            wanted: HashMap::new(),
            declared: std::collections::HashSet::new(),
            records: 0,
            done: false,
        })
    }

    fn step(&mut self) -> Result<Step, String> {
        loop {
            match self.reader.next_event() {
                None => return Ok(Step::End),
                Some(Err(e)) => return Err(mcap_error(&self.path, self.records, e)),
                Some(Ok(mcap::sans_io::LinearReadEvent::ReadRequest(n))) => {
                    let buf = self.reader.insert(n);
                    let got = self
                        .file
                        .read(buf)
                        .map_err(|e| format!("{}: {e}", self.path.display()))?;
                    self.reader.notify_read(got);
                }
                Some(Ok(mcap::sans_io::LinearReadEvent::Record { data, opcode })) => {
                    self.records += 1;
                    return Ok(Step::Record(opcode, data.to_vec()));
                }
            }
        }
    }

    fn next_message(&mut self) -> Result<Option<(u64, Vec<u8>)>, String> {
        loop {
            let (opcode, data) = match self.step()? {
                Step::End => return Ok(None),
                Step::Record(o, d) => (o, d),
            };
            let record = mcap::parse_record(opcode, &data)
                .map_err(|e| mcap_error(&self.path, self.records, e))?;
            match record {
                mcap::records::Record::Schema { header, .. } => {
                    self.schemas.insert(header.id, header.name);
                }
                mcap::records::Record::Channel(c) if c.topic != self.topic => {
                    self.declared.insert(c.id);
                }
                mcap::records::Record::Channel(c) => {
                    self.declared.insert(c.id);
                    if c.message_encoding != "cdr" {
                        return Err(format!(
                            "{}: record {}: topic {} is encoded as `{}`: the replay reads CDR",
                            self.path.display(),
                            self.records,
                            excerpt(&c.topic),
                            excerpt(&c.message_encoding)
                        ));
                    }
                    match self
                        .schemas
                        .get(&c.schema_id)
                        .and_then(|s| WrenchType::of(s))
                    {
                        Some(_) => {
                            self.wanted.insert(c.id, ());
                        }
                        None => {
                            return Err(format!(
                                "{}: record {}: topic {} has schema {} ({}): unknown, the replay \
                                 reads geometry_msgs/msg/WrenchStamped or geometry_msgs/msg/Wrench",
                                self.path.display(),
                                self.records,
                                excerpt(&c.topic),
                                c.schema_id,
                                self.schemas
                                    .get(&c.schema_id)
                                    .map_or("not in the file".to_string(), |s| excerpt(s))
                            ));
                        }
                    }
                }
                mcap::records::Record::Message { header, data }
                    if self.wanted.contains_key(&header.channel_id) =>
                {
                    return Ok(Some((header.log_time, data.into_owned())));
                }
                mcap::records::Record::Message { header, .. }
                    if !self.declared.contains(&header.channel_id) =>
                {
                    return Err(unknown_channel(&self.path, self.records, header.channel_id));
                }
                _ => {}
            }
        }
    }
}

/// The error of a message whose channel id no channel record declared before it.
fn unknown_channel(path: &Path, record: usize, id: u16) -> String {
    format!(
        "{}: record {record}: a message on channel id {id}, which no channel record before it \
         declares: a damaged or foreign MCAP (its messages cannot be attributed to a topic)",
        path.display()
    )
}

impl Iterator for McapMessages {
    type Item = Result<(u64, Vec<u8>), String>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        let next = self.next_message().transpose();
        if !matches!(next, Some(Ok(_))) {
            self.done = true;
        }
        next
    }
}

/// An MCAP file's topics with their schema names and message counts (one pass over the file).
fn mcap_topics(path: &Path) -> Result<Vec<Topic>, String> {
    let mut m = McapMessages::open(path, "")?;
    let mut channels: HashMap<u16, (String, u16)> = HashMap::new();
    let mut counts: HashMap<u16, u64> = HashMap::new();
    loop {
        let (opcode, data) = match m.step()? {
            Step::End => break,
            Step::Record(o, d) => (o, d),
        };
        match mcap::parse_record(opcode, &data).map_err(|e| mcap_error(path, m.records, e))? {
            mcap::records::Record::Schema { header, .. } => {
                m.schemas.insert(header.id, header.name);
            }
            mcap::records::Record::Channel(c) => {
                channels.insert(c.id, (c.topic, c.schema_id));
            }
            mcap::records::Record::Message { header, .. } => {
                if !channels.contains_key(&header.channel_id) {
                    return Err(unknown_channel(path, m.records, header.channel_id));
                }
                *counts.entry(header.channel_id).or_insert(0) += 1;
            }
            _ => {}
        }
    }
    Ok(channels
        .iter()
        .map(|(id, (topic, schema))| Topic {
            name: topic.clone(),
            type_name: m
                .schemas
                .get(schema)
                .cloned()
                .unwrap_or_else(|| format!("schema {schema} not in the file")),
            count: counts.get(id).copied().unwrap_or(0),
        })
        .collect())
}

fn sqlite_error(path: &Path, e: rusqlite::Error) -> String {
    format!("{}: not a readable ROS 2 sqlite3 bag: {e}", path.display())
}

fn sqlite_open(path: &Path) -> Result<rusqlite::Connection, String> {
    rusqlite::Connection::open_with_flags(path, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
        .map_err(|e| sqlite_error(path, e))
}

/// A sqlite3 bag's topics with their types and message counts.
fn sqlite_topics(path: &Path) -> Result<Vec<Topic>, String> {
    let db = sqlite_open(path)?;
    let mut q = db
        .prepare(
            "SELECT t.name, t.type, (SELECT COUNT(*) FROM messages m WHERE m.topic_id = t.id) \
             FROM topics t",
        )
        .map_err(|e| sqlite_error(path, e))?;
    let rows = q
        .query_map([], |r| {
            Ok(Topic {
                name: r.get(0)?,
                type_name: r.get(1)?,
                count: r.get::<_, i64>(2)?.max(0) as u64,
            })
        })
        .map_err(|e| sqlite_error(path, e))?;
    let topics = rows
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| sqlite_error(path, e))?;
    // Rows whose topic id names no topic would be dropped without a word by the join below.
    let (orphans, first): (i64, Option<i64>) = db
        .query_row(
            "SELECT COUNT(*), MIN(id) FROM messages WHERE topic_id IS NULL OR topic_id NOT IN \
             (SELECT id FROM topics)",
            [],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )
        .map_err(|e| sqlite_error(path, e))?;
    if orphans > 0 {
        return Err(format!(
            "{}: {orphans} rows of `messages` (the first: id {}) have a topic_id that names no \
             topic of the `topics` table: a damaged bag (their messages cannot be attributed)",
            path.display(),
            first.unwrap_or(0)
        ));
    }
    Ok(topics)
}

/// The messages of one topic of a sqlite3 bag in time order, streamed from a reader thread
/// (the query's rows borrow the connection, so they live there).
fn sqlite_messages(path: &Path, topic: &str) -> Result<Messages, String> {
    let db = sqlite_open(path)?;
    let (tx, rx) = std::sync::mpsc::sync_channel::<Result<(u64, Vec<u8>), String>>(1024);
    let (path, topic) = (path.to_path_buf(), topic.to_string());
    std::thread::spawn(move || {
        let run = || -> Result<(), rusqlite::Error> {
            let mut q = db.prepare(
                "SELECT m.id, m.timestamp, m.data FROM messages m JOIN topics t ON \
                 m.topic_id = t.id WHERE t.name = ?1 ORDER BY m.timestamp, m.id",
            )?;
            let mut rows = q.query([&topic])?;
            while let Some(r) = rows.next()? {
                let id: Option<i64> = r.get(0).ok();
                let row = || match id {
                    Some(id) => format!("row id {id} of `messages`"),
                    None => "a row of `messages`".to_string(),
                };
                let cell = |e: rusqlite::Error| format!("{}: {}: {e}", path.display(), row());
                let message = match (r.get::<_, i64>(1), r.get::<_, Vec<u8>>(2)) {
                    (Ok(t), Ok(data)) if t >= 0 => Ok((t as u64, data)),
                    (Ok(t), Ok(_)) => Err(format!(
                        "{}: {}: timestamp {t} ns is before 1970 (negative)",
                        path.display(),
                        row()
                    )),
                    (Err(e), _) | (_, Err(e)) => Err(cell(e)),
                };
                let stop = message.is_err();
                if tx.send(message).is_err() || stop {
                    return Ok(());
                }
            }
            Ok(())
        };
        if let Err(e) = run() {
            let _ = tx.send(Err(sqlite_error(&path, e)));
        }
    });
    Ok(Box::new(rx.into_iter()))
}
