//! C ABI for the soleguard tip/slip monitor, for firmware written in C.
//!
//! The monitor lives in storage the caller provides (`SOLEGUARD_MONITOR_SIZE` bytes aligned to
//! `SOLEGUARD_MONITOR_ALIGN`; no allocation). Every function checks its pointers and returns a
//! [`SoleguardResult`]; none panics. The header `include/soleguard.h` is generated from this
//! crate by cbindgen and checked by `tests/header.rs`.
#![no_std]
#![deny(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]
// No code path may panic: no indexing, no unwrap (tests may).
#![cfg_attr(
    not(test),
    deny(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic,
        clippy::unreachable,
        clippy::todo
    )
)]
#![deny(clippy::undocumented_unsafe_blocks)]

// Hosted builds (the host static library and the tests) take std's panic handler; bare-metal
// builds bring their own.
#[cfg(not(target_os = "none"))]
extern crate std;
#[cfg(target_os = "none")]
mod panic;

mod config;
mod instance;
mod limit;
mod monitor;
mod result;
mod storage;
#[cfg(test)]
mod test_support;
mod types;

pub use config::{soleguard_config_check, soleguard_config_default};
pub use instance::{
    SOLEGUARD_EVENT_CAPACITY, SOLEGUARD_MONITOR_ALIGN, SOLEGUARD_MONITOR_SIZE, SoleguardMonitor,
    SoleguardMonitorStorage,
};
pub use monitor::*;
pub use result::SoleguardResult;
pub use types::*;

/// The name of a result code (e.g. `"SOLEGUARD_RESULT_NULL_POINTER"`), a static NUL-terminated
/// string; `"(unknown SoleguardResult)"` for a value that is not one. Never null.
#[unsafe(no_mangle)]
pub extern "C" fn soleguard_result_name(code: i32) -> *const core::ffi::c_char {
    SoleguardResult::name(code).as_ptr()
}
