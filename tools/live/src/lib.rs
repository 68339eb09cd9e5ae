//! `soleguard-live`: a board's status-frame stream (serial port or TCP) decoded, checked and
//! served live to Foxglove over its WebSocket protocol, and recorded to MCAP (see `README.md`).
// One `unsafe` block, in `nodelay` (a descriptor of this process borrowed for `setsockopt`).
#![deny(unsafe_code)]
#![deny(missing_docs)]

pub mod decoder;
pub mod live;
pub mod messages;
pub mod nodelay;
pub mod sdk_log;
pub mod sequence;
pub mod source;
