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

mod csv_out;
mod frame;
mod plots;
mod run;
mod stances;
mod summary;
mod text;
mod warnings;

pub use frame::{InputFrame, Origin, cop_centre, parse_axes, to_ground};
pub use plots::yaw_limits;
pub use run::{
    Comparison, ExactState, LimitChoice, MonitorRecord, Record, UNDER_EXACT_SLACK,
    attach_exact_comparison, attach_monitor, attach_monitor_with, compare, judge_exact,
    runtime_budget,
};
pub use stances::{Stance, find_stances};
pub use summary::{ExactSummary, Figures, JsonSummary, StanceSummary, sample_durations};

use run::monitor_config;
use soleguard::ConfigError;
use soleguard::Sole;
pub use soleguard_logs::sole::parse_sole;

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

/// `"(x, y)"` with 4 decimals (m).
fn point_text(c: [f64; 2]) -> String {
    format!("({:.4}, {:.4})", c[0], c[1])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trace::TraceSample;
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
