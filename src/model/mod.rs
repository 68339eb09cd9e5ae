//! The exact contact model in `f64`, written against `core` and `libm` only, so that `build.rs`
//! compiles this very module (via `#[path]`) to generate the tables: one source of truth.

pub mod contact;
pub mod real;
pub mod sole;
pub mod wrench;
