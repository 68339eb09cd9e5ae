//! Replays an F/T recording through the exact model (and, side by side, the firmware's monitor
//! with its tables) and summarises what happened: states over time, first slip and tip, peak
//! utilization, per stance and overall.
//!
//! A recording ([`Source`]) is read twice at once, each time as a stream from the file itself
//! (no temporary copy is made, so nothing is left behind however the tool ends): a stance scan
//! running ahead splits it into stances (runs of samples loaded above `fz_min / 2` that reach
//! `fz_min`, [`StanceScanner`]) and places the sole of each for ground-frame data (a force plate,
//! a treadmill: [`Origin`], with the belt in [`InputFrame::Ground`]'s `belt_speed`), while the
//! run judges every sample ([`run`]), the exact model spread over every core. The stances and
//! rows go to sinks ([`RowSink`]): the summary ([`Summarizer`], with warnings when the data look
//! mis-signed, misplaced or in the wrong frame), the CSV writers, the plots. Memory stays flat
//! in the recording's length and its number of stances.
//!
//! With the tables, the monitor also runs a second time with the exact model as its slip limit
//! (`ExactLimit`, same configuration, same `f32` samples), so the two monitors differ only in the
//! slip limit: the summary counts every sample whose states differ and every sample where the
//! tables' `u` is below the exact one, including samples the tables do not cover (where the
//! monitor falls back to `|F|/(μFz)`). A sample below exact breaks the tables' guarantee: the
//! summary says so first ([`JsonSummary::table_guarantee_held`]).

mod bag;
mod csv_out;
mod frame;
mod input;
mod mcap_out;
mod plots;
mod run;
mod stances;
mod summary;
mod text;
mod warnings;

pub use bag::{Bag, Topic, WrenchType, decode_wrench, is_bag};
pub use csv_out::{CellWriter, EventsCsv, SAMPLE_COLUMNS, SamplesCsv};
pub use frame::{InputFrame, Origin, parse_axes, to_ground};
pub use input::{Kind, Samples, Source, Start, kind_of, read_small};
pub use mcap_out::{McapOut, TOPICS};
pub use plots::{PlotPoints, yaw_limits};
pub use run::{
    Comparison, ExactState, Fan, LimitChoice, MonitorLimit, MonitorRecord, Record, Row, RowSink,
    RunSpec, RunStats, UNDER_EXACT_SLACK, compare, exact_bounds, judge_exact, judge_geometry, run,
    runtime_budget, table_for,
};
pub use stances::{CopSamples, MAX_KEPT, Stance, StanceScanner, TRIM, find_stances};
pub use summary::{
    DEFAULT_MAX_FAULT_SHARE, ExactSummary, Faults, Figures, JsonSummary, StanceOut, StanceSummary,
    Summarizer, sample_durations,
};
pub use text::summary_table;

use run::monitor_config;
use soleguard::{ConfigError, SlipLimit, Sole};
pub use soleguard_logs::sole::parse_sole;

use crate::trace::TraceSample;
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
                    "--mu {:?}: out of the monitor's range (f32, from {} to {})",
                    self.mu,
                    soleguard::monitor::config::MIN_MU,
                    soleguard::monitor::config::MAX_MU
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

/// Everything a replay of samples in memory found, sample by sample (for tests and small
/// recordings; `soleguard-replay` streams instead).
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
    /// Which slip limit the monitor ran with (e.g. `tables`, `exact limit`).
    pub monitor_limit: String,
    /// The same monitor's verdicts with the exact model as its slip limit, when [`Self::monitor`]
    /// ran with tables.
    pub exact_monitor: Option<Vec<MonitorRecord>>,
    summary: JsonSummary,
    exact_summary: ExactSummary,
}

/// The stances of `source` and their sole placement, as a list (for a replay kept in memory;
/// [`run`] finds them as it goes); `progress(k)` after every `k` samples.
pub fn scan(
    source: &Source,
    options: &ReplayOptions,
    progress: &dyn Fn(u64),
) -> Result<Vec<Stance>, String> {
    scan_into(source, options, progress)
}

fn scan_into(
    source: &Source,
    options: &ReplayOptions,
    progress: &dyn Fn(u64),
) -> Result<Vec<Stance>, String> {
    let mut scanner = StanceScanner::new(options.frame, options.fz_min);
    let mut k = 0;
    for s in source.open()? {
        let s = s?;
        scanner.push(s.t, &options.frame.unplaced(&s.wrench));
        k += 1;
        if k == 4096 {
            progress(k);
            k = 0;
        }
    }
    progress(k);
    Ok(scanner.finish())
}

/// Collects every row of a run in memory.
struct Collector {
    records: Vec<Record>,
    monitor: Vec<MonitorRecord>,
    exact_monitor: Vec<MonitorRecord>,
}

impl RowSink for Collector {
    fn row(&mut self, row: &Row) -> Result<(), String> {
        self.records.push(row.record);
        if let Some(m) = &row.monitor {
            self.monitor.push(MonitorRecord::of(m));
        }
        if let Some(m) = &row.exact_monitor {
            self.exact_monitor.push(MonitorRecord::of(m));
        }
        Ok(())
    }
}

impl Replay {
    /// Runs the exact model over the samples (a monitor is attached by [`attach_monitor_with`]).
    /// Times must increase, by at least 1 µs per sample, as [`crate::trace::read_trace`] ensures.
    pub fn exact(samples: &[TraceSample], options: ReplayOptions) -> Self {
        let spec = RunSpec::<soleguard::ExactLimit> {
            monitor: None,
            exact: true,
            summary_only: false,
        };
        Self::collect(samples, options, spec)
    }

    /// Runs `spec` over the samples, keeping every row; a run that fails (a monitor the options
    /// cannot configure) keeps no rows and says why in its warnings.
    pub fn collect<L: SlipLimit>(
        samples: &[TraceSample],
        options: ReplayOptions,
        spec: RunSpec<L>,
    ) -> Self {
        let source = Source::Memory(samples);
        let stances = scan(&source, &options, &|_| {}).unwrap_or_default();
        let limit_name = spec.monitor.as_ref().map(|(_, n)| n.clone());
        let compared = matches!(spec.monitor, Some((MonitorLimit::Table(_), _))) && spec.exact;
        let exact = spec.exact;
        let mut all = Collector {
            records: Vec::with_capacity(samples.len()),
            monitor: Vec::new(),
            exact_monitor: Vec::new(),
        };
        let mut summary = Summarizer::new(&options, limit_name.clone(), exact, compared);
        let ran = run(
            &source,
            &options,
            spec,
            &mut Fan(vec![&mut all, &mut summary]),
            &|_| {},
        );
        let mut json = summary.summary();
        let exact_summary = summary.exact_summary();
        if let Err(e) = ran {
            json.warnings.insert(0, e);
        }
        let Collector {
            records,
            monitor,
            exact_monitor,
        } = all;
        Replay {
            options,
            records,
            monitor: limit_name.is_some().then_some(monitor),
            monitor_limit: limit_name.unwrap_or_default(),
            exact_monitor: compared.then_some(exact_monitor),
            stances,
            summary: json,
            exact_summary,
        }
    }

    /// The exact model's summary.
    pub fn exact_summary(&self) -> ExactSummary {
        self.exact_summary.clone()
    }

    /// The `--json` summary.
    pub fn json_summary(&self) -> JsonSummary {
        self.summary.clone()
    }

    /// What looks wrong ([`JsonSummary::warnings`]).
    pub fn warnings(&self) -> Vec<String> {
        self.summary.warnings.clone()
    }

    /// The table/exact comparison, when the table monitor and the exact-limit monitor both ran.
    pub fn comparison(&self) -> Option<Comparison> {
        Some(compare(
            self.monitor.as_ref()?,
            self.exact_monitor.as_ref()?,
        ))
    }

    /// The human-readable summary ([`summary_table`]).
    pub fn summary_table(&self) -> String {
        summary_table(&self.summary, &self.options)
    }
}

/// The exit status of a run whose tables' guarantee failed: on some sample the table monitor's
/// `u` was below the exact-limit monitor's.
pub const GUARANTEE_VIOLATED: u8 = 3;

/// The exit status of a run where more than the allowed share of the loaded samples could not
/// be judged (`--max-fault-percent`, default 1 %).
pub const TOO_MANY_FAULTS: u8 = 4;

/// The exit status `soleguard-replay` ends a completed run with: [`GUARANTEE_VIOLATED`] when the
/// guarantee failed and `allow_under_exact` (`--allow-under-exact`) is not given, else
/// [`TOO_MANY_FAULTS`] when more than the allowed share of loaded samples are faults, else 0.
pub fn exit_status(summary: &JsonSummary, allow_under_exact: bool) -> u8 {
    if summary.guarantee_violated() && !allow_under_exact {
        GUARANTEE_VIOLATED
    } else if summary.too_many_faults() {
        TOO_MANY_FAULTS
    } else {
        0
    }
}

/// Runs the monitor with the chosen slip limit over the samples (with the tables, also the
/// exact-limit monitor they are compared with), replacing the replay's rows.
pub fn attach_monitor_with(
    replay: &mut Replay,
    samples: &[TraceSample],
    choice: LimitChoice,
) -> Result<(), String> {
    match choice {
        LimitChoice::Exact => {
            let spec = RunSpec::<soleguard::ExactLimit> {
                monitor: Some((MonitorLimit::Exact, "exact limit".into())),
                exact: true,
                summary_only: false,
            };
            *replay = Replay::collect(samples, replay.options, spec);
            Ok(())
        }
        LimitChoice::Tables => {
            let (table, name) = table_for(replay.options.sole)?;
            attach_monitor(replay, samples, table, name)
        }
    }
}

/// Runs the monitor with the slip limit `limit` (called `limit_name`) over the samples, and the
/// exact-limit monitor it is compared with, replacing the replay's rows.
pub fn attach_monitor<L: SlipLimit>(
    replay: &mut Replay,
    samples: &[TraceSample],
    limit: L,
    limit_name: &str,
) -> Result<(), String> {
    let spec = RunSpec {
        monitor: Some((MonitorLimit::Table(limit), limit_name.to_string())),
        exact: true,
        summary_only: false,
    };
    *replay = Replay::collect(samples, replay.options, spec);
    match replay.summary.warnings.first() {
        Some(w) if replay.records.is_empty() && !samples.is_empty() => Err(w.clone()),
        _ => Ok(()),
    }
}

/// `"(x, y)"` with 4 decimals (m).
fn point_text(c: [f64; 2]) -> String {
    format!("({:.4}, {:.4})", c[0], c[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use soleguard::Wrench;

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
