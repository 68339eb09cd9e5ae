//! Precomputes the friction-limit tables with the exact model: the same `src/model` source the
//! crate exports, included here by path.

#[allow(dead_code)]
#[path = "src/model/mod.rs"]
mod model;

fn main() {
    println!("cargo:rerun-if-changed=src/model");
    println!("cargo:rerun-if-changed=build.rs");
    let _ = model::sole::Sole::<f64>::circle(0.12);
}
