//! The monitor in the caller's storage: the size and alignment C reserves for it (checked against
//! the real layout at compile time), the storage type and the opaque handle, the marks that say
//! a storage holds a monitor or a released one, and the checks that turn a handle back into the
//! monitor. Nothing here is read before its pointer is checked.

use core::ptr::NonNull;

use soleguard::Status;
use soleguard::monitor::Monitor;

use crate::limit::Limit;
use crate::result::SoleguardResult;
use crate::storage::aligned;
use crate::types::SOLEGUARD_MAX_VERTICES;

/// Capacity of a monitor's event queue; when it is full the oldest event is dropped and counted.
pub const SOLEGUARD_EVENT_CAPACITY: usize = 8;

/// Bytes of storage a monitor needs (the exact size of the Rust state; 32-bit targets).
#[cfg(target_pointer_width = "32")]
pub const SOLEGUARD_MONITOR_SIZE: usize = 740;
/// Alignment (bytes) the monitor's storage needs (32-bit targets).
#[cfg(target_pointer_width = "32")]
pub const SOLEGUARD_MONITOR_ALIGN: usize = 4;
/// Bytes of storage a monitor needs (the exact size of the Rust state; 64-bit targets).
#[cfg(target_pointer_width = "64")]
pub const SOLEGUARD_MONITOR_SIZE: usize = 768;
/// Alignment (bytes) the monitor's storage needs (64-bit targets).
#[cfg(target_pointer_width = "64")]
pub const SOLEGUARD_MONITOR_ALIGN: usize = 8;

/// Storage for one monitor with the right size and alignment, for a `static` or a stack variable.
#[repr(C, align(8))]
pub struct SoleguardMonitorStorage {
    /// Opaque; pass the storage to `soleguard_monitor_init`.
    pub bytes: [u8; SOLEGUARD_MONITOR_SIZE],
}

/// A monitor living in caller storage, as `soleguard_monitor_init` returns it (opaque).
pub struct SoleguardMonitor {
    _opaque: [u8; 0],
}

/// "SOLG": marks storage that `soleguard_monitor_init` set up.
pub(crate) const MAGIC: u32 = 0x534f_4c47;
/// "DEAD": marks storage whose monitor `soleguard_monitor_deinit` released.
pub(crate) const RELEASED: u32 = 0x4445_4144;

/// What lives in the caller's storage. `magic` first, at offset 0, so it can be checked before
/// the rest is trusted.
#[repr(C)]
pub(crate) struct Instance {
    pub(crate) magic: u32,
    /// The status of the last sample, for `soleguard_monitor_status`.
    pub(crate) last: Status,
    pub(crate) monitor: Monitor<Limit, SOLEGUARD_EVENT_CAPACITY, SOLEGUARD_MAX_VERTICES>,
}

// The documented constants are the real layout: a change of the monitor's state fails the build
// here (and then the header check) instead of silently overrunning C storage.
const _: () = assert!(size_of::<Instance>() == SOLEGUARD_MONITOR_SIZE);
const _: () = assert!(align_of::<Instance>() == SOLEGUARD_MONITOR_ALIGN);
const _: () = assert!(size_of::<SoleguardMonitorStorage>() >= SOLEGUARD_MONITOR_SIZE);
const _: () = assert!(align_of::<SoleguardMonitorStorage>() >= SOLEGUARD_MONITOR_ALIGN);

/// The storage behind a handle, once it is checked: non-null, aligned, and marked by
/// `soleguard_monitor_init`.
///
/// # Safety
/// A non-null, aligned `monitor` points to at least `SOLEGUARD_MONITOR_SIZE` readable bytes.
pub(crate) unsafe fn checked(
    monitor: *const SoleguardMonitor,
) -> Result<NonNull<Instance>, SoleguardResult> {
    let p = aligned(monitor.cast::<Instance>())?;
    // SAFETY: non-null and aligned for `Instance` (so for its first field, a `u32` at offset 0
    // of a `repr(C)` struct) and readable (contract).
    let magic = unsafe { p.as_ptr().cast::<u32>().read() };
    match magic {
        MAGIC => Ok(p),
        RELEASED => Err(SoleguardResult::Released),
        _ => Err(SoleguardResult::NotInitialized),
    }
}

/// The monitor behind a handle, for reading.
///
/// # Safety
/// As [`checked`], and nothing writes the storage for `'a`.
pub(crate) unsafe fn instance<'a>(
    monitor: *const SoleguardMonitor,
) -> Result<&'a Instance, SoleguardResult> {
    // SAFETY: the contract of `checked` is part of this function's.
    let p = unsafe { checked(monitor) }?;
    // SAFETY: the magic word says `soleguard_monitor_init` wrote a whole `Instance` here; no
    // one writes it for `'a` (contract).
    Ok(unsafe { p.as_ref() })
}

/// The monitor behind a handle, for updating.
///
/// # Safety
/// As [`checked`], the storage is writable, and nothing else accesses it for `'a`.
pub(crate) unsafe fn instance_mut<'a>(
    monitor: *mut SoleguardMonitor,
) -> Result<&'a mut Instance, SoleguardResult> {
    // SAFETY: the contract of `checked` is part of this function's.
    let mut p = unsafe { checked(monitor) }?;
    // SAFETY: the magic word says `soleguard_monitor_init` wrote a whole `Instance` here; the
    // memory is exclusively ours for `'a` (contract).
    Ok(unsafe { p.as_mut() })
}
