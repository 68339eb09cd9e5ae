//! Stream mode (`stream TRACE [LOOPS]` on the semihosting command line): replays one bundled
//! trace through the firmware's table monitor at the trace's own sample rate (real time, paced
//! by SysTick) and writes one status frame per sample (`soleguard::status_frame`, 34 bytes) on
//! USART1, QEMU's first serial port (`-serial tcp:…` reaches it from the host; `soleguard-live
//! --tcp` reads it, `scripts/live-demo.sh` starts both). `LOOPS` passes over the trace, `0` (the
//! default) without end; between passes the monitor is reset and the frame time keeps counting
//! (one sample period after the pass's last sample), so the stream never goes back in time.
//! Exits with success after the last pass.
//!
//! Run without `-icount`: SysTick then follows the host clock, and the firmware sleeps (`wfi`)
//! between samples, so QEMU idles instead of spinning.

use cortex_m::peripheral::{SYST, syst::SystClkSource};
use soleguard::status_frame::{STATUS_FRAME_LEN, StatusFrame, encode};

use crate::cycles::wraps;
use crate::trace::{TRACES, Trace};
use crate::{TableMonitorOf, TableSlots, TableUpdate, by_sole, install_table};

/// SysTick counts per microsecond (core clock, 168 MHz on netduinoplus2).
const TICKS_PER_US: u32 = 168;
/// Longest sample period SysTick's 24-bit reload can pace (µs).
const MAX_PERIOD_US: u32 = 0x00FF_FFFF / TICKS_PER_US;

/// USART1 on the STM32F405 (QEMU `stm32f2xx-usart`, serial port 0).
mod usart1 {
    /// Status register.
    pub const SR: usize = 0x4001_1000;
    /// Data register.
    pub const DR: usize = 0x4001_1004;
    /// Baud rate register.
    pub const BRR: usize = 0x4001_1008;
    /// Control register 1.
    pub const CR1: usize = 0x4001_100C;
    /// RCC APB2 peripheral clock enable register.
    pub const RCC_APB2ENR: usize = 0x4002_3844;
    /// `SR.TXE`: the data register can take the next byte.
    pub const TXE: u32 = 1 << 7;
    /// `CR1.UE | CR1.TE`: USART and transmitter enabled.
    pub const ENABLE_TX: u32 = (1 << 13) | (1 << 3);
    /// `RCC_APB2ENR.USART1EN`.
    pub const CLOCK: u32 = 1 << 4;
    /// 921 600 baud from the 84 MHz APB2 clock (mantissa 5, fraction 11/16); QEMU ignores it.
    pub const BRR_921600: u32 = (5 << 4) | 11;
}

/// Reads a 32-bit peripheral register.
#[allow(unsafe_code)]
fn read_reg(addr: usize) -> u32 {
    // SAFETY: `addr` is one of the USART1/RCC register addresses above (aligned, always mapped
    // on the STM32F405); a volatile read has no other effect on memory.
    unsafe { core::ptr::read_volatile(addr as *const u32) }
}

/// Writes a 32-bit peripheral register.
#[allow(unsafe_code)]
fn write_reg(addr: usize, value: u32) {
    // SAFETY: as in `read_reg`; these registers belong to this module alone.
    unsafe { core::ptr::write_volatile(addr as *mut u32, value) }
}

/// USART1 as a transmitter (clock on, 921 600 baud 8N1, transmitter enabled).
fn uart_init() {
    write_reg(
        usart1::RCC_APB2ENR,
        read_reg(usart1::RCC_APB2ENR) | usart1::CLOCK,
    );
    write_reg(usart1::BRR, usart1::BRR_921600);
    write_reg(usart1::CR1, usart1::ENABLE_TX);
}

/// Writes `bytes` on USART1, waiting for `TXE` before each.
fn uart_write(bytes: &[u8]) {
    for &b in bytes {
        while read_reg(usart1::SR) & usart1::TXE == 0 {}
        write_reg(usart1::DR, u32::from(b));
    }
}

/// The stream's arguments: `stream TRACE [LOOPS]`.
#[derive(Clone, Copy)]
pub struct Args {
    /// Index of the trace in `TRACES` (`usize::MAX`: unknown, refused by [`run`]).
    pub trace: usize,
    /// Passes over the trace; 0: without end.
    pub loops: u32,
}

/// `Some` when the command line asks for the stream mode.
pub fn parse(line: &str) -> Option<Args> {
    let mut words = line.split_ascii_whitespace();
    words.find(|w| *w == "stream")?;
    let name = words.next().unwrap_or("");
    let trace = TRACES
        .iter()
        .position(|t| t.name == name)
        .unwrap_or_else(|| {
            defmt::error!("stream: no trace {=str}", name);
            usize::MAX
        });
    let loops = match words.next() {
        None => 0,
        Some(w) => w.parse().unwrap_or_else(|_| {
            defmt::error!("stream: LOOPS {=str} is not a number", w);
            u32::MAX
        }),
    };
    Some(Args { trace, loops })
}

/// Runs the stream mode; `true` when every pass was streamed.
#[inline(never)]
pub fn run(syst: SYST, slots: &mut TableSlots, args: Args) -> bool {
    let Some(trace) = TRACES.get(args.trace) else {
        return false;
    };
    if args.loops == u32::MAX {
        return false;
    }
    let period = match trace.t_us.get(..2) {
        Some([a, b]) if *b > *a && b - a <= MAX_PERIOD_US => b - a,
        _ => {
            defmt::error!("stream: {=str} has no usable sample period", trace.name);
            return false;
        }
    };
    by_sole!(trace, &mut *slots.table, &mut *slots.polygon, |slot| {
        stream(syst, slot, trace, period, args.loops)
    })
}

/// Streams `trace` on the monitor installed in `slot`, one sample per `period` µs.
fn stream<const V: usize>(
    mut syst: SYST,
    slot: &mut Option<TableMonitorOf<V>>,
    trace: &Trace,
    period: u32,
    loops: u32,
) -> bool
where
    TableMonitorOf<V>: TableUpdate,
{
    let Some(m) = install_table(slot, trace) else {
        defmt::error!(
            "stream: {=str}: no table or invalid config for this sole",
            trace.name
        );
        return false;
    };
    let (Some(&t_first), Some(&t_last)) = (trace.t_us.first(), trace.t_us.last()) else {
        return false;
    };
    uart_init();
    // One SysTick interrupt per sample period; `wraps()` counts them.
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(period * TICKS_PER_US - 1);
    syst.clear_current();
    syst.enable_interrupt();
    syst.enable_counter();
    defmt::info!(
        "stream: {=str}, {=usize} samples every {=u32} us, {=u32} passes (0: without end), status frames on USART1",
        trace.name,
        trace.len(),
        period,
        loops
    );
    let start = wraps();
    let (mut sent, mut pass, mut offset) = (0u32, 0u32, 0u32);
    let mut buf = [0u8; STATUS_FRAME_LEN];
    while loops == 0 || pass < loops {
        m.reset();
        for i in 0..trace.len() {
            let Some(sample) = trace.sample(i) else { break };
            let due = offset.wrapping_add(sample.t - t_first) / period;
            while wraps().wrapping_sub(start) < due {
                cortex_m::asm::wfi();
            }
            let status = m.update_out_of_line(sample);
            while m.pop_event().is_some() {}
            let mut frame = StatusFrame::from(&status);
            frame.time_us = offset.wrapping_add(sample.t);
            encode(&frame, &mut buf);
            uart_write(&buf);
            sent = sent.wrapping_add(1);
        }
        offset = offset.wrapping_add(t_last - t_first + period);
        pass += 1;
    }
    defmt::info!(
        "stream: {=u32} status frames sent in {=u32} passes",
        sent,
        pass
    );
    true
}
