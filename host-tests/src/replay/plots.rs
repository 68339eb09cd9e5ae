//! The replay's PNG plots: ZMP in the sole, yaw moment against its friction limits, utilization,
//! from every `step`-th row ([`PlotPoints`], 3000 to 6000 points whatever the length).

use super::ReplayOptions;
use super::run::{ExactState, Record, Row, RowSink};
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

/// Points kept for the plots: every `step`-th row's record and the monitor's `u`.
pub struct PlotPoints<'a> {
    options: &'a ReplayOptions,
    step: usize,
    rows: Vec<(Record, Option<f64>)>,
}

/// The most rows [`PlotPoints`] keeps: beyond it every other one is dropped and the step doubles.
const MAX_PLOT_ROWS: usize = 6000;

impl<'a> PlotPoints<'a> {
    /// Keeps every `step`-th row, the step doubling whenever [`MAX_PLOT_ROWS`] are kept: 3000 to
    /// 6000 rows whatever the recording's length (known or not).
    pub fn new(options: &'a ReplayOptions) -> Self {
        PlotPoints {
            options,
            step: 1,
            rows: Vec::new(),
        }
    }

    /// Draws `zmp.png`, `yaw.png` and `utilization.png` into `dir`; `monitor_limit` names the
    /// monitor's slip limit in the legend (`None`: no monitor ran).
    pub fn draw(
        &self,
        dir: &std::path::Path,
        title: &str,
        monitor_limit: Option<&str>,
    ) -> crate::plots::PlotResult {
        use crate::plots::{Series, line_chart, palette, zmp_chart};
        std::fs::create_dir_all(dir)?;
        let zmp: Vec<(f64, f64)> = self
            .rows
            .iter()
            .filter_map(|(r, _)| r.zmp.map(|p| (p[0], p[1])))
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
        for (r, _) in &self.rows {
            if r.zmp.is_some() {
                mz.push((r.t, r.ground.moment[2]));
            } else {
                mz.push(nan);
            }
            match yaw_limits(self.options, r) {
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
            .rows
            .iter()
            .map(|(r, _)| r.u.map_or(nan, |u| (r.t, u)))
            .collect();
        let mut series = vec![Series::new("u exact", palette::BLUE, u)];
        if let Some(limit) = monitor_limit {
            let mu: Vec<(f64, f64)> = self
                .rows
                .iter()
                .map(|(r, m)| match (r.zmp, m) {
                    (Some(_), Some(u)) => (r.t, *u),
                    _ => nan,
                })
                .collect();
            let label = format!("u monitor ({limit})");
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

impl RowSink for PlotPoints<'_> {
    fn row(&mut self, row: &Row) -> Result<(), String> {
        if row.index.is_multiple_of(self.step) {
            self.rows
                .push((row.record, row.monitor.map(|m| m.utilization as f64)));
            if self.rows.len() >= MAX_PLOT_ROWS {
                let mut k = 0;
                self.rows.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.step *= 2;
            }
        }
        Ok(())
    }
}
