//! The friction-limit table generator: builds the tables of `soleguard-core`'s format with the
//! exact model, certifies them through the very lookup the firmware runs, and writes them as
//! Rust source with their report. `soleguard`'s `build.rs` runs [`build_script::run`]; the host
//! tools build tables for any sole at run time with [`builder`] and [`owned`], and key their
//! cache with [`key`].
//!
//! - [`builder`]: the pipeline model → exact node values → ZMP-cell bound → rounded-up fixed
//!   point → error measurement.
//! - [`zmp_bound`]: the ZMP step of the conservatism argument, per ZMP cell.
//! - [`certify`]: the check grid and the error distribution over it.
//! - [`surface`]: what the generator asks of a limit-surface model, and the exact model's adapter.
//! - [`runner`]: the per-ZMP work spread over threads; [`owned`]: a build into owned buffers.
//! - [`spec`], [`codegen`], [`report`], [`build_script`]: `tables/*.toml` → certified Rust source.
//! - [`key`]: the hash of every generator input, shared by `build.rs` and the run-time cache.
#![forbid(unsafe_code)]
#![deny(missing_docs)]
// `!(x >= y)` is used on purpose throughout: it is also true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

// The core modules the generator is written against, under the names it uses.
pub use soleguard_core::limit_table::{Axis, Edge, Outline, Segment, Table, TableShape};
pub(crate) use soleguard_core::limit_table::{direction, grid, outline, table};
pub(crate) use soleguard_core::model;

pub mod build_script;
pub mod builder;
pub(crate) mod built;
pub mod certify;
pub mod codegen;
mod errors;
pub mod generate;
pub(crate) mod interior;
pub mod key;
pub mod owned;
pub mod premises;
pub mod report;
pub mod runner;
pub mod spec;
pub mod surface;
pub mod validate;
pub mod zmp_bound;

pub use builder::{Budget, BuildError, Certificate, RimCheck};
pub use generate::GenError;
pub use owned::{Built, build_owned};
pub use runner::Threads;

#[cfg(test)]
mod tests;
