//! The replay's PNG plots: ZMP in the sole, yaw moment against its friction limits, utilization.

use super::{ExactState, Record, Replay, ReplayOptions};
use soleguard::{Contact, PressureLaw};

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

impl Replay {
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
