//! Embeds the generator's source set (`src/key/sources.rs`) for the generator key.

#[path = "src/key/sources.rs"]
mod sources;

use std::path::{Path, PathBuf};

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    // Where soleguard-core's sources are, from its build script: beside this crate in the
    // repository, in the registry (or a vendor folder) when built from a package.
    let core = PathBuf::from(
        std::env::var_os("DEP_SOLEGUARD_CORE_SRC").expect("soleguard-core's build script sets it"),
    );
    let gen_src = manifest.join("src");
    // The `libm` version: from the workspace's lock file in the repository; from a package, from
    // the lock file `cargo package` put beside its manifest (the versions it was verified with).
    let packaged = manifest.join("Cargo.lock");
    let lock = if packaged.is_file() {
        packaged
    } else {
        manifest.join("../../Cargo.lock")
    };
    println!("cargo:rerun-if-env-changed=DEP_SOLEGUARD_CORE_SRC");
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
