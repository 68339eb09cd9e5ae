//! The panic handler a `no_std` static library needs on bare metal. On a hosted target the
//! library links `std`, whose handler is used instead.
//!
//! No code path of the C API panics (no indexing, no `unwrap`; clippy denies both in this crate,
//! and the QEMU test checks that the linked firmware contains no panic path at all). Should one
//! remain anyway, the handler executes a permanently undefined instruction: the core raises a
//! HardFault, which the firmware's own handler turns into its safe state.

#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    loop {
        #[cfg(target_arch = "arm")]
        // SAFETY: `udf` only raises an exception; it touches no memory and no register state
        // that Rust relies on (the function never returns).
        unsafe {
            core::arch::asm!("udf #0", options(nomem, nostack));
        }
        #[cfg(not(target_arch = "arm"))]
        core::hint::spin_loop();
    }
}
