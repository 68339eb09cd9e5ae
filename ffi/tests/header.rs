//! The committed C header is what cbindgen generates from the current source.
//! To update it after an API change: `SOLEGUARD_BLESS=1 cargo test -p soleguard-ffi --test header`.

use std::path::Path;

#[test]
fn committed_header_is_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen could not generate the header")
        .write(&mut generated);
    let path = dir.join("include/soleguard.h");
    if std::env::var_os("SOLEGUARD_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write include/soleguard.h");
        return;
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "ffi/include/soleguard.h is stale; regenerate it with \
         `SOLEGUARD_BLESS=1 cargo test -p soleguard-ffi --test header` and commit it"
    );
}
