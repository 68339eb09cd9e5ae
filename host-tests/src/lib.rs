//! Host-side tools and test support for soleguard (std).
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod baselines;
pub mod eval;
pub mod status_stream;
