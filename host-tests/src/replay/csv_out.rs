//! The two CSV writers: one row per sample (`--samples`) and the state transitions (`--events`).

use super::{ExactState, Record, Replay};

impl Replay {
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
}
