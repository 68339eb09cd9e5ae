//! Replays an F/T trace through the exact model (and, side by side, the firmware's monitor with its
//! tables) and summarises what happened: states over time, first slip and tip, peak utilization,
//! per stance and overall.
//!
//! A recording is split into stances (runs of samples loaded above `fz_min / 2` that reach
//! `fz_min`, [`find_stances`]); ground-frame data (a force plate, a treadmill) get the sole placed
//! per stance ([`Origin`]), on a treadmill moving with the belt ([`InputFrame::Ground`]'s
//! `belt_speed`). [`Replay::warnings`] says when the data look mis-signed, misplaced or in the
//! wrong frame.
//!
//! With the tables, the monitor also runs a second time with the exact model as its slip limit
//! (`ExactLimit`, same configuration, same `f32` samples), so the two monitors differ only in the
//! slip limit: the summary counts every sample whose states differ and every sample where the
//! tables' `u` is below the exact one, including samples the tables do not cover (where the
//! monitor falls back to `|F|/(μFz)`).

use crate::trace::TraceSample;
use serde::Serialize;
use soleguard::monitor::{ContactThresholds, SensorRange};
use soleguard::{
    Config, ConfigError, Contact, ContactError, Monitor, Mounting, PressureLaw, Sample, SlipLimit,
    Sole, State, Wrench,
};
use soleguard_gen::builder::Budget;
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
        /// Treadmill belt speed (m/s): the belt, and a foot standing on it, moves along sole
        /// `−x` at this speed, so within a stance the sole centre is at
        /// `origin − (belt_speed (t − t_stance), 0)` (`t_stance`: the stance's first loaded
        /// sample). `0` for a fixed floor.
        belt_speed: f64,
        /// The columns hold the wrench the foot exerts on the ground (the action force, as some
        /// plates report it): every force and moment is negated first.
        negate: bool,
    },
}

impl InputFrame {
    /// Ground-frame data on a fixed floor, ground reaction sign (no belt, no negation).
    pub fn ground(axes: [[f64; 3]; 3], origin: Origin) -> Self {
        InputFrame::Ground {
            axes,
            origin,
            belt_speed: 0.0,
            negate: false,
        }
    }
}

/// The sole centre for ground-frame data, per stance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Origin {
    /// At this point `(x, y)` (m, sole axes, relative to the data origin) in every stance (with
    /// a belt: at each stance's first loaded sample).
    At([f64; 2]),
    /// Per stance, the centre of the bounding box of the centre of pressure (on a treadmill, in
    /// the belt's frame) over the stance's samples with `Fz` above a quarter of its peak (a foot
    /// on a force plate).
    Auto,
}

/// One stance: a run of loaded samples, and the samples around it that it claims.
#[derive(Clone, Debug, PartialEq)]
pub struct Stance {
    /// 0-based index in the recording.
    pub index: usize,
    /// The run of samples with `Fz > fz_min / 2` (at least one above `fz_min`).
    pub loaded: std::ops::Range<usize>,
    /// The samples judged with this stance's sole placement: from half-way through the gap
    /// before the run to half-way through the gap after it (the whole file's ends included).
    pub samples: std::ops::Range<usize>,
    /// Ground-frame data: the sole centre (m, sole axes, relative to the data origin) at the
    /// run's first sample; `None` for sensor-frame data (the sole moves with the sensor).
    pub origin: Option<[f64; 2]>,
}

/// Splits a recording into stances by its vertical force `fz` (N): runs of samples with
/// `fz > fz_min / 2` that reach above `fz_min` (the monitor's contact hysteresis), each claiming
/// the samples up to half-way to its neighbours. `origin` is left `None`.
pub fn find_stances(fz: &[f64], fz_min: f64) -> Vec<Stance> {
    let mut runs: Vec<std::ops::Range<usize>> = Vec::new();
    let mut i = 0;
    while i < fz.len() {
        if fz[i] > fz_min / 2.0 {
            let start = i;
            while i < fz.len() && fz[i] > fz_min / 2.0 {
                i += 1;
            }
            if fz[start..i].iter().any(|&f| f > fz_min) {
                runs.push(start..i);
            }
        } else {
            i += 1;
        }
    }
    let n = runs.len();
    (0..n)
        .map(|k| {
            let from = if k == 0 {
                0
            } else {
                (runs[k - 1].end + runs[k].start) / 2
            };
            let to = if k + 1 == n {
                fz.len()
            } else {
                (runs[k].end + runs[k + 1].start) / 2
            };
            Stance {
                index: k,
                loaded: runs[k].clone(),
                samples: from..to,
                origin: None,
            }
        })
        .collect()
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
                // The sole is valid in f64 (parsed): the monitor's f32 copy is not.
                ConfigError::Sole(se) => format!(
                    "--sole {}: not a valid sole in f32, the monitor's number type ({se}); \
                     the monitor takes sizes of {} to {} m",
                    soleguard_logs::sole::format_sole(&self.sole),
                    soleguard::monitor::config::MIN_SOLE_SIZE,
                    soleguard::monitor::config::MAX_SOLE_SIZE
                ),
                ConfigError::SoleSize => format!(
                    "--sole {}: out of the monitor's range ({e})",
                    soleguard_logs::sole::format_sole(&self.sole)
                ),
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

/// Turns trace rows into ground-reaction wrenches in the sole frame about the sole centre, split
/// into stances ([`find_stances`] with `fz_min`); for ground-frame data each stance says where
/// its sole centre is.
pub fn to_ground(
    samples: &[TraceSample],
    frame: &InputFrame,
    fz_min: f64,
) -> (Vec<Wrench>, Vec<Stance>) {
    match frame {
        InputFrame::Sensor(m) => {
            let g: Vec<Wrench> = samples
                .iter()
                .map(|s| m.ground_reaction(&s.wrench))
                .collect();
            let fz: Vec<f64> = g.iter().map(|w| w.force[2]).collect();
            (g, find_stances(&fz, fz_min))
        }
        InputFrame::Ground {
            axes,
            origin,
            belt_speed,
            negate,
        } => {
            let sign = if *negate { -1.0 } else { 1.0 };
            let rot = |v: [f64; 3]| soleguard::model::wrench::rotate(axes, v.map(|x| sign * x));
            let rotated: Vec<Wrench> = samples
                .iter()
                .map(|s| Wrench::new(rot(s.wrench.force), rot(s.wrench.moment)))
                .collect();
            let fz: Vec<f64> = rotated.iter().map(|w| w.force[2]).collect();
            let mut stances = find_stances(&fz, fz_min);
            // Belt travel since the stance's first loaded sample (m along sole −x).
            let travel = |t: f64, t0: f64| belt_speed * (t - t0);
            for st in &mut stances {
                let t0 = samples[st.loaded.start].t;
                let c = match origin {
                    Origin::At(c) => *c,
                    Origin::Auto => {
                        let run = st.loaded.clone();
                        // The CoP in the belt's frame: the data origin moves with the belt.
                        let belt: Vec<Wrench> = run
                            .clone()
                            .map(|i| shift(&rotated[i], [-travel(samples[i].t, t0), 0.0]))
                            .collect();
                        cop_centre(&belt)
                    }
                };
                st.origin = Some(c);
            }
            let fixed = match origin {
                Origin::At(c) => *c,
                Origin::Auto => [0.0, 0.0],
            };
            let mut moved = Vec::with_capacity(samples.len());
            let mut k = 0;
            for (i, w) in rotated.iter().enumerate() {
                while k + 1 < stances.len() && i >= stances[k].samples.end {
                    k += 1;
                }
                let c = match stances.get(k) {
                    Some(st) => {
                        let c = st.origin.unwrap_or(fixed);
                        let d = travel(samples[i].t, samples[st.loaded.start].t);
                        [c[0] - d, c[1]]
                    }
                    None => fixed,
                };
                moved.push(shift(w, c));
            }
            (moved, stances)
        }
    }
}

/// The same wrench about the point `(c, 0)` (sole axes): `M − r × F`.
fn shift(w: &Wrench, c: [f64; 2]) -> Wrench {
    let rxf = soleguard::model::wrench::cross([c[0], c[1], 0.0], w.force);
    Wrench::new(
        w.force,
        [
            w.moment[0] - rxf[0],
            w.moment[1] - rxf[1],
            w.moment[2] - rxf[2],
        ],
    )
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
fn monitor_config<L>(o: &ReplayOptions, limit: L) -> Config<L> {
    let (mounting, sensor) = match &o.frame {
        InputFrame::Sensor(m) => (*m, SensorRange::default()),
        InputFrame::Ground { .. } => (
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

/// Figures over some samples (one stance or the whole recording): the monitor's and the exact
/// model's. The maxima are over the loaded samples, `Fz` above the contact threshold
/// (`loaded_above_fz_n` of the [`JsonSummary`]), never down to the monitor's leave threshold.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Figures {
    /// The monitor's first slipping sample (s), or null.
    pub first_slip_s: Option<f64>,
    /// The monitor's first tipping sample (s), or null.
    pub first_tip_s: Option<f64>,
    /// The monitor's largest `u` over the loaded samples.
    pub max_utilization: f64,
    /// Time of that `u` (s), or null when no sample is loaded.
    pub max_utilization_t_s: Option<f64>,
    /// The monitor's largest `μ_required` over the loaded samples.
    pub max_mu_required: f64,
    /// Seconds the monitor spent in each state.
    pub seconds_in_state: BTreeMap<String, f64>,
    /// The exact model's first slipping sample (s), or null.
    pub exact_first_slip_s: Option<f64>,
    /// The exact model's first tipping sample (s), or null.
    pub exact_first_tip_s: Option<f64>,
    /// The exact model's largest `u` over the loaded samples with the ZMP strictly inside.
    pub exact_max_utilization: f64,
    /// Time of that `u` (s), or null.
    pub exact_max_utilization_t_s: Option<f64>,
    /// The exact model's largest `μ_required = u μ` over the same samples.
    pub exact_max_mu_required: f64,
    /// Seconds per exact state.
    pub exact_seconds_in_state: BTreeMap<String, f64>,
    /// Loaded samples the exact model could not judge (state `OutOfRange`).
    pub exact_out_of_range_samples: usize,
}

/// One stance in the `--json` summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StanceSummary {
    /// 0-based stance index.
    pub index: usize,
    /// First and last sample of the loaded run (s).
    pub start_s: f64,
    /// Last sample of the loaded run (s).
    pub end_s: f64,
    /// Samples with `Fz` above the contact threshold.
    pub loaded_samples: usize,
    /// The sole centre (m, sole axes, relative to the data origin; on a treadmill at
    /// `start_s`), or null for sensor-frame data.
    pub origin_m: Option<[f64; 2]>,
    /// How far the ZMP moves along sole x from the first to the last sample above a quarter of
    /// the stance's peak `Fz` (m; on a treadmill in the belt's frame): negative is backwards.
    pub cop_travel_x_m: Option<f64>,
    /// The stance's figures.
    #[serde(flatten)]
    pub figures: Figures,
}

/// The summary `--json` prints.
///
/// The monitor figures (`first_slip_s`, …) describe the monitor with the chosen slip limit
/// (`monitor_limit`; the exact model's own when no monitor ran); `table_*` compare the table
/// monitor with the same monitor run on the exact model (null when the tables did not run, i.e.
/// `--limit exact`); `exact_*` are the exact `f64` model's own per-sample verdicts (no
/// debounce, no hysteresis).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JsonSummary {
    /// Number of samples.
    pub samples: usize,
    /// The monitor's slip limit: `tables`, `run-time table`, `exact limit` (or `none`: the
    /// exact model alone).
    pub monitor_limit: String,
    /// The load above which samples count as loaded for the maxima (N): the contact threshold.
    pub loaded_above_fz_n: f64,
    /// How the sole was placed: `mounting` (sensor frame), `fixed` or `auto` (per stance).
    pub origin: String,
    /// The treadmill belt speed used (m/s; 0 for a fixed floor), null for sensor-frame data.
    pub belt_speed_m_s: Option<f64>,
    /// The whole recording's figures.
    #[serde(flatten)]
    pub overall: Figures,
    /// Samples whose table-monitor and exact-limit-monitor states differ (slip kind included),
    /// counting samples the tables do not cover.
    pub table_exact_disagreements: Option<usize>,
    /// Samples where the table monitor's `u` is below the exact-limit monitor's (relative slack
    /// [`UNDER_EXACT_SLACK`]): the tables under-report.
    pub table_under_exact_samples: Option<usize>,
    /// Samples where the exact-limit monitor is `Slipping` and the table monitor is not.
    pub table_missed_slip_samples: Option<usize>,
    /// Per stance ([`find_stances`]).
    pub stances: Vec<StanceSummary>,
    /// What looks wrong with the data or the options ([`Replay::warnings`]).
    pub warnings: Vec<String>,
}

/// Everything a replay found.
#[derive(Clone, Debug)]
pub struct Replay {
    /// The options used.
    pub options: ReplayOptions,
    /// The stances, with the sole-centre origin each used for ground-frame data.
    pub stances: Vec<Stance>,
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
    /// Largest `u` (loaded, ZMP inside).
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

fn round_seconds(m: &mut BTreeMap<String, f64>) {
    for v in m.values_mut() {
        *v = (*v * 1e6).round() / 1e6;
    }
}

/// `"(x, y)"` with 4 decimals (m).
fn point_text(c: [f64; 2]) -> String {
    format!("({:.4}, {:.4})", c[0], c[1])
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

    /// `true` for a sample loaded above the contact threshold.
    fn loaded(&self, r: &Record) -> bool {
        r.ground.force[2] > self.options.fz_min
    }

    /// The exact model's summary.
    pub fn exact_summary(&self) -> ExactSummary {
        let dt = self.durations();
        let f = self.figures_with(0..self.records.len(), &dt);
        ExactSummary {
            first_slip_s: f.exact_first_slip_s,
            first_tip_s: f.exact_first_tip_s,
            max_utilization: f.exact_max_utilization,
            max_utilization_t: f.exact_max_utilization_t_s.unwrap_or(0.0),
            seconds_in_state: self.exact_seconds(0..self.records.len(), &dt, false),
            slipping_samples: self
                .records
                .iter()
                .filter(|r| r.exact == ExactState::Slipping)
                .count(),
            out_of_range_samples: f.exact_out_of_range_samples,
        }
    }

    /// Seconds per exact state over `range` (with `all`, every state named, zeros included).
    fn exact_seconds(
        &self,
        range: std::ops::Range<usize>,
        dt: &[f64],
        all: bool,
    ) -> BTreeMap<String, f64> {
        let mut seconds = BTreeMap::new();
        if all {
            for name in ["NoContact", "Stable", "Tipping", "Slipping", "OutOfRange"] {
                seconds.insert(name.to_string(), 0.0);
            }
        }
        for i in range {
            *seconds
                .entry(format!("{:?}", self.records[i].exact))
                .or_insert(0.0) += dt[i];
        }
        seconds
    }

    /// Every sample's duration ([`sample_durations`]).
    fn durations(&self) -> Vec<f64> {
        let t: Vec<f64> = self.records.iter().map(|r| r.t).collect();
        sample_durations(&t)
    }

    /// The monitor's and the exact model's figures over the samples `range`.
    pub fn figures(&self, range: std::ops::Range<usize>) -> Figures {
        self.figures_with(range, &self.durations())
    }

    /// [`Self::figures`] with the durations given.
    fn figures_with(&self, range: std::ops::Range<usize>, dt: &[f64]) -> Figures {
        let mu = self.options.mu;
        let mut f = Figures {
            first_slip_s: None,
            first_tip_s: None,
            max_utilization: 0.0,
            max_utilization_t_s: None,
            max_mu_required: 0.0,
            seconds_in_state: BTreeMap::new(),
            exact_first_slip_s: None,
            exact_first_tip_s: None,
            exact_max_utilization: 0.0,
            exact_max_utilization_t_s: None,
            exact_max_mu_required: 0.0,
            exact_seconds_in_state: self.exact_seconds(range.clone(), dt, true),
            exact_out_of_range_samples: 0,
        };
        for r in &self.records[range.clone()] {
            match r.exact {
                ExactState::Slipping => {
                    f.exact_first_slip_s.get_or_insert(r.t);
                }
                ExactState::Tipping => {
                    f.exact_first_tip_s.get_or_insert(r.t);
                }
                ExactState::OutOfRange => f.exact_out_of_range_samples += 1,
                _ => {}
            }
            if let Some(u) = r.u
                && self.loaded(r)
                && (f.exact_max_utilization_t_s.is_none() || u > f.exact_max_utilization)
            {
                f.exact_max_utilization = u;
                f.exact_max_utilization_t_s = Some(r.t);
            }
        }
        f.exact_max_mu_required = f.exact_max_utilization * mu;
        match &self.monitor {
            Some(m) => {
                for name in ["NoContact", "Stable", "TipRisk", "Tipping", "SlipRisk"] {
                    f.seconds_in_state.insert(name.to_string(), 0.0);
                }
                for i in range {
                    let (r, m) = (&self.records[i], &m[i]);
                    *f.seconds_in_state.entry(m.state.clone()).or_insert(0.0) += dt[i];
                    if m.slipping {
                        f.first_slip_s.get_or_insert(r.t);
                    }
                    if m.tipping {
                        f.first_tip_s.get_or_insert(r.t);
                    }
                    if self.loaded(r) {
                        if f.max_utilization_t_s.is_none() || m.u > f.max_utilization {
                            f.max_utilization = m.u;
                            f.max_utilization_t_s = Some(r.t);
                        }
                        f.max_mu_required = f.max_mu_required.max(m.mu_required);
                    }
                }
            }
            None => {
                f.first_slip_s = f.exact_first_slip_s;
                f.first_tip_s = f.exact_first_tip_s;
                f.max_utilization = f.exact_max_utilization;
                f.max_utilization_t_s = f.exact_max_utilization_t_s;
                f.max_mu_required = f.exact_max_mu_required;
                f.seconds_in_state = f.exact_seconds_in_state.clone();
            }
        }
        round_seconds(&mut f.seconds_in_state);
        round_seconds(&mut f.exact_seconds_in_state);
        f
    }

    /// The ZMP's travel along sole x over stance `st` (see [`StanceSummary::cop_travel_x_m`]).
    pub fn cop_travel_x(&self, st: &Stance) -> Option<f64> {
        let run = &self.records[st.loaded.clone()];
        let peak = run.iter().map(|r| r.ground.force[2]).fold(0.0, f64::max);
        let mut heavy = run
            .iter()
            .filter(|r| r.ground.force[2] > 0.25 * peak)
            .filter_map(|r| r.ground.zmp());
        let first = heavy.next()?;
        let last = heavy.next_back().unwrap_or(first);
        Some(last[0] - first[0])
    }

    /// The `--json` summary.
    pub fn json_summary(&self) -> JsonSummary {
        let c = self.comparison();
        let dt = self.durations();
        let (origin, belt) = match self.options.frame {
            InputFrame::Sensor(_) => ("mounting", None),
            InputFrame::Ground {
                origin, belt_speed, ..
            } => (
                match origin {
                    Origin::At(_) => "fixed",
                    Origin::Auto => "auto",
                },
                Some(belt_speed),
            ),
        };
        let stances = self
            .stances
            .iter()
            .map(|st| StanceSummary {
                index: st.index,
                start_s: self.records[st.loaded.start].t,
                end_s: self.records[st.loaded.end - 1].t,
                loaded_samples: self.records[st.loaded.clone()]
                    .iter()
                    .filter(|r| self.loaded(r))
                    .count(),
                origin_m: st.origin,
                cop_travel_x_m: self.cop_travel_x(st),
                figures: self.figures_with(st.samples.clone(), &dt),
            })
            .collect();
        JsonSummary {
            samples: self.records.len(),
            monitor_limit: if self.monitor.is_some() {
                self.monitor_limit.clone()
            } else {
                "none".to_string()
            },
            loaded_above_fz_n: self.options.fz_min,
            origin: origin.to_string(),
            belt_speed_m_s: belt,
            overall: self.figures_with(0..self.records.len(), &dt),
            table_exact_disagreements: c.map(|c| c.disagreements),
            table_under_exact_samples: c.map(|c| c.under_exact),
            table_missed_slip_samples: c.map(|c| c.missed_slip),
            stances,
            warnings: self.warnings(),
        }
    }

    /// The table/exact comparison, when the table monitor and the exact-limit monitor both ran.
    pub fn comparison(&self) -> Option<Comparison> {
        Some(compare(
            self.monitor.as_ref()?,
            self.exact_monitor.as_ref()?,
        ))
    }

    /// What looks wrong, as sentences with the option that fixes it: most loaded samples pulling
    /// (`Fz < 0`: the action-force sign, `--negate`), most loaded samples of a stance tipping
    /// (the sole misplaced: `--origin`, `--axes`, `--sole`), the centre of pressure running backwards by
    /// more than the sole's length within a stance (a treadmill: `--belt-speed`).
    pub fn warnings(&self) -> Vec<String> {
        let o = &self.options;
        let ground = matches!(o.frame, InputFrame::Ground { .. });
        let mut out = Vec::new();
        let pushing = self.records.iter().filter(|r| self.loaded(r)).count();
        let pulling = self
            .records
            .iter()
            .filter(|r| r.ground.force[2] < -o.fz_min)
            .count();
        if pulling > pushing {
            out.push(if ground {
                format!(
                    "{pulling} of {} samples with |Fz| > {} N have Fz < 0 (the monitor's \
                     Fault(Pulling)): the file seems to hold the force the foot exerts on the \
                     ground (the action force, some plates' sign); --negate turns it into the \
                     ground reaction on the foot (or check --axes: sole z is up)",
                    pulling + pushing,
                    o.fz_min
                )
            } else {
                format!(
                    "{pulling} of {} samples with |Fz| > {} N have Fz < 0 after the mounting \
                     (the monitor's Fault(Pulling)): check the mounting's rotation (the sensor \
                     axis along the leg) and the sign of the sensor's force",
                    pulling + pushing,
                    o.fz_min
                )
            });
        }
        // Per stance: a sole misplaced in one stance of several is a majority there only.
        let judged = |st: &Stance| -> (usize, usize) {
            let loaded: Vec<&Record> = self.records[st.loaded.clone()]
                .iter()
                .filter(|r| self.loaded(r) && r.exact != ExactState::OutOfRange)
                .collect();
            let tipping = loaded
                .iter()
                .filter(|r| r.exact == ExactState::Tipping)
                .count();
            (tipping, loaded.len())
        };
        let tipping: Vec<(&Stance, (usize, usize))> = self
            .stances
            .iter()
            .map(|st| (st, judged(st)))
            .filter(|(_, (t, n))| 2 * t > *n)
            .collect();
        if let Some((st, (t, n))) = tipping.first() {
            let hint = match o.frame {
                InputFrame::Sensor(_) => {
                    "check the mounting (offset_m: the sensor origin in the sole frame; rotation) \
                     and --sole"
                        .to_string()
                }
                InputFrame::Ground {
                    origin: Origin::At(c),
                    ..
                } => format!(
                    "the sole centre --origin {},{} may be far from where the foot stood; \
                     --origin auto places it on each stance's centre of pressure (also check \
                     --axes and --sole)",
                    c[0], c[1]
                ),
                InputFrame::Ground {
                    origin: Origin::Auto,
                    ..
                } => "check --axes (sole x forward, y left, z up), --sole (half-length x \
                      half-width) and, on a treadmill, --belt-speed"
                    .to_string(),
            };
            let centre = st.origin.map_or(String::new(), |c| {
                format!(", sole centre {} m", point_text(c))
            });
            out.push(format!(
                "{} of {} stances are mostly Tipping (the ZMP off the sole), e.g. stance {} \
                 ({:.3}-{:.3} s{centre}: {t} of {n} loaded samples): {hint}",
                tipping.len(),
                self.stances.len(),
                st.index,
                self.records[st.loaded.start].t,
                self.records[st.loaded.end - 1].t,
            ));
        }
        if ground {
            let length = match o.sole {
                Sole::Rectangle { l, .. } => 2.0 * l,
                Sole::Circle { r } => 2.0 * r,
                Sole::Polygon(_) => 2.0 * o.sole.extent().1,
            };
            let back: Vec<(&Stance, f64)> = self
                .stances
                .iter()
                .filter_map(|st| Some((st, self.cop_travel_x(st)?)))
                .filter(|(_, d)| *d < -length)
                .collect();
            if let Some((st, d)) = back.first() {
                let (t0, t1) = (
                    self.records[st.loaded.start].t,
                    self.records[st.loaded.end - 1].t,
                );
                let belt = match o.frame {
                    InputFrame::Ground { belt_speed, .. } => belt_speed,
                    InputFrame::Sensor(_) => 0.0,
                };
                let fix = if belt == 0.0 {
                    "a treadmill? give the belt speed with --belt-speed M/S (the belt moving \
                     along sole -x); or the walking direction is -x: check --axes"
                        .to_string()
                } else {
                    format!(
                        "with --belt-speed {belt} the belt's frame still runs backwards: the \
                         belt may be faster, or the walking direction is -x (check --axes)"
                    )
                };
                out.push(format!(
                    "{} of {} stances have the centre of pressure running backwards by more \
                     than the sole's length ({length} m), e.g. stance {} ({t0:.3}-{t1:.3} s): \
                     {:.3} m: {fix}",
                    back.len(),
                    self.stances.len(),
                    st.index,
                    -d
                ));
            }
        }
        out
    }

    /// One row per sample, as CSV: `t_s,stance,fz_n,state,exact_state,zmp_x_m,zmp_y_m,
    /// tip_margin_m,u_t,u_monitor,u_exact,mu_required,mu_required_exact` (empty cells where a
    /// value is undefined: no stance, no monitor, no contact, the ZMP off the sole).
    /// `u_monitor` and `mu_required` are the monitor's (its slip limit: [`Self::monitor_limit`]),
    /// the rest the exact `f64` model's; numbers are printed in full (shortest round trip).
    pub fn samples_csv(&self) -> String {
        let mut out = String::from(
            "t_s,stance,fz_n,state,exact_state,zmp_x_m,zmp_y_m,tip_margin_m,u_t,u_monitor,\
             u_exact,mu_required,mu_required_exact\n",
        );
        let opt = |x: Option<f64>| x.map_or(String::new(), |x| x.to_string());
        let mut k = 0;
        for (i, r) in self.records.iter().enumerate() {
            while k + 1 < self.stances.len() && i >= self.stances[k].samples.end {
                k += 1;
            }
            let stance = self
                .stances
                .get(k)
                .map_or(String::new(), |s| s.index.to_string());
            let m = self.monitor.as_ref().map(|m| &m[i]);
            out.push_str(&format!(
                "{},{stance},{},{},{:?},{},{},{},{},{},{},{},{}\n",
                r.t,
                r.ground.force[2],
                m.map_or("", |m| m.state.as_str()),
                r.exact,
                opt(r.zmp.map(|p| p[0])),
                opt(r.zmp.map(|p| p[1])),
                opt(r.zmp.map(|p| self.options.sole.tip_margin(p))),
                opt(r.u_translational),
                opt(m.map(|m| m.u)),
                opt(r.u),
                opt(m.map(|m| m.mu_required)),
                opt(r.u.map(|u| u * self.options.mu)),
            ));
        }
        out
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

    /// The human-readable summary: exact model and (when it ran) the monitor side by side,
    /// overall and per stance.
    pub fn summary_table(&self) -> String {
        let j = self.json_summary();
        let f = &j.overall;
        let opt = |x: Option<f64>| x.map_or("-".to_string(), |t| format!("{t:.3} s"));
        let mut out = String::new();
        let o = &self.options;
        let placement = match o.frame {
            InputFrame::Sensor(_) => String::new(),
            InputFrame::Ground {
                origin, belt_speed, ..
            } => {
                let mut p = match origin {
                    Origin::At(c) => format!(", sole centre at {} m", point_text(c)),
                    Origin::Auto => ", sole centre per stance (auto)".to_string(),
                };
                if belt_speed != 0.0 {
                    p.push_str(&format!(", belt {belt_speed} m/s"));
                }
                p
            }
        };
        out.push_str(&format!(
            "sole {:?}, mu = {}, Fz_min = {} N (maxima over Fz > {} N){placement}\n",
            o.sole, o.mu, o.fz_min, j.loaded_above_fz_n
        ));
        let mon = self.monitor.is_some();
        let monitor_head = if mon {
            format!("monitor ({})", j.monitor_limit)
        } else {
            "monitor (not run)".to_string()
        };
        out.push_str(&format!(
            "{:<28}{:>18}  {:>24}\n",
            "", "exact model", monitor_head
        ));
        let m = |s: String| if mon { s } else { "-".into() };
        let row = |out: &mut String, name: &str, e: String, mo: String| {
            out.push_str(&format!("{name:<28}{e:>18}  {mo:>24}\n"));
        };
        row(
            &mut out,
            "samples",
            self.records.len().to_string(),
            m(j.samples.to_string()),
        );
        row(
            &mut out,
            "stances",
            self.stances.len().to_string(),
            String::new(),
        );
        row(
            &mut out,
            "first slip",
            opt(f.exact_first_slip_s),
            m(opt(f.first_slip_s)),
        );
        row(
            &mut out,
            "first tip",
            opt(f.exact_first_tip_s),
            m(opt(f.first_tip_s)),
        );
        let at = |u: f64, t: Option<f64>| match t {
            Some(t) => format!("{u:.3} @ {t:.3} s"),
            None => "-".to_string(),
        };
        row(
            &mut out,
            "max u (loaded)",
            at(f.exact_max_utilization, f.exact_max_utilization_t_s),
            m(at(f.max_utilization, f.max_utilization_t_s)),
        );
        row(
            &mut out,
            "max mu_required (loaded)",
            format!("{:.3}", f.exact_max_mu_required),
            m(format!("{:.3}", f.max_mu_required)),
        );
        row(
            &mut out,
            "out of the model's range",
            f.exact_out_of_range_samples.to_string(),
            String::new(),
        );
        let count = |c: Option<usize>| c.map_or("-".to_string(), |c| c.to_string());
        for (name, c) in [
            ("table/exact disagreements", j.table_exact_disagreements),
            ("table u below exact", j.table_under_exact_samples),
            ("exact slipping, table not", j.table_missed_slip_samples),
        ] {
            row(&mut out, name, String::new(), m(count(c)));
        }
        out.push_str("seconds in state:\n");
        for (k, v) in &f.exact_seconds_in_state {
            out.push_str(&format!("  exact   {k:<24}{v:>10.3}\n"));
        }
        if mon {
            for (k, v) in &f.seconds_in_state {
                out.push_str(&format!("  monitor {k:<24}{v:>10.3}\n"));
            }
        }
        if !j.stances.is_empty() {
            out.push_str(&format!(
                "stances (exact | {monitor_head}):\n  {:>3} {:>15} {:>20} {:>7} {:>9} {:>9} | {:>7} {:>9} {:>9}\n",
                "#", "loaded (s)", "sole centre (m)", "max u", "slip", "tip", "max u", "slip", "tip"
            ));
            for st in &j.stances {
                let g = &st.figures;
                let t = |x: Option<f64>| x.map_or("-".to_string(), |t| format!("{t:.3}"));
                out.push_str(&format!(
                    "  {:>3} {:>15} {:>20} {:>7} {:>9} {:>9} | {:>7} {:>9} {:>9}\n",
                    st.index,
                    format!("{:.3}-{:.3}", st.start_s, st.end_s),
                    st.origin_m.map_or("-".to_string(), point_text),
                    g.exact_max_utilization_t_s
                        .map_or("-".to_string(), |_| format!(
                            "{:.3}",
                            g.exact_max_utilization
                        )),
                    t(g.exact_first_slip_s),
                    t(g.exact_first_tip_s),
                    m(g.max_utilization_t_s
                        .map_or("-".to_string(), |_| format!("{:.3}", g.max_utilization))),
                    m(t(g.first_slip_s)),
                    m(t(g.first_tip_s)),
                ));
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
            let label = format!("u monitor ({})", self.monitor_limit);
            series.push(Series::new(&label, palette::ORANGE, mu).dashed());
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
        let frame = InputFrame::ground(parse_axes("x,y,z").unwrap(), Origin::Auto);
        let (g, stances) = to_ground(&s, &frame, 20.0);
        assert_eq!(stances.len(), 1);
        let c = stances[0].origin.unwrap();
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
