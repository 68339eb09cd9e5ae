//! The return code of every C function.

/// What a `soleguard_*` call did. `0` is success; negative values are errors (no output
/// argument was written, except the `reason` of `INVALID_CONFIG`); positive values are
/// non-error outcomes.
#[repr(i32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoleguardResult {
    /// Success.
    Ok = 0,
    /// `soleguard_monitor_pop_event`: the event queue is empty (not an error).
    NoEvent = 1,
    /// A required pointer argument is null.
    NullPointer = -1,
    /// A pointer is not aligned for its type (storage: to `SOLEGUARD_MONITOR_ALIGN`).
    Misaligned = -2,
    /// The storage is shorter than `SOLEGUARD_MONITOR_SIZE` bytes.
    StorageTooSmall = -3,
    /// The handle does not point at a monitor that `soleguard_monitor_init` set up.
    NotInitialized = -4,
    /// The configuration was rejected; the reason is a `SoleguardConfigError`.
    InvalidConfig = -5,
    /// The handle's monitor was released by `soleguard_monitor_deinit` (use after deinit).
    Released = -6,
}

impl SoleguardResult {
    /// The code's name as a NUL-terminated C string, for logs.
    pub(crate) const fn name(code: i32) -> &'static core::ffi::CStr {
        match code {
            0 => c"SOLEGUARD_RESULT_OK",
            1 => c"SOLEGUARD_RESULT_NO_EVENT",
            -1 => c"SOLEGUARD_RESULT_NULL_POINTER",
            -2 => c"SOLEGUARD_RESULT_MISALIGNED",
            -3 => c"SOLEGUARD_RESULT_STORAGE_TOO_SMALL",
            -4 => c"SOLEGUARD_RESULT_NOT_INITIALIZED",
            -5 => c"SOLEGUARD_RESULT_INVALID_CONFIG",
            -6 => c"SOLEGUARD_RESULT_RELEASED",
            _ => c"(unknown SoleguardResult)",
        }
    }
}

/// `Ok(())` or the error as the C return code.
pub(crate) fn code(r: Result<(), SoleguardResult>) -> SoleguardResult {
    match r {
        Ok(()) => SoleguardResult::Ok,
        Err(e) => e,
    }
}
