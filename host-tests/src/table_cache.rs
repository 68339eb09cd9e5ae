//! Run-time tables ([`crate::table_build::build_for`]) cached on disk, so a second replay of the
//! same non-shipped sole loads its table instead of rebuilding it (a rectangle builds in tens
//! of seconds, a polygon in minutes: the build reports what it measured).
//!
//! The key is the table family (circle, or a rectangle's aspect ratio by its exact `f32` bits)
//! and a generator version: a hash of this crate's version, the generator key (every source of
//! the model, the table format and the generator, and the `libm` version:
//! [`soleguard_gen::key::generator_key`], the key `build.rs` uses too), the run-time grid
//! choices (`table_build.rs`), the grid of the shipped template table and the budget. A failed build is cached too (its error), so a
//! sole with no certifiable table fails at once the second time; delete the file to retry.
//!
//! The cache cannot serve a wrong table:
//! - **A private directory** ([`cache_dir`]): `$SOLEGUARD_CACHE_DIR`, else
//!   `$XDG_CACHE_HOME/soleguard`, else `~/.cache/soleguard` — never a shared temporary folder.
//!   It is created `0700`; a directory that is a symlink, not ours, or group/world-writable is
//!   refused ([`private_dir`]): the table is built in memory and a warning says why.
//! - **No symlink followed**: a cache file is read only if it is a regular file (not followed:
//!   `symlink_metadata`), ours and not group/world-writable, and the opened file is that very
//!   inode. Files are written to a temporary name with an unpredictable part, created
//!   exclusively (`create_new`, mode `0600`: a pre-placed file or symlink there fails the write),
//!   then renamed over the target (a rename replaces a symlink, never follows it).
//! - **A spot check on load** ([`SPOT_LOADS`] seeded random loads against the exact model,
//!   [`soleguard_gen::validate`]): a table that decodes but is not the certified one
//!   (its scale or values changed and the checksum recomputed, or another family's table) has
//!   loads below exact and is rebuilt, with a note saying so. The checksum only catches
//!   truncation.

use crate::table_build::{OwnedTable, TableError, build_for, shape_of};
use soleguard::Sole;
use soleguard::limit_table::{Axis, Edge, Outline, Segment, Table, TableShape};
use soleguard_gen::Threads;
use soleguard_gen::builder::Budget;
use soleguard_gen::key::{Fnv, generator_key};
use soleguard_gen::surface::ExactSurface;
use soleguard_gen::validate::{Report, validate};
use std::ffi::OsString;
use std::io::{Read, Write};
use std::os::unix::fs::{DirBuilderExt, MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// File magic and format version.
const MAGIC: &[u8; 8] = b"SGTCACH1";

fn template_of(sole: Sole) -> &'static Table<'static> {
    match sole {
        Sole::Circle { .. } => &soleguard::tables::CIRCLE,
        Sole::Rectangle { .. } => &soleguard::tables::RECT_PAPER,
        // The gauge and direction axes of a run-time polygon table (`table_build::build_for`).
        Sole::Polygon(_) => &soleguard::tables::SHOE_HEXAGON,
    }
}

/// A polygon's table outline as bits (its scaled vertices and chain): similar polygons share a
/// table, other ones never do; empty for the other shapes or a polygon without an outline.
fn outline_bits(sole: Sole) -> Vec<u32> {
    let Sole::Polygon(ref p) = sole else {
        return Vec::new();
    };
    let Ok(r) = soleguard::limit_table::outline::reference(p.vertices()) else {
        return Vec::new();
    };
    let o = r.outline();
    let mut bits: Vec<u32> = o.vertices.iter().flatten().map(|x| x.to_bits()).collect();
    for e in o.chain {
        for x in [e.start, e.end, e.gauge, e.along].iter().flatten() {
            bits.push(x.to_bits());
        }
    }
    let closed = r.fold == [false, false];
    for seg in crate::table_build::chain_axis(r.m, closed) {
        bits.extend([seg.start.to_bits(), seg.end.to_bits(), u32::from(seg.cells)]);
    }
    bits
}

/// The generator version: a hash of the crate version, the generator's sources, the template's
/// grid (its rim parts' too) and `budget`.
pub fn generator_version(sole: Sole, budget: &Budget) -> u64 {
    let mut h = Fnv::new();
    h.piece(env!("CARGO_PKG_VERSION").as_bytes());
    h.piece(&generator_key().to_le_bytes());
    h.piece(include_str!("table_build.rs").as_bytes());
    let t = template_of(sole);
    for part in std::iter::once(t).chain(t.rim.iter()) {
        let grid = format!(
            "{:?} {:?} {:?} {}",
            part.zmp[0].segments, part.zmp[1].segments, part.direction.segments, part.rotation_sub
        );
        h.piece(grid.as_bytes());
    }
    h.piece(format!("{budget:?}").as_bytes());
    let outline: Vec<u8> = outline_bits(sole)
        .iter()
        .flat_map(|b| b.to_le_bytes())
        .collect();
    h.piece(&outline);
    h.0
}

/// The cache file's name for `sole` and `budget`: `circle-VERSION.bin` or
/// `rect-ASPECTBITS-VERSION.bin` (hex).
pub fn cache_file_name(sole: Sole, budget: &Budget) -> String {
    let v = generator_version(sole, budget);
    match shape_of(sole) {
        Some(TableShape::Circle) => format!("circle-{v:016x}.bin"),
        Some(TableShape::Rectangle { aspect }) => {
            format!("rect-{:08x}-{v:016x}.bin", aspect.to_bits())
        }
        // The outline is in the version hash: one file per polygon up to scale.
        Some(TableShape::Polygon { .. }) => format!("polygon-{v:016x}.bin"),
        // No table outline (an invalid polygon): the name is never used for a build.
        None => format!("none-{v:016x}.bin"),
    }
}

/// The cache directory (see the module docs) from the process environment; empty when no
/// private place is known (no `$SOLEGUARD_CACHE_DIR`, `$XDG_CACHE_HOME` or `$HOME`), and then
/// [`table_for`] builds in memory and says why.
pub fn cache_dir() -> PathBuf {
    cache_dir_from(|name| std::env::var_os(name)).unwrap_or_default()
}

/// [`cache_dir`] with the environment read by `var`: `$SOLEGUARD_CACHE_DIR`, else
/// `$XDG_CACHE_HOME/soleguard`, else `$HOME/.cache/soleguard` (the XDG and home paths only if
/// absolute, as the XDG base directory specification asks).
pub fn cache_dir_from(var: impl Fn(&str) -> Option<OsString>) -> Result<PathBuf, String> {
    let set = |name: &str| var(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(d) = set("SOLEGUARD_CACHE_DIR") {
        return Ok(d);
    }
    if let Some(d) = set("XDG_CACHE_HOME").filter(|d| d.is_absolute()) {
        return Ok(d.join("soleguard"));
    }
    if let Some(h) = set("HOME").filter(|d| d.is_absolute()) {
        return Ok(h.join(".cache").join("soleguard"));
    }
    Err("no private cache directory: set SOLEGUARD_CACHE_DIR, XDG_CACHE_HOME or HOME".into())
}

/// This process's effective user id (Linux: `/proc/self/status`); `None` where it cannot be
/// read, and then nothing is cached.
pub fn effective_uid() -> Option<u32> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("Uid:"))?;
    line.split_whitespace().nth(2)?.parse().ok()
}

/// Creates `dir` (mode `0700`, parents as the umask says) if it is missing and checks that it
/// is private: a real directory (not a symlink), owned by `uid`, not group- or world-writable.
/// `Err` says which check failed; the cache is then not used.
pub fn private_dir(dir: &Path, uid: u32) -> Result<(), String> {
    if dir.as_os_str().is_empty() {
        return cache_dir_from(|_| None).map(|_| ());
    }
    if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    match std::fs::DirBuilder::new().mode(0o700).create(dir) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(format!("{}: {e}", dir.display())),
    }
    let m = std::fs::symlink_metadata(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    if m.file_type().is_symlink() {
        return Err(format!("{} is a symlink", dir.display()));
    }
    if !m.is_dir() {
        return Err(format!("{} is not a directory", dir.display()));
    }
    if m.uid() != uid {
        return Err(format!(
            "{} belongs to user {}, not to us ({uid})",
            dir.display(),
            m.uid()
        ));
    }
    if m.mode() & 0o022 != 0 {
        return Err(format!(
            "{} is group- or world-writable (mode {:o})",
            dir.display(),
            m.mode() & 0o7777
        ));
    }
    Ok(())
}

/// Seeded random loads a table read from the cache must pass before it is used.
pub const SPOT_LOADS: u64 = 3_000;

/// The seed of the spot check (not the build's: other loads than those it passed).
pub const SPOT_SEED: u64 = 0x5eed_cac4e;

/// The spot check of a table read from the cache: it must be the family of `sole` (shape and,
/// for a polygon, the outline the build gives it) and pass [`SPOT_LOADS`] random loads
/// against the exact model. `Err` says what failed.
pub fn spot_check(table: &Table, sole: Sole) -> Result<Report, String> {
    let family = shape_of(sole);
    if family != Some(table.shape) {
        return Err(format!(
            "it is a table for {:?}, not for {family:?}",
            table.shape
        ));
    }
    if let Sole::Polygon(ref p) = sole {
        let r =
            soleguard::limit_table::outline::reference(p.vertices()).map_err(|e| format!("{e}"))?;
        if r.outline() != table.outline {
            return Err("its outline is not this polygon's".into());
        }
    }
    let model = ExactSurface::new(table).ok_or("its reference sole is invalid")?;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let v = validate(table, &model, SPOT_LOADS, SPOT_SEED, &Threads(threads));
    if v.passed() {
        Ok(v)
    } else {
        let w = v.worst;
        Err(format!(
            "{} of {} random loads below the exact model, {} unanswered (worst: ZMP {:?}, \
             u_table {} against u_exact {})",
            v.below, v.loads, v.unanswered, w.zmp, w.u_table, w.u_exact
        ))
    }
}

/// A run-time table, built now or loaded from the cache.
#[derive(Debug)]
pub struct CachedTable {
    /// The table (its data leaked: it lives as long as the tool).
    pub table: Table<'static>,
    /// The certificates, as text.
    pub certificate: String,
    /// `true` when it was loaded from the cache.
    pub from_cache: bool,
    /// The cache file.
    pub path: PathBuf,
}

/// The run-time table for `sole` from the cache in `dir`, or built (and cached) when it is not
/// there or fails its [`spot_check`]; a failed build is cached as its error text and returned as
/// `Err` (`from_cache` tells whether the error came from the cache). A directory that is not
/// private ([`private_dir`]) or any other cache I/O error only costs the cache (the table is
/// still built, in memory), and is returned in the `String` notes, as is the measured build time.
pub fn table_for(
    sole: Sole,
    budget: &Budget,
    dir: &Path,
) -> (Result<CachedTable, (String, bool)>, Vec<String>) {
    table_for_with(sole, budget, dir, || build_for(sole, budget))
}

/// [`table_for`] with the table built by `build` when the cache has none.
pub fn table_for_with(
    sole: Sole,
    budget: &Budget,
    dir: &Path,
    build: impl FnOnce() -> Result<OwnedTable, TableError>,
) -> (Result<CachedTable, (String, bool)>, Vec<String>) {
    let path = dir.join(cache_file_name(sole, budget));
    let key = path
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let mut notes = Vec::new();
    let private = effective_uid()
        .ok_or_else(|| "cannot read this process's user id".to_string())
        .and_then(|uid| private_dir(dir, uid).map(|()| uid));
    let uid = match private {
        Ok(uid) => Some(uid),
        Err(e) => {
            notes.push(format!(
                "not a private cache directory, not used ({e}): the table is built in memory"
            ));
            None
        }
    };
    if let Some(uid) = uid {
        match read_private(&path, uid) {
            Ok(Some(bytes)) => match decode(&bytes, &key) {
                Some(Entry::Built(table, certificate)) => match spot_check(&table, sole) {
                    Ok(_) => {
                        return (
                            Ok(CachedTable {
                                table,
                                certificate,
                                from_cache: true,
                                path,
                            }),
                            notes,
                        );
                    }
                    Err(e) => notes.push(format!(
                        "{}: the cached table fails its spot check against the exact model \
                         ({e}): rebuilding",
                        path.display()
                    )),
                },
                Some(Entry::Failed(e)) => {
                    return (
                        Err((
                            format!("{e} (cached in {}; delete it to retry)", path.display()),
                            true,
                        )),
                        notes,
                    );
                }
                None => notes.push(format!(
                    "{}: not a valid cache file (truncated or another version): rebuilding",
                    path.display()
                )),
            },
            Ok(None) => {}
            Err(e) => notes.push(format!("{}: {e}: rebuilding", path.display())),
        }
    }
    let t0 = Instant::now();
    let (bytes, result) = match build() {
        Ok(owned) => {
            notes.push(format!(
                "built and certified in {:.1} s (measured), then passed {} random loads \
                 against the exact model (build attempt {})",
                t0.elapsed().as_secs_f64(),
                owned.validation.report.loads,
                owned.validation.attempt + 1
            ));
            let certificate = format!(
                "{:?}; rim parts {:?}; rim check {:?}; validation {:?}",
                owned.certificate, owned.rim_certificates, owned.rim_check, owned.validation
            );
            let table = leak_owned(owned);
            let bytes = encode(&Entry::Built(table, certificate.clone()), &key);
            (bytes, Ok((table, certificate)))
        }
        Err(e) => {
            let text = format!("{e}");
            notes.push(format!(
                "the build failed after {:.1} s (measured)",
                t0.elapsed().as_secs_f64()
            ));
            (encode(&Entry::Failed(text.clone()), &key), Err(text))
        }
    };
    if uid.is_some()
        && let Err(e) = write_atomic(&path, &bytes)
    {
        notes.push(format!("{}: {e}: the table is not cached", path.display()));
    }
    let result = result
        .map(|(table, certificate)| CachedTable {
            table,
            certificate,
            from_cache: false,
            path,
        })
        .map_err(|e| (e, false));
    (result, notes)
}

/// The bytes of the cache file `path` if it is one we may trust: a regular file (a symlink is
/// not followed), owned by `uid`, not group- or world-writable, and the file opened is the one
/// checked. `Ok(None)` when there is none; `Err` says why one was not read.
fn read_private(path: &Path, uid: u32) -> std::io::Result<Option<Vec<u8>>> {
    let refuse = |why: String| Err(std::io::Error::other(why));
    let m = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e),
    };
    if !m.file_type().is_file() {
        return refuse("not a regular file (a symlink is not followed)".into());
    }
    if m.uid() != uid || m.mode() & 0o022 != 0 {
        return refuse(format!(
            "owned by user {} with mode {:o}: only our own, not group/world-writable files \
             are read",
            m.uid(),
            m.mode() & 0o7777
        ));
    }
    let mut f = std::fs::File::open(path)?;
    let opened = f.metadata()?;
    if opened.dev() != m.dev() || opened.ino() != m.ino() {
        return refuse("replaced while it was being opened".into());
    }
    let mut bytes = Vec::new();
    f.read_to_end(&mut bytes)?;
    Ok(Some(bytes))
}

/// The built table with its data kept for the rest of the run.
fn leak_owned(owned: crate::table_build::OwnedTable) -> Table<'static> {
    let owned: &'static crate::table_build::OwnedTable = Box::leak(Box::new(owned));
    owned.table()
}

/// A file name beside `path` that no one can predict: the process id, a call counter, the
/// time and the per-process random keys of the standard library's hasher.
fn temporary_name(path: &Path) -> PathBuf {
    use std::hash::{BuildHasher, Hasher};
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u64(call);
    h.write_u128(
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos()),
    );
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    path.with_file_name(format!(
        ".{name}.{}-{call}-{:016x}.tmp",
        std::process::id(),
        h.finish()
    ))
}

/// Writes `bytes` to the new file `tmp` (created exclusively, mode `0600`: an existing file or
/// symlink there is an error, never followed or overwritten).
fn write_new(tmp: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(tmp)?;
    f.write_all(bytes)?;
    f.sync_all()
}

/// Writes `bytes` to `path` whole: to an exclusive temporary file beside it, then renamed
/// over it (a rename replaces a symlink at `path`, it does not follow it).
fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary_name(path);
    write_new(&tmp, bytes)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

#[allow(clippy::large_enum_variant)] // one at a time, never stored in bulk
enum Entry<'a> {
    Built(Table<'a>, String),
    Failed(String),
}

struct Writer(Vec<u8>);

impl Writer {
    fn u8(&mut self, x: u8) {
        self.0.push(x);
    }
    fn u16(&mut self, x: u16) {
        self.0.extend(x.to_le_bytes());
    }
    fn u32(&mut self, x: u32) {
        self.0.extend(x.to_le_bytes());
    }
    fn f32(&mut self, x: f32) {
        self.u32(x.to_bits());
    }
    fn len(&mut self, n: usize) {
        self.0.extend((n as u64).to_le_bytes());
    }
    fn text(&mut self, s: &str) {
        self.len(s.len());
        self.0.extend(s.as_bytes());
    }
    fn axis(&mut self, a: &Axis) {
        self.len(a.segments.len());
        for s in a.segments {
            self.f32(s.start);
            self.f32(s.end);
            self.u16(s.cells);
            self.f32(s.inv_h);
        }
    }
    fn part(&mut self, t: &Table) {
        match t.shape {
            TableShape::Circle => {
                self.u8(0);
                self.f32(0.0);
            }
            TableShape::Rectangle { aspect } => {
                self.u8(1);
                self.f32(aspect);
            }
            TableShape::Polygon { fold } => {
                self.u8(2);
                self.f32(f32::from(u8::from(fold[0]) | (u8::from(fold[1]) << 1)));
                self.len(t.outline.vertices.len());
                for v in t.outline.vertices {
                    self.f32(v[0]);
                    self.f32(v[1]);
                }
                self.len(t.outline.chain.len());
                for e in t.outline.chain {
                    for x in [e.start, e.end, e.gauge, e.along].iter().flatten() {
                        self.f32(*x);
                    }
                }
            }
        }
        self.u16(t.rotation_sub);
        self.f32(t.value_scale);
        self.axis(&t.zmp[0]);
        self.axis(&t.zmp[1]);
        self.axis(&t.direction);
        self.len(t.rotation.len());
        for &x in t.rotation {
            self.f32(x);
        }
        self.len(t.values.len());
        for &x in t.values {
            self.u16(x);
        }
    }
}

fn encode(entry: &Entry, key: &str) -> Vec<u8> {
    let mut w = Writer(MAGIC.to_vec());
    w.text(key);
    match entry {
        Entry::Failed(e) => {
            w.u8(0);
            w.text(e);
        }
        Entry::Built(t, certificate) => {
            w.u8(1);
            w.text(certificate);
            w.part(t);
            w.len(t.rim.len());
            for p in t.rim {
                w.part(p);
            }
        }
    }
    let sum = Fnv::new().bytes(&w.0).0;
    w.0.extend(sum.to_le_bytes());
    w.0
}

struct Reader<'b>(&'b [u8]);

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Option<&[u8]> {
        if n > self.0.len() {
            return None;
        }
        let (a, b) = self.0.split_at(n);
        self.0 = b;
        Some(a)
    }
    fn u8(&mut self) -> Option<u8> {
        Some(self.take(1)?[0])
    }
    fn u16(&mut self) -> Option<u16> {
        Some(u16::from_le_bytes(self.take(2)?.try_into().ok()?))
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn f32(&mut self) -> Option<f32> {
        Some(f32::from_bits(self.u32()?))
    }
    fn len(&mut self) -> Option<usize> {
        let n = u64::from_le_bytes(self.take(8)?.try_into().ok()?);
        // Never more items than bytes left (a corrupt length must not allocate wildly).
        usize::try_from(n).ok().filter(|&n| n <= self.0.len())
    }
    fn text(&mut self) -> Option<String> {
        let n = self.len()?;
        String::from_utf8(self.take(n)?.to_vec()).ok()
    }
    fn axis(&mut self) -> Option<Axis<'static>> {
        let n = self.len()?;
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(Segment {
                start: self.f32()?,
                end: self.f32()?,
                cells: self.u16()?,
                inv_h: self.f32()?,
            });
        }
        Some(Axis::new(Box::leak(v.into_boxed_slice())))
    }
    fn part(&mut self) -> Option<Table<'static>> {
        let (shape, outline) = match (self.u8()?, self.f32()?) {
            (0, _) => (TableShape::Circle, Outline::NONE),
            (1, aspect) => (TableShape::Rectangle { aspect }, Outline::NONE),
            (2, bits) if (0.0..=3.0).contains(&bits) && bits.fract() == 0.0 => {
                let b = bits as u8;
                let fold = [b & 1 == 1, b & 2 == 2];
                let n = self.len()?;
                let vertices = (0..n)
                    .map(|_| Some([self.f32()?, self.f32()?]))
                    .collect::<Option<Vec<_>>>()?;
                let n = self.len()?;
                let mut chain = Vec::with_capacity(n);
                for _ in 0..n {
                    let mut pair = || Some([self.f32()?, self.f32()?]);
                    chain.push(Edge {
                        start: pair()?,
                        end: pair()?,
                        gauge: pair()?,
                        along: pair()?,
                    });
                }
                let outline = Outline {
                    vertices: Box::leak(vertices.into_boxed_slice()),
                    chain: Box::leak(chain.into_boxed_slice()),
                };
                (TableShape::Polygon { fold }, outline)
            }
            _ => return None,
        };
        let rotation_sub = self.u16()?;
        let value_scale = self.f32()?;
        let zmp = [self.axis()?, self.axis()?];
        let direction = self.axis()?;
        let n = self.len()?;
        let rotation = (0..n).map(|_| self.f32()).collect::<Option<Vec<f32>>>()?;
        let n = self.len()?;
        let values = (0..n).map(|_| self.u16()).collect::<Option<Vec<u16>>>()?;
        Some(Table {
            shape,
            zmp,
            direction,
            rotation_sub,
            rotation: Box::leak(rotation.into_boxed_slice()),
            value_scale,
            values: Box::leak(values.into_boxed_slice()),
            rim: &[],
            outline,
        })
    }
}

/// The entry in `bytes` when its magic, key and checksum match and the table validates.
fn decode(bytes: &[u8], key: &str) -> Option<Entry<'static>> {
    let (body, sum) = bytes.split_at_checked(bytes.len().checked_sub(8)?)?;
    if Fnv::new().bytes(body).0 != u64::from_le_bytes(sum.try_into().ok()?) {
        return None;
    }
    let mut r = Reader(body);
    if r.take(MAGIC.len())? != MAGIC || r.text()? != key {
        return None;
    }
    let entry = match r.u8()? {
        0 => Entry::Failed(r.text()?),
        1 => {
            let certificate = r.text()?;
            let main = r.part()?;
            let n = r.len()?;
            let rim = (0..n).map(|_| r.part()).collect::<Option<Vec<_>>>()?;
            let table = Table {
                rim: Box::leak(rim.into_boxed_slice()),
                ..main
            };
            table.validate().ok()?;
            Entry::Built(table, certificate)
        }
        _ => return None,
    };
    r.0.is_empty().then_some(entry)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_round_trips_bit_for_bit() {
        let t = soleguard::tables::RECT_PAPER;
        let bytes = encode(&Entry::Built(t, "c".into()), "k");
        let Some(Entry::Built(back, c)) = decode(&bytes, "k") else {
            panic!("no table back");
        };
        assert_eq!(c, "c");
        assert_eq!(format!("{back:?}"), format!("{t:?}"));
        assert_eq!(back.values, t.values);
        assert_eq!(back.rim.len(), t.rim.len());
        // Another key, a flipped byte, a truncation: not read.
        assert!(decode(&bytes, "other").is_none());
        let mut bad = bytes.clone();
        bad[40] ^= 1;
        assert!(decode(&bad, "k").is_none());
        assert!(decode(&bytes[..bytes.len() - 1], "k").is_none());
        let bytes = encode(&Entry::Failed("Generate".into()), "k");
        assert!(matches!(decode(&bytes, "k"), Some(Entry::Failed(e)) if e == "Generate"));
    }

    #[test]
    fn a_polygon_table_round_trips_with_its_outline() {
        for t in [
            soleguard::tables::SHOE_HEXAGON,
            soleguard::tables::CHAMFERED_RECT,
        ] {
            let bytes = encode(&Entry::Built(t, "c".into()), "k");
            let Some(Entry::Built(back, _)) = decode(&bytes, "k") else {
                panic!("no table back");
            };
            assert_eq!(format!("{back:?}"), format!("{t:?}"));
            assert_eq!(back.outline, t.outline);
            assert_eq!(back.rim[0].outline, t.outline);
        }
    }

    #[test]
    fn polygon_keys_differ_by_outline_not_scale() {
        use crate::figures::{chamfered_rectangle, shoe_hexagon};
        let b = Budget::default();
        let hex = cache_file_name(shoe_hexagon(), &b);
        assert!(hex.starts_with("polygon-"), "{hex}");
        assert_eq!(hex, cache_file_name(shoe_hexagon().scaled(2.0), &b));
        assert_ne!(hex, cache_file_name(chamfered_rectangle(), &b));
        let v = shoe_hexagon().vertices().unwrap().to_vec();
        let moved: Vec<[f64; 2]> = v.iter().map(|p| [p[0] - 0.01, p[1]]).collect();
        assert_ne!(hex, cache_file_name(Sole::polygon(&moved).unwrap(), &b));
    }

    /// A cached failure comes back as the error, without a build.
    #[test]
    fn a_cached_failure_is_returned() {
        let dir = std::env::temp_dir().join(format!("soleguard-cache-unit-{}", std::process::id()));
        let sole = Sole::rectangle(0.1, 0.0123).unwrap();
        let budget = Budget::default();
        let name = cache_file_name(sole, &budget);
        let bytes = encode(&Entry::Failed("Generate(Stalled)".into()), &name);
        private_dir(&dir, effective_uid().unwrap()).unwrap();
        write_atomic(&dir.join(&name), &bytes).unwrap();
        let start = std::time::Instant::now();
        let (r, notes) = table_for(sole, &budget, &dir);
        assert!(start.elapsed().as_secs_f64() < 1.0);
        assert!(notes.is_empty(), "{notes:?}");
        let (e, cached) = r.unwrap_err();
        assert!(cached);
        assert!(e.starts_with("Generate(Stalled) (cached in "), "{e}");
        assert!(e.contains("delete it to retry"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn keys_differ_by_aspect_bits_and_budget() {
        let b = Budget::default();
        let a = cache_file_name(Sole::rectangle(0.1, 0.05).unwrap(), &b);
        let same = cache_file_name(Sole::rectangle(0.2, 0.1).unwrap(), &b);
        assert_eq!(a, same);
        let next = f32::from_bits(0.5f32.to_bits() + 1) as f64;
        let other = cache_file_name(Sole::rectangle(1.0, next).unwrap(), &b);
        assert_ne!(a, other);
        let b2 = Budget {
            max_error: b.max_error * 2.0,
            ..b
        };
        assert_ne!(a, cache_file_name(Sole::rectangle(0.1, 0.05).unwrap(), &b2));
        assert!(a.starts_with("rect-3f000000-"), "{a}");
    }

    /// A fresh private directory for one test.
    fn private(test: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "soleguard-cache-{test}-{}-{:x}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_nanos()
        ));
        private_dir(&dir, effective_uid().unwrap()).unwrap();
        dir
    }

    /// The paper's rectangle (its table is the shipped, certified `RECT_PAPER`).
    fn paper() -> Sole {
        Sole::rectangle(0.104, 0.0708).unwrap()
    }

    /// Plants `table` as the cache entry of the paper's rectangle in `dir` (a valid file: the
    /// right key, the checksum of its bytes), and returns the path.
    fn plant(dir: &Path, table: Table) -> PathBuf {
        let name = cache_file_name(paper(), &Budget::default());
        let path = dir.join(&name);
        std::fs::write(&path, encode(&Entry::Built(table, "planted".into()), &name)).unwrap();
        std::fs::set_permissions(&path, std::os::unix::fs::PermissionsExt::from_mode(0o600))
            .unwrap();
        path
    }

    /// `table_for_with` on the paper's rectangle in `dir`, counting the builds (each fails, so
    /// nothing but a cached table can come back `Ok`).
    fn lookup(dir: &Path) -> (Result<CachedTable, (String, bool)>, Vec<String>, usize) {
        let mut builds = 0;
        let (r, notes) = table_for_with(paper(), &Budget::default(), dir, || {
            builds += 1;
            Err(Box::new(soleguard_gen::validate::Refusal::Build {
                attempt: 0,
                error: soleguard_gen::builder::BuildError::Buffer,
            }))
        });
        (r, notes, builds)
    }

    fn leak(v: Vec<u16>) -> &'static [u16] {
        Box::leak(v.into_boxed_slice())
    }

    #[test]
    fn the_intact_table_is_served_from_the_cache_after_its_spot_check() {
        let dir = private("intact");
        plant(&dir, soleguard::tables::RECT_PAPER);
        let t0 = Instant::now();
        let (r, notes, builds) = lookup(&dir);
        let secs = t0.elapsed().as_secs_f64();
        let c = r.unwrap();
        assert!(c.from_cache && builds == 0, "{notes:?}");
        assert_eq!(c.table.values, soleguard::tables::RECT_PAPER.values);
        println!("load with spot check ({SPOT_LOADS} loads): {secs:.3} s");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_halved_value_scale_with_its_checksum_recomputed_is_rebuilt() {
        let dir = private("scale");
        let t = soleguard::tables::RECT_PAPER;
        plant(
            &dir,
            Table {
                value_scale: t.value_scale * 0.5,
                ..t
            },
        );
        let (r, notes, builds) = lookup(&dir);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("fails its spot check"), "{notes:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_table_scaled_by_0_3_is_rebuilt() {
        let dir = private("values");
        let t = soleguard::tables::RECT_PAPER;
        let scaled = leak(t.values.iter().map(|&v| (v as f32 * 0.3) as u16).collect());
        plant(
            &dir,
            Table {
                values: scaled,
                ..t
            },
        );
        let (r, notes, builds) = lookup(&dir);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("below the exact model"), "{notes:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_swapped_table_is_rebuilt() {
        let dir = private("swap");
        plant(&dir, soleguard::tables::CIRCLE);
        let (r, notes, builds) = lookup(&dir);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("not for"), "{notes:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn there_is_no_shared_temporary_fallback() {
        let none = |_: &str| None;
        assert!(cache_dir_from(none).is_err());
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                pairs
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, v)| OsString::from(v))
            }
        };
        assert_eq!(
            cache_dir_from(env(&[("HOME", "/home/a")])).unwrap(),
            Path::new("/home/a/.cache/soleguard")
        );
        // A relative XDG_CACHE_HOME is ignored, as the specification asks.
        assert_eq!(
            cache_dir_from(env(&[("HOME", "/home/a"), ("XDG_CACHE_HOME", "rel")])).unwrap(),
            Path::new("/home/a/.cache/soleguard")
        );
        assert_eq!(
            cache_dir_from(env(&[("HOME", "/h"), ("XDG_CACHE_HOME", "/x")])).unwrap(),
            Path::new("/x/soleguard")
        );
        assert_eq!(
            cache_dir_from(env(&[("SOLEGUARD_CACHE_DIR", "/c"), ("HOME", "/h")])).unwrap(),
            Path::new("/c")
        );
        // No place known: built in memory, said so.
        let (r, notes, builds) = lookup(Path::new(""));
        assert!(r.is_err() && builds == 1);
        assert!(
            notes[0].contains("not a private cache directory"),
            "{notes:?}"
        );
    }

    #[test]
    fn a_new_directory_is_private() {
        let dir = private("mode").join("inner");
        private_dir(&dir, effective_uid().unwrap()).unwrap();
        let m = std::fs::symlink_metadata(&dir).unwrap();
        assert_eq!(m.mode() & 0o777, 0o700);
        let _ = std::fs::remove_dir_all(dir.parent().unwrap());
    }

    /// A planted table in a shared (world-writable) directory, or one whose owner is not us,
    /// or a symlinked directory, is never read: the table is built in memory.
    #[test]
    fn a_shared_foreign_or_symlinked_directory_is_refused() {
        use std::os::unix::fs::PermissionsExt;
        let dir = private("shared");
        plant(&dir, soleguard::tables::RECT_PAPER);
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o1777)).unwrap();
        let (r, notes, builds) = lookup(&dir);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("world-writable"), "{notes:?}");
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).unwrap();
        // A symlink to the (private, valid) directory: not followed.
        let link = dir.with_extension("link");
        std::os::unix::fs::symlink(&dir, &link).unwrap();
        let (r, notes, builds) = lookup(&link);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("symlink"), "{notes:?}");
        let _ = std::fs::remove_file(&link);
        // Another owner (only root can hand a directory to another user).
        let uid = effective_uid().unwrap();
        assert!(
            private_dir(&dir, uid + 1)
                .unwrap_err()
                .contains("belongs to user")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A file in the cache that others may write, or that is not ours, is not read.
    #[test]
    fn a_cache_file_others_can_write_is_not_read() {
        use std::os::unix::fs::PermissionsExt;
        let dir = private("file-mode");
        let path = plant(&dir, soleguard::tables::RECT_PAPER);
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o666)).unwrap();
        let (r, notes, builds) = lookup(&dir);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("mode 666"), "{notes:?}");
        let uid = effective_uid().unwrap();
        assert!(read_private(&path, uid + 1).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A symlink pre-placed at the cache file's name is neither read nor written through: the
    /// file it points to (outside the cache) keeps its bytes, and the name becomes a file.
    #[test]
    fn a_symlink_at_the_target_name_is_not_followed() {
        let dir = private("symlink");
        let outside = dir.with_extension("outside");
        let name = cache_file_name(paper(), &Budget::default());
        let valid = encode(
            &Entry::Built(soleguard::tables::RECT_PAPER, "c".into()),
            &name,
        );
        std::fs::write(&outside, &valid).unwrap();
        std::os::unix::fs::symlink(&outside, dir.join(&name)).unwrap();
        let (r, notes, builds) = lookup(&dir);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("not a regular file"), "{notes:?}");
        assert_eq!(std::fs::read(&outside).unwrap(), valid);
        let m = std::fs::symlink_metadata(dir.join(&name)).unwrap();
        assert!(m.file_type().is_file());
        let _ = std::fs::remove_file(&outside);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The temporary file is created exclusively: a symlink (or file) pre-placed at its name
    /// makes the write fail, and the file it points to is untouched; its name is not
    /// predictable from one call to the next.
    #[test]
    fn a_symlink_at_the_temporary_name_is_not_followed() {
        let dir = private("tmp");
        let target = dir.join("t.bin");
        let (a, b) = (temporary_name(&target), temporary_name(&target));
        assert_ne!(a, b);
        let outside = dir.with_extension("victim");
        std::fs::write(&outside, b"keep").unwrap();
        std::os::unix::fs::symlink(&outside, &a).unwrap();
        let e = write_new(&a, b"evil").unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::AlreadyExists);
        assert_eq!(std::fs::read(&outside).unwrap(), b"keep");
        let _ = std::fs::remove_file(&outside);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
