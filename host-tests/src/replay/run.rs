//! The run loop: the exact model's per-sample verdict, and the firmware's monitor (with the
//! tables, and again with the exact model as its slip limit) over the same samples.

use super::{InputFrame, Replay, ReplayOptions, to_ground};
use crate::trace::TraceSample;
use serde::Serialize;
use soleguard::limit_table::builder::Budget;
use soleguard::monitor::{ContactThresholds, SensorLimits};
use soleguard::{
    Config, Contact, ContactError, Monitor, Mounting, PressureLaw, Sample, SlipLimit, State, Wrench,
};
use soleguard_logs::mounting::mounting_f32;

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

/// The exact model's verdict on one ground-reaction wrench. Every sample gets a state: an error
/// from the model (or a wrench that overflowed to ±inf in the frame transform) is
/// [`ExactState::OutOfRange`], never a fallback that could hide a slip.
pub fn judge_exact(opts: &ReplayOptions, t: f64, g: &Wrench) -> Record {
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
    let f = [g.force[0], g.force[1]];
    let ut = libm::hypot(f[0], f[1]) / (opts.mu * fz);
    rec.u_translational = ut.is_finite().then_some(ut);
    // A finite wrench whose ZMP overflows (|M| / Fz beyond f64) has its ZMP beyond any sole.
    let Some(zmp) = g.zmp() else {
        rec.exact = ExactState::Tipping;
        return rec;
    };
    rec.zmp = Some(zmp);
    if opts.sole.tip_margin(zmp) <= 0.0 {
        rec.exact = ExactState::Tipping;
        return rec;
    }
    let u = Contact::new(opts.sole, opts.mu, fz, zmp, PressureLaw::Clipped)
        .and_then(|c| c.utilization(f, g.moment[2]));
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
    rec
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

/// Runs the monitor with the chosen slip limit (see [`attach_monitor`]).
pub fn attach_monitor_with(
    replay: &mut Replay,
    samples: &[TraceSample],
    choice: LimitChoice,
) -> Result<(), String> {
    let sole = replay.options.sole;
    if choice == LimitChoice::Exact {
        return attach_monitor(
            replay,
            samples,
            soleguard::ExactLimit::new(sole),
            "exact limit",
        );
    }
    if let Some(t) = soleguard::tables::shipped_for(sole) {
        attach_monitor(replay, samples, t, "tables")?;
        return attach_exact_comparison(replay, samples);
    }
    let budget = runtime_budget();
    let dir = crate::table_cache::cache_dir();
    let name = crate::table_cache::cache_file_name(sole, &budget);
    if !dir.join(&name).exists() {
        eprintln!(
            "no shipped table for {sole:?}: building and certifying one (takes ~30 s; cached \
             as {})",
            dir.join(&name).display()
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
    attach_monitor(replay, samples, table, "run-time table")?;
    attach_exact_comparison(replay, samples)
}

/// The budget of the replay's run-time tables: 1.5× the shipped rectangle's error budget, a
/// 0.3 guard.
pub fn runtime_budget() -> Budget {
    Budget {
        max_error: 1.5 * soleguard::tables::RECT_PAPER_MAX_ERROR as f64,
        guard_fraction: 0.3,
        ..Budget::default()
    }
}

/// Runs the monitor a second time with the exact model as its slip limit (same configuration,
/// same samples) and keeps its verdicts in [`Replay::exact_monitor`], the reference the table
/// monitor ([`Replay::monitor`]) is compared with.
pub fn attach_exact_comparison(replay: &mut Replay, samples: &[TraceSample]) -> Result<(), String> {
    let limit = soleguard::ExactLimit::new(replay.options.sole);
    replay.exact_monitor = Some(run_monitor(replay, samples, limit)?);
    Ok(())
}

/// The monitor configuration the replay uses (see [`attach_monitor`]).
pub(super) fn monitor_config<L>(o: &ReplayOptions, limit: L) -> Config<L> {
    let (mounting, sensor) = match &o.frame {
        InputFrame::Sensor(m) => (*m, SensorLimits::default()),
        InputFrame::Ground { .. } => (
            Mounting::aligned(0.0),
            SensorLimits {
                force_max: [1.0e6; 3],
                moment_max: [1.0e6; 3],
                ..SensorLimits::default()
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

/// Runs the firmware's monitor (`soleguard::Monitor` with the slip limit `limit`, normally the
/// build-time tables) over the same samples, exactly as the firmware would, and attaches its
/// verdicts. Sensor-frame traces go in as they are with their mounting (and the paper's Mini45
/// full scale); ground-frame data, already mapped and moved to the sole centre, go in through an
/// aligned zero-height mounting with no full-scale limit. The contact threshold is `fz_min` to
/// enter and `fz_min / 2` to leave.
pub fn attach_monitor<L: SlipLimit>(
    replay: &mut Replay,
    samples: &[TraceSample],
    limit: L,
    limit_name: &str,
) -> Result<(), String> {
    replay.monitor = Some(run_monitor(replay, samples, limit)?);
    replay.monitor_limit = limit_name.to_string();
    replay.exact_monitor = None;
    Ok(())
}

/// The monitor's per-sample verdicts with slip limit `limit` (see [`attach_monitor`]).
fn run_monitor<L: SlipLimit>(
    replay: &Replay,
    samples: &[TraceSample],
    limit: L,
) -> Result<Vec<MonitorRecord>, String> {
    let o = &replay.options;
    let aligned = Mounting::aligned(0.0);
    let mut monitor: soleguard::PolygonMonitor<L> = Monitor::new(monitor_config(o, limit))
        .map_err(|e| format!("monitor configuration: {e:?}"))?;
    let mut out = Vec::with_capacity(samples.len());
    for (s, r) in samples.iter().zip(&replay.records) {
        let input = match o.frame {
            InputFrame::Sensor(_) => s.wrench,
            InputFrame::Ground { .. } => aligned.sensor_reading(&r.ground),
        };
        let wrench = Wrench::new(
            input.force.map(|x| x as f32),
            input.moment.map(|x| x as f32),
        );
        let t_us = (s.t * 1e6).round();
        let status = monitor.update(Sample {
            t: t_us.rem_euclid(4_294_967_296.0) as u32,
            wrench,
            saturated: false,
        });
        monitor.drain_events().for_each(drop);
        out.push(MonitorRecord {
            state: format!("{:?}", status.state),
            slipping: matches!(status.state, State::Slipping(_)),
            tipping: status.state == State::Tipping,
            u: status.utilization as f64,
            mu_required: status.mu_required as f64,
            table_slip: (status.state.in_contact() && status.coupled)
                .then_some(status.utilization >= 1.0),
        });
    }
    Ok(out)
}

/// Relative slack for "the tables' `u` is below the exact `u`": `u_table < (1 − 1e-6) u_exact`
/// (rounding of the `f32` results).
pub const UNDER_EXACT_SLACK: f64 = 1e-6;

/// How the table monitor compares with the exact-limit monitor, sample by sample.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Comparison {
    /// Samples whose states differ (slip kind included).
    pub disagreements: usize,
    /// Samples where the table monitor's `u` is below the exact-limit monitor's (beyond
    /// [`UNDER_EXACT_SLACK`]).
    pub under_exact: usize,
    /// Samples where the exact-limit monitor is `Slipping` and the table monitor is not.
    pub missed_slip: usize,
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

impl Replay {
    /// Runs the exact model over the trace (the monitor is attached separately). Times must
    /// increase, by at least 1 µs per sample, as [`crate::trace::read_trace`] ensures.
    pub fn exact(samples: &[TraceSample], options: ReplayOptions) -> Self {
        Self::exact_with_progress(samples, options, |_| {})
    }

    /// [`Self::exact`], calling `tick(k)` after every `k` samples judged (for a progress bar).
    pub fn exact_with_progress(
        samples: &[TraceSample],
        options: ReplayOptions,
        mut tick: impl FnMut(u64),
    ) -> Self {
        let (ground, stances) = to_ground(samples, &options.frame, options.fz_min);
        let mut records = Vec::with_capacity(samples.len());
        for (i, (s, g)) in samples.iter().zip(&ground).enumerate() {
            records.push(judge_exact(&options, s.t, g));
            if i % 256 == 255 {
                tick(256);
            }
        }
        tick((samples.len() % 256) as u64);
        Replay {
            options,
            stances,
            records,
            monitor: None,
            monitor_limit: String::new(),
            exact_monitor: None,
        }
    }
}
