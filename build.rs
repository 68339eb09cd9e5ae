//! Precomputes the friction-limit tables with the exact model: the same `src/model` source the
//! crate exports, included here by path.

#[allow(dead_code)]
#[path = "src/model/mod.rs"]
mod model;

fn main() {
    println!("cargo:rerun-if-changed=src/model");
    println!("cargo:rerun-if-changed=build.rs");
    // The model derives `defmt::Format` under this cfg rather than `feature = "defmt"`, because
    // this build script compiles the model too and has no defmt.
    if std::env::var_os("CARGO_FEATURE_DEFMT").is_some() {
        println!("cargo::rustc-cfg=soleguard_defmt");
    }
    let _ = model::sole::Sole::<f64>::circle(0.12);
}
