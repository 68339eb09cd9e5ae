//! The two CSV writers, streamed row by row: one row per sample (`--samples`) and the state
//! transitions (`--events`).
//!
//! A per-sample column is one entry of [`SAMPLE_COLUMNS`] (its name and how its cell is
//! written), so a new quantity is one more entry.

use super::ReplayOptions;
use super::run::{ExactState, Row, RowSink};
use soleguard::State;
use std::fmt::Write as _;
use std::io::Write;

/// How one per-sample cell is written: empty where the value is undefined.
pub type CellWriter = fn(&Row, &ReplayOptions, &mut String);

fn opt(out: &mut String, x: Option<f64>) {
    if let Some(x) = x {
        let _ = write!(out, "{x}");
    }
}

/// The `--samples` columns: `state`, `u_monitor`, `mu_required`, `time_to_slip_s` (the
/// forecast's time until `u` reaches 1 at its trend, empty when none) and `slip_imminent` (0/1)
/// are the monitor's (with its slip limit), the rest the exact `f64` model's; numbers in full (shortest round trip).
pub const SAMPLE_COLUMNS: &[(&str, CellWriter)] = &[
    ("t_s", |r, _, o| opt(o, Some(r.record.t))),
    ("stance", |r, _, o| {
        if let Some(k) = r.stance {
            let _ = write!(o, "{k}");
        }
    }),
    ("fz_n", |r, _, o| opt(o, Some(r.record.ground.force[2]))),
    ("state", |r, _, o| {
        if let Some(m) = &r.monitor {
            let _ = write!(o, "{:?}", m.state);
        }
    }),
    ("exact_state", |r, _, o| {
        let _ = write!(o, "{:?}", r.record.exact);
    }),
    ("zmp_x_m", |r, _, o| opt(o, r.record.zmp.map(|p| p[0]))),
    ("zmp_y_m", |r, _, o| opt(o, r.record.zmp.map(|p| p[1]))),
    ("tip_margin_m", |r, s, o| {
        opt(o, r.record.zmp.map(|p| s.sole.tip_margin(p)))
    }),
    ("u_t", |r, _, o| opt(o, r.record.u_translational)),
    ("u_monitor", |r, _, o| {
        opt(o, r.monitor.map(|m| m.utilization as f64))
    }),
    ("u_exact", |r, _, o| opt(o, r.record.u)),
    ("mu_required", |r, _, o| {
        opt(o, r.monitor.map(|m| m.mu_required as f64))
    }),
    ("mu_required_exact", |r, s, o| {
        opt(o, r.record.u.map(|u| u * s.mu))
    }),
    ("time_to_slip_s", |r, _, o| {
        opt(o, r.monitor.and_then(|m| m.time_to_slip).map(f64::from))
    }),
    ("slip_imminent", |r, _, o| {
        if let Some(m) = &r.monitor {
            o.push(if m.slip_imminent { '1' } else { '0' });
        }
    }),
];

/// Writes `--samples`: a header of [`SAMPLE_COLUMNS`], then one line per row.
pub struct SamplesCsv<'a, W: Write> {
    out: W,
    options: &'a ReplayOptions,
    line: String,
    name: String,
}

impl<'a, W: Write> SamplesCsv<'a, W> {
    /// Writes the header to `out` (`name` names it in errors).
    pub fn new(mut out: W, options: &'a ReplayOptions, name: &str) -> Result<Self, String> {
        let head: Vec<&str> = SAMPLE_COLUMNS.iter().map(|c| c.0).collect();
        writeln!(out, "{}", head.join(",")).map_err(|e| format!("{name}: {e}"))?;
        Ok(SamplesCsv {
            out,
            options,
            line: String::new(),
            name: name.to_string(),
        })
    }

    /// Flushes the output.
    pub fn finish(mut self) -> Result<(), String> {
        self.out.flush().map_err(|e| format!("{}: {e}", self.name))
    }
}

impl<W: Write> RowSink for SamplesCsv<'_, W> {
    fn row(&mut self, row: &Row) -> Result<(), String> {
        self.line.clear();
        for (k, (_, cell)) in SAMPLE_COLUMNS.iter().enumerate() {
            if k > 0 {
                self.line.push(',');
            }
            cell(row, self.options, &mut self.line);
        }
        self.line.push('\n');
        self.out
            .write_all(self.line.as_bytes())
            .map_err(|e| format!("{}: {e}", self.name))
    }
}

/// Writes `--events`: `t_s,source,from,to,zmp_x_m,zmp_y_m,utilization,mu_required`, one line
/// per state change of the exact model and of the monitor, in time order (the exact model's
/// first at the same sample).
pub struct EventsCsv<W: Write> {
    out: W,
    mu: f64,
    exact: bool,
    prev_exact: Option<ExactState>,
    prev_monitor: Option<State>,
    name: String,
}

impl<W: Write> EventsCsv<W> {
    /// Writes the header to `out`; `exact`: the exact model judged the samples (its changes are
    /// listed).
    pub fn new(mut out: W, mu: f64, exact: bool, name: &str) -> Result<Self, String> {
        writeln!(
            out,
            "t_s,source,from,to,zmp_x_m,zmp_y_m,utilization,mu_required"
        )
        .map_err(|e| format!("{name}: {e}"))?;
        Ok(EventsCsv {
            out,
            mu,
            exact,
            prev_exact: None,
            prev_monitor: None,
            name: name.to_string(),
        })
    }

    /// Flushes the output.
    pub fn finish(mut self) -> Result<(), String> {
        self.out.flush().map_err(|e| format!("{}: {e}", self.name))
    }
}

impl<W: Write> RowSink for EventsCsv<W> {
    fn row(&mut self, row: &Row) -> Result<(), String> {
        let r = &row.record;
        let zmp = match r.zmp {
            Some(p) => format!("{:.4},{:.4}", p[0], p[1]),
            None => ",".to_string(),
        };
        let io = |e: std::io::Error| format!("{}: {e}", self.name);
        if self.exact && self.prev_exact != Some(r.exact) {
            let from = self
                .prev_exact
                .map(|p| format!("{p:?}"))
                .unwrap_or_default();
            let u = r.u.or(r.u_translational).unwrap_or(0.0);
            writeln!(
                self.out,
                "{:.4},exact,{from},{:?},{zmp},{:.4},{:.4}",
                r.t,
                r.exact,
                u,
                u * self.mu
            )
            .map_err(io)?;
            self.prev_exact = Some(r.exact);
        }
        if let Some(m) = &row.monitor
            && self.prev_monitor != Some(m.state)
        {
            let from = self
                .prev_monitor
                .map(|p| format!("{p:?}"))
                .unwrap_or_default();
            writeln!(
                self.out,
                "{:.4},monitor,{from},{:?},{zmp},{:.4},{:.4}",
                r.t, m.state, m.utilization as f64, m.mu_required as f64
            )
            .map_err(|e| format!("{}: {e}", self.name))?;
            self.prev_monitor = Some(m.state);
        }
        Ok(())
    }
}
