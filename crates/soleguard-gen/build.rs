//! Embeds the generator's source set (`src/key/sources.rs`) for the generator key.

#[path = "src/key/sources.rs"]
mod sources;

use std::path::{Path, PathBuf};

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let core = manifest.join("../soleguard-core/src");
    let gen_src = manifest.join("src");
    let lock = manifest.join("../../Cargo.lock");
    for p in [&core, &gen_src, &lock] {
        println!("cargo:rerun-if-changed={}", p.display());
    }
    let roots: [(&str, &Path); 2] = [
        ("soleguard-core/src", &core),
        ("soleguard-gen/src", &gen_src),
    ];
    let set = sources::collect(&roots, &lock)
        .unwrap_or_else(|e| panic!("soleguard-gen: reading the generator sources: {e}"));
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it"));
    std::fs::write(out.join("generator_sources.bin"), set)
        .unwrap_or_else(|e| panic!("soleguard-gen: writing OUT_DIR: {e}"));
}
