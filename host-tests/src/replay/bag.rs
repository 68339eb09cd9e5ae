//! ROS 2 bags as a replay input: a bag folder (its `metadata.yaml` naming the storage files), an
//! MCAP file (`.mcap`, chunks uncompressed, zstd or lz4) or a sqlite3 file (`.db3`), one topic
//! of `geometry_msgs/msg/WrenchStamped` or `geometry_msgs/msg/Wrench`, streamed message by
//! message.
//!
//! Messages are CDR (either byte order), decoded by [`decode_wrench`]: the two message layouts
//! are fixed (a time, a string, six doubles), so a short reader of our own does it without a
//! ROS or DDS dependency. Times: `header.stamp` of a `WrenchStamped`, the receive (log) time
//! where a stamp is zero or not after the previous sample's time (counted, and warned about);
//! the receive time for a `Wrench`.

use crate::trace::{TraceSample, check_time};
use std::collections::{BTreeMap, HashMap};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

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
    /// Samples of the last pass timed by their receive time because the header stamp was zero
    /// or not after the previous sample.
    pub receive_timed: Arc<AtomicUsize>,
}

/// `true` for what [`Bag::open`] reads: a folder with `metadata.yaml`, a `.mcap` or a `.db3`.
pub fn is_bag(path: &Path) -> bool {
    path.join("metadata.yaml").is_file()
        || matches!(
            path.extension().and_then(|e| e.to_str()),
            Some("mcap" | "db3")
        )
}

/// The storage files a `metadata.yaml` names (`relative_file_paths`, block or flow list) and its
/// `storage_identifier`.
fn read_metadata(dir: &Path) -> Result<(Vec<PathBuf>, Option<String>), String> {
    let meta = dir.join("metadata.yaml");
    let text = std::fs::read_to_string(&meta).map_err(|e| format!("{}: {e}", meta.display()))?;
    let unquote = |s: &str| s.trim().trim_matches(|c| c == '"' || c == '\'').to_string();
    let mut files = Vec::new();
    let mut storage = None;
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let t = line.trim();
        if let Some(v) = t.strip_prefix("storage_identifier:") {
            storage = Some(unquote(v));
        } else if let Some(v) = t.strip_prefix("relative_file_paths:") {
            let v = v.trim();
            if let Some(list) = v.strip_prefix('[').and_then(|v| v.strip_suffix(']')) {
                files.extend(list.split(',').map(unquote).filter(|s| !s.is_empty()));
            } else {
                while let Some(item) = lines.peek().and_then(|l| l.trim().strip_prefix("- ")) {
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
    let mut paths = Vec::new();
    for f in files {
        let p = dir.join(&f);
        if !p.is_file() {
            return Err(format!(
                "{}: names the storage file `{}`, which is not in {}",
                meta.display(),
                soleguard_logs::excerpt::excerpt(&f),
                dir.display()
            ));
        }
        paths.push(p);
    }
    Ok((paths, storage))
}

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
                    soleguard_logs::excerpt::excerpt(other)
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
                let rows: Vec<String> = topics
                    .values()
                    .map(|t| format!("  {} ({}, {} messages)", t.name, t.type_name, t.count))
                    .collect();
                format!("the bag's topics:\n{}", rows.join("\n"))
            }
        };
        let at = path.display();
        let chosen = match topic {
            Some(name) => topics.get(name).ok_or_else(|| {
                format!(
                    "{at}: no topic `{}`; {}",
                    soleguard_logs::excerpt::excerpt(name),
                    list()
                )
            })?,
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
                chosen.name,
                chosen.type_name,
                list()
            )
        })?;
        if chosen.count == 0 {
            return Err(format!(
                "{at}: topic {} has no messages (an empty bag)",
                chosen.name
            ));
        }
        Ok(Bag {
            given: path.to_path_buf(),
            files,
            storage,
            topic: chosen.name.clone(),
            kind,
            receive_timed: Arc::new(AtomicUsize::new(0)),
        })
    }

    /// The topic's samples, in order, as one stream over the storage files.
    pub fn samples(&self) -> Result<super::Samples<'_>, String> {
        self.receive_timed.store(0, Ordering::Relaxed);
        let mut files = self.files.iter();
        let mut current: Option<Messages> = None;
        let mut previous: Option<(f64, usize)> = None;
        let mut index = 0usize;
        let mut failed = false;
        Ok(Box::new(std::iter::from_fn(move || {
            loop {
                if failed {
                    return None;
                }
                if current.is_none() {
                    let f = files.next()?;
                    let opened = match self.storage {
                        Storage::Mcap => {
                            McapMessages::open(f, &self.topic).map(|m| Box::new(m) as Messages)
                        }
                        Storage::Sqlite => sqlite_messages(f, &self.topic),
                    };
                    match opened {
                        Ok(m) => current = Some(m),
                        Err(e) => {
                            failed = true;
                            return Some(Err(e));
                        }
                    }
                }
                let Some(next) = current.as_mut().and_then(Iterator::next) else {
                    current = None;
                    continue;
                };
                index += 1;
                let sample = next.and_then(|(log_time, data)| {
                    self.sample(index, log_time, &data, &mut previous)
                });
                failed = sample.is_err();
                return Some(sample);
            }
        })))
    }

    /// Message `index` (1-based) received at `log_time` (ns) as a sample.
    fn sample(
        &self,
        index: usize,
        log_time: u64,
        data: &[u8],
        previous: &mut Option<(f64, usize)>,
    ) -> Result<TraceSample, String> {
        let at = || {
            format!(
                "{}: topic {}, message {index} (received at {log_time} ns)",
                self.given.display(),
                self.topic
            )
        };
        let (stamp, v) = decode_wrench(self.kind, data).map_err(|e| format!("{}: {e}", at()))?;
        let received = log_time as f64 * 1e-9;
        let mut t = received;
        if let Some((sec, nanosec)) = stamp {
            let s = sec as f64 + nanosec as f64 * 1e-9;
            let usable = (sec, nanosec) != (0, 0) && previous.is_none_or(|(p, _)| s > p);
            if usable {
                t = s;
            } else {
                self.receive_timed.fetch_add(1, Ordering::Relaxed);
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

    /// The warning about receive-timed samples of the last pass, if any.
    pub fn note(&self) -> Option<String> {
        let n = self.receive_timed.load(Ordering::Relaxed);
        (n > 0).then(|| {
            format!(
                "{n} messages on {} had a zero header stamp or one not after the previous \
                 sample: their receive time was used instead",
                self.topic
            )
        })
    }
}

/// A file error as text, naming the file and how far reading got.
fn mcap_error(path: &Path, records: usize, e: mcap::McapError) -> String {
    let what = match e {
        mcap::McapError::UnexpectedEof => "truncated: the file ends inside a record".to_string(),
        e => e.to_string(),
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
                mcap::records::Record::Channel(c) if c.topic == self.topic => {
                    if c.message_encoding != "cdr" {
                        return Err(format!(
                            "{}: record {}: topic {} is encoded as `{}`: the replay reads CDR",
                            self.path.display(),
                            self.records,
                            c.topic,
                            soleguard_logs::excerpt::excerpt(&c.message_encoding)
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
                                c.topic,
                                c.schema_id,
                                self.schemas
                                    .get(&c.schema_id)
                                    .map_or("not in the file", String::as_str)
                            ));
                        }
                    }
                }
                mcap::records::Record::Message { header, data }
                    if self.wanted.contains_key(&header.channel_id) =>
                {
                    return Ok(Some((header.log_time, data.into_owned())));
                }
                _ => {}
            }
        }
    }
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
    rows.collect::<Result<Vec<_>, _>>()
        .map_err(|e| sqlite_error(path, e))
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
                "SELECT m.timestamp, m.data FROM messages m JOIN topics t ON m.topic_id = t.id \
                 WHERE t.name = ?1 ORDER BY m.timestamp, m.id",
            )?;
            let mut rows = q.query([&topic])?;
            while let Some(r) = rows.next()? {
                let t: i64 = r.get(0)?;
                let data: Vec<u8> = r.get(1)?;
                if tx.send(Ok((t.max(0) as u64, data))).is_err() {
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
