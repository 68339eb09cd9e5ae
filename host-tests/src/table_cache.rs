//! Run-time tables ([`crate::table_build::build_for`]) cached on disk, so a second replay of the
//! same non-shipped sole loads its table instead of rebuilding it (20–30 s).
//!
//! The key is the table family (circle, or a rectangle's aspect ratio by its exact `f32` bits)
//! and a generator version: a hash of this crate's version, the generator key (every source of
//! the model, the table format and the generator, and the `libm` version:
//! [`soleguard_gen::key::generator_key`], the key `build.rs` uses too), the run-time grid
//! choices (`table_build.rs`), the grid of the shipped template table and the budget. A failed build is cached too (its error), so a
//! sole with no certifiable table fails at once the second time; delete the file to retry.
//!
//! The directory is `$SOLEGUARD_CACHE_DIR`, else `soleguard-table-cache` in the cargo target
//! directory of the running tool (the folder holding `release/` or `debug/`), else in the
//! system's temporary folder. Files are written whole to a temporary name and renamed, and end
//! with a checksum; a file that does not read back (truncated, another version) is rebuilt.

use crate::table_build::{build_for, shape_of};
use soleguard::Sole;
use soleguard::limit_table::{Axis, Edge, Outline, Segment, Table, TableShape};
use soleguard_gen::builder::Budget;
use soleguard_gen::key::{Fnv, generator_key};
use std::path::{Path, PathBuf};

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

/// The cache directory (see the module docs).
pub fn cache_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("SOLEGUARD_CACHE_DIR").filter(|d| !d.is_empty()) {
        return PathBuf::from(d);
    }
    let target = std::env::current_exe().ok().and_then(|exe| {
        exe.ancestors()
            .find(|a| {
                a.file_name()
                    .is_some_and(|n| n == "release" || n == "debug")
            })
            .and_then(Path::parent)
            .map(Path::to_path_buf)
    });
    target
        .unwrap_or_else(std::env::temp_dir)
        .join("soleguard-table-cache")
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
/// there; a failed build is cached as its error text and returned as `Err` (`from_cache` tells
/// whether the error came from the cache). Cache I/O errors only cost the cache (the table is
/// still built), and are returned in the `String` warnings.
pub fn table_for(
    sole: Sole,
    budget: &Budget,
    dir: &Path,
) -> (Result<CachedTable, (String, bool)>, Vec<String>) {
    let path = dir.join(cache_file_name(sole, budget));
    let key = path
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .into_owned();
    let mut notes = Vec::new();
    match std::fs::read(&path) {
        Ok(bytes) => match decode(&bytes, &key) {
            Some(Entry::Built(table, certificate)) => {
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
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => notes.push(format!("{}: {e}: rebuilding", path.display())),
    }
    let (bytes, result) = match build_for(sole, budget) {
        Ok(owned) => {
            let certificate = format!(
                "{:?}; rim parts {:?}; rim check {:?}",
                owned.certificate, owned.rim_certificates, owned.rim_check
            );
            let table = leak_owned(owned);
            let bytes = encode(&Entry::Built(table, certificate.clone()), &key);
            (bytes, Ok((table, certificate)))
        }
        Err(e) => {
            let text = format!("{e:?}");
            (encode(&Entry::Failed(text.clone()), &key), Err(text))
        }
    };
    if let Err(e) = write_atomic(dir, &path, &bytes) {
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

/// The built table with its data kept for the rest of the run.
fn leak_owned(owned: crate::table_build::OwnedTable) -> Table<'static> {
    let owned: &'static crate::table_build::OwnedTable = Box::leak(Box::new(owned));
    owned.table()
}

fn write_atomic(dir: &Path, path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    // Unique per process and call: two threads of one tool may build the same table at once.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = path.with_extension(format!("tmp{}-{call}", std::process::id()));
    std::fs::write(&tmp, bytes)?;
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
        write_atomic(&dir, &dir.join(&name), &bytes).unwrap();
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
}
