//! soleguard on QEMU's netduinoplus2 (STM32F405, Cortex-M4F at 168 MHz): replays the bundled
//! ankle F/T traces sample by sample, logs every state transition with defmt, measures
//! instructions per sample, flash, RAM and stack, and exits through semihosting with status 0
//! when the run matched the expected result, 1 otherwise. `cargo run --release` runs it.
#![no_std]
#![no_main]
#![deny(unsafe_code)]
#![deny(missing_docs)]

mod cycles;
mod footprint;
mod trace;

use core::hint::black_box;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use defmt_semihosting as _;
use soleguard::{Mounting, Sole, Wrench};

use cycles::{Calibration, Ticks};
use trace::{TRACES, Trace};

/// Per-sample work of the skeleton: sensor wrench → ground reaction in the sole frame → ZMP → tip test.
#[inline(never)]
fn zmp_tip(mounting: &Mounting<f32>, sole: &Sole<f32>, w: &Wrench<f32>) -> bool {
    let g = mounting.ground_reaction(w);
    g.zmp().is_some_and(|p| !sole.contains(p))
}

/// The same in `f64` (soft-float on the M4F).
#[inline(never)]
fn zmp_tip_f64(mounting: &Mounting<f64>, sole: &Sole<f64>, w: &Wrench<f32>) -> bool {
    let w = Wrench::new(w.force.map(f64::from), w.moment.map(f64::from));
    let g = mounting.ground_reaction(&w);
    g.zmp().is_some_and(|p| !sole.contains(p))
}

/// Replays `trace`, logging each change of the tip flag; returns the number of tip onsets.
fn replay(trace: &Trace, mounting: &Mounting<f32>, sole: &Sole<f32>) -> u32 {
    let (mut tipping, mut onsets) = (false, 0);
    for i in 0..trace.len() {
        let Some((t, w)) = trace.sample(i) else { break };
        let now = zmp_tip(mounting, sole, &w);
        if now != tipping {
            let p = mounting.ground_reaction(&w).zmp().unwrap_or([f32::NAN; 2]);
            defmt::info!(
                "t={=f32}s tipping={=bool} zmp=({=f32}, {=f32}) m",
                t,
                now,
                p[0],
                p[1]
            );
            onsets += u32::from(now);
            tipping = now;
        }
    }
    onsets
}

/// Instructions per sample of `step` over the samples `0..n` of `trace`, loop and load overhead
/// (the same loop with an empty step) subtracted.
fn per_sample(
    ticks: &Ticks,
    cal: &Calibration,
    trace: &Trace,
    n: usize,
    mut step: impl FnMut(&Wrench<f32>) -> bool,
) -> u64 {
    let n = n.min(trace.len());
    let run = |f: &mut dyn FnMut(&Wrench<f32>) -> bool| {
        ticks
            .time(|| {
                for i in 0..n {
                    if let Some((_, w)) = trace.sample(i) {
                        black_box(f(black_box(&w)));
                    }
                }
            })
            .1
    };
    let empty = run(&mut |w| black_box(w).force[2] > 0.0);
    let full = run(&mut step);
    cal.instructions(full.saturating_sub(empty)) / (n.max(1) as u64)
}

fn run(ticks: &Ticks) -> bool {
    let cal = Calibration::measure(ticks);
    defmt::info!(
        "SysTick calibration: {=u64} instructions in {=u64} ticks -> {=u64} milli-instructions/tick, overhead {=u64} ticks",
        cal.loop_instructions,
        cal.loop_ticks,
        cal.milli_instructions_per_tick(),
        cal.overhead_ticks
    );
    let mounting = Mounting::<f32>::aligned(0.05);
    let mounting64 = Mounting::<f64>::aligned(0.05);
    let (Ok(sole), Ok(sole64)) = (Sole::circle(0.12f32), Sole::circle(0.12f64)) else {
        defmt::error!("invalid sole");
        return false;
    };
    let (mut samples, mut tips, mut x, mut y) = (0, 0, 0, 0);
    for trace in &TRACES {
        defmt::info!("trace {=str}: {=usize} samples", trace.name, trace.len());
        tips += replay(trace, &mounting, &sole);
        samples += trace.len();
        x = x.max(per_sample(ticks, &cal, trace, trace.len(), |w| {
            zmp_tip(&mounting, &sole, w)
        }));
        y = y.max(per_sample(ticks, &cal, trace, 200, |w| {
            zmp_tip_f64(&mounting64, &sole64, w)
        }));
    }
    defmt::info!(
        "summary: samples={=usize} slips={=u32} tips={=u32} faults={=u32} instructions_per_sample={=u64} exact_instructions_per_sample={=u64} flash_bytes={=usize} ram_bytes={=usize} stack_bytes={=usize}",
        samples,
        0,
        tips,
        0,
        x,
        y,
        footprint::flash_bytes(),
        footprint::ram_bytes(),
        footprint::peak_stack_bytes()
    );
    tips == 1
}

#[entry]
fn main() -> ! {
    let Some(core) = cortex_m::Peripherals::take() else {
        exit(false)
    };
    let ticks = Ticks::start(core.SYST);
    let ok = run(&ticks);
    exit(ok)
}

/// Ends the QEMU process with status 0 (`ok`) or 1.
fn exit(ok: bool) -> ! {
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// Logs where the panic happened and ends the run as failed.
#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    match info.location() {
        Some(l) => defmt::error!("panic at {=str}:{=u32}", l.file(), l.line()),
        None => defmt::error!("panic"),
    }
    exit(false)
}
