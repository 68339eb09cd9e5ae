//! The generator key (`soleguard_gen::key`), which the committed tables' cache line and the host
//! tools' run-time table cache share, comes from every generator input: the sources of
//! `soleguard-core` and `soleguard-gen` as they are, and the `libm` version. These tests live
//! here, outside the generator crate, so that editing them does not change the key.

use soleguard_gen::key::{Fnv, GENERATOR_SOURCES, generator_key, key_of, sources};
use std::path::{Path, PathBuf};

/// `crates/soleguard-gen`.
fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../crates/soleguard-gen")
}

fn roots(base: &Path) -> [(String, PathBuf); 2] {
    [
        ("soleguard-core/src".into(), base.join("soleguard-core/src")),
        ("soleguard-gen/src".into(), base.join("soleguard-gen/src")),
    ]
}

fn collect_at(base: &Path, lock: &Path) -> Vec<u8> {
    let r = roots(base);
    let r: Vec<(&str, &Path)> = r.iter().map(|(l, p)| (l.as_str(), p.as_path())).collect();
    sources::collect(&r, lock).unwrap()
}

fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dest = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_tree(&e.path(), &dest);
        } else {
            std::fs::copy(e.path(), dest).unwrap();
        }
    }
}

#[test]
fn the_embedded_set_is_the_sources_as_they_are() {
    let base = crate_dir().join("..");
    let set = collect_at(&base, &base.join("../Cargo.lock"));
    assert_eq!(set, GENERATOR_SOURCES);
    // Every generator module is in it, the outline map among them.
    for f in [
        "soleguard-core/src/limit_table/outline.rs",
        "soleguard-gen/src/builder.rs",
    ] {
        let needle = f.as_bytes();
        assert!(set.windows(needle.len()).any(|w| w == needle), "{f}");
    }
}

#[test]
fn a_change_to_any_generator_input_changes_the_key() {
    let base = crate_dir().join("..");
    let tmp = std::env::temp_dir().join(format!(
        "soleguard-gen-key-{}-{:?}",
        std::process::id(),
        std::time::SystemTime::now()
    ));
    for c in ["soleguard-core/src", "soleguard-gen/src"] {
        copy_tree(&base.join(c), &tmp.join(c));
    }
    let lock = tmp.join("Cargo.lock");
    std::fs::copy(base.join("../Cargo.lock"), &lock).unwrap();
    assert_eq!(key_of(&collect_at(&tmp, &lock)), generator_key());

    // One character of the polygon outline code (a file the run-time polygon tables use).
    let outline = tmp.join("soleguard-core/src/limit_table/outline.rs");
    let text = std::fs::read_to_string(&outline).unwrap();
    std::fs::write(&outline, text.replacen("0.5", "0.50", 1)).unwrap();
    let changed = key_of(&collect_at(&tmp, &lock));
    assert_ne!(changed, generator_key());
    std::fs::write(&outline, &text).unwrap();

    // A new generator file.
    std::fs::write(tmp.join("soleguard-gen/src/extra.rs"), "// x\n").unwrap();
    assert_ne!(key_of(&collect_at(&tmp, &lock)), generator_key());
    std::fs::remove_file(tmp.join("soleguard-gen/src/extra.rs")).unwrap();

    // Another libm.
    let l = std::fs::read_to_string(&lock).unwrap();
    let v = sources::libm_version(&l).unwrap().to_string();
    let other = l.replacen(&format!("version = \"{v}\""), "version = \"0.2.99\"", 1);
    assert_eq!(sources::libm_version(&other), Some("0.2.99"));
    std::fs::write(&lock, other).unwrap();
    assert_ne!(key_of(&collect_at(&tmp, &lock)), generator_key());
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn every_workspace_pins_the_same_libm() {
    let root = crate_dir().join("../..");
    let main = std::fs::read_to_string(root.join("Cargo.lock")).unwrap();
    let v = sources::libm_version(&main).unwrap();
    for e in std::fs::read_dir(root.join("boards")).unwrap() {
        let lock = e.unwrap().path().join("Cargo.lock");
        // A board that links no libm (the ADC driver's own workspace) has none to disagree.
        let text = std::fs::read_to_string(&lock).unwrap_or_default();
        if let Some(b) = sources::libm_version(&text) {
            assert_eq!(b, v, "{}", lock.display());
        }
    }
}

#[test]
fn line_endings_do_not_change_text_hashes() {
    let mut a = Fnv::new();
    a.text("a\r\nb\n");
    let mut b = Fnv::new();
    b.text("a\nb\n");
    assert_eq!(a, b);
    let mut c = Fnv::new();
    c.piece(b"ab").piece(b"c");
    let mut d = Fnv::new();
    d.piece(b"a").piece(b"bc");
    assert_ne!(c, d);
}
