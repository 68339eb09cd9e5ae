//! Repeatable instruction counts from SysTick under QEMU's `-icount shift=0`.
//!
//! With `-icount shift=0` QEMU advances virtual time by exactly 1 ns per executed guest
//! instruction, and SysTick (clock source = core clock, 168 MHz on netduinoplus2) counts that
//! virtual time. So SysTick ticks are an instruction count scaled by ≈ 1000/168 ≈ 5.95
//! instructions per tick. The scale is not assumed: [`Calibration::measure`] times a loop of a
//! known number of instructions (`subs` + `bne`, 2 per iteration) and every later figure is
//! converted with the measured ratio. QEMU's DWT cycle counter reads 0, so it cannot be used.
//!
//! SysTick is 24-bit (wraps every ≈ 0.1 s of virtual time ≈ 10⁸ instructions); its interrupt
//! counts the wraps so long runs (the exact model) are measured too. The interrupt's own few
//! instructions once per 10⁸ are inside the measurement, which is negligible.

use core::sync::atomic::{AtomicU32, Ordering};
use cortex_m::peripheral::{SCB, SYST, syst::SystClkSource};
use cortex_m_rt::exception;

/// SysTick reload value: the full 24-bit range.
const RELOAD: u32 = 0x00FF_FFFF;

/// SysTick wraps handled so far.
static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// SysTick wraps so far: with a short reload (the stream mode's one per sample period), a count
/// of periods.
pub fn wraps() -> u32 {
    WRAPS.load(Ordering::Relaxed)
}

/// A free-running 64-bit tick counter on SysTick.
pub struct Ticks {
    syst: SYST,
}

impl Ticks {
    /// Starts SysTick on the core clock, full reload, wrap interrupt on.
    pub fn start(mut syst: SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_interrupt();
        syst.enable_counter();
        Self { syst }
    }

    /// Ticks since [`Self::start`], monotone. The counter runs `…, 1, 0, RELOAD, …` and the
    /// wrap interrupt is raised on `1 → 0`, one tick before the reload: a count that has seen
    /// that wrap but still reads 0 is the last tick of the old period, not a full period on.
    #[inline(never)]
    pub fn now(&self) -> u64 {
        let _ = &self.syst;
        cortex_m::interrupt::free(|_| {
            let wraps = u64::from(WRAPS.load(Ordering::Relaxed));
            let before = SYST::get_current();
            // A wrap that happened inside this critical section is pending, not yet counted:
            // then the counter is read again after it and the wrap counted here.
            let (wraps, current) = if SCB::is_pendst_pending() {
                (wraps + 1, SYST::get_current())
            } else {
                (wraps, before)
            };
            let period = u64::from(RELOAD + 1);
            if current == 0 {
                (wraps * period).saturating_sub(1)
            } else {
                wraps * period + u64::from(RELOAD - current)
            }
        })
    }

    /// Ticks spent in `f`.
    #[inline(always)]
    pub fn time<R>(&self, f: impl FnOnce() -> R) -> (R, u64) {
        let t0 = self.now();
        let r = f();
        let t1 = self.now();
        (r, t1 - t0)
    }
}

/// Exactly `2 * iterations` instructions (`iterations ≥ 1`): `subs` + `bne` per iteration.
#[inline(always)]
#[allow(unsafe_code)]
fn counted_loop(iterations: u32) {
    // SAFETY: a register-only countdown loop; touches no memory and no stack.
    unsafe {
        core::arch::asm!(
            "1:",
            "subs {n}, {n}, #1",
            "bne 1b",
            n = inout(reg) iterations => _,
            options(nomem, nostack),
        );
    }
}

/// The measured ticks ↔ instructions relation.
#[derive(Clone, Copy, defmt::Format)]
pub struct Calibration {
    /// Ticks of an empty measurement (two back-to-back [`Ticks::now`]); subtracted from every figure.
    pub overhead_ticks: u64,
    /// Instructions executed by the calibration loop.
    pub loop_instructions: u64,
    /// Ticks the calibration loop took (overhead subtracted).
    pub loop_ticks: u64,
}

impl Calibration {
    /// Instructions in the calibration loop: 2 × 10⁶ (≈ 2 ms of virtual time).
    const ITERATIONS: u32 = 1_000_000;

    /// Times an empty region and a loop of a known instruction count.
    pub fn measure(ticks: &Ticks) -> Self {
        let (_, overhead_ticks) = ticks.time(|| ());
        let (_, raw) = ticks.time(|| counted_loop(Self::ITERATIONS));
        Self {
            overhead_ticks,
            loop_instructions: 2 * u64::from(Self::ITERATIONS),
            loop_ticks: raw.saturating_sub(overhead_ticks),
        }
    }

    /// Instructions per tick × 1000 (≈ 5952 for 168 MHz), for the log.
    pub fn milli_instructions_per_tick(&self) -> u64 {
        self.loop_instructions * 1000 / self.loop_ticks.max(1)
    }

    /// Instructions in `ticks - baseline_ticks`: a region minus a baseline region measured the
    /// same way (the measurement overhead cancels).
    pub fn difference(&self, ticks: u64, baseline_ticks: u64) -> u64 {
        ticks.saturating_sub(baseline_ticks) * self.loop_instructions / self.loop_ticks.max(1)
    }

    /// Instructions per repetition in `ticks - baseline_ticks` for a region that repeats its
    /// work `repeats` times, rounded to the nearest instruction.
    pub fn per_repeat(&self, ticks: u64, baseline_ticks: u64, repeats: u32) -> u64 {
        let den = self.loop_ticks.max(1) * u64::from(repeats.max(1));
        (ticks.saturating_sub(baseline_ticks) * self.loop_instructions + den / 2) / den
    }
}
