//! Flash, static RAM and peak stack of this image, from cortex-m-rt's linker symbols.
//!
//! - `flash_bytes` = end of the `.data` initialiser image (`__sidata + (__edata - __sdata)`)
//!   minus the flash origin: vector table, `.text`, `.rodata` (traces, tables, expected events)
//!   and the `.data` copy. The defmt string table is not in flash (it is a non-allocated ELF
//!   section that only the host decoder reads).
//! - `ram_bytes` = `__sheap - __sdata`: `.data`, `.bss` and `.uninit`, all statics (the
//!   monitors, the event queues, the logger's state). The stack is not included.
//! - `stack_bytes` = deepest stack use in this run. cortex-m-rt's `paint-stack` feature fills
//!   `[_stack_end, _stack_start)` with `0xCCCC_CCCC` in the reset handler before `main`;
//!   [`peak_stack_bytes`] scans up from `_stack_end` for the first overwritten word. It includes
//!   the reset handler, `main`, the monitor's calls, the defmt logger and the exception frames.

/// Value cortex-m-rt's `paint-stack` writes over the stack.
const PAINT: u32 = 0xCCCC_CCCC;

// Linker-script symbols: only their addresses are taken (`&raw const`), never their values.
#[allow(unsafe_code)]
unsafe extern "C" {
    static __sdata: u32;
    static __edata: u32;
    static __sidata: u32;
    static __sheap: u32;
    static _stack_start: u32;
    static _stack_end: u32;
}

/// Flash origin in memory.x.
const FLASH_ORIGIN: usize = 0x0800_0000;

fn addr(p: *const u32) -> usize {
    p as usize
}

/// Bytes of flash the image occupies (see the module doc).
pub fn flash_bytes() -> usize {
    let data = addr(&raw const __edata) - addr(&raw const __sdata);
    addr(&raw const __sidata) + data - FLASH_ORIGIN
}

/// Bytes of RAM taken by statics (see the module doc).
pub fn ram_bytes() -> usize {
    addr(&raw const __sheap) - addr(&raw const __sdata)
}

/// Bytes reserved for the stack (between the statics and the top of RAM).
pub fn stack_reserved_bytes() -> usize {
    addr(&raw const _stack_start) - addr(&raw const _stack_end)
}

/// Peak stack use since reset (see the module doc).
#[allow(unsafe_code)]
pub fn peak_stack_bytes() -> usize {
    let bottom = (&raw const _stack_end).cast::<u32>();
    let words = stack_reserved_bytes() / 4;
    let mut untouched = 0;
    while untouched < words {
        // SAFETY: `bottom + untouched` lies in the stack region [_stack_end, _stack_start), which
        // is RAM reserved for the stack; a volatile read of it has no side effect.
        let w = unsafe { core::ptr::read_volatile(bottom.add(untouched)) };
        if w != PAINT {
            break;
        }
        untouched += 1;
    }
    (words - untouched) * 4
}
