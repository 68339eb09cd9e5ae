//! Host-side tools and test support for soleguard (std).
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod eval;
pub mod eval_request;
pub mod eval_table;
pub mod figures;
pub mod forecast_study;
pub mod plots;
pub mod replay;
pub mod status_stream;
pub mod table_build;
pub mod table_cache;
pub mod tracegen;
pub mod validate;

// The file formats live in `soleguard-logs` (shared with `boards/qemu-f405`'s build script);
// re-exported under the module names the tools and tests use.
pub use soleguard_logs::mounting as mounting_file;
pub use soleguard_logs::trace;
// The baselines (contact wrench cone, ellipsoid limit surface) live in `soleguard-baselines`
// (shared with `boards/qemu-f405`'s build script, which counts their verdicts on the traces).
pub use soleguard_baselines as baselines;
