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
//! - **A private directory** ([`cache_dir`]): an absolute `$SOLEGUARD_CACHE_DIR` (a relative one
//!   is refused), else `$XDG_CACHE_HOME/soleguard`, else `~/.cache/soleguard` (both only if
//!   absolute) — never a shared temporary folder. It is opened component by component from `/`
//!   without following a symlink ([`private_dir`]); every parent must be ours or root's and not
//!   group/world-writable (sticky `1777` folders included), the directory itself ours, not
//!   group/world-writable, created `0700` if missing. Otherwise the table is built in memory
//!   and a note says why (nothing claims it was cached).
//! - **One handle, no path resolved twice** ([`CacheDir`]): reads and writes go through the
//!   handle on the directory that was checked (`openat`, `renameat`), so swapping the directory
//!   for a symlink during a build writes nowhere else (and a note says the path moved). A cache
//!   file is read only if it is a regular file (`O_NOFOLLOW`: a symlink is not followed), ours,
//!   not group/world-writable and at most [`MAX_CACHE_BYTES`] (checked on the opened file before
//!   a byte is read). Files are written to a temporary name with an unpredictable part, created
//!   exclusively (mode `0600`: a pre-placed file or symlink there fails the write), then renamed
//!   over the target (a rename replaces a symlink, never follows it).
//! - **A hash bound to the key**: the file holds its key (the name, with the generator version)
//!   and a hash of the key and body; damage, truncation or a file of another generator fails it.
//! - **A tag only this cache gives** ([`KEY_FILE`], [`CacheDir::key`]): an HMAC-SHA-256 of the
//!   file under the directory's own random key (`0600`, ours, 32 bytes, else not used). The
//!   cache tags only a table it built and certified, or one it found the same bit for bit as a
//!   fresh build; any other file (a table scaled by 0.999 with its hash recomputed, a copy from
//!   another machine, a file tagged under another directory's key) carries no valid tag.
//! - **Checked on load**: the family and a spot check of [`SPOT_LOADS`] seeded random loads
//!   against the exact model ([`spot_check`]); then a table whose tag verifies is used as it is
//!   (a hit costs the read, the tag and the spot check), and one without is compared with a
//!   fresh build ([`check_node_premises`], as slow as a build): used if the same (and tagged),
//!   else the fresh build is, with a note saying so. The user's own directory is no reason to
//!   trust a file; the user's own key is.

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
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// File magic and format version (2: the tag of [`KEY_FILE`]'s key after the body and its hash).
const MAGIC: &[u8; 8] = b"SGTCACH2";

/// The cache directory's key file: 32 random bytes, mode `0600`, made at the first use of the
/// directory. Only a holder of the key (the user, or a process running as the user) can tag a
/// cache file; a table is tagged only by the cache itself, after building and certifying it (or
/// after comparing it bit for bit with a fresh build).
pub const KEY_FILE: &str = "table-key";

/// Bytes of the key and of a tag (HMAC-SHA-256).
const KEY_LEN: usize = 32;

/// HMAC-SHA-256 (RFC 2104) of `msg` under `key` (at most one block, 64 bytes).
fn hmac_sha256(key: &[u8], msg: &[u8]) -> [u8; KEY_LEN] {
    use sha2::{Digest, Sha256};
    assert!(key.len() <= 64, "a key of at most one block");
    let mut block = [0u8; 64];
    block[..key.len()].copy_from_slice(key);
    let pad = |b: u8| block.map(|k| k ^ b);
    let inner = Sha256::new()
        .chain_update(pad(0x36))
        .chain_update(msg)
        .finalize();
    Sha256::new()
        .chain_update(pad(0x5c))
        .chain_update(inner)
        .finalize()
        .into()
}

/// Sets the tag (the last [`KEY_LEN`] bytes of an [`encode`]d file) to the HMAC of the rest
/// under `key`.
fn seal(bytes: &mut [u8], key: &[u8; KEY_LEN]) {
    let n = bytes.len() - KEY_LEN;
    let tag = hmac_sha256(key, &bytes[..n]);
    bytes[n..].copy_from_slice(&tag);
}

/// `true` when the file's tag is the HMAC of the rest under `key` (compared in constant time).
fn tag_verifies(bytes: &[u8], key: &[u8; KEY_LEN]) -> bool {
    let Some(n) = bytes.len().checked_sub(KEY_LEN) else {
        return false;
    };
    let want = hmac_sha256(key, &bytes[..n]);
    want.iter()
        .zip(&bytes[n..])
        .fold(0u8, |d, (a, b)| d | (a ^ b))
        == 0
}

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

/// The cache directory (see the module docs) from the process environment, or why there is
/// none (no absolute `$SOLEGUARD_CACHE_DIR`, `$XDG_CACHE_HOME` or `$HOME`): then [`table_for`]
/// builds in memory and says why.
pub fn cache_dir() -> Result<PathBuf, String> {
    cache_dir_from(|name| std::env::var_os(name))
}

/// [`cache_dir`] with the environment read by `var`: `$SOLEGUARD_CACHE_DIR`, else
/// `$XDG_CACHE_HOME/soleguard`, else `$HOME/.cache/soleguard` (the XDG and home paths only if
/// absolute, as the XDG base directory specification asks). A relative `$SOLEGUARD_CACHE_DIR`
/// is refused (it would resolve from wherever the tool is started).
pub fn cache_dir_from(var: impl Fn(&str) -> Option<OsString>) -> Result<PathBuf, String> {
    let set = |name: &str| var(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(d) = set("SOLEGUARD_CACHE_DIR") {
        if !d.is_absolute() {
            return Err(format!(
                "SOLEGUARD_CACHE_DIR `{}` is a relative path: give an absolute one",
                soleguard_logs::excerpt::excerpt(&d.to_string_lossy())
            ));
        }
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

/// This process's effective user id.
pub fn effective_uid() -> u32 {
    rustix::process::geteuid().as_raw()
}

/// The most bytes a cache file may have: far more than any table (the shipped polygon tables
/// with their rim parts are below 1 MB). A larger file is refused before it is read.
pub const MAX_CACHE_BYTES: u64 = 64 << 20;

/// A private cache directory, opened: every read and write goes through this handle on the
/// directory that was checked, so no path is resolved again between the check and the write
/// (swapping the directory for a symlink during a build changes nothing).
#[derive(Debug)]
pub struct CacheDir {
    fd: rustix::fd::OwnedFd,
    path: PathBuf,
    uid: u32,
}

/// `true` for a mode others may write: group or world write permission.
fn shared_mode(mode: u32) -> bool {
    mode & 0o022 != 0
}

/// Opens (creating missing parts, mode `0700`) the absolute directory `dir` component by
/// component from `/`, each opened relative to its parent's handle without following a
/// symlink, and checks each: every parent owned by `uid` or root and not group- or
/// world-writable (a sticky `1777` folder such as `/tmp` included), the directory itself a real
/// directory owned by `uid`, not group- or world-writable. `Err` says which check failed; the
/// cache is then not used.
pub fn private_dir(dir: &Path, uid: u32) -> Result<CacheDir, String> {
    use rustix::fs::{Mode, OFlags};
    use std::path::Component;
    if !dir.is_absolute() {
        return Err(format!(
            "{} is a relative path",
            soleguard_logs::excerpt::excerpt(&dir.to_string_lossy())
        ));
    }
    let flags = OFlags::RDONLY | OFlags::DIRECTORY | OFlags::NOFOLLOW | OFlags::CLOEXEC;
    let at =
        |p: &Path, e: rustix::io::Errno| format!("{}: {}", p.display(), std::io::Error::from(e));
    let mut fd = rustix::fs::open("/", flags, Mode::empty()).map_err(|e| at(Path::new("/"), e))?;
    let mut here = PathBuf::from("/");
    let parts: Vec<Component> = dir.components().collect();
    for (k, c) in parts.iter().enumerate() {
        let name = match c {
            Component::RootDir => continue,
            Component::Normal(n) => *n,
            _ => {
                return Err(format!(
                    "{} has a `..` or `.` component: give a plain absolute path",
                    dir.display()
                ));
            }
        };
        here.push(name);
        let last = k + 1 == parts.len();
        let next = match rustix::fs::openat(&fd, name, flags, Mode::empty()) {
            Err(rustix::io::Errno::NOENT) => {
                match rustix::fs::mkdirat(&fd, name, Mode::from_raw_mode(0o700)) {
                    Ok(()) | Err(rustix::io::Errno::EXIST) => {}
                    Err(e) => return Err(at(&here, e)),
                }
                rustix::fs::openat(&fd, name, flags, Mode::empty())
            }
            r => r,
        };
        let next = match next {
            Ok(f) => f,
            Err(rustix::io::Errno::LOOP) => {
                return Err(format!("{} is a symlink (not followed)", here.display()));
            }
            Err(rustix::io::Errno::NOTDIR) => {
                let link = rustix::fs::statat(&fd, name, rustix::fs::AtFlags::SYMLINK_NOFOLLOW)
                    .is_ok_and(|st| {
                        rustix::fs::FileType::from_raw_mode(st.st_mode)
                            == rustix::fs::FileType::Symlink
                    });
                return Err(if link {
                    format!("{} is a symlink (not followed)", here.display())
                } else {
                    format!("{} is not a directory", here.display())
                });
            }
            Err(e) => return Err(at(&here, e)),
        };
        let st = rustix::fs::fstat(&next).map_err(|e| at(&here, e))?;
        let mode = st.st_mode as u32;
        let owner = st.st_uid as u32;
        if last && owner != uid {
            return Err(format!(
                "{} belongs to user {owner}, not to us ({uid})",
                here.display()
            ));
        }
        if !last && owner != uid && owner != 0 {
            return Err(format!(
                "its parent {} belongs to user {owner}, neither us ({uid}) nor root: that user \
                 could replace the cache",
                here.display()
            ));
        }
        if shared_mode(mode) {
            let what = if last { "" } else { "its parent " };
            return Err(format!(
                "{what}{} is group- or world-writable (mode {:o}): others could replace the \
                 cache",
                here.display(),
                mode & 0o7777
            ));
        }
        fd = next;
    }
    Ok(CacheDir {
        fd,
        path: dir.to_path_buf(),
        uid,
    })
}

impl CacheDir {
    /// The directory's path as given.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `Some(note)` when the path no longer names the directory this handle holds (it was
    /// moved or swapped for a symlink since it was checked).
    fn moved(&self) -> Option<String> {
        let now = std::fs::symlink_metadata(&self.path).ok();
        let held = rustix::fs::fstat(&self.fd).ok()?;
        let same = now.is_some_and(|m| {
            m.is_dir() && m.dev() == held.st_dev as u64 && m.ino() == held.st_ino as u64
        });
        (!same).then(|| {
            format!(
                "{} no longer names the cache directory that was checked (moved, or replaced \
                 by a symlink, since): the table was written into the directory checked, not \
                 where that path leads now",
                self.path.display()
            )
        })
    }

    /// The bytes of the cache file `name` if it is one we may trust: a regular file (a symlink
    /// is not followed, a FIFO or device is not read), owned by us, not group- or
    /// world-writable, at most [`MAX_CACHE_BYTES`] (checked before reading; reading stops there
    /// too). `Ok(None)` when there is none; `Err` says why one was not read.
    fn read(&self, name: &str) -> std::io::Result<Option<Vec<u8>>> {
        use rustix::fs::{FileType, Mode, OFlags};
        let refuse = |why: String| Err(std::io::Error::other(why));
        let flags = OFlags::RDONLY | OFlags::NOFOLLOW | OFlags::NONBLOCK | OFlags::CLOEXEC;
        let fd = match rustix::fs::openat(&self.fd, name, flags, Mode::empty()) {
            Ok(fd) => fd,
            Err(rustix::io::Errno::NOENT) => return Ok(None),
            Err(rustix::io::Errno::LOOP) => {
                return refuse("not a regular file (a symlink is not followed)".into());
            }
            Err(e) => return Err(e.into()),
        };
        let st = rustix::fs::fstat(&fd)?;
        if FileType::from_raw_mode(st.st_mode) != FileType::RegularFile {
            return refuse("not a regular file (a symlink is not followed)".into());
        }
        let (owner, mode) = (st.st_uid as u32, st.st_mode as u32);
        if owner != self.uid || shared_mode(mode) {
            return refuse(format!(
                "owned by user {owner} with mode {:o}: only our own, not group/world-writable \
                 files are read",
                mode & 0o7777
            ));
        }
        let size = st.st_size.max(0) as u64;
        if size > MAX_CACHE_BYTES {
            return refuse(format!(
                "{size} bytes, more than any table ({MAX_CACHE_BYTES}): not read"
            ));
        }
        let mut bytes = Vec::with_capacity(size as usize);
        std::fs::File::from(fd)
            .take(MAX_CACHE_BYTES + 1)
            .read_to_end(&mut bytes)?;
        if bytes.len() as u64 > MAX_CACHE_BYTES {
            return refuse(format!("grew beyond {MAX_CACHE_BYTES} bytes while read"));
        }
        Ok(Some(bytes))
    }

    /// Writes `bytes` to the new file `tmp` in the directory (created exclusively, mode
    /// `0600`, never following a symlink: an existing file or symlink there is an error).
    fn write_new(&self, tmp: &str, bytes: &[u8]) -> std::io::Result<()> {
        use rustix::fs::{Mode, OFlags};
        let flags = OFlags::WRONLY | OFlags::CREATE | OFlags::EXCL | OFlags::NOFOLLOW;
        let fd = rustix::fs::openat(
            &self.fd,
            tmp,
            flags | OFlags::CLOEXEC,
            Mode::from_raw_mode(0o600),
        )?;
        let mut f = std::fs::File::from(fd);
        f.write_all(bytes)?;
        f.sync_all()
    }

    /// Writes `bytes` as `name` whole: to an exclusive temporary file in the directory, then
    /// renamed over `name` (a rename replaces a symlink there, it does not follow it).
    fn write_atomic(&self, name: &str, bytes: &[u8]) -> std::io::Result<()> {
        let tmp = temporary_name(name);
        self.write_new(&tmp, bytes)?;
        rustix::fs::renameat(&self.fd, &tmp, &self.fd, name)
            .map_err(std::io::Error::from)
            .inspect_err(|_| {
                let _ = rustix::fs::unlinkat(&self.fd, &tmp, rustix::fs::AtFlags::empty());
            })
    }

    /// This directory's key ([`KEY_FILE`]), made now if there is none: 32 bytes from
    /// `/dev/urandom`, written to an exclusive `0600` temporary file and linked in under its
    /// name (`linkat` never replaces: of two processes making one at once, both use the
    /// first). `Err` says why there is no key to use (then no cached table is trusted on its
    /// tag).
    pub fn key(&self) -> Result<[u8; KEY_LEN], String> {
        if let Some(k) = self.read_key()? {
            return Ok(k);
        }
        let mut k = [0u8; KEY_LEN];
        std::fs::File::open("/dev/urandom")
            .and_then(|mut f| f.read_exact(&mut k))
            .map_err(|e| format!("/dev/urandom: {e}"))?;
        let tmp = temporary_name(KEY_FILE);
        self.write_new(&tmp, &k)
            .map_err(|e| format!("{KEY_FILE}: {e}"))?;
        let linked = rustix::fs::linkat(
            &self.fd,
            &tmp,
            &self.fd,
            KEY_FILE,
            rustix::fs::AtFlags::empty(),
        );
        let _ = rustix::fs::unlinkat(&self.fd, &tmp, rustix::fs::AtFlags::empty());
        match linked {
            Ok(()) | Err(rustix::io::Errno::EXIST) => {}
            Err(e) => return Err(format!("{KEY_FILE}: {}", std::io::Error::from(e))),
        }
        self.read_key()?
            .ok_or_else(|| format!("{KEY_FILE} vanished as it was made"))
    }

    /// The key file's bytes, if it is one to trust: a regular file (a symlink is not followed),
    /// ours, readable and writable by us alone (mode `0600` or stricter: anyone who can read it
    /// can tag a file), exactly [`KEY_LEN`] bytes. `Ok(None)` when there is none.
    fn read_key(&self) -> Result<Option<[u8; KEY_LEN]>, String> {
        use rustix::fs::{FileType, Mode, OFlags};
        let flags = OFlags::RDONLY | OFlags::NOFOLLOW | OFlags::NONBLOCK | OFlags::CLOEXEC;
        let fd = match rustix::fs::openat(&self.fd, KEY_FILE, flags, Mode::empty()) {
            Ok(fd) => fd,
            Err(rustix::io::Errno::NOENT) => return Ok(None),
            Err(rustix::io::Errno::LOOP) => {
                return Err(format!("{KEY_FILE} is a symlink (not followed)"));
            }
            Err(e) => return Err(format!("{KEY_FILE}: {}", std::io::Error::from(e))),
        };
        let st = rustix::fs::fstat(&fd).map_err(|e| format!("{KEY_FILE}: {e}"))?;
        let (owner, mode) = (st.st_uid as u32, st.st_mode as u32);
        if FileType::from_raw_mode(st.st_mode) != FileType::RegularFile {
            return Err(format!("{KEY_FILE} is not a regular file"));
        }
        if owner != self.uid || mode & 0o077 != 0 {
            return Err(format!(
                "{KEY_FILE} is owned by user {owner} with mode {:o}: only our own file that no \
                 one else can read or write (0600) is used",
                mode & 0o7777
            ));
        }
        if st.st_size != KEY_LEN as i64 {
            return Err(format!(
                "{KEY_FILE} has {} bytes, not {KEY_LEN}",
                st.st_size
            ));
        }
        let mut k = [0u8; KEY_LEN];
        std::fs::File::from(fd)
            .read_exact(&mut k)
            .map_err(|e| format!("{KEY_FILE}: {e}"))?;
        Ok(Some(k))
    }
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

/// What [`check_node_premises`] found.
pub enum NodeCheck {
    /// The table's values are the generator's; how long the check took (s, measured).
    Passed(f64),
    /// They are not (or could not be checked): why, and the table built for the check, if one
    /// was (the check builds one: it is used instead of the cached one).
    Failed(String, Option<Box<Result<OwnedTable, TableError>>>),
}

/// Checks a cached table's stored values against what the generator gives at its nodes.
///
/// **Why a rebuild, not a node check.** Every stored node is the exact face gauge rounded up and
/// raised by its ZMP cells' bound and the rounding slack, so `soleguard_gen::premises::check_nodes`
/// (every node at or above the exact gauge) holds for a correct table — but also for one scaled
/// by 0.999: every shipped node carries at least 0.2 % of bound and slack (smallest margins
/// 2.3e-3 to 5.1e-3), and a table lowered within that margin is no longer the one the argument
/// covers. Nor does a denser spot check catch it (measured on `RECT_PAPER`: 3 000, 30 000 and
/// 300 000 seeded random loads, 0.1 s, 1.2 s and 13 s, pass it scaled by 0.999 and 0.9999, its
/// tightest loads being rim-bound ones the scale does not touch). So the table is built again
/// (`build`, deterministic: the same bits on any number of threads) and compared bit for bit
/// ([`same_table`]): sound, and as slow as a build (45–52 s measured for `rect:0.1x0.045` on the
/// shared 2-core machine). It is the check of a file the cache did not tag ([`KEY_FILE`]); a
/// tagged file is the cache's own, unchanged, and needs no rebuild. (Storing the ZMP-cell
/// ratios with the table and recomputing the nodes from them would leave open whether the
/// stored ratios are the generator's: that again takes a build, or a tag.)
pub fn check_node_premises(
    table: &Table,
    sole: Sole,
    build: impl FnOnce() -> Result<OwnedTable, TableError>,
) -> NodeCheck {
    let _ = sole;
    let t0 = Instant::now();
    match build() {
        Ok(fresh) => match same_table(table, &fresh.table()) {
            Ok(()) => NodeCheck::Passed(t0.elapsed().as_secs_f64()),
            Err(e) => NodeCheck::Failed(
                format!("it differs from a fresh build: {e}"),
                Some(Box::new(Ok(fresh))),
            ),
        },
        Err(e) => NodeCheck::Failed(
            format!("it could not be checked: the build to compare with failed ({e})"),
            Some(Box::new(Err(e))),
        ),
    }
}

/// `Ok` when two tables are the same bit for bit (every part, rim parts included); `Err` names
/// the first difference.
pub fn same_table(a: &Table, b: &Table) -> Result<(), String> {
    fn parts<'t>(t: &Table<'t>) -> Vec<Table<'t>> {
        std::iter::once(Table { rim: &[], ..*t })
            .chain(t.rim.iter().copied())
            .collect()
    }
    let (pa, pb) = (parts(a), parts(b));
    if pa.len() != pb.len() {
        return Err(format!("{} parts against {}", pa.len(), pb.len()));
    }
    for (k, (x, y)) in pa.iter().zip(&pb).enumerate() {
        let what = if k == 0 {
            "the main grid".to_string()
        } else {
            format!("rim part {k}")
        };
        if x.value_scale.to_bits() != y.value_scale.to_bits() {
            return Err(format!(
                "{what}: value scale {:e} against {:e} (ratio {})",
                x.value_scale,
                y.value_scale,
                x.value_scale / y.value_scale
            ));
        }
        if let Some(i) =
            (0..x.values.len().max(y.values.len())).find(|&i| x.values.get(i) != y.values.get(i))
        {
            return Err(format!("{what}: value {i} differs"));
        }
        let bits = |v: &[f32]| v.iter().map(|r| r.to_bits()).collect::<Vec<_>>();
        if bits(x.rotation) != bits(y.rotation) {
            return Err(format!("{what}: its rotation limits differ"));
        }
        if format!("{x:?}") != format!("{y:?}") {
            return Err(format!("{what}: its grid or outline differs"));
        }
    }
    Ok(())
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
/// there or fails [`spot_check`] or [`check_node_premises`]; a failed build is cached as its error text and returned as
/// `Err` (`from_cache` tells whether the error came from the cache). A directory that is not
/// private ([`private_dir`]) or any other cache I/O error only costs the cache (the table is
/// still built, in memory), and is returned in the `String` notes, as are the measured build
/// time and where the table was cached.
pub fn table_for(
    sole: Sole,
    budget: &Budget,
    dir: &Result<PathBuf, String>,
) -> (Result<CachedTable, (String, bool)>, Vec<String>) {
    table_for_with(sole, budget, dir, || build_for(sole, budget))
}

/// [`table_for`] with the table built by `build` when the cache has none.
pub fn table_for_with(
    sole: Sole,
    budget: &Budget,
    dir: &Result<PathBuf, String>,
    build: impl FnOnce() -> Result<OwnedTable, TableError>,
) -> (Result<CachedTable, (String, bool)>, Vec<String>) {
    let name = cache_file_name(sole, budget);
    let mut notes = Vec::new();
    let opened = dir
        .as_ref()
        .map_err(Clone::clone)
        .and_then(|d| private_dir(d, effective_uid()));
    let cache = match opened {
        Ok(c) => Some(c),
        Err(e) => {
            notes.push(format!(
                "not a private cache directory, not used ({e}): the table is built in memory \
                 and not cached"
            ));
            None
        }
    };
    let path = cache
        .as_ref()
        .map_or_else(|| PathBuf::from(&name), |c| c.path().join(&name));
    // No key: no cached table is trusted on its tag (each is compared with a fresh build), and
    // the tables written carry none.
    let key = cache.as_ref().and_then(|c| {
        c.key()
            .inspect_err(|e| {
                notes.push(format!(
                    "{}: no key for the cache files' tags ({e}): a cached table is compared \
                     with a fresh build before it is used",
                    c.path().display()
                ))
            })
            .ok()
    });
    let mut build = Some(build);
    let mut built = None;
    let t_read = Instant::now();
    if let Some(c) = &cache {
        match c.read(&name) {
            Ok(Some(bytes)) => match decode(&bytes, &name) {
                Some(Entry::Built(table, certificate)) => match spot_check(&table, sole) {
                    Err(e) => notes.push(format!(
                        "{}: the cached table fails its spot check against the exact model \
                         ({e}): rebuilding",
                        path.display()
                    )),
                    // Tagged under this directory's key: these are the bytes the cache wrote
                    // after building and certifying the table, unchanged.
                    Ok(_) if key.as_ref().is_some_and(|k| tag_verifies(&bytes, k)) => {
                        notes.push(format!(
                            "{}: the cached table passed its checks (its tag verified, and \
                             its spot check: {:.2} s, measured)",
                            path.display(),
                            t_read.elapsed().as_secs_f64()
                        ));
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
                    Ok(_) => {
                        let rebuild = || match build.take() {
                            Some(b) => b(),
                            None => build_for(sole, budget),
                        };
                        match check_node_premises(&table, sole, rebuild) {
                            NodeCheck::Passed(secs) => {
                                notes.push(format!(
                                    "{}: the cached table passed its checks (no valid tag: \
                                     the same bit for bit as a fresh build, {secs:.1} s, \
                                     measured)",
                                    path.display()
                                ));
                                // The generator's table: tagged, a hit next time.
                                if let (Some(c), Some(k)) = (&cache, &key) {
                                    let mut tagged = bytes.clone();
                                    seal(&mut tagged, k);
                                    if let Err(e) = c.write_atomic(&name, &tagged) {
                                        notes.push(format!(
                                            "{}: {e}: its tag is not stored",
                                            path.display()
                                        ));
                                    }
                                }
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
                            NodeCheck::Failed(e, fresh) => {
                                notes.push(format!(
                                    "{}: the cached table has no valid tag (not written by this \
                                     cache, or changed since), and is not used: {e}",
                                    path.display()
                                ));
                                built = fresh.map(|b| *b);
                            }
                        }
                    }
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
                    "{}: not a valid cache file (damaged, truncated or another version: its \
                     hash does not match its body and key): rebuilding",
                    path.display()
                )),
            },
            Ok(None) => {}
            Err(e) => notes.push(format!("{}: {e}: rebuilding", path.display())),
        }
    }
    let t0 = Instant::now();
    let built = match (built, build.take()) {
        (Some(b), _) => b,
        (None, Some(build)) => build(),
        (None, None) => build_for(sole, budget),
    };
    let (bytes, result) = match built {
        Ok(owned) => {
            let r = owned.validation.report;
            notes.push(format!(
                "built and certified in {:.1} s (measured), then passed {} random loads against \
                 the exact model ({} drawn: {} fell on the sole's edge by f32 rounding, no load \
                 a table must answer; {} the model could not judge; build attempt {})",
                t0.elapsed().as_secs_f64(),
                r.loads - r.model_unanswered,
                soleguard_gen::validate::BUILD_LOADS,
                soleguard_gen::validate::BUILD_LOADS.saturating_sub(r.loads),
                r.model_unanswered,
                owned.validation.attempt + 1
            ));
            let certificate = format!(
                "{:?}; rim parts {:?}; rim check {:?}; validation {:?}",
                owned.certificate, owned.rim_certificates, owned.rim_check, owned.validation
            );
            let table = leak_owned(owned);
            let mut bytes = encode(&Entry::Built(table, certificate.clone()), &name);
            if let Some(k) = &key {
                seal(&mut bytes, k);
            }
            (bytes, Ok((table, certificate)))
        }
        Err(e) => {
            let text = format!("{e}");
            notes.push(format!(
                "the build failed after {:.1} s (measured)",
                t0.elapsed().as_secs_f64()
            ));
            let mut bytes = encode(&Entry::Failed(text.clone()), &name);
            if let Some(k) = &key {
                seal(&mut bytes, k);
            }
            (bytes, Err(text))
        }
    };
    if let Some(c) = &cache {
        match c.write_atomic(&name, &bytes) {
            Ok(()) => {
                notes.push(format!("cached as {}", path.display()));
                notes.extend(c.moved());
            }
            Err(e) => notes.push(format!("{}: {e}: the table is not cached", path.display())),
        }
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

/// The built table with its data kept for the rest of the run.
fn leak_owned(owned: crate::table_build::OwnedTable) -> Table<'static> {
    let owned: &'static crate::table_build::OwnedTable = Box::leak(Box::new(owned));
    owned.table()
}

/// A file name beside `name` that no one can predict: the process id, a call counter, the
/// time and the per-process random keys of the standard library's hasher.
fn temporary_name(name: &str) -> String {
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
    format!(
        ".{name}.{}-{call}-{:016x}.tmp",
        std::process::id(),
        h.finish()
    )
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
    // The tag, zero until [`seal`]ed (as a file written by someone without the key).
    w.0.extend([0u8; KEY_LEN]);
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
    let bytes = &bytes[..bytes.len().checked_sub(KEY_LEN)?];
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

    /// A fresh private directory for one test, beside the test binary (the system's temporary
    /// folder is world-writable, so the cache refuses anything under it).
    fn private(test: &str) -> PathBuf {
        let exe = std::env::current_exe().unwrap();
        let dir = exe.parent().unwrap().join(format!(
            "soleguard-cache-{test}-{}-{:x}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_nanos()
        ));
        private_dir(&dir, effective_uid()).unwrap();
        dir
    }

    /// A cached failure comes back as the error, without a build.
    #[test]
    fn a_cached_failure_is_returned() {
        let dir = private("failure");
        let sole = Sole::rectangle(0.1, 0.0123).unwrap();
        let budget = Budget::default();
        let name = cache_file_name(sole, &budget);
        let bytes = encode(&Entry::Failed("Generate(Stalled)".into()), &name);
        let c = private_dir(&dir, effective_uid()).unwrap();
        c.write_atomic(&name, &bytes).unwrap();
        let mut builds = 0;
        let (r, notes) = table_for_with(sole, &budget, &Ok(dir.clone()), || {
            builds += 1;
            build_for(sole, &budget)
        });
        assert_eq!(builds, 0);
        assert!(notes.is_empty(), "{notes:?}");
        let (e, cached) = r.unwrap_err();
        assert!(cached);
        assert!(e.starts_with("Generate(Stalled) (cached in "), "{e}");
        assert!(e.contains("delete it to retry"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The paper's rectangle (its table is the shipped, certified `RECT_PAPER`).
    fn paper() -> Sole {
        Sole::rectangle(0.104, 0.0708).unwrap()
    }

    /// Plants `table` as the cache entry of the paper's rectangle in `dir` (a valid file: the
    /// right key, the hash of its bytes), and returns the path.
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
        let (r, notes) = table_for_with(paper(), &Budget::default(), &Ok(dir.into()), || {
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

    /// A table without a valid tag is compared with a fresh build: a planted table, even the
    /// intact one, is not used when that build fails (it cannot be checked).
    #[test]
    fn a_table_that_cannot_be_checked_is_not_used() {
        let dir = private("intact");
        plant(&dir, soleguard::tables::RECT_PAPER);
        let (r, notes, builds) = lookup(&dir);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("could not be checked"), "{notes:?}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_halved_value_scale_with_its_hash_recomputed_is_rebuilt() {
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

    /// The comparison with a fresh build catches a table scaled by a factor just below 1 (the
    /// spot check does not), one changed value, a changed rim part.
    #[test]
    fn slightly_changed_tables_differ_from_the_generator_s() {
        let t = soleguard::tables::RECT_PAPER;
        assert_eq!(same_table(&t, &t), Ok(()));
        for factor in [0.999f32, 0.9999] {
            let scaled = Table {
                value_scale: t.value_scale * factor,
                ..t
            };
            assert!(spot_check(&scaled, paper()).is_ok(), "{factor}");
            let e = same_table(&scaled, &t).unwrap_err();
            assert!(e.contains("value scale"), "{e}");
        }
        let mut values = t.values.to_vec();
        values[17] -= 1;
        let one = Table {
            values: leak(values),
            ..t
        };
        assert!(same_table(&one, &t).unwrap_err().contains("value 17"));
        let mut rim = t.rim.to_vec();
        rim[1].value_scale *= 0.999;
        let rim = Table {
            rim: Box::leak(rim.into_boxed_slice()),
            ..t
        };
        assert!(same_table(&rim, &t).unwrap_err().contains("rim part 2"));
        // A cached table scaled by 0.3 fails the spot check already.
        let dir = private("values16");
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

    /// A damaged file (one byte flipped), and one far larger than any table, are not used; the
    /// large one is refused before it is read.
    #[test]
    fn damaged_and_oversized_files_are_not_used() {
        let dir = private("damaged");
        let path = plant(&dir, soleguard::tables::RECT_PAPER);
        let mut bytes = std::fs::read(&path).unwrap();
        let mid = bytes.len() / 2;
        bytes[mid] ^= 0x10;
        std::fs::write(&path, &bytes).unwrap();
        let (r, notes, builds) = lookup(&dir);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("not a valid cache file"), "{notes:?}");
        // Sparse: MAX_CACHE_BYTES + 1 bytes without writing them.
        let big = std::fs::File::create(&path).unwrap();
        big.set_len(MAX_CACHE_BYTES + 1).unwrap();
        let (r, notes, builds) = lookup(&dir);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("more than any table"), "{notes:?}");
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
        // A relative XDG_CACHE_HOME is ignored, as the specification asks; a relative HOME too.
        assert_eq!(
            cache_dir_from(env(&[("HOME", "/home/a"), ("XDG_CACHE_HOME", "rel")])).unwrap(),
            Path::new("/home/a/.cache/soleguard")
        );
        assert!(cache_dir_from(env(&[("HOME", "rel")])).is_err());
        assert_eq!(
            cache_dir_from(env(&[("HOME", "/h"), ("XDG_CACHE_HOME", "/x")])).unwrap(),
            Path::new("/x/soleguard")
        );
        assert_eq!(
            cache_dir_from(env(&[("SOLEGUARD_CACHE_DIR", "/c"), ("HOME", "/h")])).unwrap(),
            Path::new("/c")
        );
        // A relative SOLEGUARD_CACHE_DIR is refused, not resolved from the current directory.
        let e = cache_dir_from(env(&[("SOLEGUARD_CACHE_DIR", "cache"), ("HOME", "/h")]));
        assert!(e.unwrap_err().contains("relative"));
        // No place known: built in memory, said so, and nothing claims it was cached.
        let mut builds = 0;
        let (r, notes) =
            table_for_with(paper(), &Budget::default(), &Err("no place".into()), || {
                builds += 1;
                Err(Box::new(soleguard_gen::validate::Refusal::Build {
                    attempt: 0,
                    error: soleguard_gen::builder::BuildError::Buffer,
                }))
            });
        assert!(r.is_err() && builds == 1);
        assert!(
            notes[0].contains("not a private cache directory"),
            "{notes:?}"
        );
        assert!(!notes.iter().any(|n| n.contains("cached as")), "{notes:?}");
        assert!(private_dir(Path::new("relative/dir"), effective_uid()).is_err());
    }

    #[test]
    fn a_new_directory_is_private() {
        let dir = private("mode").join("inner");
        private_dir(&dir, effective_uid()).unwrap();
        let m = std::fs::symlink_metadata(&dir).unwrap();
        assert_eq!(m.mode() & 0o777, 0o700);
        let _ = std::fs::remove_dir_all(dir.parent().unwrap());
    }

    /// A planted table in a shared (world-writable) directory, or one whose owner is not us,
    /// or a symlinked directory, is never read: the table is built in memory. The same for a
    /// directory whose parent is world-writable (sticky or not) or a symlink.
    #[test]
    fn a_shared_foreign_or_symlinked_directory_or_parent_is_refused() {
        use std::os::unix::fs::PermissionsExt;
        let dir = private("shared");
        plant(&dir, soleguard::tables::RECT_PAPER);
        for mode in [0o1777, 0o777, 0o770] {
            std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(mode)).unwrap();
            let (r, notes, builds) = lookup(&dir);
            assert!(r.is_err() && builds == 1, "{notes:?}");
            assert!(notes[0].contains("world-writable"), "{notes:?}");
        }
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).unwrap();
        // A symlink to the (private, valid) directory: not followed.
        let link = dir.with_extension("link");
        std::os::unix::fs::symlink(&dir, &link).unwrap();
        let (r, notes, builds) = lookup(&link);
        assert!(r.is_err() && builds == 1, "{notes:?}");
        assert!(notes[0].contains("symlink"), "{notes:?}");
        // A cache directory below a symlinked parent, or below a world-writable parent.
        let inner = link.join("inner");
        let e = private_dir(&inner, effective_uid()).unwrap_err();
        assert!(e.contains("is a symlink"), "{e}");
        for mode in [0o1777, 0o777] {
            std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(mode)).unwrap();
            let e = private_dir(&dir.join("inner"), effective_uid()).unwrap_err();
            assert!(
                e.contains("its parent") && e.contains("world-writable"),
                "{e}"
            );
        }
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).unwrap();
        let _ = std::fs::remove_file(&link);
        // Another owner (only root can hand a directory to another user).
        let uid = effective_uid();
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

    /// The directory is swapped for a symlink to another directory while the table is built:
    /// the table goes into the directory that was checked (through its handle), never into the
    /// symlink's target, and a note says the path moved.
    #[test]
    fn a_directory_swapped_during_the_build_is_not_written_through() {
        let dir = private("swap-mid");
        let elsewhere = dir.with_extension("elsewhere");
        std::fs::create_dir_all(&elsewhere).unwrap();
        let moved = dir.with_extension("moved");
        let name = cache_file_name(paper(), &Budget::default());
        let (r, notes) = table_for_with(paper(), &Budget::default(), &Ok(dir.clone()), || {
            std::fs::rename(&dir, &moved).unwrap();
            std::os::unix::fs::symlink(&elsewhere, &dir).unwrap();
            Err(Box::new(soleguard_gen::validate::Refusal::Build {
                attempt: 0,
                error: soleguard_gen::builder::BuildError::Buffer,
            }))
        });
        assert!(r.is_err());
        assert!(
            std::fs::read_dir(&elsewhere).unwrap().next().is_none(),
            "written through the symlink"
        );
        assert!(moved.join(&name).is_file(), "{notes:?}");
        assert!(
            notes
                .iter()
                .any(|n| n.contains("no longer names the cache directory")),
            "{notes:?}"
        );
        let _ = std::fs::remove_file(&dir);
        let _ = std::fs::remove_dir_all(&moved);
        let _ = std::fs::remove_dir_all(&elsewhere);
    }

    /// The temporary file is created exclusively: a symlink (or file) pre-placed at its name
    /// makes the write fail, and the file it points to is untouched; its name is not
    /// predictable from one call to the next.
    #[test]
    fn a_symlink_at_the_temporary_name_is_not_followed() {
        let dir = private("tmp");
        let c = private_dir(&dir, effective_uid()).unwrap();
        let (a, b) = (temporary_name("t.bin"), temporary_name("t.bin"));
        assert_ne!(a, b);
        let outside = dir.with_extension("victim");
        std::fs::write(&outside, b"keep").unwrap();
        std::os::unix::fs::symlink(&outside, dir.join(&a)).unwrap();
        let e = c.write_new(&a, b"evil").unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::AlreadyExists);
        assert_eq!(std::fs::read(&outside).unwrap(), b"keep");
        let _ = std::fs::remove_file(&outside);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// RFC 4231, test case 2.
    #[test]
    fn hmac_sha256_is_rfc_4231() {
        let tag = hmac_sha256(b"Jefe", b"what do ya want for nothing?");
        let hex: String = tag.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(
            hex,
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843"
        );
    }

    /// Plants `table` as [`plant`] does, tagged under the directory's own key.
    fn plant_tagged(dir: &Path, table: Table) -> PathBuf {
        let path = plant(dir, table);
        let key = private_dir(dir, effective_uid()).unwrap().key().unwrap();
        let mut bytes = std::fs::read(&path).unwrap();
        seal(&mut bytes, &key);
        std::fs::write(&path, bytes).unwrap();
        path
    }

    /// The directory's key is made once, `0600`, 32 bytes, and read back the same.
    #[test]
    fn the_key_is_made_private_once() {
        use std::os::unix::fs::PermissionsExt;
        let dir = private("key");
        let c = private_dir(&dir, effective_uid()).unwrap();
        let k = c.key().unwrap();
        assert_eq!(c.key().unwrap(), k);
        assert_eq!(
            private_dir(&dir, effective_uid()).unwrap().key().unwrap(),
            k
        );
        let m = std::fs::metadata(dir.join(KEY_FILE)).unwrap();
        assert_eq!((m.len(), m.permissions().mode() & 0o777), (32, 0o600));
        let other = private("key-other");
        assert_ne!(
            private_dir(&other, effective_uid()).unwrap().key().unwrap(),
            k
        );
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&other);
    }

    /// The table the cache wrote (tagged under the directory's key) is used as it is: no build.
    #[test]
    fn a_tagged_table_is_used_without_a_build() {
        let dir = private("tagged");
        plant_tagged(&dir, soleguard::tables::RECT_PAPER);
        let (r, notes, builds) = lookup(&dir);
        let t = r.unwrap();
        assert!(t.from_cache && builds == 0, "{notes:?}");
        assert!(notes[0].contains("tag verified"), "{notes:?}");
        assert_eq!(same_table(&t.table, &soleguard::tables::RECT_PAPER), Ok(()));
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// The tables the spot check passes (value scale ×0.999 and ×0.9999, main grid or a rim
    /// part; one stored value one step lower): planted with a valid hash and no tag, tagged
    /// under another directory's key, or tagged here and changed afterwards (hash recomputed,
    /// tag kept), none is used without a build (the build here fails, so none comes back).
    #[test]
    fn scaled_or_changed_tables_are_not_used() {
        let t = soleguard::tables::RECT_PAPER;
        let mut changed: Vec<(String, Table)> = Vec::new();
        for factor in [0.999f32, 0.9999] {
            changed.push((
                format!("scale x{factor}"),
                Table {
                    value_scale: t.value_scale * factor,
                    ..t
                },
            ));
            let mut rim = t.rim.to_vec();
            rim[0].value_scale *= factor;
            changed.push((
                format!("rim part 1 x{factor}"),
                Table {
                    rim: Box::leak(rim.into_boxed_slice()),
                    ..t
                },
            ));
        }
        let mut values = t.values.to_vec();
        values[17] -= 1;
        changed.push((
            "value 17 - 1".into(),
            Table {
                values: leak(values),
                ..t
            },
        ));
        let elsewhere = private("elsewhere");
        let foreign = private_dir(&elsewhere, effective_uid())
            .unwrap()
            .key()
            .unwrap();
        for (what, table) in &changed {
            assert!(
                spot_check(table, paper()).is_ok(),
                "{what}: the spot check passes it"
            );
            let name = cache_file_name(paper(), &Budget::default());
            // No tag (as any writer without the key), and tagged under another key.
            for tag in [None, Some(foreign)] {
                let dir = private("scaled");
                let path = plant(&dir, *table);
                if let Some(k) = tag {
                    let mut bytes = std::fs::read(&path).unwrap();
                    seal(&mut bytes, &k);
                    std::fs::write(&path, bytes).unwrap();
                }
                let (r, notes, builds) = lookup(&dir);
                assert!(r.is_err() && builds == 1, "{what}, {tag:?}: {notes:?}");
                assert!(notes[0].contains("no valid tag"), "{what}: {notes:?}");
                let _ = std::fs::remove_dir_all(&dir);
            }
            // Tagged here as the intact table, then changed with its hash recomputed.
            let dir = private("retagged");
            let path = plant_tagged(&dir, t);
            let tagged = std::fs::read(&path).unwrap();
            let tag = &tagged[tagged.len() - KEY_LEN..];
            let mut bytes = encode(&Entry::Built(*table, "planted".into()), &name);
            let n = bytes.len();
            bytes[n - KEY_LEN..].copy_from_slice(tag);
            std::fs::write(&path, bytes).unwrap();
            let (r, notes, builds) = lookup(&dir);
            assert!(r.is_err() && builds == 1, "{what}: {notes:?}");
            assert!(notes[0].contains("no valid tag"), "{what}: {notes:?}");
            let _ = std::fs::remove_dir_all(&dir);
        }
        let _ = std::fs::remove_dir_all(&elsewhere);
    }

    /// A key file others can read (they could tag a file), a symlinked or short one: no table
    /// is trusted on its tag, and a note says why.
    #[test]
    fn a_key_file_others_can_read_or_a_symlinked_one_is_not_used() {
        use std::os::unix::fs::PermissionsExt;
        for case in ["0640", "0604", "symlink", "short"] {
            let dir = private("key-mode");
            plant_tagged(&dir, soleguard::tables::RECT_PAPER);
            let key = dir.join(KEY_FILE);
            match case {
                "symlink" => {
                    let real = dir.join("real-key");
                    std::fs::rename(&key, &real).unwrap();
                    std::os::unix::fs::symlink(&real, &key).unwrap();
                }
                "short" => std::fs::write(&key, [1u8; 16]).unwrap(),
                mode => std::fs::set_permissions(
                    &key,
                    std::fs::Permissions::from_mode(u32::from_str_radix(mode, 8).unwrap()),
                )
                .unwrap(),
            }
            let (r, notes, builds) = lookup(&dir);
            assert!(r.is_err() && builds == 1, "{case}: {notes:?}");
            assert!(
                notes[0].contains("no key for the cache files' tags"),
                "{case}: {notes:?}"
            );
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}
