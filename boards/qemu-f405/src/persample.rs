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
//! On the rectangle trace the baselines (`src/baselines.rs`) are timed on each contact sample the
//! same way (one out-of-line call per repetition, minus the empty loop), from the sensor-frame
//! sample through the same transform.

use core::hint::black_box;

use soleguard::{Sample, State, Status, Wrench};

use crate::baselines::{self, CWC_ROWS, Transform};
use crate::cycles::{Calibration, Ticks};
use crate::trace::{RECT_BASELINE, RectBaseline, Trace, TraceSole};
use crate::{TableMonitorOf, TableUpdate};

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
    /// The baselines, on the rectangle trace.
    pub baselines: Option<BaselineCosts>,
}

/// Copies the monitor state (out of line: the same code in the timed and the baseline region).
#[inline(never)]
fn restore<const V: usize>(dst: &mut TableMonitorOf<V>, src: &TableMonitorOf<V>) {
    dst.clone_from(src);
}

/// Ticks of [`REPEAT`] × (restore, update, drain) and of [`REPEAT`] × restore.
#[inline(never)]
fn time_update<const V: usize>(
    ticks: &Ticks,
    m: &mut TableMonitorOf<V>,
    saved: &TableMonitorOf<V>,
    s: &Sample,
) -> (u64, u64)
where
    TableMonitorOf<V>: TableUpdate,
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

/// Times every sample of `trace` (trace number `index`) alone, starting from the fresh monitor
/// `m`; `saved` is scratch space for the state before each sample. Leaves `m` after the last
/// sample.
#[inline(never)]
pub fn time_trace<const V: usize>(
    ticks: &Ticks,
    cal: &Calibration,
    index: usize,
    trace: &'static Trace,
    m: &mut TableMonitorOf<V>,
    saved: &mut TableMonitorOf<V>,
) -> TraceCosts
where
    TableMonitorOf<V>: TableUpdate,
{
    let mut out = TraceCosts::default();
    let rect = (index == RECT.trace).then(|| Transform::new(&trace.mounting));
    let mut base = BaselineCosts::default();
    // The verdict check at the smaller friction coefficient (not timed).
    let u_check = baselines::cwc_face_matrix(RECT.l, RECT.w, RECT.check_mu);
    restore(saved, m);
    for i in 0..trace.len() {
        let Some(s) = trace.sample(i) else { break };
        let (full, empty) = time_update(ticks, m, saved, &s);
        let cost = cal.per_repeat(full, empty, REPEAT);
        restore(m, saved);
        let before = m.state();
        let status = m.update_out_of_line(s);
        while m.pop_event().is_some() {}
        restore(saved, m);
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
