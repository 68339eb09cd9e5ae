//! The generator's source set: what [`GENERATOR_SOURCES`](super::GENERATOR_SOURCES) holds. Also
//! compiled by this crate's build script (by path), so the set embedded in the crate and the one
//! a test collects afresh come from the same code. `std` only.

use std::io;
use std::path::Path;

/// The source set of the folders `roots` (`(label, folder)`: every `.rs` file below `folder`,
/// named `label/relative/path`) and the `libm` version pinned by the lock file `lock`: for each
/// file in path order its name and its text (`\r\n` read as `\n`, so a checkout's line endings do
/// not matter), length-prefixed, then the `libm` version.
pub fn collect(roots: &[(&str, &Path)], lock: &Path) -> io::Result<Vec<u8>> {
    let mut files = Vec::new();
    for (label, dir) in roots {
        rs_files(dir, label, &mut files)?;
    }
    files.sort();
    let mut out = Vec::new();
    for (name, path) in &files {
        let text = std::fs::read(path)?;
        piece(&mut out, name.as_bytes());
        piece(&mut out, &crlf_to_lf(&text));
    }
    let lock_text = std::fs::read_to_string(lock)?;
    let libm = libm_version(&lock_text).ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("{}: no libm package", lock.display()),
        )
    })?;
    piece(&mut out, format!("libm {libm}").as_bytes());
    Ok(out)
}

/// The `version` of the `libm` package in a `Cargo.lock`'s text.
pub fn libm_version(lock: &str) -> Option<&str> {
    let mut lines = lock.lines();
    while let Some(l) = lines.next() {
        if l.trim() == "name = \"libm\"" {
            let v = lines.next()?.trim().strip_prefix("version = \"")?;
            return v.strip_suffix('"');
        }
    }
    None
}

fn rs_files(
    dir: &Path,
    label: &str,
    out: &mut Vec<(String, std::path::PathBuf)>,
) -> io::Result<()> {
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        let name = format!("{label}/{}", e.file_name().to_string_lossy());
        if e.file_type()?.is_dir() {
            rs_files(&e.path(), &name, out)?;
        } else if name.ends_with(".rs") {
            out.push((name, e.path()));
        }
    }
    Ok(())
}

fn piece(out: &mut Vec<u8>, bytes: &[u8]) {
    out.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
    out.extend_from_slice(bytes);
}

fn crlf_to_lf(b: &[u8]) -> Vec<u8> {
    let mut v = Vec::with_capacity(b.len());
    for (i, &x) in b.iter().enumerate() {
        if !(x == b'\r' && b.get(i + 1) == Some(&b'\n')) {
            v.push(x);
        }
    }
    v
}
