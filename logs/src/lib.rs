//! The host-side file formats of soleguard, read and written in one place: F/T traces as
//! delimited text ([`trace`]), OpenSim storage files with ground reactions ([`mot`]), the sensor
//! mounting and the generator settings as TOML ([`mounting`]), and a sole
//! as text (`circle:R`, `rect:LxW`: [`sole`]).
//!
//! Used by the host tools (`soleguard-host-tests`: `soleguard-replay`, `soleguard-tracegen`, …)
//! and by the build script of `boards/qemu-f405`, which compiles the bundled `traces/` into
//! firmware data, so that a trace the replay tool accepts is read the same way by the board.
//! Std only; its dependencies are `soleguard`, `serde`, `toml`, `csv` and `memchr`.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod excerpt;
pub mod mot;
pub mod mounting;
pub mod sole;
pub mod trace;
