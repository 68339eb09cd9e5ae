//! The time-to-slip forecast measured against the `SlipRisk` threshold: for every exact-model
//! slip onset, how long before it each raised its warning (lead), and how many warnings no exact
//! slip followed (false warnings).
//!
//! [`leads`] scores one stream of `(t, monitor status, exact state)`; the replay can call it per
//! stance. The rest builds the study of `soleguard-forecast-study`: a seeded set of generated
//! ramps (to slip over 30–500 ms; to plateaus at 0.7–0.95 that fall back; sensor noise 0.2–1 %
//! of `Fz`), the bundled traces and the real force-plate stances, each run through the monitor
//! with the shipped tables for several filter time constants and horizons.

use crate::replay::{ExactState, InputFrame, Origin, Replay, ReplayOptions, parse_axes};
use crate::trace::TraceSample;
use crate::tracegen::Rng;
use serde::Serialize;
use soleguard::monitor::ForecastSettings;
use soleguard::{
    Config, LimitTable, Monitor, Mounting, PolygonMonitor, Sample, Sole, State, Status, Wrench,
};

/// Exact slipping samples closer than this (s) belong to one slip: a later onset needs this long
/// without an exact slip before it.
pub const ONSET_SEPARATION_S: f64 = 0.020;
/// A warning raised at most this long (s) after an onset is a late warning (negative lead);
/// later, the onset counts as missed.
pub const LATE_WINDOW_S: f64 = 0.050;

/// The leads before one exact slip onset.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct OnsetLead {
    /// Time of the first exact slipping sample (s).
    pub t_s: f64,
    /// Onset minus the rise of the `slip_imminent` run up at the onset (s; negative: raised
    /// within [`LATE_WINDOW_S`] after it); `None` when it was not raised in time.
    pub slip_imminent_lead_s: Option<f64>,
    /// The same for the `SlipRisk` threshold (state `SlipRisk` or `Slipping`).
    pub slip_risk_lead_s: Option<f64>,
}

/// Leads and warnings of one stream.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LeadReport {
    /// Every exact slip onset, in time order.
    pub onsets: Vec<OnsetLead>,
    /// Rises of `slip_imminent`.
    pub slip_imminent_warnings: usize,
    /// Rises of `slip_imminent` with no exact slipping sample while it stayed up or within the
    /// horizon after the rise.
    pub slip_imminent_false: usize,
    /// Rises of the `SlipRisk` threshold (entering `SlipRisk` or `Slipping` from another state).
    pub slip_risk_warnings: usize,
    /// Rises of the `SlipRisk` threshold followed by no exact slip (same rule).
    pub slip_risk_false: usize,
}

/// `true` when the status is at the `SlipRisk` threshold or beyond.
pub fn at_slip_risk(status: &Status) -> bool {
    matches!(status.state, State::SlipRisk | State::Slipping(_))
}

/// Scores one stream of samples `(t in s, monitor status, exact state)`, in time order:
/// per exact slip onset the lead of `slip_imminent` and of `SlipRisk`, and the warnings of each
/// that no exact slip followed within `horizon_s` of the rise (or while the warning stood).
/// The same as feeding the stream to a [`LeadTracker`] one sample at a time.
pub fn leads(stream: &[(f64, Status, ExactState)], horizon_s: f64) -> LeadReport {
    let mut tracker = LeadTracker::new(horizon_s);
    for (t, status, exact) in stream {
        tracker.add(*t, status, *exact);
    }
    tracker.report()
}

/// The warnings of one flag (`slip_imminent` or the `SlipRisk` threshold), followed sample by
/// sample: its runs, the ones not yet known to be followed by an exact slip, and the onsets
/// still waiting for a late rise.
#[derive(Clone, Debug, Default)]
struct FlagRuns {
    /// Rise time of the run that is up (s).
    up_since: Option<f64>,
    /// Rises so far.
    rises: usize,
    /// Rises no exact slip followed (while up, or within the horizon of the rise).
    false_rises: usize,
    /// Runs not yet followed by an exact slip: (latest time a slip still counts, run still up).
    pending: Vec<(f64, bool)>,
    /// Onsets (indices into the report's) the flag was not up at, waiting for a rise within
    /// [`LATE_WINDOW_S`].
    late: Vec<usize>,
}

impl FlagRuns {
    /// One sample at `t` with the flag `up` and the exact model slipping or not; `onsets` are
    /// the report's so far, `lead` picks this flag's lead in one.
    fn add(
        &mut self,
        t: f64,
        up: bool,
        slip: bool,
        horizon_s: f64,
        onsets: &mut [OnsetLead],
        lead: LeadOf,
    ) {
        match (up, self.up_since) {
            (true, None) => {
                self.up_since = Some(t);
                self.rises += 1;
                self.pending.push((t + horizon_s, true));
                // A late warning: the onsets it comes within the window of.
                for &k in &self.late {
                    if let Some(o) = onsets.get_mut(k)
                        && t - o.t_s <= LATE_WINDOW_S
                    {
                        *lead(o) = Some(o.t_s - t);
                    }
                }
                self.late.clear();
            }
            (false, Some(_)) => {
                self.up_since = None;
                for p in self.pending.iter_mut() {
                    p.1 = false;
                }
            }
            _ => {}
        }
        if up {
            // The run's window reaches at least to its last sample.
            for p in self.pending.iter_mut().filter(|p| p.1) {
                p.0 = p.0.max(t);
            }
        }
        if slip {
            self.pending.retain(|p| t > p.0);
        }
        let expired = self.pending.iter().filter(|p| t > p.0).count();
        self.false_rises += expired;
        self.pending.retain(|p| t <= p.0);
        self.late
            .retain(|&k| onsets.get(k).is_some_and(|o| t - o.t_s <= LATE_WINDOW_S));
    }

    /// A new onset at `t` (this sample): its lead if the flag is up, else it waits for a rise.
    fn onset(&mut self, t: f64, k: usize, o: &mut OnsetLead, lead: LeadOf) {
        match self.up_since {
            Some(s) => *lead(o) = Some(t - s),
            None => self.late.push(k),
        }
    }
}

/// One stance of a replay: the warnings of `slip_imminent` (the time-to-slip forecast, OR-ed
/// with the slip level) and of the `SlipRisk` threshold, and their leads before the exact
/// model's slip onsets (rules of [`leads`], the monitor's default horizon).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StanceForecast {
    /// Rises of `slip_imminent`.
    pub warnings: usize,
    /// Rises of the `SlipRisk` threshold (entering `SlipRisk` or `Slipping`).
    pub slip_risk_warnings: usize,
    /// Rises of `slip_imminent` no exact slip followed (null without the exact model).
    pub false_warnings: Option<usize>,
    /// The same for `SlipRisk`.
    pub slip_risk_false_warnings: Option<usize>,
    /// The stance's first exact slip onset (s), or null.
    pub first_onset_s: Option<f64>,
    /// Lead of `slip_imminent` before that onset (s; negative: raised up to 50 ms after it),
    /// null when there is no onset or no warning in time.
    pub lead_s: Option<f64>,
    /// The same for `SlipRisk`.
    pub slip_risk_lead_s: Option<f64>,
    /// Every exact slip onset of the stance with both leads.
    pub onsets: Vec<OnsetLead>,
}

/// Which lead of an onset a flag sets.
type LeadOf = fn(&mut OnsetLead) -> &mut Option<f64>;

fn imminent_lead(o: &mut OnsetLead) -> &mut Option<f64> {
    &mut o.slip_imminent_lead_s
}

fn risk_lead(o: &mut OnsetLead) -> &mut Option<f64> {
    &mut o.slip_risk_lead_s
}

/// [`leads`] one sample at a time, in memory bounded by the onsets (for a replay's stances).
#[derive(Clone, Debug, Default)]
pub struct LeadTracker {
    horizon_s: f64,
    last_slip: Option<f64>,
    onsets: Vec<OnsetLead>,
    imminent: FlagRuns,
    risk: FlagRuns,
}

impl LeadTracker {
    /// A tracker for warnings scored against `horizon_s` (s).
    pub fn new(horizon_s: f64) -> Self {
        Self {
            horizon_s,
            ..Self::default()
        }
    }

    /// The next sample, at `t` (s, not before the previous one).
    pub fn add(&mut self, t: f64, status: &Status, exact: ExactState) {
        let slip = exact == ExactState::Slipping;
        let h = self.horizon_s;
        let (imminent, risk) = (imminent_lead as LeadOf, risk_lead as LeadOf);
        self.imminent
            .add(t, status.slip_imminent, slip, h, &mut self.onsets, imminent);
        self.risk
            .add(t, at_slip_risk(status), slip, h, &mut self.onsets, risk);
        if slip {
            if self.last_slip.is_none_or(|l| t - l > ONSET_SEPARATION_S) {
                let k = self.onsets.len();
                let mut o = OnsetLead {
                    t_s: t,
                    slip_imminent_lead_s: None,
                    slip_risk_lead_s: None,
                };
                self.imminent.onset(t, k, &mut o, imminent);
                self.risk.onset(t, k, &mut o, risk);
                self.onsets.push(o);
            }
            self.last_slip = Some(t);
        }
    }

    /// A tracker for a replay's stance: the monitor's default forecast horizon.
    pub fn for_replay() -> Self {
        Self::new(f64::from(ForecastSettings::default().horizon_s))
    }

    /// The stance's figures for the replay's summary; `exact`: the exact model judged the
    /// samples (else there are no onsets, and no warning can be called false).
    pub fn stance_forecast(&self, exact: bool) -> StanceForecast {
        let r = self.report();
        let first = r.onsets.first();
        StanceForecast {
            warnings: r.slip_imminent_warnings,
            slip_risk_warnings: r.slip_risk_warnings,
            false_warnings: exact.then_some(r.slip_imminent_false),
            slip_risk_false_warnings: exact.then_some(r.slip_risk_false),
            first_onset_s: first.map(|o| o.t_s),
            lead_s: first.and_then(|o| o.slip_imminent_lead_s),
            slip_risk_lead_s: first.and_then(|o| o.slip_risk_lead_s),
            onsets: r.onsets,
        }
    }

    /// The report of the samples so far (runs still waiting for a slip count as false).
    pub fn report(&self) -> LeadReport {
        LeadReport {
            onsets: self.onsets.clone(),
            slip_imminent_warnings: self.imminent.rises,
            slip_imminent_false: self.imminent.false_rises + self.imminent.pending.len(),
            slip_risk_warnings: self.risk.rises,
            slip_risk_false: self.risk.false_rises + self.risk.pending.len(),
        }
    }
}

/// What a generated load does.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum RampKind {
    /// `u` rises linearly from [`RAMP_START_U`] to 1 over the duration and on to 1.2, then holds.
    Slip,
    /// `u` rises linearly from [`RAMP_START_U`] to the plateau over the duration, holds 300 ms and
    /// falls back as fast.
    Plateau(f64),
    /// `u` steady at this level for [`STEADY_LENGTH_S`] (the duration is unused): the load a
    /// standing or slowly moving foot holds, where only the noise moves `u`.
    Steady(f64),
}

/// Length of a steady plateau (s).
pub const STEADY_LENGTH_S: f64 = 1.0;

/// `u` of the generated loads before and after the ramp.
pub const RAMP_START_U: f64 = 0.2;
/// The generated loads' normal force (N): the paper's 18 kg robot on one foot.
pub const RAMP_FZ: f64 = 176.4;
/// The generated loads' friction coefficient.
pub const RAMP_MU: f64 = 0.6;
/// The generated loads' sole: the circle of the paper's turning experiments (radius, m).
pub const RAMP_RADIUS: f64 = 0.12;

/// One generated load.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RampCase {
    /// Slip or plateau.
    pub kind: RampKind,
    /// Duration of the rise from [`RAMP_START_U`] to 1 (slip) or to the plateau (s).
    pub duration_s: f64,
    /// Sensor noise, standard deviation per force channel as a fraction of `Fz` (moments: the
    /// same times 0.01 m).
    pub noise: f64,
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Seed of the noise, the ZMP and the force direction.
    pub seed: u64,
}

impl RampCase {
    /// Time from `u = 0.3` to `u = 1` of a slip ramp (s).
    pub fn slip_time_from_0_3(&self) -> f64 {
        self.duration_s * (1.0 - 0.3) / (1.0 - RAMP_START_U)
    }

    /// The clean target utilization at time `t` (s); the rise starts at 0.1 s.
    pub fn utilization(&self, t: f64) -> f64 {
        let t0 = 0.1;
        let slope = match self.kind {
            RampKind::Slip => (1.0 - RAMP_START_U) / self.duration_s,
            RampKind::Plateau(p) => (p - RAMP_START_U) / self.duration_s,
            RampKind::Steady(p) => return p,
        };
        let x = t - t0;
        match self.kind {
            RampKind::Slip => (RAMP_START_U + slope * x.max(0.0)).min(1.2),
            RampKind::Plateau(p) => {
                let hold = 0.3;
                let up = RAMP_START_U + slope * x.max(0.0);
                let down = p - slope * (x - self.duration_s - hold).max(0.0);
                up.min(p).min(down).max(RAMP_START_U)
            }
            RampKind::Steady(p) => p,
        }
    }

    /// Length of the generated record (s).
    pub fn length_s(&self) -> f64 {
        match self.kind {
            RampKind::Slip => 0.1 + self.duration_s * 1.25 + 0.05,
            RampKind::Plateau(_) => 0.1 + 2.0 * self.duration_s + 0.3 + 0.1,
            RampKind::Steady(_) => STEADY_LENGTH_S,
        }
    }

    /// The samples: ground reaction in sole axes about the sole centre (N, N·m), the ZMP fixed
    /// inside half the radius, the force in a fixed direction, no free moment about the ZMP (a
    /// purely translational load: exact `u = |F|/(μ Fz)`), Gaussian noise on all six channels.
    pub fn samples(&self) -> Vec<TraceSample> {
        let mut rng = Rng::new(self.seed);
        let r = 0.5 * RAMP_RADIUS * rng.uniform().sqrt();
        let a = 2.0 * std::f64::consts::PI * rng.uniform();
        let p = [r * a.cos(), r * a.sin()];
        let dir = 2.0 * std::f64::consts::PI * rng.uniform();
        let n = (self.length_s() * self.rate_hz).round() as usize;
        let sf = self.noise * RAMP_FZ;
        let sm = sf * 0.01;
        (0..n)
            .map(|k| {
                let t = k as f64 / self.rate_hz;
                let f = self.utilization(t) * RAMP_MU * RAMP_FZ;
                let (fx, fy, fz) = (f * dir.cos(), f * dir.sin(), RAMP_FZ);
                let clean = [fx, fy, fz, p[1] * fz, -p[0] * fz, p[0] * fy - p[1] * fx];
                let noisy: Vec<f64> = clean
                    .iter()
                    .enumerate()
                    .map(|(i, x)| x + rng.gaussian() * if i < 3 { sf } else { sm })
                    .collect();
                TraceSample {
                    t,
                    wrench: soleguard::Wrench::new(
                        [noisy[0], noisy[1], noisy[2]],
                        [noisy[3], noisy[4], noisy[5]],
                    ),
                }
            })
            .collect()
    }
}

/// The generated set: slip ramps over 30–500 ms and plateaus at 0.7–0.95 over the same rise
/// times, each at noise 0.2, 0.5, 1 and 2 % of `Fz`, at 1 and 2 kHz; and steady plateaus at
/// 0.5–0.9 at noise 0.5 and 2 %, 1 and 2 kHz, two seeds each.
pub fn ramp_set(seed: u64) -> Vec<RampCase> {
    let durations = [
        0.030, 0.045, 0.060, 0.080, 0.100, 0.130, 0.180, 0.250, 0.350, 0.500,
    ];
    let plateaus = [0.70, 0.75, 0.80, 0.85, 0.90, 0.95];
    let mut kinds = vec![RampKind::Slip];
    kinds.extend(plateaus.iter().map(|&p| RampKind::Plateau(p)));
    let mut out = Vec::new();
    let mut k = 0u64;
    let mut next_seed = || {
        k += 1;
        seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15)
    };
    for kind in kinds {
        for &duration_s in &durations {
            for noise in [0.002, 0.005, 0.010, 0.020] {
                for rate_hz in [1000.0, 2000.0] {
                    out.push(RampCase {
                        kind,
                        duration_s,
                        noise,
                        rate_hz,
                        seed: next_seed(),
                    });
                }
            }
        }
    }
    for level in [0.5, 0.6, 0.7, 0.75, 0.8, 0.85, 0.9] {
        for noise in [0.005, 0.020] {
            for rate_hz in [1000.0, 2000.0] {
                for _ in 0..2 {
                    out.push(RampCase {
                        kind: RampKind::Steady(level),
                        duration_s: STEADY_LENGTH_S,
                        noise,
                        rate_hz,
                        seed: next_seed(),
                    });
                }
            }
        }
    }
    out
}

/// A recording ready for the monitor: the samples as the monitor gets them, the exact verdicts,
/// and how to configure the monitor.
#[derive(Clone, Debug)]
pub struct Recording {
    /// Name (the file stem, or the generated case).
    pub name: String,
    /// Sample times (s) and the sensor-frame readings the monitor is fed.
    pub readings: Vec<(f64, Wrench<f32>)>,
    /// The exact model's verdict per sample.
    pub exact: Vec<ExactState>,
    /// Sole, `μ` and mounting the monitor is built with.
    pub sole: Sole<f32>,
    /// Friction coefficient.
    pub mu: f32,
    /// Sensor mounting (aligned, at the sole centre, for ground-frame data).
    pub mounting: Mounting<f32>,
    /// Contact threshold to enter (N); leave at half of it.
    pub fz_min: f32,
    /// The generated case, when this is one.
    pub case: Option<RampCase>,
}

/// The exact verdicts and the monitor's input for `samples` replayed with `options`.
pub fn recording(name: &str, samples: &[TraceSample], options: ReplayOptions) -> Recording {
    let replay = Replay::exact(samples, options);
    let aligned = Mounting::aligned(0.0);
    let (mounting, readings) = match options.frame {
        InputFrame::Sensor(m) => (
            soleguard_logs::mounting::mounting_f32(&m),
            samples
                .iter()
                .map(|s| (s.t, f32_wrench(&s.wrench)))
                .collect(),
        ),
        InputFrame::Ground { .. } => (
            Mounting::aligned(0.0),
            samples
                .iter()
                .zip(&replay.records)
                .map(|(s, r)| (s.t, f32_wrench(&aligned.sensor_reading(&r.ground))))
                .collect(),
        ),
    };
    Recording {
        name: name.to_string(),
        readings,
        exact: replay.records.iter().map(|r| r.exact).collect(),
        sole: options.sole.cast::<f32>(),
        mu: options.mu as f32,
        mounting,
        fz_min: options.fz_min as f32,
        case: None,
    }
}

fn f32_wrench(w: &soleguard::Wrench<f64>) -> Wrench<f32> {
    Wrench::new(w.force.map(|x| x as f32), w.moment.map(|x| x as f32))
}

/// The generated case as a recording (ground frame, sole centre origin, 20 N contact).
pub fn ramp_recording(case: &RampCase) -> Recording {
    let options = ReplayOptions {
        sole: Sole::Circle { r: RAMP_RADIUS },
        mu: RAMP_MU,
        frame: InputFrame::ground(identity(), Origin::At([0.0, 0.0])),
        fz_min: 20.0,
    };
    let name = match case.kind {
        RampKind::Slip => format!(
            "slip {:.0} ms noise {:.1} % {} Hz",
            case.duration_s * 1e3,
            case.noise * 100.0,
            case.rate_hz
        ),
        RampKind::Plateau(p) => format!(
            "plateau {p:.2} {:.0} ms noise {:.1} % {} Hz",
            case.duration_s * 1e3,
            case.noise * 100.0,
            case.rate_hz
        ),
        RampKind::Steady(p) => format!(
            "steady {p:.2} noise {:.1} % {} Hz seed {}",
            case.noise * 100.0,
            case.rate_hz,
            case.seed
        ),
    };
    let mut r = recording(&name, &case.samples(), options);
    r.case = Some(*case);
    r
}

fn identity() -> [[f64; 3]; 3] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

/// A bundled trace (`traces/NAME.csv` with its mounting and `[generator]` sole and `μ`).
pub fn trace_recording(csv: &std::path::Path) -> Result<Recording, String> {
    let text = std::fs::read_to_string(csv).map_err(|e| format!("{}: {e}", csv.display()))?;
    let samples = crate::trace::read_trace(text.as_bytes()).map_err(|e| format!("{e:?}"))?;
    let mpath = soleguard_logs::mounting::mounting_path(csv);
    let mtext = std::fs::read_to_string(&mpath).map_err(|e| format!("{}: {e}", mpath.display()))?;
    let mounting = soleguard_logs::mounting::parse_mounting(&mtext)?;
    let generator = soleguard_logs::mounting::parse_generator(&mtext)?
        .ok_or_else(|| format!("{}: no [generator] table", mpath.display()))?;
    let options = ReplayOptions {
        sole: generator.sole,
        mu: generator.mu,
        frame: InputFrame::Sensor(mounting),
        fz_min: 20.0,
    };
    let name = csv
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(recording(&name, &samples, options))
}

/// A real force-plate stance (`data/real/*.csv`, lab axes: walking along +y) on a sole of the
/// paper's aspect ratio, 0.2 m long, at friction `mu`, the sole centre at the CoP's bounding-box
/// centre (as `soleguard-replay --frame ground --axes y,-x,z --origin auto`).
pub fn real_recording(csv: &std::path::Path, mu: f64) -> Result<Recording, String> {
    let text = std::fs::read_to_string(csv).map_err(|e| format!("{}: {e}", csv.display()))?;
    let samples = crate::trace::read_trace(text.as_bytes()).map_err(|e| format!("{e:?}"))?;
    let options = ReplayOptions {
        sole: real_sole(),
        mu,
        frame: InputFrame::ground(parse_axes("y,-x,z")?, Origin::Auto),
        fz_min: 20.0,
    };
    let stem = csv
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(recording(&format!("{stem} mu {mu}"), &samples, options))
}

/// The sole of the real stances: 0.2 m × 0.136 m, the paper's aspect ratio (a shipped table).
pub fn real_sole() -> Sole {
    Sole::Rectangle {
        l: 0.1,
        w: 0.1 * 0.0708 / 0.104,
    }
}

/// Runs the monitor (shipped table for the sole, `forecast` settings) over `rec` and returns
/// the stream [`leads`] scores; `None` when no table ships for the sole.
pub fn run(rec: &Recording, forecast: ForecastSettings) -> Option<Vec<(f64, Status, ExactState)>> {
    let limit: LimitTable<'static> = soleguard::tables::shipped_for(rec.sole)?;
    let mut config = Config::new(limit, rec.sole, rec.mu, rec.mounting);
    config.contact.fz_enter = rec.fz_min;
    config.contact.fz_leave = rec.fz_min / 2.0;
    config.sensor.force_max = [1.0e6; 3];
    config.sensor.moment_max = [1.0e6; 3];
    config.forecast = forecast;
    let mut monitor: PolygonMonitor<LimitTable<'static>> = Monitor::new(config).ok()?;
    Some(
        rec.readings
            .iter()
            .zip(&rec.exact)
            .map(|(&(t, wrench), &exact)| {
                let us = (t * 1e6).round().rem_euclid(4_294_967_296.0) as u32;
                let status = monitor.update(Sample {
                    t: us,
                    wrench,
                    saturated: false,
                });
                monitor.drain_events().for_each(drop);
                (t, status, exact)
            })
            .collect(),
    )
}

/// The median of `xs` (`None` when empty).
pub fn median(xs: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(imminent: bool, state: State) -> Status {
        let mut s = Status::empty(0, state);
        s.slip_imminent = imminent;
        s
    }

    #[test]
    fn leads_and_false_warnings_of_a_constructed_stream() {
        use ExactState::{Slipping as X, Stable as O};
        use State::{SlipRisk, Slipping, Stable};
        // 1 ms samples: imminent from 2 ms, SlipRisk from 5 ms, exact slip from 8 ms; a second
        // imminent run at 30–31 ms that nothing follows; a late SlipRisk for a slip at 60 ms.
        let mut stream = Vec::new();
        for k in 0..80 {
            let t = k as f64 * 1e-3;
            let imminent = (2..12).contains(&k) || (30..32).contains(&k) || (58..70).contains(&k);
            let state = if (5..8).contains(&k) {
                SlipRisk
            } else if (8..12).contains(&k) {
                Slipping(soleguard::SlipKind::Translational)
            } else if (63..70).contains(&k) {
                SlipRisk
            } else {
                Stable
            };
            let exact = if (8..11).contains(&k) || (60..66).contains(&k) {
                X
            } else {
                O
            };
            stream.push((t, status(imminent, state), exact));
        }
        let r = leads(&stream, 0.005);
        assert_eq!(r.onsets.len(), 2);
        let close = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-12;
        assert!(close(r.onsets[0].slip_imminent_lead_s, 0.006));
        assert!(close(r.onsets[0].slip_risk_lead_s, 0.003));
        assert!(close(r.onsets[1].slip_imminent_lead_s, 0.002));
        assert!(close(r.onsets[1].slip_risk_lead_s, -0.003));
        assert_eq!((r.slip_imminent_warnings, r.slip_imminent_false), (3, 1));
        assert_eq!((r.slip_risk_warnings, r.slip_risk_false), (2, 0));
    }

    #[test]
    fn slips_close_together_are_one_onset_and_a_late_miss_is_none() {
        let mut stream = Vec::new();
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            let exact = if k == 10 || k == 25 || k == 100 {
                ExactState::Slipping
            } else {
                ExactState::Stable
            };
            stream.push((t, status(k == 180, State::Stable), exact));
        }
        let r = leads(&stream, 0.01);
        let at: Vec<f64> = r.onsets.iter().map(|o| o.t_s).collect();
        assert_eq!(at, [0.010, 0.100]);
        assert!(r.onsets.iter().all(|o| o.slip_risk_lead_s.is_none()));
        assert!(r.onsets.iter().all(|o| o.slip_imminent_lead_s.is_none()));
        assert_eq!((r.slip_imminent_warnings, r.slip_imminent_false), (1, 1));
    }

    #[test]
    fn a_generated_slip_ramp_crosses_one_at_its_duration() {
        let case = RampCase {
            kind: RampKind::Slip,
            duration_s: 0.05,
            noise: 0.0,
            rate_hz: 1000.0,
            seed: 3,
        };
        assert!((case.utilization(0.15) - 1.0).abs() < 1e-12);
        let rec = ramp_recording(&case);
        let first = rec.exact.iter().position(|&e| e == ExactState::Slipping);
        // The exact model (not the formula) says slip from 0.15 s (`u = 1` there, within
        // rounding) or the sample after.
        assert!(matches!(first, Some(150 | 151)), "{first:?}");
        let plateau = RampCase {
            kind: RampKind::Plateau(0.9),
            ..case
        };
        let rec = ramp_recording(&plateau);
        assert!(rec.exact.iter().all(|&e| e == ExactState::Stable));
    }

    /// The scoring rule written over the whole stream at once (the rule's first form): the
    /// streaming [`LeadTracker`] must give the same report.
    fn leads_batch(stream: &[(f64, Status, ExactState)], horizon_s: f64) -> LeadReport {
        let t: Vec<f64> = stream.iter().map(|s| s.0).collect();
        let slip: Vec<bool> = stream.iter().map(|s| s.2 == ExactState::Slipping).collect();
        let imminent: Vec<bool> = stream.iter().map(|s| s.1.slip_imminent).collect();
        let risk: Vec<bool> = stream.iter().map(|s| at_slip_risk(&s.1)).collect();

        let mut onset_idx = Vec::new();
        let mut last_slip: Option<f64> = None;
        for i in 0..stream.len() {
            if slip[i] {
                if last_slip.is_none_or(|l| t[i] - l > ONSET_SEPARATION_S) {
                    onset_idx.push(i);
                }
                last_slip = Some(t[i]);
            }
        }
        let runs = |flag: &[bool]| -> Vec<(usize, usize)> {
            let mut out = Vec::new();
            let mut start = None;
            for (i, &f) in flag.iter().enumerate() {
                match (f, start) {
                    (true, None) => start = Some(i),
                    (false, Some(s)) => {
                        out.push((s, i));
                        start = None;
                    }
                    _ => {}
                }
            }
            if let Some(s) = start {
                out.push((s, flag.len()));
            }
            out
        };
        let lead = |runs: &[(usize, usize)], i: usize| -> Option<f64> {
            if let Some(&(s, _)) = runs.iter().find(|&&(s, e)| s <= i && i < e) {
                return Some(t[i] - t[s]);
            }
            runs.iter()
                .find(|&&(s, _)| s > i && t[s] - t[i] <= LATE_WINDOW_S)
                .map(|&(s, _)| t[i] - t[s])
        };
        let false_warnings = |runs: &[(usize, usize)]| -> usize {
            runs.iter()
                .filter(|&&(s, e)| {
                    let until = (t[s] + horizon_s).max(t[e - 1]);
                    !(s..stream.len())
                        .take_while(|&j| t[j] <= until)
                        .any(|j| slip[j])
                })
                .count()
        };
        let (imm_runs, risk_runs) = (runs(&imminent), runs(&risk));
        LeadReport {
            onsets: onset_idx
                .iter()
                .map(|&i| OnsetLead {
                    t_s: t[i],
                    slip_imminent_lead_s: lead(&imm_runs, i),
                    slip_risk_lead_s: lead(&risk_runs, i),
                })
                .collect(),
            slip_imminent_warnings: imm_runs.len(),
            slip_imminent_false: false_warnings(&imm_runs),
            slip_risk_warnings: risk_runs.len(),
            slip_risk_false: false_warnings(&risk_runs),
        }
    }

    #[test]
    fn the_streaming_tracker_gives_the_whole_stream_report() {
        let mut seed = 0x5eed_1234_abcd_0001u64;
        let mut next = |n: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed % n
        };
        let mut nonempty = 0;
        for _ in 0..400 {
            // Runs of random length for each flag and the exact slip: 1 ms samples, with gaps.
            let mut stream = Vec::new();
            let (mut imminent, mut risk, mut slip) = (false, false, false);
            let mut t = 0.0;
            for _ in 0..300 {
                if next(8) == 0 {
                    imminent = !imminent;
                }
                if next(10) == 0 {
                    risk = !risk;
                }
                if next(25) == 0 {
                    slip = !slip;
                }
                t += if next(50) == 0 { 0.030 } else { 0.001 };
                let state = if risk { State::SlipRisk } else { State::Stable };
                let exact = if slip {
                    ExactState::Slipping
                } else {
                    ExactState::Stable
                };
                stream.push((t, status(imminent, state), exact));
            }
            for horizon in [0.0, 0.004, 0.04] {
                let (a, b) = (leads(&stream, horizon), leads_batch(&stream, horizon));
                assert_eq!(a, b, "horizon {horizon}");
                nonempty += usize::from(!a.onsets.is_empty() && a.slip_imminent_false > 0);
            }
        }
        // The streams exercise onsets and false warnings, not only empty reports.
        assert!(nonempty > 100, "{nonempty}");
    }
}
