//! The run loop: the exact model's per-sample verdict, and the firmware's monitor (with the
//! tables, and again with the exact model as its slip limit) over the same samples, streamed.
//!
//! A reader thread turns samples into ground wrenches in batches; worker threads (one per core)
//! judge each batch with the exact model and record the slip-limit query the exact-limit
//! monitor will ask for each sample ([`RecordingLimit`]); the calling thread takes the batches
//! back in order and runs the stateful monitors, answering the exact-limit monitor's queries
//! from the recorded answers ([`ReplayedLimit`]: the same query, bit for bit, gets the same
//! answer; any other is computed on the spot). The results equal a sequential run's; memory is
//! a few batches, whatever the recording's length.

use super::stances::{Stance, StanceScanner};
use super::{ReplayOptions, Source};
use serde::Serialize;
use soleguard::monitor::{ContactThresholds, SensorRange};
use soleguard::slip_limit::SlipQuery;
use soleguard::{
    Config, Contact, ContactError, ExactLimit, Mounting, PolygonMonitor, PressureLaw, Sample,
    SlipLimit, State, Status, Wrench,
};
use soleguard_gen::builder::Budget;
use soleguard_logs::mounting::mounting_f32;
use std::cell::{Cell, RefCell};
use std::collections::BTreeMap;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};

/// The exact model's verdict on one sample (no debounce, no hysteresis).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub enum ExactState {
    /// `Fz ≤ fz_min`.
    NoContact,
    /// In contact, ZMP strictly inside, `u ≤ 1`.
    Stable,
    /// ZMP on or outside the sole boundary (Eq. 5).
    Tipping,
    /// `u > 1`: the tangential wrench is outside the limit surface (Sect. 2.4).
    Slipping,
    /// In contact, but the exact model cannot judge the sample: it returned an error (e.g. a
    /// value beyond its range) or the wrench overflowed in the frame transform. The error is in
    /// [`Record::model_error`].
    OutOfRange,
    /// In contact with the ZMP inside, but the exact model was not run (`--no-exact`).
    NotJudged,
}

impl ExactState {
    /// Every state, in the order of [`Self::index`].
    pub const ALL: [ExactState; 6] = [
        ExactState::NoContact,
        ExactState::Stable,
        ExactState::Tipping,
        ExactState::Slipping,
        ExactState::OutOfRange,
        ExactState::NotJudged,
    ];

    /// The state's place in [`Self::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One replayed sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// Time (s).
    pub t: f64,
    /// Ground-reaction wrench on the foot about the sole centre, sole axes (N, N·m).
    pub ground: Wrench,
    /// ZMP (m) when in contact.
    pub zmp: Option<[f64; 2]>,
    /// Exact state.
    pub exact: ExactState,
    /// Exact utilization `u` when defined (contact, ZMP inside).
    pub u: Option<f64>,
    /// Translational utilization `|F|/(μFz)` when in contact (and finite).
    pub u_translational: Option<f64>,
    /// Why the exact model could not judge the sample ([`ExactState::OutOfRange`]).
    pub model_error: Option<ContactError>,
}

/// What the firmware's monitor said about one sample.
#[derive(Clone, Debug, PartialEq)]
pub struct MonitorRecord {
    /// Debounced state, as its `Debug` text (`Stable`, `Slipping(Rotational)`, …).
    pub state: String,
    /// `true` for a slipping state.
    pub slipping: bool,
    /// `true` for the tipping state.
    pub tipping: bool,
    /// Utilization `u` from the tables.
    pub u: f64,
    /// Friction coefficient required, from the tables.
    pub mu_required: f64,
    /// The table's instantaneous slip verdict (`u > 1`) when it could judge the sample.
    pub table_slip: Option<bool>,
}

impl MonitorRecord {
    /// The record of one monitor status.
    pub fn of(status: &Status) -> Self {
        MonitorRecord {
            state: format!("{:?}", status.state),
            slipping: matches!(status.state, State::Slipping(_)),
            tipping: status.state == State::Tipping,
            u: status.utilization as f64,
            mu_required: status.mu_required as f64,
            table_slip: (status.state.in_contact() && status.coupled)
                .then_some(status.utilization >= 1.0),
        }
    }
}

/// What the geometry alone says about one ground-reaction wrench: no contact, a non-finite
/// wrench, the ZMP off the sole; else [`ExactState::NotJudged`] with the ZMP and `|F|/(μFz)`.
pub fn judge_geometry(opts: &ReplayOptions, t: f64, g: &Wrench) -> Record {
    let fz = g.force[2];
    let mut rec = Record {
        t,
        ground: *g,
        zmp: None,
        exact: ExactState::NoContact,
        u: None,
        u_translational: None,
        model_error: None,
    };
    if fz.is_nan() || fz <= opts.fz_min {
        return rec;
    }
    if !g.is_finite() {
        rec.exact = ExactState::OutOfRange;
        rec.model_error = Some(ContactError::NonFinite);
        return rec;
    }
    let ut = libm::hypot(g.force[0], g.force[1]) / (opts.mu * fz);
    rec.u_translational = ut.is_finite().then_some(ut);
    // A finite wrench whose ZMP overflows (|M| / Fz beyond f64) has its ZMP beyond any sole.
    let Some(zmp) = g.zmp() else {
        rec.exact = ExactState::Tipping;
        return rec;
    };
    rec.zmp = Some(zmp);
    rec.exact = if opts.sole.tip_margin(zmp) <= 0.0 {
        ExactState::Tipping
    } else {
        ExactState::NotJudged
    };
    rec
}

/// The exact model's verdict on one ground-reaction wrench. Every sample gets a state: an error
/// from the model (or a wrench that overflowed to ±inf in the frame transform) is
/// [`ExactState::OutOfRange`], never a fallback that could hide a slip.
pub fn judge_exact(opts: &ReplayOptions, t: f64, g: &Wrench) -> Record {
    let mut rec = judge_geometry(opts, t, g);
    let Some(zmp) = rec.zmp.filter(|_| rec.exact == ExactState::NotJudged) else {
        return rec;
    };
    let u = Contact::new(opts.sole, opts.mu, g.force[2], zmp, PressureLaw::Clipped)
        .and_then(|c| c.utilization([g.force[0], g.force[1]], g.moment[2]));
    set_exact(&mut rec, u);
    rec
}

/// The exact state and `u` of a record from the exact model's answer.
fn set_exact(rec: &mut Record, u: Result<f64, ContactError>) {
    match u {
        Ok(u) if u.is_finite() => {
            rec.u = Some(u);
            rec.exact = if u > 1.0 {
                ExactState::Slipping
            } else {
                ExactState::Stable
            };
        }
        Ok(_) => {
            rec.exact = ExactState::OutOfRange;
            rec.model_error = Some(ContactError::NonFinite);
        }
        Err(e) => {
            rec.exact = ExactState::OutOfRange;
            rec.model_error = Some(e);
        }
    }
}

/// Bounds `[lo, hi]` of the exact model's `u` for the ground wrench `g` on `contact`, from two
/// facts of the limit set (the friction wrenches the sole can give, of which `u` is the gauge):
/// it lies in the cylinder `|F| ≤ μ Fz` (so `u ≥ |F| / (μ Fz)`), and it is convex and holds the
/// pure translations (`|F| = μ Fz`, no moment about the ZMP) and the pure rotations about the
/// ZMP (`±A`, from [`Contact::friction_at_cor`]), so it holds their convex hull, whose gauge
/// `|k| + |F − k F_A| / (μ Fz)` with `k = τ / τ_A` is `hi ≥ u` (`τ` the moment about the ZMP).
/// Both are widened by 1e-9 relative (the model's own rounding). `None` where the rotation's
/// moment is not a usable number. Costs a fraction of `u` itself (one friction integral, no
/// root finding: 0.4 µs against 25 µs measured).
pub fn exact_bounds(contact: &Contact, g: &Wrench, zmp: [f64; 2]) -> Option<(f64, f64)> {
    let (f, mz) = ([g.force[0], g.force[1]], g.moment[2]);
    let mufz = contact.mu() * contact.fz();
    let about_zmp = |fx: f64, fy: f64, mz: f64| mz - (zmp[0] * fy - zmp[1] * fx);
    let a = contact.friction_at_cor(zmp, soleguard::Spin::Ccw);
    let tau_a = about_zmp(a.fx, a.fy, a.mz);
    if !(tau_a.is_finite() && tau_a.abs() > 0.0 && mufz > 0.0) {
        return None;
    }
    let k = about_zmp(f[0], f[1], mz) / tau_a;
    let hi = k.abs() + libm::hypot(f[0] - k * a.fx, f[1] - k * a.fy) / mufz;
    let lo = libm::hypot(f[0], f[1]) / mufz;
    (hi.is_finite() && lo.is_finite()).then_some((lo * (1.0 - 1e-9), hi * (1.0 + 1e-9) + 1e-300))
}

/// Which slip limit the monitor runs with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitChoice {
    /// The firmware's tables: the shipped one for the sole's shape, or one built and certified
    /// at run time on the shipped grid for another rectangle aspect ratio.
    Tables,
    /// The exact model (`soleguard::ExactLimit`).
    Exact,
}

/// The budget of the replay's run-time tables: no accuracy ceiling. A run-time table is
/// conservative by construction whatever its accuracy, so a user's sole gets a table rather than
/// a refusal; its measured error is in the build's certificate and message.
pub fn runtime_budget() -> Budget {
    Budget {
        max_error: f64::INFINITY,
        beyond_max_error: f64::INFINITY,
        ..Budget::default()
    }
}

/// The firmware's table for `sole` and what to call it: the shipped one (`tables`), or one built
/// and certified at run time and cached on disk (`run-time table`); building says so on stderr.
pub fn table_for(
    sole: soleguard::Sole,
) -> Result<(soleguard::LimitTable<'static>, &'static str), String> {
    if let Some(t) = soleguard::tables::shipped_for(sole) {
        return Ok((t, "tables"));
    }
    let budget = runtime_budget();
    let dir = crate::table_cache::cache_dir();
    let name = crate::table_cache::cache_file_name(sole, &budget);
    if !dir.as_ref().is_ok_and(|d| d.join(&name).exists()) {
        eprintln!(
            "no shipped table for {sole:?}: building, certifying and validating one (minutes for a \
             polygon; the time it took and where it is cached follow)"
        );
    }
    let (built, notes) = crate::table_cache::table_for(sole, &budget, &dir);
    for n in notes {
        eprintln!("table cache: {n}");
    }
    let cached = built
        .map_err(|(e, _)| format!("no certified table for {sole:?}: {e} (try --limit exact)"))?;
    let table: &'static soleguard::limit_table::Table<'static> = Box::leak(Box::new(cached.table));
    let table = soleguard::LimitTable::for_sole(table, sole).map_err(|e| format!("{e:?}"))?;
    Ok((table, "run-time table"))
}

/// The monitor configuration the replay uses. Sensor-frame traces go in as they are with their
/// mounting (and the paper's Mini45 full scale); ground-frame data, already mapped and moved to
/// the sole centre, go in through an aligned zero-height mounting with no full-scale limit. The
/// contact threshold is `fz_min` to enter and `fz_min / 2` to leave.
pub(super) fn monitor_config<L>(o: &ReplayOptions, limit: L) -> Config<L> {
    let (mounting, sensor) = match &o.frame {
        super::InputFrame::Sensor(m) => (*m, SensorRange::default()),
        super::InputFrame::Ground { .. } => (
            Mounting::aligned(0.0),
            SensorRange {
                force_max: [1.0e6; 3],
                moment_max: [1.0e6; 3],
                ..SensorRange::default()
            },
        ),
    };
    let mut config = Config::new(
        limit,
        o.sole.cast::<f32>(),
        o.mu as f32,
        mounting_f32(&mounting),
    );
    config.contact = ContactThresholds {
        fz_enter: o.fz_min as f32,
        fz_leave: (o.fz_min / 2.0) as f32,
        ..ContactThresholds::default()
    };
    config.sensor = sensor;
    config
}

/// A slip-limit query and the exact model's answer to it.
type Answer = (SlipQuery, Option<f32>);

/// `true` when two queries are the same bit for bit.
fn same_query(a: &SlipQuery, b: &SlipQuery) -> bool {
    let bits =
        |q: &SlipQuery| [q.zmp[0], q.zmp[1], q.force[0], q.force[1], q.mz, q.fz].map(f32::to_bits);
    bits(a) == bits(b)
}

/// The exact limit, remembering the last query asked and its answer (a worker's monitor).
struct RecordingLimit {
    exact: ExactLimit,
    last: RefCell<Option<Answer>>,
}

impl SlipLimit for RecordingLimit {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        let answer = self.exact.mu_required(q);
        *self.last.borrow_mut() = Some((*q, answer));
        answer
    }
}

/// The exact limit answering from a recorded answer when the query is the recorded one, bit for
/// bit, and by the exact model otherwise.
pub(super) struct ReplayedLimit {
    exact: ExactLimit,
    next: Cell<Option<Answer>>,
    /// Queries that were not recorded and were computed on the spot.
    pub misses: Cell<u64>,
}

impl ReplayedLimit {
    fn new(sole: soleguard::Sole) -> Self {
        ReplayedLimit {
            exact: ExactLimit::new(sole),
            next: Cell::new(None),
            misses: Cell::new(0),
        }
    }
}

impl SlipLimit for ReplayedLimit {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        match self.next.take() {
            Some((recorded, answer)) if same_query(&recorded, q) => answer,
            _ => {
                self.misses.set(self.misses.get() + 1);
                self.exact.mu_required(q)
            }
        }
    }
}

/// One sample as the run loop hands it on: time, the ground wrench, the monitors' verdicts.
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// 0-based sample index.
    pub index: usize,
    /// The duration the sample stands for (s): the step to the next sample, the last one
    /// repeating the previous step.
    pub dt: f64,
    /// The stance whose samples include this one.
    pub stance: Option<usize>,
    /// The wrench as read (input frame and units).
    pub input: Wrench,
    /// The exact model's verdict (or the geometry's alone with `--no-exact`).
    pub record: Record,
    /// The monitor with its slip limit (the tables, or the exact limit with `--limit exact`).
    pub monitor: Option<Status>,
    /// The same monitor with the exact limit, when the monitor above runs on tables.
    pub exact_monitor: Option<Status>,
}

/// Something that takes the replay's rows one by one (a summary, a CSV writer, a plot).
pub trait RowSink {
    /// Takes the next row.
    fn row(&mut self, row: &Row) -> Result<(), String>;

    /// Takes the next stance, just before its first row.
    fn stance(&mut self, _stance: &Stance) -> Result<(), String> {
        Ok(())
    }
}

/// Hands each row to every sink in turn.
pub struct Fan<'a>(pub Vec<&'a mut dyn RowSink>);

impl RowSink for Fan<'_> {
    fn row(&mut self, row: &Row) -> Result<(), String> {
        for s in self.0.iter_mut() {
            s.row(row)?;
        }
        Ok(())
    }

    fn stance(&mut self, stance: &Stance) -> Result<(), String> {
        for s in self.0.iter_mut() {
            s.stance(stance)?;
        }
        Ok(())
    }
}

/// The monitors a run has, and whether the exact model judges every sample.
pub struct RunSpec<L> {
    /// The monitor's slip limit and its name, or `None` for the exact model alone.
    pub monitor: Option<(MonitorLimit<L>, String)>,
    /// Judge every sample with the exact model (and, with tables, run the exact-limit monitor).
    pub exact: bool,
    /// Only the summary takes the rows (no per-sample output): the exact model's `u` is then
    /// computed only where it can change the summary ([`judge_decisive`]); elsewhere the sample's
    /// exact state is decided by bounds ([`exact_bounds`]) and its `u` left out (`None`).
    pub summary_only: bool,
}

/// The slip limit of the run's monitor.
pub enum MonitorLimit<L> {
    /// A table (or any other limit under test), compared with the exact-limit monitor.
    Table(L),
    /// The exact model.
    Exact,
}

/// Samples per batch handed between threads.
const BATCH: usize = 2048;

/// One sample on its way: read and placed by the reader, judged by a worker.
#[derive(Clone)]
struct Item {
    stance: Option<usize>,
    /// The stance, on the first sample of it.
    starts: Option<Arc<Stance>>,
    input: Wrench,
    sample: Sample,
    record: Record,
    answer: Option<Answer>,
}

type Batch = (usize, Result<Vec<Item>, String>);

/// The monitor's sample of a ground wrench: the sensor reading as read (sensor frame), else the
/// placed ground wrench through the aligned mounting; times in whole µs, wrapping.
fn monitor_sample(o: &ReplayOptions, t: f64, input: &Wrench, ground: &Wrench) -> Sample {
    let w = match o.frame {
        super::InputFrame::Sensor(_) => *input,
        super::InputFrame::Ground { .. } => Mounting::aligned(0.0).sensor_reading(ground),
    };
    let t_us = (t * 1e6).round();
    Sample {
        t: t_us.rem_euclid(4_294_967_296.0) as u32,
        wrench: Wrench::new(w.force.map(|x| x as f32), w.moment.map(|x| x as f32)),
        saturated: false,
    }
}

/// Reads `source` once to find its stances ([`StanceScanner`]) and sends each as soon as it is
/// settled; stops early when the run no longer takes them. A read error is sent on as it is:
/// the run stops there, before judging a sample whose stance is not settled.
fn scan_stances(source: &Source, o: &ReplayOptions, out: SyncSender<Result<Stance, String>>) {
    let samples = match source.open() {
        Ok(s) => s,
        Err(e) => {
            let _ = out.send(Err(e));
            return;
        }
    };
    let mut scanner = StanceScanner::new(o.frame, o.fz_min);
    for s in samples {
        let s = match s {
            Ok(s) => s,
            Err(e) => {
                let _ = out.send(Err(e));
                return;
            }
        };
        scanner.push(s.t, &o.frame.unplaced(&s.wrench));
        for st in scanner.settled() {
            if out.send(Ok(st)).is_err() {
                return;
            }
        }
    }
    for st in scanner.finish() {
        if out.send(Ok(st)).is_err() {
            return;
        }
    }
}

/// Reads `source`, places each sample's sole by its stance (from `stances`, the concurrent
/// stance scan, in order) and sends batches.
fn read_batches(
    source: &Source,
    o: &ReplayOptions,
    stances: Receiver<Result<Stance, String>>,
    out: SyncSender<Batch>,
) {
    let mut samples = match source.open() {
        Ok(s) => s,
        Err(e) => {
            let _ = out.send((0, Err(e)));
            return;
        }
    };
    let mut current: Option<Arc<Stance>> = None;
    let mut no_more = false;
    let mut i = 0;
    let mut number = 0;
    loop {
        let mut batch = Vec::with_capacity(BATCH);
        let mut failed = None;
        for s in samples.by_ref().take(BATCH) {
            let s = match s {
                Ok(s) => s,
                Err(e) => {
                    failed = Some(e);
                    break;
                }
            };
            let mut starts = None;
            while !no_more && current.as_ref().is_none_or(|st| i >= st.samples.end) {
                match stances.recv() {
                    Ok(Ok(st)) => {
                        let st = Arc::new(st);
                        starts = Some(Arc::clone(&st));
                        current = Some(st);
                    }
                    Ok(Err(e)) => {
                        failed = Some(e);
                        break;
                    }
                    Err(_) => {
                        no_more = true;
                        current = None;
                    }
                }
            }
            if failed.is_some() {
                break;
            }
            let stance = current.as_deref().filter(|st| st.samples.contains(&i));
            let ground = o.frame.place(&o.frame.unplaced(&s.wrench), s.t, stance);
            batch.push(Item {
                stance: stance.map(|st| st.index),
                starts: starts.filter(|st| st.samples.contains(&i)),
                input: s.wrench,
                sample: monitor_sample(o, s.t, &s.wrench, &ground),
                record: judge_geometry(o, s.t, &ground),
                answer: None,
            });
            i += 1;
        }
        let last = batch.len() < BATCH || failed.is_some();
        if !batch.is_empty() {
            if out.send((number, Ok(batch))).is_err() {
                return;
            }
            // Batches are numbered without gaps: the run takes them back in that order.
            number += 1;
        }
        if let Some(e) = failed {
            let _ = out.send((number, Err(e)));
            return;
        }
        if last {
            return;
        }
    }
}

/// Judges a batch with the exact model and records the exact-limit monitor's queries. The
/// worker's monitor starts fresh per batch and enters contact at the leave threshold, so it asks
/// at every sample the run's monitor can ask at.
fn judge_batch(o: &ReplayOptions, items: &mut [Item], record_queries: bool, summary_only: bool) {
    let mut monitor = record_queries.then(|| {
        let mut config = monitor_config(
            o,
            RecordingLimit {
                exact: ExactLimit::new(o.sole),
                last: RefCell::new(None),
            },
        );
        config.contact.fz_enter = config.contact.fz_leave;
        PolygonMonitor::<RecordingLimit>::new(config).ok()
    });
    if summary_only {
        judge_decisive(o, items);
    }
    for it in items.iter_mut() {
        if !summary_only {
            it.record = judge_exact(o, it.record.t, &it.record.ground);
        }
        if let Some(Some(m)) = monitor.as_mut() {
            m.update(it.sample);
            m.drain_events().for_each(drop);
            it.answer = m.limit().last.borrow_mut().take();
        }
    }
}

/// The exact model's verdicts on a batch for a summary: every sample gets its exact state, and
/// its `u` wherever it can be a maximum. Misses nothing the summary reports:
/// - a sample whose bounds ([`exact_bounds`]) have `hi ≤ 1` is `Stable`, `lo > 1` `Slipping`;
///   the others are judged by the exact model;
/// - within the batch, per stance (and for the samples of no stance), the samples are taken
///   by decreasing `hi` and judged while `hi` is at least the largest exact `u` found so far:
///   a sample left out has `u ≤ hi <` a judged sample's `u` of the same stance, so it is no
///   maximum of its stance nor of the recording (maxima are strict: the first largest wins).
fn judge_decisive(o: &ReplayOptions, items: &mut [Item]) {
    struct Open {
        k: usize,
        contact: Contact,
        hi: f64,
    }
    let mut open: Vec<Open> = Vec::new();
    for (k, it) in items.iter_mut().enumerate() {
        let rec = &mut it.record;
        let Some(zmp) = rec.zmp.filter(|_| rec.exact == ExactState::NotJudged) else {
            continue;
        };
        let g = rec.ground;
        let contact = match Contact::new(o.sole, o.mu, g.force[2], zmp, PressureLaw::Clipped) {
            Ok(c) => c,
            Err(_) => {
                *rec = judge_exact(o, rec.t, &g);
                continue;
            }
        };
        match exact_bounds(&contact, &g, zmp) {
            Some((lo, hi)) if hi <= 1.0 || lo > 1.0 => {
                rec.exact = if lo > 1.0 {
                    ExactState::Slipping
                } else {
                    ExactState::Stable
                };
                open.push(Open { k, contact, hi });
            }
            // The exact model on the contact already fitted: the same numbers as
            // `judge_exact` (the same `Contact::new` inputs), without fitting it twice.
            _ => set_exact(
                rec,
                contact.utilization([g.force[0], g.force[1]], g.moment[2]),
            ),
        }
    }
    // Per stance: the largest exact u already known, then the open samples by decreasing hi.
    let mut best: BTreeMap<Option<usize>, f64> = BTreeMap::new();
    for it in items.iter() {
        if let Some(u) = it.record.u {
            let b = best.entry(it.stance).or_insert(f64::NEG_INFINITY);
            *b = b.max(u);
        }
    }
    open.sort_by(|a, b| b.hi.total_cmp(&a.hi));
    for x in open {
        let it = &mut items[x.k];
        let b = best.entry(it.stance).or_insert(f64::NEG_INFINITY);
        if x.hi < *b {
            continue;
        }
        let g = it.record.ground;
        set_exact(
            &mut it.record,
            x.contact.utilization([g.force[0], g.force[1]], g.moment[2]),
        );
        if let Some(u) = it.record.u {
            *b = b.max(u);
        }
    }
}

/// Runs the replay over `source` (read twice at once: by a stance scan running ahead, and by the
/// run itself), handing every stance and row in order to `sink`; `progress(k)` is called after
/// every `k` samples. Memory stays flat in the recording's length and its number of stances.
pub fn run<L: SlipLimit>(
    source: &Source,
    o: &ReplayOptions,
    spec: RunSpec<L>,
    sink: &mut dyn RowSink,
    progress: &dyn Fn(u64),
) -> Result<RunStats, String> {
    let mut table: Option<PolygonMonitor<L>> = None;
    let mut exact_monitor: Option<PolygonMonitor<ReplayedLimit>> = None;
    let config_error = |e| format!("monitor configuration: {e:?}");
    match spec.monitor {
        None => {}
        Some((MonitorLimit::Table(l), _)) => {
            table = Some(PolygonMonitor::new(monitor_config(o, l)).map_err(config_error)?);
            if spec.exact {
                exact_monitor = Some(
                    PolygonMonitor::new(monitor_config(o, ReplayedLimit::new(o.sole)))
                        .map_err(config_error)?,
                );
            }
        }
        Some((MonitorLimit::Exact, _)) => {
            exact_monitor = Some(
                PolygonMonitor::new(monitor_config(o, ReplayedLimit::new(o.sole)))
                    .map_err(config_error)?,
            );
        }
    }
    let record_queries = exact_monitor.is_some();
    let summary_only = spec.summary_only;
    let workers = if spec.exact {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        0
    };
    let mut stats = RunStats::default();
    std::thread::scope(|scope| -> Result<(), String> {
        let (read_tx, read_rx) = sync_channel::<Batch>(2 * workers.max(1));
        let (stance_tx, stance_rx) = sync_channel::<Result<Stance, String>>(64);
        scope.spawn(move || scan_stances(source, o, stance_tx));
        scope.spawn(move || read_batches(source, o, stance_rx, read_tx));
        let judged: Receiver<Batch> = if workers == 0 {
            read_rx
        } else {
            let (tx, rx) = sync_channel::<Batch>(2 * workers);
            let shared = Arc::new(Mutex::new(read_rx));
            for _ in 0..workers {
                let (shared, tx) = (Arc::clone(&shared), tx.clone());
                scope.spawn(move || {
                    loop {
                        let next = match shared.lock() {
                            Ok(rx) => rx.recv(),
                            Err(_) => return,
                        };
                        let Ok((number, batch)) = next else { return };
                        let batch = batch.map(|mut items| {
                            judge_batch(o, &mut items, record_queries, summary_only);
                            items
                        });
                        if tx.send((number, batch)).is_err() {
                            return;
                        }
                    }
                });
            }
            drop(tx);
            rx
        };
        // Batches back in order; the previous row waits for the next sample's time (its dt).
        let mut waiting: BTreeMap<usize, Result<Vec<Item>, String>> = BTreeMap::new();
        let mut expected = 0;
        let mut previous: Option<(Row, Option<Arc<Stance>>)> = None;
        let mut index = 0;
        for (number, batch) in judged.iter() {
            waiting.insert(number, batch);
            while let Some(batch) = waiting.remove(&expected) {
                expected += 1;
                let items = batch?;
                progress(items.len() as u64);
                for it in items {
                    let monitor = table.as_mut().map(|m| {
                        let s = m.update(it.sample);
                        m.drain_events().for_each(drop);
                        s
                    });
                    let exact = exact_monitor.as_mut().map(|m| {
                        m.limit().next.set(it.answer);
                        let s = m.update(it.sample);
                        m.drain_events().for_each(drop);
                        s
                    });
                    let (monitor, exact_monitor) = match (table.is_some(), exact) {
                        (true, e) => (monitor, e),
                        (false, e) => (e, None),
                    };
                    let row = Row {
                        index,
                        dt: 0.0,
                        stance: it.stance,
                        input: it.input,
                        record: it.record,
                        monitor,
                        exact_monitor,
                    };
                    index += 1;
                    if let Some((mut p, starts)) = previous.take() {
                        p.dt = (row.record.t - p.record.t).max(0.0);
                        if let Some(st) = starts {
                            sink.stance(&st)?;
                        }
                        sink.row(&p)?;
                        stats.last_dt = p.dt;
                    }
                    previous = Some((row, it.starts));
                }
            }
        }
        // A batch that never came (its reader or worker ended early) is an error, never a
        // shorter run.
        if let Some((number, batch)) = waiting.into_iter().next() {
            batch?;
            return Err(format!(
                "internal: the samples before batch {number} were not judged"
            ));
        }
        if let Some((mut p, starts)) = previous.take() {
            p.dt = stats.last_dt;
            if let Some(st) = starts {
                sink.stance(&st)?;
            }
            sink.row(&p)?;
        }
        stats.samples = index;
        Ok(())
    })?;
    if let Some(m) = exact_monitor.as_ref() {
        stats.recomputed_queries = m.limit().misses.get();
    }
    Ok(stats)
}

/// What a run counted besides its rows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunStats {
    /// Samples run.
    pub samples: usize,
    /// The last step between samples (s).
    pub last_dt: f64,
    /// Exact-limit queries that were not recorded by a worker and were computed in order.
    pub recomputed_queries: u64,
}

/// Relative slack for "the tables' `u` is below the exact `u`": `u_table < (1 − 1e-6) u_exact`
/// (rounding of the `f32` results).
pub const UNDER_EXACT_SLACK: f64 = 1e-6;

/// How the table monitor compares with the exact-limit monitor, sample by sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Comparison {
    /// Samples whose states differ (slip kind included).
    pub disagreements: usize,
    /// Samples where the table monitor's `u` is below the exact-limit monitor's (beyond
    /// [`UNDER_EXACT_SLACK`]).
    pub under_exact: usize,
    /// Samples where the exact-limit monitor is `Slipping` and the table monitor is not.
    pub missed_slip: usize,
    /// The first sample below exact: time (s), the table's `u` and the exact `u`.
    pub first_under: Option<(f64, f64, f64)>,
}

impl Comparison {
    /// Adds one sample's two verdicts (`table` against the reference `exact`) at time `t`.
    pub fn add(&mut self, t: f64, table: &Status, exact: &Status) {
        self.disagreements += usize::from(table.state != exact.state);
        let (ut, ue) = (table.utilization as f64, exact.utilization as f64);
        if ut < (1.0 - UNDER_EXACT_SLACK) * ue {
            self.under_exact += 1;
            self.first_under.get_or_insert((t, ut, ue));
        }
        self.missed_slip += usize::from(
            matches!(exact.state, State::Slipping(_)) && !matches!(table.state, State::Slipping(_)),
        );
    }
}

/// Compares two monitors' per-sample verdicts (`table` against the reference `exact`).
pub fn compare(table: &[MonitorRecord], exact: &[MonitorRecord]) -> Comparison {
    let mut c = Comparison::default();
    for (t, e) in table.iter().zip(exact) {
        c.disagreements += usize::from(t.state != e.state);
        c.under_exact += usize::from(t.u < (1.0 - UNDER_EXACT_SLACK) * e.u);
        c.missed_slip += usize::from(e.slipping && !t.slipping);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::replay::InputFrame;
    use crate::trace::read_trace;

    /// The batched run with recorded exact-limit answers gives the sequential exact-limit
    /// monitor's statuses, sample for sample.
    #[test]
    fn replayed_answers_equal_a_sequential_exact_monitor() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let text = std::fs::read_to_string(root.join("traces/turn-fast-mu025.csv")).unwrap();
        let samples = read_trace(text.as_bytes()).unwrap();
        let mounting = std::fs::read_to_string(root.join("traces/turn-fast-mu025.mounting.toml"));
        let o = ReplayOptions {
            sole: soleguard::Sole::circle(0.12).unwrap(),
            mu: 0.25,
            frame: InputFrame::Sensor(
                soleguard_logs::mounting::parse_mounting(&mounting.unwrap()).unwrap(),
            ),
            fz_min: 20.0,
        };
        let source = Source::Memory(&samples);
        struct Keep(Vec<Status>);
        impl RowSink for Keep {
            fn row(&mut self, row: &Row) -> Result<(), String> {
                self.0.push(row.monitor.unwrap());
                Ok(())
            }
        }
        let mut kept = Keep(Vec::new());
        let spec = RunSpec::<ExactLimit> {
            monitor: Some((MonitorLimit::Exact, "exact limit".into())),
            exact: true,
            summary_only: false,
        };
        let stats = run(&source, &o, spec, &mut kept, &|_| {}).unwrap();
        let mut m =
            PolygonMonitor::<ExactLimit>::new(monitor_config(&o, ExactLimit::new(o.sole))).unwrap();
        let sequential: Vec<Status> = samples
            .iter()
            .map(|s| m.update(monitor_sample(&o, s.t, &s.wrench, &s.wrench)))
            .collect();
        assert_eq!(kept.0.len(), samples.len());
        assert!(kept.0 == sequential, "the batched run differs");
        assert!(
            kept.0.iter().any(|s| matches!(s.state, State::Slipping(_))),
            "the trace slips"
        );
        // Only batch starts can miss (a worker's monitor starts without history).
        let batches = samples.len().div_ceil(BATCH) as u64;
        assert!(stats.recomputed_queries <= batches, "{stats:?}");
    }
}
