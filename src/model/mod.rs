//! The exact contact model in `f64`, written against `core` and `libm` only, so that `build.rs`
//! compiles this very module (via `#[path]`) to generate the tables: one source of truth.

pub mod contact;
pub mod range;
pub mod real;
pub mod sole;
pub mod wrench;

mod elliptic;
mod friction;
mod friction_circle;
mod friction_polygon;
mod gauss;
mod limits;
mod pressure;

#[cfg(test)]
mod model_tests;
