//! soleguard on QEMU's netduinoplus2 (STM32F405, Cortex-M4F at 168 MHz): replays the bundled
//! ankle F/T traces through the monitor sample by sample and checks the state transitions against
//! the exact model's (computed on the host by `build.rs`); exits through semihosting with status
//! 0 when everything matched, 1 otherwise.
//!
//! Three modes, chosen on the semihosting command line ([`probe::mode`]):
//! - **demo** (`cargo run --release`): logs every transition with defmt and one summary line;
//! - **benchmark** (`cargo run --release -- bench`): the same replay and check without the event
//!   log, then instructions per sample and per contact sample (each sample timed alone), the
//!   baselines, the exact model, flash, RAM and stack;
//! - **stream** (`stream TRACE [LOOPS]`, `scripts/live-demo.sh`): one trace at its sample rate,
//!   a status frame per sample on USART1 ([`stream`]).
#![no_std]
#![no_main]
#![deny(unsafe_code)]
#![deny(missing_docs)]

mod baselines;
mod check;
mod cycles;
mod footprint;
mod persample;
mod probe;
mod stream;
mod trace;

use core::hint::black_box;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use defmt_semihosting as _;
use soleguard::monitor::DEFAULT_EVENT_CAPACITY;
use soleguard::{
    Config, Event, ExactLimit, LimitTable, Monitor, PolygonMonitor, Sample, SlipLimit, SlipQuery,
    State, Status,
};

use check::Checker;
use cycles::{Calibration, Ticks};
use persample::{GivenLimit, GivenMonitorOf, Pair, Stats, TraceCosts};
use trace::{RECT_BASELINE, TRACES, Trace};

/// The firmware's monitor: tables answer the slip question (rectangle and circle soles).
type TableMonitor = Monitor<LimitTable<'static>>;
/// The firmware's monitor for a polygon sole: the same, with room for the vertices.
type PolygonTableMonitor = PolygonMonitor<LimitTable<'static>>;
/// A table monitor with room for `V` polygon vertices ([`TableMonitor`]: 0).
type TableMonitorOf<const V: usize> = Monitor<LimitTable<'static>, DEFAULT_EVENT_CAPACITY, V>;
/// The reference: the exact `f64` model (soft-float on the M4F) answers it.
type ExactMonitor = Monitor<ExactLimit>;
/// The reference for a polygon sole.
type PolygonExactMonitor = PolygonMonitor<ExactLimit>;
/// An exact monitor with room for `V` polygon vertices.
type ExactMonitorOf<const V: usize> = Monitor<ExactLimit, DEFAULT_EVENT_CAPACITY, V>;

/// A firmware table monitor's out-of-line update: [`update_table`] for rectangles and circles,
/// [`update_polygon_table`] for polygons (two functions, so each has its own symbol for
/// `cycles.sh`, `profile.sh` and `sizes.sh`).
pub trait TableUpdate {
    /// One update through the out-of-line function.
    fn update_out_of_line(&mut self, sample: Sample) -> Status;
}

impl TableUpdate for TableMonitor {
    #[inline(always)]
    fn update_out_of_line(&mut self, sample: Sample) -> Status {
        update_table(self, sample)
    }
}

impl TableUpdate for PolygonTableMonitor {
    #[inline(always)]
    fn update_out_of_line(&mut self, sample: Sample) -> Status {
        update_polygon_table(self, sample)
    }
}

/// The statics the firmware's table monitors live in: one per vertex capacity.
pub struct TableSlots {
    /// For rectangle and circle soles.
    pub table: &'static mut Option<TableMonitor>,
    /// For polygon soles.
    pub polygon: &'static mut Option<PolygonTableMonitor>,
}

/// Evaluates `$body` with `$slot` bound to `$rect` or, for a polygon sole of `$trace`, to
/// `$poly`: the body is compiled once per monitor type (generic code over the vertex capacity).
macro_rules! by_sole {
    ($trace:expr, $rect:expr, $poly:expr, |$slot:pat_param| $body:expr) => {
        if $trace.is_polygon() {
            let $slot = $poly;
            $body
        } else {
            let $slot = $rect;
            $body
        }
    };
}
pub(crate) use by_sole;

/// Vertex capacity of the polygon monitors.
const POLYGON_V: usize = soleguard::model::sole::MAX_VERTICES;

/// Samples per trace (evenly spread) on which the exact model is timed: it costs ~2·10⁷
/// instructions per sample, so 8 per trace keep the QEMU run to a few seconds.
const EXACT_SUBSET: usize = 8;

/// A slip limit that answers at once (`μ_required = 0.1`): timing the monitor with it gives the
/// monitor's own cost (frame transform, ZMP, tip margin, debounce, events) without the table
/// lookup. Only for that measurement.
#[derive(Clone, Copy)]
struct ConstantLimit;

impl SlipLimit for ConstantLimit {
    fn mu_required(&self, _: &SlipQuery) -> Option<f32> {
        Some(black_box(0.1))
    }
}

/// One constant-limit update, out of line like [`update_table`].
#[inline(never)]
fn update_constant<const V: usize>(
    monitor: &mut Monitor<ConstantLimit, DEFAULT_EVENT_CAPACITY, V>,
    sample: Sample,
) -> Status {
    monitor.update(sample)
}

/// One update of the monitor on [`GivenLimit`] (the table's answer given), out of line like
/// [`update_table`].
#[inline(never)]
fn update_given<const V: usize>(monitor: &mut GivenMonitorOf<V>, sample: Sample) -> Status {
    monitor.update(sample)
}

impl<const V: usize> TableUpdate for GivenMonitorOf<V> {
    #[inline(always)]
    fn update_out_of_line(&mut self, sample: Sample) -> Status {
        update_given(self, sample)
    }
}

/// Puts a monitor for `trace` configured like [`install_table`]'s, on [`GivenLimit`], into
/// `slot`.
#[inline(never)]
fn install_given<'a, const V: usize>(
    slot: &'a mut Option<GivenMonitorOf<V>>,
    trace: &Trace,
) -> Option<&'a mut GivenMonitorOf<V>> {
    let sole = trace.sole()?;
    let config = Config::new(GivenLimit::default(), sole, trace.mu, trace.mounting);
    *slot = Monitor::new(config).ok();
    slot.as_mut()
}

/// Puts the firmware's monitor for `trace` (the shipped table for its sole) into `slot`.
/// Not inlined: the construction temporaries stay out of `main`'s frame.
#[inline(never)]
fn install_table<'a, const V: usize>(
    slot: &'a mut Option<TableMonitorOf<V>>,
    trace: &Trace,
) -> Option<&'a mut TableMonitorOf<V>> {
    let sole = trace.sole()?;
    let table = soleguard::tables::shipped_for(sole)?;
    match Monitor::new(Config::new(table, sole, trace.mu, trace.mounting)) {
        Ok(m) => Some(slot.insert(m)),
        Err(_) => {
            // No monitor: the slot does not keep the previous trace's.
            *slot = None;
            None
        }
    }
}

/// Puts the exact-model monitor for `trace`, configured like [`install_table`], into `slot`.
#[inline(never)]
fn install_exact<'a, const V: usize>(
    slot: &'a mut Option<ExactMonitorOf<V>>,
    trace: &Trace,
) -> Option<&'a mut ExactMonitorOf<V>> {
    let sole = trace.sole()?;
    let limit = ExactLimit::new(sole.cast::<f64>());
    *slot = Monitor::new(Config::new(limit, sole, trace.mu, trace.mounting)).ok();
    slot.as_mut()
}

/// What the replays found.
#[derive(Default)]
struct Tally {
    samples: usize,
    events: usize,
    slips: u32,
    tips: u32,
    faults: u32,
    failures: u32,
}

fn log_event(trace: &Trace, e: &Event) {
    defmt::info!(
        "{=str} t={=u32}us {} -> {} zmp=({=f32}, {=f32}) m u={=f32} mu_required={=f32}",
        trace.name,
        e.t,
        e.from,
        e.to,
        e.zmp[0],
        e.zmp[1],
        e.utilization,
        e.mu_required
    );
}

/// Replays `trace` through `monitor` as the sensor interrupt would, one `update` per sample,
/// draining and logging the events after each; checks them against the expected events.
#[inline(never)]
fn replay<const V: usize>(
    trace: &Trace,
    monitor: &mut TableMonitorOf<V>,
    tally: &mut Tally,
    log_events: bool,
) where
    TableMonitorOf<V>: TableUpdate,
{
    let mut checker = Checker::new(trace.expected);
    let mut slips = 0;
    for i in 0..trace.len() {
        let Some(sample) = trace.sample(i) else { break };
        let _: Status = monitor.update_out_of_line(sample);
        while let Some(e) = monitor.pop_event() {
            // A `slip_imminent` change without a state change: not part of the match rule.
            if e.from == e.to {
                continue;
            }
            if log_events {
                log_event(trace, &e);
            }
            checker.check(&e);
            match e.to {
                State::Slipping(_) => slips += 1,
                State::Tipping => tally.tips += 1,
                State::Fault(_) => tally.faults += 1,
                _ => {}
            }
        }
    }
    let max_dt_us = checker.max_dt_us();
    let (events, mut failures) = checker.finish();
    if monitor.dropped_events() > 0 {
        defmt::error!(
            "{=str}: {=u32} events dropped",
            trace.name,
            monitor.dropped_events()
        );
        failures += 1;
    }
    if let Some(want) = trace.slip_expected
        && want != (slips > 0)
    {
        defmt::error!(
            "{=str}: generator expects slip={=bool}, monitor slipped {=u32} times",
            trace.name,
            want,
            slips
        );
        failures += 1;
    }
    defmt::info!(
        "{=str}: {=usize} samples, {=usize} events (exact model: {=usize}, largest time offset {=u32} us), {=u32} slips, {=u32} failures",
        trace.name,
        trace.len(),
        events,
        trace.expected.len(),
        max_dt_us,
        slips,
        failures
    );
    tally.samples += trace.len();
    tally.events += events;
    tally.slips += slips;
    tally.failures += failures;
}

/// One table-monitor update, out of line: the code the sensor interrupt would call (one copy
/// in flash, shared by the replay and the benchmark).
#[inline(never)]
fn update_table(monitor: &mut TableMonitor, sample: Sample) -> Status {
    monitor.update(sample)
}

/// [`update_table`] for a polygon sole (the monitor with room for the vertices).
#[inline(never)]
fn update_polygon_table(monitor: &mut PolygonTableMonitor, sample: Sample) -> Status {
    monitor.update(sample)
}

/// One exact-monitor update, out of line.
#[inline(never)]
fn update_exact<const V: usize>(monitor: &mut ExactMonitorOf<V>, sample: Sample) -> Status {
    monitor.update(sample)
}

/// Ticks for `step` (an update and the event drain) on the samples `indices` of `trace`, and
/// for the same loop without `step` (sample decoding and loop only).
#[inline(never)]
fn time_updates(
    ticks: &Ticks,
    trace: &Trace,
    indices: impl Iterator<Item = usize> + Clone,
    mut step: impl FnMut(Sample),
) -> (u64, u64) {
    let (_, baseline) = ticks.time(|| {
        for i in indices.clone() {
            black_box(trace.sample(black_box(i)));
        }
    });
    let (_, full) = ticks.time(|| {
        for i in indices {
            if let Some(s) = trace.sample(black_box(i)) {
                step(s);
            }
        }
    });
    (full, baseline)
}

/// Ticks of the full replay with [`ConstantLimit`] (and its baseline), summed over the traces.
/// Not inlined: that monitor lives in this frame only.
#[inline(never)]
fn time_constant_limit(ticks: &Ticks) -> Option<(u64, u64)> {
    let (mut full, mut base) = (0, 0);
    for trace in &TRACES {
        let (f, b) = if trace.is_polygon() {
            time_constant_trace::<{ soleguard::model::sole::MAX_VERTICES }>(ticks, trace)?
        } else {
            time_constant_trace::<0>(ticks, trace)?
        };
        full += f;
        base += b;
    }
    Some((full, base))
}

/// [`time_constant_limit`] on one trace, with room for `V` vertices.
fn time_constant_trace<const V: usize>(ticks: &Ticks, trace: &Trace) -> Option<(u64, u64)> {
    let config = Config::new(ConstantLimit, trace.sole()?, trace.mu, trace.mounting);
    let mut m = Monitor::<ConstantLimit, DEFAULT_EVENT_CAPACITY, V>::new(config).ok()?;
    Some(time_updates(ticks, trace, 0..trace.len(), |s| {
        black_box(update_constant(&mut m, s));
        while m.pop_event().is_some() {}
    }))
}

/// What [`per_sample`] found, for the summary.
struct ContactFigures {
    /// Largest instructions of one contact sample, all traces (polygon ones included).
    max: u64,
    /// Mean instructions per contact sample, all traces (polygon ones included).
    mean: u64,
    /// Largest instructions of one contact sample of a polygon trace (0 without one).
    polygon_max: u64,
    /// Mean instructions per contact sample of the polygon traces (0 without one).
    polygon_mean: u64,
    /// Largest instructions of the contact wrench cone (face form) + transform on the rectangle
    /// trace's contact samples (0 without a rectangle trace).
    cwc_max: u64,
    /// Largest instructions of one contact sample through the monitor on [`GivenLimit`]
    /// (everything but the lookup), all traces.
    monitor_only_max: u64,
}

/// Times each sample of each trace alone ([`persample::time_trace`]) and logs per trace, per sole
/// shape and for the baselines on the rectangle trace. Not inlined: its statistics live in this
/// frame only (not in the firmware's stack figure, measured before). `None` if a monitor could
/// not be built.
#[inline(never)]
fn per_sample(
    ticks: &Ticks,
    cal: &Calibration,
    slots: &mut TableSlots,
    tally: &mut Tally,
) -> Option<ContactFigures> {
    // The state before each sample (statics, as the monitor's), and the monitors on the
    // table's answer with theirs.
    let saved_slot = cortex_m::singleton!(: Option<TableMonitor> = None)?;
    let saved_polygon_slot = cortex_m::singleton!(: Option<PolygonTableMonitor> = None)?;
    let given_slot = cortex_m::singleton!(: Option<GivenMonitorOf<0>> = None)?;
    let given_saved_slot = cortex_m::singleton!(: Option<GivenMonitorOf<0>> = None)?;
    let given_polygon_slot = cortex_m::singleton!(: Option<GivenMonitorOf<POLYGON_V>> = None)?;
    let given_polygon_saved_slot =
        cortex_m::singleton!(: Option<GivenMonitorOf<POLYGON_V>> = None)?;
    // Per contact sample, by sole shape (`persample::SHAPES`); and all shapes.
    let (mut per_shape, mut contact) = (
        [Stats::default(); persample::SHAPES.len()],
        Stats::default(),
    );
    // Per shipped sole (`persample::SOLES`): the whole update, and without the lookup.
    let mut per_sole = [(Stats::default(), Stats::default()); persample::SOLES.len()];
    let mut monitor_only = Stats::default();
    let mut rect_costs = None;
    for (index, trace) in TRACES.iter().enumerate() {
        let costs = by_sole!(
            trace,
            (
                &mut *slots.table,
                &mut *saved_slot,
                &mut *given_slot,
                &mut *given_saved_slot
            ),
            (
                &mut *slots.polygon,
                &mut *saved_polygon_slot,
                &mut *given_polygon_slot,
                &mut *given_polygon_saved_slot
            ),
            |(slot, saved_slot, given_slot, given_saved_slot)| {
                let pair = Pair {
                    table: install_table(slot, trace)?,
                    table_saved: install_table(saved_slot, trace)?,
                    given: install_given(given_slot, trace)?,
                    given_saved: install_given(given_saved_slot, trace)?,
                };
                persample::time_trace(ticks, cal, index, trace, pair)
            }
        );
        tally.failures += log_trace_costs(trace, &costs);
        if let Some(shape) = per_shape.get_mut(persample::shape_index(trace)) {
            shape.merge(&costs.contact);
        }
        match persample::sole_index(trace).and_then(|k| per_sole.get_mut(k)) {
            Some((full, own)) => {
                full.merge(&costs.contact);
                own.merge(&costs.monitor_only);
            }
            None => {
                defmt::error!("{=str}: its sole has no shipped table", trace.name);
                tally.failures += 1;
            }
        }
        contact.merge(&costs.contact);
        monitor_only.merge(&costs.monitor_only);
        if let Some(b) = costs.baselines {
            rect_costs = Some((b, costs.contact.n));
        }
    }
    for (stats, name) in per_shape.iter().zip(persample::SHAPES) {
        if stats.n > 0 {
            defmt::info!(
                "per contact sample, {=str} sole: {=u32} contact samples, max {=u64} instructions, mean {=u64}",
                name,
                stats.n,
                stats.max,
                stats.mean()
            );
            persample::log_worst(name, stats);
        }
    }
    persample::log_worst("contact sample, all traces", &contact);
    persample::log_worst("monitor only, all traces", &monitor_only);
    let mut cwc = None;
    if let Some((b, n)) = &rect_costs {
        if !persample::baselines_agree(b, *n) {
            tally.failures += 1;
        }
        let name = RECT_BASELINE.map_or("", |r| TRACES[r.trace].name);
        for (label, s) in [
            ("sensor -> sole transform alone", &b.transform),
            (
                "contact wrench cone (face form, 16 rows U w <= 0, U constants) + transform",
                &b.cwc,
            ),
            (
                "contact wrench cone (closed form, shared terms) + transform",
                &b.cwc_closed,
            ),
        ] {
            defmt::info!(
                "baseline on {=str}, {=u32} contact samples: {=str}: max {=u64} instructions, mean {=u64}",
                name,
                s.n,
                label,
                s.max,
                s.mean()
            );
        }
        defmt::info!(
            "ellipsoid: baseline on {=str}, {=u32} contact samples: ellipsoid limit surface + transform: max {=u64} instructions, mean {=u64}",
            name,
            b.ellipsoid.n,
            b.ellipsoid.max,
            b.ellipsoid.mean()
        );
        cwc = Some(b.cwc);
    }
    let cwc_stats = cwc.unwrap_or_default();
    for ((full, own), name) in per_sole.iter().zip(persample::SOLES) {
        if full.n > 0 {
            defmt::info!(
                "per shipped sole, {=str}: {=u32} contact samples: Monitor::update (tables, forecast on) max {=u64} mean {=u64} instructions; monitor only (the table's answer given, no lookup) max {=u64} mean {=u64}; contact wrench cone (face form) + transform max {=u64} mean {=u64}",
                name,
                full.n,
                full.max,
                full.mean(),
                own.max,
                own.mean(),
                cwc_stats.max,
                cwc_stats.mean()
            );
            persample::log_worst_monitor_only(name, own);
        }
    }
    let polygon = &per_shape[persample::POLYGON];
    Some(ContactFigures {
        max: contact.max,
        mean: contact.mean(),
        polygon_max: polygon.max,
        polygon_mean: if polygon.n > 0 { polygon.mean() } else { 0 },
        cwc_max: cwc_stats.max,
        monitor_only_max: monitor_only.max,
    })
}

/// Logs one trace's per-sample costs; returns 1 if its contact samples are not the ones
/// `build.rs` counted on the host, else 0.
fn log_trace_costs(trace: &Trace, c: &TraceCosts) -> u32 {
    let at = |s: &Stats| s.worst.map_or((0, 0), |w| (w.index, w.status.t));
    let (worst, steady) = (at(&c.contact), at(&c.steady));
    defmt::info!(
        "per sample {=str} ({=str}): {=u32} contact samples of {=usize}: max {=u64} instructions (sample {=usize}, t={=u32}us), mean {=u64}; without a state change: max {=u64} (t={=u32}us); all samples: max {=u64}, mean {=u64}",
        trace.name,
        persample::shape_name(trace),
        c.contact.n,
        trace.len(),
        c.contact.max,
        worst.0,
        worst.1,
        c.contact.mean(),
        c.steady.max,
        steady.1,
        c.all.max,
        c.all.mean()
    );
    defmt::info!(
        "per sample {=str}: monitor only (the table's answer given, no lookup): max {=u64} instructions, mean {=u64} over the contact samples; statuses differing from the table monitor's: {=u32}",
        trace.name,
        c.monitor_only.max,
        c.monitor_only.mean(),
        c.given_mismatches
    );
    if c.given_mismatches > 0 {
        defmt::error!(
            "{=str}: the monitor on the given answer differs from the table monitor on {=u32} samples",
            trace.name,
            c.given_mismatches
        );
        return 1;
    }
    if c.contact.n == trace.contact_samples {
        0
    } else {
        defmt::error!(
            "{=str}: {=u32} contact samples, build.rs counted {=u32}",
            trace.name,
            c.contact.n,
            trace.contact_samples
        );
        1
    }
}

/// Evenly spread subset of `0..n` with about [`EXACT_SUBSET`] indices.
fn subset(n: usize) -> impl Iterator<Item = usize> + Clone {
    let stride = (n / EXACT_SUBSET).max(1);
    (stride / 2..n).step_by(stride)
}

/// The demo: replays and checks every trace, logging each transition, then one summary line.
/// `slots` are the statics the firmware's monitors live in.
fn demo(slots: &mut TableSlots) -> bool {
    let mut tally = Tally::default();
    for trace in &TRACES {
        let installed = by_sole!(trace, &mut *slots.table, &mut *slots.polygon, |slot| {
            install_table(slot, trace)
                .map(|m| replay(trace, m, &mut tally, true))
                .is_some()
        });
        if !installed {
            defmt::error!(
                "{=str}: no table or invalid config for this sole",
                trace.name
            );
            return false;
        }
    }
    defmt::info!(
        "summary: traces={=usize} samples={=usize} events={=usize} slips={=u32} tips={=u32} faults={=u32} mismatches={=u32} (instruction counts: cargo run --release -- bench)",
        TRACES.len(),
        tally.samples,
        tally.events,
        tally.slips,
        tally.tips,
        tally.faults,
        tally.failures
    );
    if tally.failures > 0 {
        defmt::error!(
            "FAILED: {=u32} mismatches against the exact model",
            tally.failures
        );
    }
    tally.failures == 0
}

/// The benchmark: replay and check every trace (no event log), time it, log the figures and
/// the summary. `slots` are the statics the firmware's monitors live in.
fn bench(ticks: &Ticks, slots: &mut TableSlots) -> bool {
    let cal = Calibration::measure(ticks);
    defmt::info!(
        "SysTick calibration: {=u64} instructions in {=u64} ticks = {=u64} milli-instructions/tick (168 MHz SysTick, 1 GHz -icount), overhead {=u64} ticks",
        cal.loop_instructions,
        cal.loop_ticks,
        cal.milli_instructions_per_tick(),
        cal.overhead_ticks
    );
    defmt::info!(
        "sizes: Monitor<LimitTable> {=usize} B, PolygonMonitor<LimitTable> {=usize} B, Monitor<ExactLimit> {=usize} B, Status {=usize} B, Event {=usize} B",
        size_of::<TableMonitor>(),
        size_of::<PolygonTableMonitor>(),
        size_of::<ExactMonitor>(),
        size_of::<Status>(),
        size_of::<Event>()
    );
    let Some(exact_slot) = cortex_m::singleton!(: Option<ExactMonitor> = None) else {
        return false;
    };
    let Some(exact_polygon_slot) = cortex_m::singleton!(: Option<PolygonExactMonitor> = None)
    else {
        return false;
    };

    let mut tally = Tally::default();
    let (mut table_ticks, mut table_base) = (0, 0);
    for trace in &TRACES {
        let (full, base) = by_sole!(trace, &mut *slots.table, &mut *slots.polygon, |slot| {
            let Some(m) = install_table(slot, trace) else {
                defmt::error!(
                    "{=str}: no table or invalid config for this sole",
                    trace.name
                );
                return false;
            };
            replay(trace, m, &mut tally, false);
            m.reset();
            time_updates(ticks, trace, 0..trace.len(), |s| {
                black_box(m.update_out_of_line(s));
                while m.pop_event().is_some() {}
            })
        });
        table_ticks += full;
        table_base += base;
    }
    let x = cal.difference(table_ticks, table_base) / tally.samples.max(1) as u64;

    // The firmware's peak stack: replay, logging and the table benchmark. The diagnostics
    // below (constant limit, exact model) are not part of the firmware's path.
    let stack_bytes = footprint::peak_stack_bytes();

    // Each sample alone: per contact sample max and mean, and the baselines.
    let Some(contact) = per_sample(ticks, &cal, slots, &mut tally) else {
        return false;
    };

    // The monitor's own share: the same full replay with a constant slip limit.
    let Some((const_ticks, const_base)) = time_constant_limit(ticks) else {
        return false;
    };
    let x_const = cal.difference(const_ticks, const_base) / tally.samples.max(1) as u64;
    defmt::info!(
        "tables: {=u64} instructions/sample over {=usize} samples = monitor {=u64} (constant slip limit) + table lookup {=u64}",
        x,
        tally.samples,
        x_const,
        x.saturating_sub(x_const)
    );

    let (mut exact, mut table_sub, mut n_sub) = ((0, 0), (0, 0), 0);
    for trace in &TRACES {
        let (table, exact_trace) = by_sole!(
            trace,
            (&mut *slots.table, &mut *exact_slot),
            (&mut *slots.polygon, &mut *exact_polygon_slot),
            |(table_slot, exact_slot)| {
                let (Some(tm), Some(em)) = (
                    install_table(table_slot, trace),
                    install_exact(exact_slot, trace),
                ) else {
                    return false;
                };
                let table = time_updates(ticks, trace, subset(trace.len()), |s| {
                    black_box(tm.update_out_of_line(s));
                    while tm.pop_event().is_some() {}
                });
                let exact = time_updates(ticks, trace, subset(trace.len()), |s| {
                    black_box(update_exact(em, s));
                    while em.pop_event().is_some() {}
                });
                (table, exact)
            }
        );
        table_sub = (table_sub.0 + table.0, table_sub.1 + table.1);
        exact = (exact.0 + exact_trace.0, exact.1 + exact_trace.1);
        n_sub += subset(trace.len()).count();
    }
    let y = cal.difference(exact.0, exact.1) / n_sub.max(1) as u64;
    let x_sub = cal.difference(table_sub.0, table_sub.1) / n_sub.max(1) as u64;
    defmt::info!(
        "exact model on {=usize} samples: {=u64} instructions/sample; tables on the same samples: {=u64} (speed-up x{=f32}); peak stack with the exact model {=usize} B of {=usize} B",
        n_sub,
        y,
        x_sub,
        y as f32 / x_sub.max(1) as f32,
        footprint::peak_stack_bytes(),
        footprint::stack_reserved_bytes()
    );
    defmt::info!(
        "summary: samples={=usize} slips={=u32} tips={=u32} faults={=u32} instructions_per_sample={=u64} exact_instructions_per_sample={=u64} flash_bytes={=usize} ram_bytes={=usize} stack_bytes={=usize} contact_instructions_max={=u64} monitor_only_instructions_max={=u64} contact_instructions_mean={=u64} cwc_instructions_per_sample={=u64} polygon_contact_instructions_max={=u64} polygon_contact_instructions_mean={=u64}",
        tally.samples,
        tally.slips,
        tally.tips,
        tally.faults,
        x,
        y,
        footprint::flash_bytes(),
        footprint::ram_bytes(),
        stack_bytes,
        contact.max,
        contact.monitor_only_max,
        contact.mean,
        contact.cwc_max,
        contact.polygon_max,
        contact.polygon_mean
    );
    if tally.failures > 0 {
        defmt::error!(
            "FAILED: {=u32} mismatches against the exact model",
            tally.failures
        );
    }
    tally.failures == 0
}

#[entry]
fn main() -> ! {
    let Some(core) = cortex_m::Peripherals::take() else {
        exit(false)
    };
    // The monitors live in statics, as a sensor interrupt's monitor would.
    let (Some(table), Some(polygon)) = (
        cortex_m::singleton!(: Option<TableMonitor> = None),
        cortex_m::singleton!(: Option<PolygonTableMonitor> = None),
    ) else {
        exit(false)
    };
    let mut slots = TableSlots { table, polygon };
    let mode = probe::mode();
    // The stream paces itself with SysTick; the other modes count instructions with it.
    if let probe::Mode::Stream(args) = mode {
        exit(stream::run(core.SYST, &mut slots, args))
    }
    let ticks = Ticks::start(core.SYST);
    let ok = match mode {
        probe::Mode::Demo => demo(&mut slots),
        probe::Mode::Bench => bench(&ticks, &mut slots),
        probe::Mode::Probe {
            trace,
            index,
            given,
        } => probe::run(&mut slots, trace, index, given),
        probe::Mode::Stream(_) => false,
    };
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
