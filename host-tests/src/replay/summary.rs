//! The figures of a replay, per stance and overall, and the `--json` summary.

use super::{Comparison, ExactState, InputFrame, Origin, Record, Replay, compare};
use serde::Serialize;
use std::collections::BTreeMap;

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

impl Replay {
    /// `true` for a sample loaded above the contact threshold.
    pub(super) fn loaded(&self, r: &Record) -> bool {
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
    pub(super) fn exact_seconds(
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
    pub(super) fn durations(&self) -> Vec<f64> {
        let t: Vec<f64> = self.records.iter().map(|r| r.t).collect();
        sample_durations(&t)
    }

    /// The monitor's and the exact model's figures over the samples `range`.
    pub fn figures(&self, range: std::ops::Range<usize>) -> Figures {
        self.figures_with(range, &self.durations())
    }

    /// [`Self::figures`] with the durations given.
    pub(super) fn figures_with(&self, range: std::ops::Range<usize>, dt: &[f64]) -> Figures {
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
}
