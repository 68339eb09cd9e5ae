//! The cost of each sample on its own: the largest per-sample cost, not an average.
//!
//! Every sample of a trace is timed alone on the monitor state it meets in the replay: the state
//! before the sample is kept in a second static ([`time_trace`]'s `saved`), and the timed region
//! runs [`REPEAT`] times `restore + update + event drain` on that same state, minus a region of
//! `REPEAT` times `restore` alone. `Monitor::update` is deterministic, so every repetition executes
//! the same instructions; the repetition only divides the ±1 tick (≈ 6 instructions) of each of
//! the two SysTick differences by `REPEAT`: ±0.75 instructions per sample. Then the sample is
//! applied once for real and the state moves on.
//!
//! A **contact sample** is one whose status the monitor judged on the ground:
//! `Status::state.in_contact()` (`Stable`, `TipRisk`, `Tipping`, `SlipRisk`, `Slipping`), i.e.
//! `Fz` above the contact hysteresis and no fault; these are the samples that reach the ZMP, the
//! tip margin and the slip limit (the table lookup). `build.rs` counts the same samples on the
//! host and the run fails if the counts differ.
//!
//! The monitor's own path (everything but the table lookup) is timed on every sample the same
//! way, on a second monitor whose slip limit is [`GivenLimit`]: the table's answer for that
//! sample, set before the update and returned as a constant (one load). It sees the same
//! samples, takes the same branches and queues the same events as the table monitor (the run
//! fails on any status that differs), so its worst contact sample is the table monitor's path
//! without the lookup, state changes and slip events included.
//!
//! On the rectangle trace the baselines (`src/baselines.rs`) are timed on each contact sample the
//! same way (one out-of-line call per repetition, minus the empty loop), from the sensor-frame
//! sample through the same transform.

use core::cell::Cell;
use core::hint::black_box;

use soleguard::monitor::DEFAULT_EVENT_CAPACITY;
use soleguard::{LimitTable, Monitor, Sample, SlipLimit, SlipQuery, State, Status, Wrench, tables};

use crate::baselines::{self, CWC_ROWS, Transform};
use crate::cycles::{Calibration, Ticks};
use crate::trace::{RECT_BASELINE, RectBaseline, Trace, TraceSole};
use crate::{TableMonitorOf, TableUpdate};

/// The shipped soles the per-sole figures are kept for, in this order (by the shipped table
/// the trace's sole binds to).
pub const SOLES: [&str; 4] = ["circle", "rectangle", "chamfered rectangle", "shoe hexagon"];

/// Index of `trace`'s sole in [`SOLES`]: the shipped table it binds to (`None`: none).
pub fn sole_index(trace: &Trace) -> Option<usize> {
    let sole = trace.sole()?;
    [
        &tables::CIRCLE,
        &tables::RECT_PAPER,
        &tables::CHAMFERED_RECT,
        &tables::SHOE_HEXAGON,
    ]
    .iter()
    .position(|t| LimitTable::for_sole(t, sole).is_ok())
}

/// A slip limit whose answer is set from outside before each update: the table's answer for
/// that sample, so a monitor on it runs the table monitor's path without the lookup.
#[derive(Clone, Debug, Default)]
pub struct GivenLimit(Cell<Option<f32>>);

impl GivenLimit {
    /// The answer the next queries get.
    pub fn set(&self, answer: Option<f32>) {
        self.0.set(answer);
    }
}

impl SlipLimit for GivenLimit {
    #[inline]
    fn mu_required(&self, _: &SlipQuery) -> Option<f32> {
        self.0.get()
    }
}

/// A monitor on [`GivenLimit`] with room for `V` polygon vertices.
pub type GivenMonitorOf<const V: usize> = Monitor<GivenLimit, DEFAULT_EVENT_CAPACITY, V>;

/// The answer the table gave for the sample whose table-monitor status is `status`, as the
/// slip limit returns it: `Some(μ_required)` when `u` came from the limit, else `None` (the
/// limit did not answer, or was not asked). Fed back, it gives the same status.
pub fn table_answer(status: &Status) -> Option<f32> {
    status.coupled.then_some(status.mu_required)
}

/// The sole shapes the per-shape figures are kept for, in this order.
pub const SHAPES: [&str; 3] = ["circle", "rectangle", "polygon"];
/// Index of the polygon in [`SHAPES`].
pub const POLYGON: usize = 2;

/// Repetitions of each sample in its timed region.
pub const REPEAT: u32 = 16;

/// The rectangle trace's baseline constants (a placeholder sole when there is none: then no
/// trace has index `usize::MAX` and the baselines are not timed).
const RECT: RectBaseline = match RECT_BASELINE {
    Some(b) => b,
    None => RectBaseline {
        trace: usize::MAX,
        l: 1.0,
        w: 1.0,
        mu: 1.0,
        k: 1.0,
        contact_samples: 0,
        cwc_outside: 0,
        ellipsoid_outside: 0,
        check_mu: 1.0,
        cwc_outside_check_mu: 0,
        ellipsoid_outside_check_mu: 0,
    },
};

/// The contact wrench cone's `U` as constants, computed at compile time from the rectangle
/// trace's `l`, `w`, `μ`.
const CWC_U: [[f32; 6]; CWC_ROWS] = baselines::cwc_face_matrix(RECT.l, RECT.w, RECT.mu);

/// Where the largest cost of a set of samples was.
#[derive(Clone, Copy)]
pub struct Worst {
    /// Trace name.
    pub trace: &'static str,
    /// Sample index in the trace.
    pub index: usize,
    /// The monitor's status for that sample.
    pub status: Status,
}

/// Per-sample instruction counts over a set of samples.
#[derive(Clone, Copy, Default)]
pub struct Stats {
    /// Samples.
    pub n: u32,
    /// Sum of the per-sample instructions.
    pub sum: u64,
    /// Largest per-sample instructions.
    pub max: u64,
    /// The sample with the largest cost (the first one, on a tie).
    pub worst: Option<Worst>,
}

impl Stats {
    fn add(&mut self, instructions: u64, at: impl FnOnce() -> Worst) {
        self.n += 1;
        self.sum += instructions;
        if self.worst.is_none() || instructions > self.max {
            self.max = instructions;
            self.worst = Some(at());
        }
    }

    /// Mean instructions (rounded).
    pub fn mean(&self) -> u64 {
        let n = u64::from(self.n.max(1));
        (self.sum + n / 2) / n
    }

    /// Both sets together.
    pub fn merge(&mut self, other: &Stats) {
        self.n += other.n;
        self.sum += other.sum;
        if let Some(w) = other.worst
            && (self.worst.is_none() || other.max > self.max)
        {
            self.max = other.max;
            self.worst = Some(w);
        }
    }
}

/// The baselines on the rectangle trace's contact samples.
#[derive(Clone, Copy, Default)]
pub struct BaselineCosts {
    /// The sensor → sole transform alone (returning the wrench).
    pub transform: Stats,
    /// Contact wrench cone, face form (16 rows `U w ≤ 0`, `U` constants) + transform.
    pub cwc: Stats,
    /// Contact wrench cone in closed form (the same cone, shared terms) + transform.
    pub cwc_closed: Stats,
    /// Ellipsoid limit surface + transform.
    pub ellipsoid: Stats,
    /// Contact samples outside the cone (face form).
    pub cwc_outside: u32,
    /// Contact samples where the closed form and the face form disagree.
    pub cwc_forms_disagree: u32,
    /// Contact samples outside the ellipsoid.
    pub ellipsoid_outside: u32,
    /// Contact samples outside the cone (face form, `U` built at run time) at `RECT.check_mu`.
    pub cwc_outside_check_mu: u32,
    /// Contact samples outside the ellipsoid at `RECT.check_mu`.
    pub ellipsoid_outside_check_mu: u32,
}

/// What [`time_trace`] measured on one trace.
#[derive(Clone, Copy, Default)]
pub struct TraceCosts {
    /// Every sample (update + event drain).
    pub all: Stats,
    /// Contact samples only.
    pub contact: Stats,
    /// Contact samples that changed no state (no event to queue and drain).
    pub steady: Stats,
    /// Contact samples through the monitor on [`GivenLimit`]: everything but the lookup.
    pub monitor_only: Stats,
    /// Samples whose [`GivenLimit`] monitor status differs from the table monitor's (0, or the
    /// monitor-only figure is not the table monitor's path).
    pub given_mismatches: u32,
    /// The baselines, on the rectangle trace.
    pub baselines: Option<BaselineCosts>,
}

/// Copies the monitor state (out of line: the same code in the timed and the baseline region).
#[inline(never)]
fn restore<L: Clone, const V: usize>(
    dst: &mut Monitor<L, DEFAULT_EVENT_CAPACITY, V>,
    src: &Monitor<L, DEFAULT_EVENT_CAPACITY, V>,
) {
    dst.clone_from(src);
}

/// Ticks of [`REPEAT`] × (restore, update, drain) and of [`REPEAT`] × restore.
#[inline(never)]
fn time_update<L: SlipLimit + Clone, const V: usize>(
    ticks: &Ticks,
    m: &mut Monitor<L, DEFAULT_EVENT_CAPACITY, V>,
    saved: &Monitor<L, DEFAULT_EVENT_CAPACITY, V>,
    s: &Sample,
) -> (u64, u64)
where
    Monitor<L, DEFAULT_EVENT_CAPACITY, V>: TableUpdate,
{
    let (_, full) = ticks.time(|| {
        for _ in 0..black_box(REPEAT) {
            restore(m, saved);
            black_box(&m.update_out_of_line(*black_box(s)));
            while m.pop_event().is_some() {}
        }
    });
    let (_, base) = ticks.time(|| {
        for _ in 0..black_box(REPEAT) {
            restore(m, saved);
            black_box(&mut *m);
            black_box(s);
        }
    });
    (full, base)
}

/// The transform alone.
#[inline(never)]
fn transform_only(t: &Transform, w: &Wrench<f32>) -> Wrench<f32> {
    t.ground_reaction(w)
}

/// Transform + contact wrench cone, face form.
#[inline(never)]
fn cwc_check(t: &Transform, w: &Wrench<f32>) -> bool {
    baselines::cwc_contains(&CWC_U, &t.ground_reaction(w))
}

/// Transform + contact wrench cone, closed form.
#[inline(never)]
fn cwc_closed_check(t: &Transform, w: &Wrench<f32>) -> bool {
    baselines::cwc_closed_contains(RECT.l, RECT.w, RECT.mu, &t.ground_reaction(w))
}

/// Transform + ellipsoid limit surface.
#[inline(never)]
fn ellipsoid_check(t: &Transform, w: &Wrench<f32>) -> bool {
    baselines::ellipsoid_contains(RECT.mu, RECT.k, &t.ground_reaction(w))
}

/// Instructions of one `check` call on `w` (per repetition, empty loop subtracted).
#[inline(always)]
fn time_check<R>(
    ticks: &Ticks,
    cal: &Calibration,
    t: &Transform,
    w: &Wrench<f32>,
    check: fn(&Transform, &Wrench<f32>) -> R,
) -> u64 {
    let (_, full) = ticks.time(|| {
        for _ in 0..black_box(REPEAT) {
            black_box(check(black_box(t), black_box(w)));
        }
    });
    let (_, base) = ticks.time(|| {
        for _ in 0..black_box(REPEAT) {
            black_box(t);
            black_box(w);
        }
    });
    cal.per_repeat(full, base, REPEAT)
}

/// A table monitor and its [`GivenLimit`] twin, each with scratch space for its state before a
/// sample.
pub struct Pair<'a, const V: usize> {
    /// The firmware's table monitor, fresh.
    pub table: &'a mut TableMonitorOf<V>,
    /// Scratch for the table monitor's state.
    pub table_saved: &'a mut TableMonitorOf<V>,
    /// The same monitor configuration on [`GivenLimit`], fresh.
    pub given: &'a mut GivenMonitorOf<V>,
    /// Scratch for its state.
    pub given_saved: &'a mut GivenMonitorOf<V>,
}

/// Times every sample of `trace` (trace number `index`) alone, starting from the fresh monitors
/// of `pair`, the table monitor and its [`GivenLimit`] twin. Leaves them after the last sample.
#[inline(never)]
pub fn time_trace<const V: usize>(
    ticks: &Ticks,
    cal: &Calibration,
    index: usize,
    trace: &'static Trace,
    pair: Pair<'_, V>,
) -> TraceCosts
where
    TableMonitorOf<V>: TableUpdate,
    GivenMonitorOf<V>: TableUpdate,
{
    let Pair {
        table: m,
        table_saved: saved,
        given,
        given_saved,
    } = pair;
    let mut out = TraceCosts::default();
    let rect = (index == RECT.trace).then(|| Transform::new(&trace.mounting));
    let mut base = BaselineCosts::default();
    // The verdict check at the smaller friction coefficient (not timed).
    let u_check = baselines::cwc_face_matrix(RECT.l, RECT.w, RECT.check_mu);
    restore(saved, m);
    restore(given_saved, given);
    for i in 0..trace.len() {
        let Some(s) = trace.sample(i) else { break };
        let (full, empty) = time_update(ticks, m, saved, &s);
        let cost = cal.per_repeat(full, empty, REPEAT);
        restore(m, saved);
        let before = m.state();
        let status = m.update_out_of_line(s);
        while m.pop_event().is_some() {}
        restore(saved, m);
        // The same sample without the lookup: the table's answer given.
        given_saved.limit().set(table_answer(&status));
        let (full, empty) = time_update(ticks, given, given_saved, &s);
        let given_cost = cal.per_repeat(full, empty, REPEAT);
        restore(given, given_saved);
        let given_status = given.update_out_of_line(s);
        while given.pop_event().is_some() {}
        restore(given_saved, given);
        out.given_mismatches += u32::from(given_status != status);
        let at = || Worst {
            trace: trace.name,
            index: i,
            status,
        };
        out.all.add(cost, at);
        if !status.state.in_contact() {
            continue;
        }
        out.contact.add(cost, at);
        out.monitor_only.add(given_cost, at);
        if status.state == before {
            out.steady.add(cost, at);
        }
        if let Some(t) = &rect {
            let w = &s.wrench;
            base.transform
                .add(time_check(ticks, cal, t, w, transform_only), at);
            base.cwc.add(time_check(ticks, cal, t, w, cwc_check), at);
            base.cwc_closed
                .add(time_check(ticks, cal, t, w, cwc_closed_check), at);
            base.ellipsoid
                .add(time_check(ticks, cal, t, w, ellipsoid_check), at);
            let inside = cwc_check(t, w);
            base.cwc_outside += u32::from(!inside);
            base.cwc_forms_disagree += u32::from(inside != cwc_closed_check(t, w));
            base.ellipsoid_outside += u32::from(!ellipsoid_check(t, w));
            let g = t.ground_reaction(w);
            base.cwc_outside_check_mu += u32::from(!baselines::cwc_contains(&u_check, &g));
            base.ellipsoid_outside_check_mu +=
                u32::from(!baselines::ellipsoid_contains(RECT.check_mu, RECT.k, &g));
        }
    }
    if rect.is_some() {
        out.baselines = Some(base);
    }
    out
}

/// `true` iff the baseline verdicts equal host-tests' (computed by `build.rs`); logs them.
pub fn baselines_agree(b: &BaselineCosts, contact_samples: u32) -> bool {
    defmt::info!(
        "baseline verdicts on {=u32} contact samples: outside the contact wrench cone {=u32} (host-tests' contact_wrench_cone, f64: {=u32}; closed and face form disagree on {=u32}), outside the ellipsoid {=u32} (host-tests' ellipsoid_utilization > 1: {=u32})",
        contact_samples,
        b.cwc_outside,
        RECT.cwc_outside,
        b.cwc_forms_disagree,
        b.ellipsoid_outside,
        RECT.ellipsoid_outside
    );
    defmt::info!(
        "baseline verdicts at mu={=f32}: outside the contact wrench cone {=u32} (host-tests: {=u32}), outside the ellipsoid {=u32} (host-tests: {=u32})",
        RECT.check_mu,
        b.cwc_outside_check_mu,
        RECT.cwc_outside_check_mu,
        b.ellipsoid_outside_check_mu,
        RECT.ellipsoid_outside_check_mu
    );
    contact_samples == RECT.contact_samples
        && b.cwc_outside == RECT.cwc_outside
        && b.cwc_forms_disagree == 0
        && b.ellipsoid_outside == RECT.ellipsoid_outside
        && b.cwc_outside_check_mu == RECT.cwc_outside_check_mu
        && b.ellipsoid_outside_check_mu == RECT.ellipsoid_outside_check_mu
}

/// Index of `trace`'s sole shape in [`SHAPES`].
pub fn shape_index(trace: &Trace) -> usize {
    match trace.sole {
        TraceSole::Circle { .. } => 0,
        TraceSole::Rectangle { .. } => 1,
        TraceSole::Polygon { .. } => POLYGON,
    }
}

/// `"circle"`, `"rectangle"` or `"polygon"`: `trace`'s entry of [`SHAPES`].
pub fn shape_name(trace: &Trace) -> &'static str {
    SHAPES.get(shape_index(trace)).copied().unwrap_or("?")
}

/// Logs the worst sample of `stats`, the monitor-only figures of the sole `name` (a line
/// `cycles.sh` does not probe: it probes the table monitor's worst samples).
pub fn log_worst_monitor_only(name: &str, stats: &Stats) {
    let Some(w) = stats.worst else { return };
    defmt::info!(
        "monitor only, {=str}: worst {=str} sample {=usize} t={=u32}us: {=u64} instructions; {}",
        name,
        w.trace,
        w.index,
        w.status.t,
        stats.max,
        w.status.state
    );
}

/// Logs the worst sample of `stats` under `label`.
pub fn log_worst(label: &str, stats: &Stats) {
    let Some(w) = stats.worst else { return };
    let s = &w.status;
    let state: State = s.state;
    defmt::info!(
        "worst {=str}: {=str} sample {=usize} t={=u32}us: {=u64} instructions; {} zmp=({=f32}, {=f32}) m tip_margin_normalized={=f32} u={=f32} coupled={=bool}",
        label,
        w.trace,
        w.index,
        s.t,
        stats.max,
        state,
        s.zmp[0],
        s.zmp[1],
        s.tip_margin_normalized,
        s.utilization,
        s.coupled
    );
}
