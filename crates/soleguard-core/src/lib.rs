//! The core of soleguard that the firmware and the table generator share: the exact `f64`
//! contact model ([`model`]), the friction-limit table format and its `f32` lookup
//! ([`limit_table`]), and the reciprocal square root both use ([`fastmath`]).
//!
//! `core` + `libm` only. The firmware crate `soleguard` re-exports what a firmware user needs;
//! the generator crate `soleguard-gen` builds and certifies tables against this very code.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod fastmath;
pub mod limit_table;
pub mod model;
