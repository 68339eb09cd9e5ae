//! The exact contact model in `f64`, written against `core` and `libm` only: the firmware's
//! host checks and the table generator use this very module, one source of truth.

pub mod contact;
pub mod range;
pub mod real;
pub mod sole;
pub mod wrench;

mod cor_integrals;
mod elliptic;
mod friction;
mod friction_circle;
mod friction_polygon;
mod gauss;
mod limits;
mod pressure;
mod region;

#[cfg(test)]
mod model_tests;
