//! The figures of a replay, per stance and overall, and the `--json` summary, accumulated row by
//! row ([`Summarizer`]), one stance at a time: streamed, memory stays flat in the number of
//! stances too.

use super::run::{Comparison, ExactState, Row, RowSink};
use super::stances::Stance;
use super::warnings::{StanceNotes, StanceWarnings, Tally, warnings};
use super::{InputFrame, Origin, ReplayOptions};
use serde::Serialize;
use soleguard::State;
use std::collections::BTreeMap;

/// Figures over some samples (one stance or the whole recording): the monitor's and the exact
/// model's. The maxima are over the loaded samples, `Fz` above the contact threshold
/// (`loaded_above_fz_n` of the [`JsonSummary`]), never down to the monitor's leave threshold.
/// The `exact_*` figures are null when the exact model did not run (`--no-exact`).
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
    pub exact_max_utilization: Option<f64>,
    /// Time of that `u` (s), or null.
    pub exact_max_utilization_t_s: Option<f64>,
    /// The exact model's largest `μ_required = u μ` over the same samples.
    pub exact_max_mu_required: Option<f64>,
    /// Seconds per exact state.
    pub exact_seconds_in_state: Option<BTreeMap<String, f64>>,
    /// Loaded samples the exact model could not judge (state `OutOfRange`).
    pub exact_out_of_range_samples: Option<usize>,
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
    /// The time-to-slip forecast's warnings and leads in this stance, against the `SlipRisk`
    /// threshold's (null when no monitor ran).
    pub forecast: Option<crate::forecast_study::StanceForecast>,
}

/// Loaded samples that could not be judged, by why: the monitor's faults and the exact model's
/// out-of-range samples.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Faults {
    /// Loaded samples: `Fz` above the contact threshold, or a wrench that is not finite after
    /// the frame transform (its `Fz` unknown), or a monitor fault on input it cannot take in
    /// (`NonFinite`, `Saturated`).
    pub loaded_samples: usize,
    /// Loaded samples the monitor reports as a fault (other than `Chatter`, whose samples keep
    /// their valid numbers) or the exact model cannot judge.
    pub fault_samples: usize,
    /// `fault_samples / loaded_samples` (0 without loaded samples).
    pub fault_share: f64,
    /// The share above which the replay warns and exits with status 4 (`--max-fault-percent`).
    pub max_fault_share: f64,
    /// Loaded samples per monitor fault (`Fault(NonFinite)`, …) and `exact OutOfRange`.
    pub by_kind: BTreeMap<String, usize>,
    /// Samples (loaded or not) with a finite input value beyond `f32`'s range (±3.4e38): the
    /// monitor's number type cannot hold it (its verdict is `Fault(NonFinite)`).
    pub beyond_f32_samples: usize,
}

impl Faults {
    /// `true` when more than the allowed share of loaded samples are faults.
    pub fn exceeded(&self) -> bool {
        self.fault_samples > 0 && self.fault_share > self.max_fault_share
    }
}

/// `true` for a monitor state whose numbers are not a verdict on the sample: every fault but
/// `Chatter` (whose loaded samples keep their valid numbers and feed the evidence).
fn unjudged(state: State) -> bool {
    matches!(state, State::Fault(f) if f != soleguard::Fault::Chatter)
}

/// The default of `--max-fault-percent`, as a share: 1 %.
pub const DEFAULT_MAX_FAULT_SHARE: f64 = 0.01;

/// The summary `--json` prints.
///
/// The monitor figures (`first_slip_s`, …) describe the monitor with the chosen slip limit
/// (`monitor_limit`; the exact model's own when no monitor ran); `table_*` compare the table
/// monitor with the same monitor run on the exact model (null when the tables did not run, i.e.
/// `--limit exact`, or the exact model did not, `--no-exact`); `exact_*` are the exact `f64`
/// model's own per-sample verdicts (no debounce, no hysteresis).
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
    /// The first sample's time as the recording gives it (s): every other time here is seconds
    /// from it. Null for an empty recording.
    pub start_time_s: Option<f64>,
    /// A ROS 2 bag's first sample time, nanoseconds since the Unix epoch (exact); null for
    /// other recordings.
    pub start_time_epoch_ns: Option<i64>,
    /// The whole recording's figures.
    #[serde(flatten)]
    pub overall: Figures,
    /// Samples whose table-monitor and exact-limit-monitor states differ (slip kind included),
    /// counting samples the tables do not cover.
    pub table_exact_disagreements: Option<usize>,
    /// Samples where the table monitor's `u` is below the exact-limit monitor's (relative slack
    /// [`super::UNDER_EXACT_SLACK`]): the tables under-report.
    pub table_under_exact_samples: Option<usize>,
    /// Samples where the exact-limit monitor is `Slipping` and the table monitor is not.
    pub table_missed_slip_samples: Option<usize>,
    /// The tables' guarantee on this recording: `true` when no sample has the table's `u`
    /// below the exact one, `false` when some has (a warning says so and `soleguard-replay`
    /// exits with status 3), null when nothing was compared.
    pub table_guarantee_held: Option<bool>,
    /// Loaded samples that could not be judged ([`Faults`]).
    pub faults: Faults,
    /// Per stance ([`super::find_stances`]); when the summary streams them
    /// ([`Summarizer::streaming`]), only the stance still open.
    pub stances: Vec<StanceSummary>,
    /// Stances in the recording (so far).
    #[serde(skip)]
    pub stance_count: usize,
    /// What looks wrong with the data or the options (also printed to stderr).
    pub warnings: Vec<String>,
}

impl JsonSummary {
    /// `true` when the table monitor's `u` was below the exact-limit monitor's on some sample.
    pub fn guarantee_violated(&self) -> bool {
        self.table_guarantee_held == Some(false)
    }

    /// `true` when more than the allowed share of loaded samples could not be judged.
    pub fn too_many_faults(&self) -> bool {
        self.faults.exceeded()
    }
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

/// The figures of some samples, accumulated one row at a time.
#[derive(Clone, Debug, Default)]
pub(super) struct FigAcc {
    exact_seconds: [f64; ExactState::ALL.len()],
    exact_first_slip: Option<f64>,
    exact_first_tip: Option<f64>,
    exact_out_of_range: usize,
    pub(super) exact_slipping: usize,
    exact_max_u: f64,
    exact_max_u_t: Option<f64>,
    seconds: Vec<(State, f64)>,
    first_slip: Option<f64>,
    first_tip: Option<f64>,
    max_u: f64,
    max_u_t: Option<f64>,
    max_mu_required: f64,
}

impl FigAcc {
    fn add(&mut self, row: &Row, fz_min: f64) {
        let r = &row.record;
        let loaded = r.ground.force[2] > fz_min;
        self.exact_seconds[r.exact.index()] += row.dt;
        match r.exact {
            ExactState::Slipping => {
                self.exact_first_slip.get_or_insert(r.t);
                self.exact_slipping += 1;
            }
            ExactState::Tipping => {
                self.exact_first_tip.get_or_insert(r.t);
            }
            ExactState::OutOfRange => self.exact_out_of_range += 1,
            _ => {}
        }
        if let Some(u) = r.u
            && loaded
            && (self.exact_max_u_t.is_none() || u > self.exact_max_u)
        {
            self.exact_max_u = u;
            self.exact_max_u_t = Some(r.t);
        }
        if let Some(m) = &row.monitor {
            match self.seconds.iter_mut().find(|(s, _)| *s == m.state) {
                Some((_, secs)) => *secs += row.dt,
                None => self.seconds.push((m.state, row.dt)),
            }
            if matches!(m.state, State::Slipping(_)) {
                self.first_slip.get_or_insert(r.t);
            }
            if m.state == State::Tipping {
                self.first_tip.get_or_insert(r.t);
            }
            if loaded && !unjudged(m.state) {
                let u = m.utilization as f64;
                if self.max_u_t.is_none() || u > self.max_u {
                    self.max_u = u;
                    self.max_u_t = Some(r.t);
                }
                self.max_mu_required = self.max_mu_required.max(m.mu_required as f64);
            }
        }
    }

    /// The figures; `monitor`: a monitor ran, `exact`: the exact model judged every sample.
    fn figures(&self, mu: f64, monitor: bool, exact: bool) -> Figures {
        let mut exact_seconds = BTreeMap::new();
        for s in ExactState::ALL {
            let secs = self.exact_seconds[s.index()];
            if s != ExactState::NotJudged || secs > 0.0 {
                exact_seconds.insert(format!("{s:?}"), secs);
            }
        }
        round_seconds(&mut exact_seconds);
        let mut f = Figures {
            first_slip_s: self.first_slip,
            first_tip_s: self.first_tip,
            max_utilization: self.max_u,
            max_utilization_t_s: self.max_u_t,
            max_mu_required: self.max_mu_required,
            seconds_in_state: BTreeMap::new(),
            exact_first_slip_s: self.exact_first_slip,
            exact_first_tip_s: self.exact_first_tip,
            exact_max_utilization: Some(self.exact_max_u),
            exact_max_utilization_t_s: self.exact_max_u_t,
            exact_max_mu_required: Some(self.exact_max_u * mu),
            exact_seconds_in_state: Some(exact_seconds),
            exact_out_of_range_samples: Some(self.exact_out_of_range),
        };
        if monitor {
            for name in ["NoContact", "Stable", "TipRisk", "Tipping", "SlipRisk"] {
                f.seconds_in_state.insert(name.to_string(), 0.0);
            }
            for (s, secs) in &self.seconds {
                *f.seconds_in_state.entry(format!("{s:?}")).or_insert(0.0) += secs;
            }
            round_seconds(&mut f.seconds_in_state);
        } else {
            f.first_slip_s = f.exact_first_slip_s;
            f.first_tip_s = f.exact_first_tip_s;
            f.max_utilization = self.exact_max_u;
            f.max_utilization_t_s = f.exact_max_utilization_t_s;
            f.max_mu_required = self.exact_max_u * mu;
            f.seconds_in_state = f.exact_seconds_in_state.clone().unwrap_or_default();
        }
        if !exact {
            f.exact_first_slip_s = None;
            f.exact_max_utilization = None;
            f.exact_max_utilization_t_s = None;
            f.exact_max_mu_required = None;
            f.exact_seconds_in_state = None;
            f.exact_out_of_range_samples = None;
        }
        f
    }
}

/// A stance's figures and counts as its rows arrive.
#[derive(Clone, Debug, Default)]
struct StanceAcc {
    figures: FigAcc,
    loaded: usize,
    notes: StanceNotes,
    first_heavy_x: Option<f64>,
    last_heavy_x: Option<f64>,
    forecast: Option<crate::forecast_study::LeadTracker>,
}

/// Where finished stance summaries go when they are streamed ([`Summarizer::streaming`]).
pub type StanceOut<'a> = Box<dyn FnMut(&StanceSummary) -> Result<(), String> + 'a>;

/// Builds the [`JsonSummary`] from the rows of a run, one stance at a time: a stance's summary is
/// finished when the next stance starts and then kept (or streamed out), so memory is flat in
/// the number of stances when streamed.
pub struct Summarizer<'a> {
    options: &'a ReplayOptions,
    monitor_limit: Option<String>,
    exact: bool,
    compared: bool,
    samples: usize,
    overall: FigAcc,
    /// The stance being read and its figures so far.
    current: Option<(Stance, StanceAcc)>,
    /// Finished stance summaries, when not streamed.
    kept: Vec<StanceSummary>,
    stream: Option<StanceOut<'a>>,
    stance_warnings: StanceWarnings,
    stance_count: usize,
    tally: Tally,
    comparison: Comparison,
    faults: Faults,
    start: Option<super::Start>,
}

impl<'a> Summarizer<'a> {
    /// A summary of a run with options `options`; the monitor's slip limit name when a monitor
    /// runs, `exact` when the exact model judges every sample, `compared` when the table
    /// monitor is compared with the exact-limit monitor. The stances come with the rows
    /// ([`RowSink::stance`]).
    pub fn new(
        options: &'a ReplayOptions,
        monitor_limit: Option<String>,
        exact: bool,
        compared: bool,
    ) -> Self {
        Summarizer {
            options,
            monitor_limit,
            exact,
            compared,
            samples: 0,
            overall: FigAcc::default(),
            current: None,
            kept: Vec::new(),
            stream: None,
            stance_warnings: StanceWarnings::default(),
            stance_count: 0,
            tally: Tally::default(),
            comparison: Comparison::default(),
            faults: Faults {
                max_fault_share: DEFAULT_MAX_FAULT_SHARE,
                ..Faults::default()
            },
            start: None,
        }
    }

    /// Hands each finished stance's summary to `out` instead of keeping it: the
    /// [`JsonSummary::stances`] of [`Self::summary`] then holds only the stance still open.
    pub fn streaming(mut self, out: StanceOut<'a>) -> Self {
        self.stream = Some(out);
        self
    }

    /// Warns and fails the run (exit status 4) above this share of faulty loaded samples.
    pub fn with_max_fault_share(mut self, share: f64) -> Self {
        self.faults.max_fault_share = share;
        self
    }

    /// The recording's first sample time as recorded ([`JsonSummary::start_time_s`]).
    pub fn with_start(mut self, start: Option<super::Start>) -> Self {
        self.start = start;
        self
    }

    /// The exact model's figures over the whole recording so far.
    pub fn exact_summary(&self) -> ExactSummary {
        let f = self.overall.figures(self.options.mu, false, true);
        ExactSummary {
            first_slip_s: f.exact_first_slip_s,
            first_tip_s: f.exact_first_tip_s,
            max_utilization: f.exact_max_utilization.unwrap_or(0.0),
            max_utilization_t: f.exact_max_utilization_t_s.unwrap_or(0.0),
            seconds_in_state: f.exact_seconds_in_state.unwrap_or_default(),
            slipping_samples: self.overall.exact_slipping,
            out_of_range_samples: f.exact_out_of_range_samples.unwrap_or(0),
        }
    }

    /// The summary of one stance's rows.
    fn stance_summary(&self, st: &Stance, acc: &StanceAcc) -> StanceSummary {
        StanceSummary {
            index: st.index,
            start_s: st.start_s,
            end_s: st.end_s,
            loaded_samples: acc.loaded,
            origin_m: st.origin,
            cop_travel_x_m: acc.first_heavy_x.zip(acc.last_heavy_x).map(|(a, b)| b - a),
            figures: acc
                .figures
                .figures(self.options.mu, self.monitor_limit.is_some(), self.exact),
            forecast: acc.forecast.as_ref().map(|f| f.stance_forecast(self.exact)),
        }
    }

    /// Finishes the open stance: its summary kept or streamed, its warnings counted.
    fn close_stance(&mut self) -> Result<(), String> {
        let Some((st, acc)) = self.current.take() else {
            return Ok(());
        };
        let summary = self.stance_summary(&st, &acc);
        self.stance_warnings
            .add(self.options, &st, &acc.notes, &summary);
        self.stance_count += 1;
        match self.stream.as_mut() {
            Some(out) => out(&summary),
            None => {
                self.kept.push(summary);
                Ok(())
            }
        }
    }

    /// The summary of the rows so far (the open stance included).
    pub fn summary(&self) -> JsonSummary {
        let o = self.options;
        let monitor = self.monitor_limit.is_some();
        let (origin, belt) = match o.frame {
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
        let mut stances = self.kept.clone();
        let mut sw = self.stance_warnings;
        let mut count = self.stance_count;
        if let Some((st, acc)) = &self.current {
            let summary = self.stance_summary(st, acc);
            sw.add(o, st, &acc.notes, &summary);
            count += 1;
            stances.push(summary);
        }
        let c = self.compared.then_some(self.comparison);
        let mut faults = self.faults.clone();
        if faults.loaded_samples > 0 {
            faults.fault_share = faults.fault_samples as f64 / faults.loaded_samples as f64;
        }
        JsonSummary {
            samples: self.samples,
            monitor_limit: self.monitor_limit.clone().unwrap_or("none".into()),
            loaded_above_fz_n: o.fz_min,
            origin: origin.to_string(),
            belt_speed_m_s: belt,
            start_time_s: self.start.map(|s| s.t_s),
            start_time_epoch_ns: self.start.and_then(|s| s.epoch_ns),
            overall: self.overall.figures(o.mu, monitor, self.exact),
            table_exact_disagreements: c.map(|c| c.disagreements),
            table_under_exact_samples: c.map(|c| c.under_exact),
            table_missed_slip_samples: c.map(|c| c.missed_slip),
            table_guarantee_held: c.map(|c| c.under_exact == 0),
            warnings: warnings(o, &sw, &self.tally, c.as_ref(), &faults),
            faults,
            stance_count: count,
            stances,
        }
    }
}

impl Summarizer<'_> {
    /// Counts `row` into [`Faults`].
    fn count_faults(&mut self, row: &Row) {
        let r = &row.record;
        let g = &r.ground;
        let input = [row.input.force, row.input.moment];
        let beyond = input
            .iter()
            .flatten()
            .any(|x| x.is_finite() && x.abs() > f32::MAX as f64);
        self.faults.beyond_f32_samples += usize::from(beyond);
        let faults = [&row.monitor, &row.exact_monitor]
            .into_iter()
            .flatten()
            .filter(|s| unjudged(s.state))
            .find_map(|s| match s.state {
                State::Fault(f) => Some(f),
                _ => None,
            });
        let unreadable = matches!(
            faults,
            Some(soleguard::Fault::NonFinite | soleguard::Fault::Saturated)
        );
        let loaded = g.force[2] > self.options.fz_min || !g.is_finite() || unreadable;
        if !loaded {
            return;
        }
        self.faults.loaded_samples += 1;
        let out_of_range = r.exact == ExactState::OutOfRange;
        if let Some(f) = faults {
            *self
                .faults
                .by_kind
                .entry(format!("Fault({f:?})"))
                .or_insert(0) += 1;
        }
        if out_of_range {
            *self
                .faults
                .by_kind
                .entry("exact OutOfRange".into())
                .or_insert(0) += 1;
        }
        self.faults.fault_samples += usize::from(faults.is_some() || out_of_range);
    }
}

impl RowSink for Summarizer<'_> {
    fn stance(&mut self, stance: &Stance) -> Result<(), String> {
        self.close_stance()?;
        self.current = Some((stance.clone(), StanceAcc::default()));
        Ok(())
    }

    fn row(&mut self, row: &Row) -> Result<(), String> {
        let o = self.options;
        self.samples += 1;
        self.overall.add(row, o.fz_min);
        let fz = row.record.ground.force[2];
        self.tally.add(fz, o.fz_min);
        if let (Some(t), Some(e)) = (&row.monitor, &row.exact_monitor) {
            self.comparison.add(row.record.t, t, e);
        }
        self.count_faults(row);
        if let Some((st, acc)) = self.current.as_mut()
            && row.stance == Some(st.index)
        {
            acc.figures.add(row, o.fz_min);
            if let Some(m) = &row.monitor {
                let f = acc
                    .forecast
                    .get_or_insert_with(crate::forecast_study::LeadTracker::for_replay);
                f.add(row.record.t, m, row.record.exact);
            }
            if st.loaded.contains(&row.index) {
                acc.loaded += usize::from(fz > o.fz_min);
                acc.notes.add(o, st, &row.record);
                if fz > 0.25 * st.peak_fz
                    && let Some(p) = row.record.ground.zmp()
                {
                    acc.first_heavy_x.get_or_insert(p[0]);
                    acc.last_heavy_x = Some(p[0]);
                }
            }
        }
        Ok(())
    }
}
