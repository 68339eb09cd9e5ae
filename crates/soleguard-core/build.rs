//! Tells the generator where this crate's sources are (`DEP_SOLEGUARD_CORE_SRC` in the build
//! script of `soleguard-gen`, a direct dependent): its generator key hashes them, in the
//! repository and from a package alike.

fn main() {
    let manifest = std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it");
    let src = std::path::Path::new(&manifest).join("src");
    println!("cargo::metadata=src={}", src.display());
    println!("cargo::rerun-if-changed=build.rs");
}
