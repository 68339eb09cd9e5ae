//! The hash of every generator input: the committed tables' cache line (`build.rs`) and the
//! host tools' run-time table cache both key on [`generator_key`].

/// 64-bit FNV-1a: stable across Rust releases and machines (unlike `DefaultHasher`); a guard
/// against stale results, not against tampering (the regeneration check in `scripts/test.sh`
/// is the full comparison for committed tables; the run-time cache spot-checks what it loads).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fnv(pub u64);

impl Fnv {
    /// The empty hash.
    pub fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    /// Hashes `bytes` as they are.
    pub fn bytes(&mut self, bytes: &[u8]) -> &mut Self {
        for &x in bytes {
            self.0 = (self.0 ^ u64::from(x)).wrapping_mul(0x0000_0100_0000_01b3);
        }
        self
    }

    /// Hashes a length-prefixed piece, so that no two sequences of pieces collide by moving a
    /// boundary.
    pub fn piece(&mut self, bytes: &[u8]) -> &mut Self {
        self.bytes(&(bytes.len() as u64).to_le_bytes()).bytes(bytes)
    }

    /// Hashes a length-prefixed piece of text with `\r\n` read as `\n`, so that a checkout's
    /// line endings do not matter.
    pub fn text(&mut self, text: &str) -> &mut Self {
        self.piece(text.replace("\r\n", "\n").as_bytes())
    }
}

/// First line of a committed table: the cache format, the hash of its inputs and the hash of
/// the rest of the file.
pub(crate) const CACHE_TAG: &str = "// soleguard-table-cache v2:";

pub(crate) fn cache_line(inputs: u64, body: &str) -> String {
    let mut h = Fnv::new();
    h.text(body);
    format!(
        "{CACHE_TAG} inputs fnv1a64 {inputs:016x}, body fnv1a64 {:016x}",
        h.0
    )
}

/// Whether `committed` is the certified result of these inputs; `Err` says why not.
pub(crate) fn check_cached(committed: &str, inputs: u64) -> Result<(), &'static str> {
    let (first, body) = committed.split_once('\n').ok_or("it is empty")?;
    let first = first.trim_end_matches('\r');
    if !first.starts_with(CACHE_TAG) {
        return Err("it has no cache line");
    }
    if !first.contains(&format!("inputs fnv1a64 {inputs:016x},")) {
        return Err("the spec or the generator changed since it was blessed");
    }
    if first != cache_line(inputs, body) {
        return Err("its content does not match its hash (edited by hand?)");
    }
    Ok(())
}

/// Hash of a table's inputs: the generator, the spec's label (it names the table and appears
/// in the output) and the spec's text.
pub(crate) fn inputs_hash(generator: u64, label: &str, spec: &str) -> u64 {
    let mut h = Fnv(generator);
    h.text(label);
    h.text(spec);
    h.0
}

impl Default for Fnv {
    fn default() -> Self {
        Fnv::new()
    }
}

/// Every generator input besides a table's own spec, as the generator crate was compiled: the
/// sources of `soleguard-core` and `soleguard-gen` (every `.rs` file under their `src/`, by path)
/// and the `libm` version of the workspace's `Cargo.lock`, written by this crate's build script
/// ([`sources::collect`]).
pub const GENERATOR_SOURCES: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/generator_sources.bin"));

pub mod sources;

/// The generator's key: the hash of [`GENERATOR_SOURCES`] under the cache format tag. Any change
/// to a generator or model source file, or to the `libm` version, changes it.
pub fn generator_key() -> u64 {
    key_of(GENERATOR_SOURCES)
}

/// The key of a source set as [`sources::collect`] writes it.
pub fn key_of(sources: &[u8]) -> u64 {
    let mut h = Fnv::new();
    h.piece(CACHE_TAG.as_bytes());
    h.piece(sources);
    h.0
}
