//! Replays an F/T trace through the exact model (and, side by side, the firmware's monitor with its
//! tables) and summarises what happened: states over time, first slip and tip, peak utilization.
//!
//! With the tables, the monitor also runs a second time with the exact model as its slip limit
//! (`ExactLimit`, same configuration, same `f32` samples), so the two monitors differ only in the
//! slip limit: the summary counts every sample whose states differ and every sample where the
//! tables' `u` is below the exact one, including samples the tables do not cover (where the
//! monitor falls back to `|F|/(μFz)`).

use crate::trace::TraceSample;
use serde::Serialize;
use soleguard::limit_table::builder::Budget;
use soleguard::monitor::{ContactThresholds, SensorLimits};
use soleguard::{
    Config, ConfigError, Contact, ContactError, Monitor, Mounting, PressureLaw, Sample, SlipLimit,
    Sole, State, Wrench,
};
use soleguard_logs::mounting::mounting_f32;
pub use soleguard_logs::sole::parse_sole;
use std::collections::BTreeMap;

/// How the trace's columns relate to the sole frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InputFrame {
    /// Sensor readings (the wrench the leg exerts on the foot, sensor axes), turned into the
    /// ground reaction by the mounting (Eqs. 1–2).
    Sensor(Mounting),
    /// Already the ground-reaction wrench on the foot, as a force plate reports it: the columns are
    /// turned into sole axes by `axes` and the moments moved to the sole centre `origin`.
    Ground {
        /// Rotation input axes → sole axes (row-major).
        axes: [[f64; 3]; 3],
        /// Where the sole centre is, in sole axes relative to the data's origin (m), on `z = 0`.
        origin: Origin,
    },
}

/// The sole centre for ground-frame data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Origin {
    /// At this point `(x, y)` (m, sole axes, relative to the data origin).
    At([f64; 2]),
    /// The centre of the bounding box of the centre of pressure over the samples with
    /// `Fz` above a quarter of its peak (a foot on a force plate).
    Auto,
}

/// Parses `--axes` text like `y,-x,z`: sole x = input y, sole y = −input x, sole z = input z.
pub fn parse_axes(s: &str) -> Result<[[f64; 3]; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "`{s}`: expected three comma-separated axes like `y,-x,z`"
        ));
    }
    let mut q = [[0.0; 3]; 3];
    for (row, p) in parts.iter().enumerate() {
        let (sign, name) = match p.strip_prefix('-') {
            Some(n) => (-1.0, n),
            None => (1.0, p.strip_prefix('+').unwrap_or(p)),
        };
        let col = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return Err(format!("`{p}`: an axis is x, y or z with an optional sign")),
        };
        q[row][col] = sign;
    }
    let m = Mounting {
        rotation: q,
        ..Mounting::aligned(0.0)
    };
    m.validate()
        .map_err(|_| format!("`{s}` is not a right-handed set of axes"))?;
    Ok(q)
}

/// Replay settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayOptions {
    /// The sole.
    pub sole: Sole,
    /// Friction coefficient.
    pub mu: f64,
    /// Input frame.
    pub frame: InputFrame,
    /// Contact threshold: below this `Fz` (N) there is no contact.
    pub fz_min: f64,
}

impl ReplayOptions {
    /// Checks `mu`, `fz_min` and the monitor configuration they make (sole and mounting
    /// included) before any sample is judged; the error names the option.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.mu.is_finite() && self.mu > 0.0) {
            return Err(format!("--mu {:?}: must be a positive number", self.mu));
        }
        if !(self.fz_min.is_finite() && self.fz_min > 0.0) {
            return Err(format!(
                "--fz-min {:?}: must be a positive number of newtons",
                self.fz_min
            ));
        }
        monitor_config(self, soleguard::ExactLimit::new(self.sole))
            .validate()
            .map_err(|e| match e {
                ConfigError::Mu => format!(
                    "--mu {:?}: out of the monitor's range (f32, at least {})",
                    self.mu,
                    soleguard::monitor::config::MIN_MU
                ),
                ConfigError::Contact => format!(
                    "--fz-min {:?}: out of the monitor's range for a contact threshold",
                    self.fz_min
                ),
                ConfigError::Sole(_) | ConfigError::SoleSize => {
                    format!("--sole {:?}: out of the monitor's range ({e:?})", self.sole)
                }
                ConfigError::Mounting(_) | ConfigError::MountingRange => {
                    format!("mounting: out of the monitor's range ({e:?})")
                }
                _ => format!("monitor configuration: {e:?}"),
            })
    }
}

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

/// Turns trace rows into ground-reaction wrenches in the sole frame about the sole centre, and
/// says which origin was used for ground-frame data.
pub fn to_ground(samples: &[TraceSample], frame: &InputFrame) -> (Vec<Wrench>, Option<[f64; 2]>) {
    match frame {
        InputFrame::Sensor(m) => (
            samples
                .iter()
                .map(|s| m.ground_reaction(&s.wrench))
                .collect(),
            None,
        ),
        InputFrame::Ground { axes, origin } => {
            let rot = |v: [f64; 3]| soleguard::model::wrench::rotate(axes, v);
            let rotated: Vec<Wrench> = samples
                .iter()
                .map(|s| Wrench::new(rot(s.wrench.force), rot(s.wrench.moment)))
                .collect();
            let c = match origin {
                Origin::At(c) => *c,
                Origin::Auto => cop_centre(&rotated),
            };
            let r = [c[0], c[1], 0.0];
            let moved = rotated
                .iter()
                .map(|w| {
                    let rxf = soleguard::model::wrench::cross(r, w.force);
                    Wrench::new(
                        w.force,
                        [
                            w.moment[0] - rxf[0],
                            w.moment[1] - rxf[1],
                            w.moment[2] - rxf[2],
                        ],
                    )
                })
                .collect();
            (moved, Some(c))
        }
    }
}

/// Centre of the bounding box of the CoP over samples with `Fz > 0.25 max Fz` (m).
pub fn cop_centre(w: &[Wrench]) -> [f64; 2] {
    let peak = w.iter().map(|w| w.force[2]).fold(0.0, f64::max);
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in w
        .iter()
        .filter(|w| w.force[2] > 0.25 * peak && peak > 0.0)
        .filter_map(Wrench::zmp)
    {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if lo[0].is_finite() {
        [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0]
    } else {
        [0.0, 0.0]
    }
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

/// The yaw-moment limits `[Mz_min, Mz_max]` (N·m about `o`) friction can resist together with the
/// sample's tangential force, by the exact model (Sect. 2.4); `None` without contact or beyond it.
pub fn yaw_limits(opts: &ReplayOptions, r: &Record) -> Option<(f64, f64)> {
    let zmp = r.zmp?;
    if !matches!(r.exact, ExactState::Stable | ExactState::Slipping) {
        return None;
    }
    let g = &r.ground;
    let c = Contact::new(opts.sole, opts.mu, g.force[2], zmp, PressureLaw::Clipped).ok()?;
    let l = c.limits([g.force[0], g.force[1]]).ok()?;
    Some((l.mz_min, l.mz_max))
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
    let budget = Budget {
        max_error: 1.5 * soleguard::tables::RECT_PAPER_MAX_ERROR as f64,
        guard_fraction: 0.3,
        ..Budget::default()
    };
    if sole.vertices().is_some() {
        return Err(
            "no friction-limit table exists for polygon soles yet: use --limit exact".into(),
        );
    }
    eprintln!("no shipped table for {sole:?}: building and certifying one (takes ~30 s)");
    let owned = crate::table_build::build_for(sole, &budget)
        .map_err(|e| format!("no certified table for {sole:?}: {e:?} (try --limit exact)"))?;
    let view = owned.table();
    let table = soleguard::LimitTable::for_sole(&view, sole).map_err(|e| format!("{e:?}"))?;
    attach_monitor(replay, samples, table, "run-time table")?;
    attach_exact_comparison(replay, samples)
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
fn monitor_config<L>(o: &ReplayOptions, limit: L) -> Config<L> {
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

/// The summary `--json` prints (exactly these keys).
///
/// The first six describe the monitor with the chosen slip limit (`monitor_limit`); `table_*`
/// compare the table monitor with the same monitor run on the exact model (null when the tables
/// did not run, i.e. `--limit exact`); `exact_*` are the exact `f64` model's own per-sample
/// verdicts (no debounce, no hysteresis).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JsonSummary {
    /// Number of samples.
    pub samples: usize,
    /// Time (s) of the first slipping sample, or null.
    pub first_slip_s: Option<f64>,
    /// Time (s) of the first tipping sample, or null.
    pub first_tip_s: Option<f64>,
    /// Largest utilization `u`.
    pub max_utilization: f64,
    /// Largest friction coefficient required.
    pub max_mu_required: f64,
    /// Seconds spent in each state.
    pub seconds_in_state: BTreeMap<String, f64>,
    /// The monitor's slip limit: `tables`, `run-time table`, `exact limit` (or `none`: the
    /// exact model alone).
    pub monitor_limit: String,
    /// Samples whose table-monitor and exact-limit-monitor states differ (slip kind included),
    /// counting samples the tables do not cover.
    pub table_exact_disagreements: Option<usize>,
    /// Samples where the table monitor's `u` is below the exact-limit monitor's (relative slack
    /// [`UNDER_EXACT_SLACK`]): the tables under-report.
    pub table_under_exact_samples: Option<usize>,
    /// Samples where the exact-limit monitor is `Slipping` and the table monitor is not.
    pub table_missed_slip_samples: Option<usize>,
    /// The exact model's first slipping sample (s), or null.
    pub exact_first_slip_s: Option<f64>,
    /// The exact model's first tipping sample (s), or null.
    pub exact_first_tip_s: Option<f64>,
    /// The exact model's largest `u` over the loaded samples (`Fz > exact_loaded_above_fz_n`,
    /// ZMP strictly inside).
    pub exact_max_utilization: f64,
    /// The exact model's largest `μ_required = u μ` over the same samples.
    pub exact_max_mu_required: f64,
    /// The load threshold of the `exact_*` figures (N): the contact threshold `--fz-min`.
    pub exact_loaded_above_fz_n: f64,
    /// Loaded samples the exact model could not judge (an error from the model, e.g. a value
    /// beyond its range): state `OutOfRange`.
    pub exact_out_of_range_samples: usize,
}

/// Everything a replay found.
#[derive(Clone, Debug)]
pub struct Replay {
    /// The options used.
    pub options: ReplayOptions,
    /// The sole-centre origin used for ground-frame data.
    pub origin: Option<[f64; 2]>,
    /// Per-sample exact verdicts.
    pub records: Vec<Record>,
    /// Per-sample monitor verdicts, when the monitor ran.
    pub monitor: Option<Vec<MonitorRecord>>,
    /// Which slip limit the monitor ran with (e.g. `tables`, `exact`).
    pub monitor_limit: String,
    /// The same monitor's verdicts with the exact model as its slip limit, when [`Self::monitor`]
    /// ran with tables ([`attach_exact_comparison`]).
    pub exact_monitor: Option<Vec<MonitorRecord>>,
}

/// The duration each sample stands for (s): the step to the next sample, the last one repeating
/// the previous step.
pub fn sample_durations(t: &[f64]) -> Vec<f64> {
    let n = t.len();
    (0..n)
        .map(|i| {
            if i + 1 < n {
                (t[i + 1] - t[i]).max(0.0)
            } else if n >= 2 {
                (t[n - 1] - t[n - 2]).max(0.0)
            } else {
                0.0
            }
        })
        .collect()
}

/// Summary of the exact model's verdicts alone.
#[derive(Clone, Debug, PartialEq)]
pub struct ExactSummary {
    /// First slipping sample (s).
    pub first_slip_s: Option<f64>,
    /// First tipping sample (s).
    pub first_tip_s: Option<f64>,
    /// Largest `u` (contact, ZMP inside).
    pub max_utilization: f64,
    /// Time of the largest `u` (s).
    pub max_utilization_t: f64,
    /// Seconds per exact state.
    pub seconds_in_state: BTreeMap<String, f64>,
    /// Number of slipping samples.
    pub slipping_samples: usize,
    /// Number of samples the model could not judge ([`ExactState::OutOfRange`]).
    pub out_of_range_samples: usize,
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
        let (ground, origin) = to_ground(samples, &options.frame);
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
            origin,
            records,
            monitor: None,
            monitor_limit: String::new(),
            exact_monitor: None,
        }
    }

    /// The exact model's summary.
    pub fn exact_summary(&self) -> ExactSummary {
        let t: Vec<f64> = self.records.iter().map(|r| r.t).collect();
        let dt = sample_durations(&t);
        let mut seconds = BTreeMap::new();
        let mut s = ExactSummary {
            first_slip_s: None,
            first_tip_s: None,
            max_utilization: 0.0,
            max_utilization_t: 0.0,
            seconds_in_state: BTreeMap::new(),
            slipping_samples: 0,
            out_of_range_samples: 0,
        };
        for (r, d) in self.records.iter().zip(&dt) {
            *seconds.entry(format!("{:?}", r.exact)).or_insert(0.0) += d;
            match r.exact {
                ExactState::Slipping => {
                    s.slipping_samples += 1;
                    s.first_slip_s.get_or_insert(r.t);
                }
                ExactState::Tipping => {
                    s.first_tip_s.get_or_insert(r.t);
                }
                ExactState::OutOfRange => s.out_of_range_samples += 1,
                _ => {}
            }
            if let Some(u) = r.u
                && u > s.max_utilization
                && r.ground.force[2] > self.options.fz_min
            {
                s.max_utilization = u;
                s.max_utilization_t = r.t;
            }
        }
        s.seconds_in_state = seconds;
        s
    }

    /// The `--json` summary: the monitor's verdicts when it ran, else the exact model's.
    pub fn json_summary(&self) -> JsonSummary {
        let mut j = self.json_summary_raw();
        for v in j.seconds_in_state.values_mut() {
            *v = (*v * 1e6).round() / 1e6;
        }
        j
    }

    /// The table/exact comparison, when the table monitor and the exact-limit monitor both ran.
    pub fn comparison(&self) -> Option<Comparison> {
        Some(compare(
            self.monitor.as_ref()?,
            self.exact_monitor.as_ref()?,
        ))
    }

    fn json_summary_raw(&self) -> JsonSummary {
        let t: Vec<f64> = self.records.iter().map(|r| r.t).collect();
        let dt = sample_durations(&t);
        let e = self.exact_summary();
        let c = self.comparison();
        let mut j = JsonSummary {
            samples: self.records.len(),
            first_slip_s: e.first_slip_s,
            first_tip_s: e.first_tip_s,
            max_utilization: e.max_utilization,
            max_mu_required: e.max_utilization * self.options.mu,
            seconds_in_state: BTreeMap::new(),
            monitor_limit: "none".to_string(),
            table_exact_disagreements: c.map(|c| c.disagreements),
            table_under_exact_samples: c.map(|c| c.under_exact),
            table_missed_slip_samples: c.map(|c| c.missed_slip),
            exact_first_slip_s: e.first_slip_s,
            exact_first_tip_s: e.first_tip_s,
            exact_max_utilization: e.max_utilization,
            exact_max_mu_required: e.max_utilization * self.options.mu,
            exact_loaded_above_fz_n: self.options.fz_min,
            exact_out_of_range_samples: e.out_of_range_samples,
        };
        let mut seconds = BTreeMap::new();
        match &self.monitor {
            Some(m) => {
                for name in ["NoContact", "Stable", "TipRisk", "Tipping", "SlipRisk"] {
                    seconds.insert(name.to_string(), 0.0);
                }
                let mut first_slip = None;
                let mut first_tip = None;
                let (mut max_u, mut max_mu) = (0.0f64, 0.0f64);
                for ((r, m), d) in self.records.iter().zip(m).zip(&dt) {
                    *seconds.entry(m.state.clone()).or_insert(0.0) += d;
                    if m.slipping {
                        first_slip.get_or_insert(r.t);
                    }
                    if m.tipping {
                        first_tip.get_or_insert(r.t);
                    }
                    max_u = max_u.max(m.u);
                    max_mu = max_mu.max(m.mu_required);
                }
                j.first_slip_s = first_slip;
                j.first_tip_s = first_tip;
                j.max_utilization = max_u;
                j.max_mu_required = max_mu;
                j.monitor_limit = self.monitor_limit.clone();
            }
            None => {
                for name in ["NoContact", "Stable", "Tipping", "Slipping", "OutOfRange"] {
                    seconds.insert(name.to_string(), 0.0);
                }
                seconds.extend(e.seconds_in_state);
            }
        }
        j.seconds_in_state = seconds;
        j
    }

    /// State transitions as CSV: `t_s,source,from,to,zmp_x_m,zmp_y_m,utilization,mu_required`.
    pub fn events_csv(&self) -> String {
        let mut out = String::from("t_s,source,from,to,zmp_x_m,zmp_y_m,utilization,mu_required\n");
        let mut rows: Vec<(f64, String)> = Vec::new();
        let zmp_text = |r: &Record| match r.zmp {
            Some(p) => format!("{:.4},{:.4}", p[0], p[1]),
            None => ",".to_string(),
        };
        let mut prev: Option<ExactState> = None;
        for r in &self.records {
            if prev != Some(r.exact) {
                let from = prev.map(|p| format!("{p:?}")).unwrap_or_default();
                let u = r.u.or(r.u_translational).unwrap_or(0.0);
                rows.push((
                    r.t,
                    format!(
                        "{:.4},exact,{from},{:?},{},{:.4},{:.4}",
                        r.t,
                        r.exact,
                        zmp_text(r),
                        u,
                        u * self.options.mu
                    ),
                ));
                prev = Some(r.exact);
            }
        }
        if let Some(m) = &self.monitor {
            let mut prev: Option<&str> = None;
            for (r, m) in self.records.iter().zip(m) {
                if prev != Some(m.state.as_str()) {
                    rows.push((
                        r.t,
                        format!(
                            "{:.4},monitor,{},{},{},{:.4},{:.4}",
                            r.t,
                            prev.unwrap_or(""),
                            m.state,
                            zmp_text(r),
                            m.u,
                            m.mu_required
                        ),
                    ));
                    prev = Some(m.state.as_str());
                }
            }
        }
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, row) in rows {
            out.push_str(&row);
            out.push('\n');
        }
        out
    }

    /// The human-readable summary: exact model and (when it ran) the monitor side by side.
    pub fn summary_table(&self) -> String {
        let e = self.exact_summary();
        let j = self.json_summary();
        let opt = |x: Option<f64>| x.map_or("-".to_string(), |t| format!("{t:.3} s"));
        let mut out = String::new();
        let o = &self.options;
        out.push_str(&format!(
            "sole {:?}, mu = {}, Fz_min = {} N{}\n",
            o.sole,
            o.mu,
            o.fz_min,
            self.origin
                .map(|c| format!(
                    ", sole centre at ({:.4}, {:.4}) m of the data origin",
                    c[0], c[1]
                ))
                .unwrap_or_default()
        ));
        out.push_str(&format!(
            "{:<28}{:>18}{:>18}\n",
            "",
            "exact model",
            format!("monitor ({})", j.monitor_limit)
        ));
        let mon = self.monitor.is_some();
        let m = |s: String| if mon { s } else { "-".into() };
        out.push_str(&format!(
            "{:<28}{:>18}{:>18}\n",
            "samples",
            self.records.len(),
            m(j.samples.to_string())
        ));
        out.push_str(&format!(
            "{:<28}{:>18}{:>18}\n",
            "first slip",
            opt(e.first_slip_s),
            m(opt(j.first_slip_s))
        ));
        out.push_str(&format!(
            "{:<28}{:>18}{:>18}\n",
            "first tip",
            opt(e.first_tip_s),
            m(opt(j.first_tip_s))
        ));
        out.push_str(&format!(
            "{:<28}{:>18}{:>18}\n",
            "max u",
            format!("{:.3} @ {:.3} s", e.max_utilization, e.max_utilization_t),
            m(format!("{:.3}", j.max_utilization))
        ));
        out.push_str(&format!(
            "{:<28}{:>18}{:>18}\n",
            "max mu_required",
            format!("{:.3}", e.max_utilization * o.mu),
            m(format!("{:.3}", j.max_mu_required))
        ));
        let count = |c: Option<usize>| c.map_or("-".to_string(), |c| c.to_string());
        out.push_str(&format!(
            "{:<28}{:>18}{:>18}\n",
            "out of the model's range", e.out_of_range_samples, ""
        ));
        for (name, c) in [
            ("table/exact disagreements", j.table_exact_disagreements),
            ("table u below exact", j.table_under_exact_samples),
            ("exact slipping, table not", j.table_missed_slip_samples),
        ] {
            out.push_str(&format!("{:<28}{:>18}{:>18}\n", name, "", m(count(c))));
        }
        out.push_str("seconds in state:\n");
        for (k, v) in &e.seconds_in_state {
            out.push_str(&format!("  exact   {k:<24}{v:>10.3}\n"));
        }
        if mon {
            for (k, v) in &j.seconds_in_state {
                out.push_str(&format!("  monitor {k:<24}{v:>10.3}\n"));
            }
        }
        out
    }

    /// Draws `zmp.png`, `yaw.png` and `utilization.png` into `dir`.
    pub fn draw_plots(&self, dir: &std::path::Path, title: &str) -> crate::plots::PlotResult {
        use crate::plots::{Series, line_chart, palette, zmp_chart};
        std::fs::create_dir_all(dir)?;
        let step = (self.records.len() / 3000).max(1);
        let zmp: Vec<(f64, f64)> = self
            .records
            .iter()
            .step_by(step)
            .filter_map(|r| r.zmp.map(|p| (p[0], p[1])))
            .collect();
        zmp_chart(
            &dir.join("zmp.png"),
            &format!("{title}: ZMP in the sole"),
            &self.options.sole,
            &zmp,
        )?;

        let nan = (f64::NAN, f64::NAN);
        let mut mz = Vec::new();
        let mut hi = Vec::new();
        let mut lo = Vec::new();
        for r in self.records.iter().step_by(step) {
            if r.zmp.is_some() {
                mz.push((r.t, r.ground.moment[2]));
            } else {
                mz.push(nan);
            }
            match yaw_limits(&self.options, r) {
                Some((a, b)) => {
                    lo.push((r.t, a));
                    hi.push((r.t, b));
                }
                None => {
                    lo.push(nan);
                    hi.push(nan);
                }
            }
        }
        line_chart(
            &dir.join("yaw.png"),
            &format!("{title}: yaw moment against the friction limit"),
            "t (s)",
            "Mz about the sole centre (N·m)",
            &[
                Series::new("Mz (ground reaction)", palette::BLUE, mz),
                Series::new("Mz_max (exact)", palette::RED, hi),
                Series::new("Mz_min (exact)", palette::RED, lo).dashed(),
            ],
            &[],
        )?;

        let u: Vec<(f64, f64)> = self
            .records
            .iter()
            .step_by(step)
            .map(|r| r.u.map_or(nan, |u| (r.t, u)))
            .collect();
        let mut series = vec![Series::new("u exact", palette::BLUE, u)];
        if let Some(m) = &self.monitor {
            let mu: Vec<(f64, f64)> = self
                .records
                .iter()
                .zip(m)
                .step_by(step)
                .map(|(r, m)| if r.zmp.is_some() { (r.t, m.u) } else { nan })
                .collect();
            series.push(Series::new("u monitor (tables)", palette::ORANGE, mu).dashed());
        }
        line_chart(
            &dir.join("utilization.png"),
            &format!("{title}: friction utilization u"),
            "t (s)",
            "u (1 = limit surface)",
            &series,
            &[(1.0, palette::RED)],
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_and_reject() {
        let q = parse_axes("y,-x,z").unwrap();
        assert_eq!(q, [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
        assert!(parse_axes("x,x,z").is_err());
        assert!(parse_axes("y,x,z").is_err()); // left-handed
        assert!(parse_axes("x,y").is_err());
    }

    #[test]
    fn ground_frame_moves_moments_to_the_sole_centre() {
        // A 100 N push at plate point (0.03, -0.2) in plate axes; the foot centre is there.
        let s = [TraceSample {
            t: 0.0,
            wrench: Wrench::new([0.0, 0.0, 100.0], [-20.0, -3.0, 0.0]),
        }];
        let frame = InputFrame::Ground {
            axes: parse_axes("x,y,z").unwrap(),
            origin: Origin::Auto,
        };
        let (g, origin) = to_ground(&s, &frame);
        let c = origin.unwrap();
        assert!((c[0] - 0.03).abs() < 1e-12 && (c[1] + 0.2).abs() < 1e-12);
        let p = g[0].zmp().unwrap();
        assert!(p[0].abs() < 1e-12 && p[1].abs() < 1e-12);
    }

    #[test]
    fn durations() {
        assert_eq!(sample_durations(&[0.0, 0.5, 1.5]), vec![0.5, 1.0, 1.0]);
        assert_eq!(sample_durations(&[2.0]), vec![0.0]);
    }
}
