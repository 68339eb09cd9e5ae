//! Host-side tools and test support for soleguard (std).
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod baselines;
pub mod eval;
pub mod eval_table;
pub mod figures;
pub mod mounting_file;
pub mod plots;
pub mod replay;
pub mod status_stream;
pub mod table_build;
pub mod trace;
pub mod tracegen;
pub mod validate;
