//! Host-side tools and test support for soleguard (std).

pub mod figures;
pub mod mounting_file;
pub mod plots;
pub mod replay;
pub mod trace;
pub mod tracegen;
