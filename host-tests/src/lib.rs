//! Host-side tools and test support for soleguard (std).

pub mod status_stream;
