//! The time-to-slip forecast study: lead time and false warnings of `slip_imminent` against the
//! `SlipRisk` threshold, on generated ramps, the bundled traces and the real stances, for several
//! filter time constants, horizons and minimum utilizations. Prints a markdown table; `--plot`
//! draws lead time against ramp speed for the default settings.
//!
//! `cargo run --release -p soleguard-host-tests --bin soleguard-forecast-study -- --plot
//! docs/figures/forecast-lead.png`

use clap::Parser;
use soleguard::monitor::ForecastSettings;
use soleguard_host_tests::forecast_study::{
    LeadReport, RampKind, Recording, leads, median, ramp_recording, ramp_set, real_recording, run,
    trace_recording,
};
use soleguard_host_tests::plots::{Series, line_chart, palette};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(about = "Lead time and false warnings of the time-to-slip forecast against SlipRisk")]
struct Args {
    /// Seed of the generated ramps.
    #[arg(long, default_value_t = 20261222)]
    seed: u64,
    /// Repository root (traces/, data/real/).
    #[arg(long, default_value = ".")]
    root: PathBuf,
    /// Draw lead time against ramp speed (default settings and SlipRisk) to this PNG.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Filter time constants to try (ms, comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "5,10,20")]
    tau_ms: Vec<f64>,
    /// Horizons to try (ms, comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "20,40,60,80")]
    horizon_ms: Vec<f64>,
    /// Minimum utilizations to try (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "0.5,0.6,0.7")]
    min_u: Vec<f64>,
}

/// Figures of one setting over one group of recordings.
#[derive(Default)]
struct Group {
    imminent_leads: Vec<f64>,
    risk_leads: Vec<f64>,
    onsets: usize,
    imminent_missed: usize,
    risk_missed: usize,
    /// Onsets where `slip_imminent` rose later than `SlipRisk`.
    later: usize,
    imminent_false: usize,
    risk_false: usize,
    /// Rises of `slip_imminent` and of `SlipRisk` (warning episodes).
    imminent_warnings: usize,
    risk_warnings: usize,
}

impl Group {
    fn add(&mut self, r: &LeadReport) {
        for o in &r.onsets {
            self.onsets += 1;
            match o.slip_imminent_lead_s {
                Some(l) => self.imminent_leads.push(l),
                None => self.imminent_missed += 1,
            }
            match o.slip_risk_lead_s {
                Some(l) => self.risk_leads.push(l),
                None => self.risk_missed += 1,
            }
            let (a, b) = (
                o.slip_imminent_lead_s.unwrap_or(f64::NEG_INFINITY),
                o.slip_risk_lead_s.unwrap_or(f64::NEG_INFINITY),
            );
            if a < b - 1e-9 {
                self.later += 1;
            }
        }
        self.imminent_false += r.slip_imminent_false;
        self.risk_false += r.slip_risk_false;
        self.imminent_warnings += r.slip_imminent_warnings;
        self.risk_warnings += r.slip_risk_warnings;
    }

    /// Warning episodes, `slip_imminent` / `SlipRisk`.
    fn episodes(&self) -> String {
        format!("{} / {}", self.imminent_warnings, self.risk_warnings)
    }

    fn lead_text(&self) -> String {
        let ms = |x: Option<f64>| x.map_or("–".into(), |v| format!("{:.1}", v * 1e3));
        format!(
            "{} / {}",
            ms(median(&self.imminent_leads)),
            ms(median(&self.risk_leads))
        )
    }
}

fn main() -> ExitCode {
    let a = Args::parse();
    match study(&a) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("soleguard-forecast-study: {e}");
            ExitCode::FAILURE
        }
    }
}

fn study(a: &Args) -> Result<(), String> {
    let cases = ramp_set(a.seed);
    eprintln!("{} generated loads, exact model ...", cases.len());
    let ramps: Vec<Recording> = cases.iter().map(ramp_recording).collect();
    let mut traces = Vec::new();
    let mut names: Vec<PathBuf> = std::fs::read_dir(a.root.join("traces"))
        .map_err(|e| format!("traces/: {e}"))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    names.sort();
    for p in &names {
        traces.push(trace_recording(p)?);
    }
    let mut real = Vec::new();
    let mut real_names: Vec<PathBuf> = std::fs::read_dir(a.root.join("data/real"))
        .map_err(|e| format!("data/real/: {e}"))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    real_names.sort();
    for p in &real_names {
        for mu in [0.6, 0.35] {
            real.push(real_recording(p, mu)?);
        }
    }

    println!(
        "Generated set: {} loads (seed {}), {} bundled traces, {} real stances × μ 0.6 / 0.35 \
         (data/real: Kinetics Toolkit, F. Chénier, Apache-2.0).\n",
        ramps.len(),
        a.seed,
        traces.len(),
        real_names.len()
    );
    println!(
        "| τ (ms) | horizon (ms) | min u | fast ramps: median lead imminent / SlipRisk (ms) | \
         ratio | all slip ramps: median lead (ms) | later than SlipRisk | steady plateaus ≤ 0.9 \
         at 0.5 % / 2 %: warning episodes imminent / SlipRisk | rises to plateaus ≤ 0.9 at \
         0.5 % / 2 %: episodes imminent / SlipRisk | all rises to plateaus: false | traces: \
         onsets, lead (ms), false | real stances: onsets, lead (ms), false |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for &tau in &a.tau_ms {
        for &h in &a.horizon_ms {
            for &min_u in &a.min_u {
                let settings = ForecastSettings {
                    time_constant_s: (tau * 1e-3) as f32,
                    horizon_s: (h * 1e-3) as f32,
                    min_utilization: min_u as f32,
                };
                let row = evaluate(&ramps, &traces, &real, settings)?;
                println!(
                    "| {tau} | {h} | {min_u} | {} | {} | {} | {} | {}; {} | {}; {} | {} / {} | \
                     {}, {}, {} / {} | {}, {}, {} / {} |",
                    row.fast.lead_text(),
                    match (
                        median(&row.fast.imminent_leads),
                        median(&row.fast.risk_leads)
                    ) {
                        (Some(x), Some(y)) if y > 0.0 => format!("{:.2}", x / y),
                        _ => "–".into(),
                    },
                    row.slips.lead_text(),
                    row.slips.later + row.traces.later + row.real.later,
                    row.steady[0].episodes(),
                    row.steady[1].episodes(),
                    row.rises[0].episodes(),
                    row.rises[1].episodes(),
                    row.plateaus.imminent_false,
                    row.plateaus.risk_false,
                    row.traces.onsets,
                    row.traces.lead_text(),
                    row.traces.imminent_false,
                    row.traces.risk_false,
                    row.real.onsets,
                    row.real.lead_text(),
                    row.real.imminent_false,
                    row.real.risk_false,
                );
            }
        }
    }
    if let Some(path) = &a.plot {
        plot(path, &ramps)?;
    }
    Ok(())
}

struct Row {
    fast: Group,
    slips: Group,
    /// Steady plateaus ≤ 0.9 at 0.5 % and at 2 % noise.
    steady: [Group; 2],
    /// Rises to plateaus ≤ 0.9 at 0.5 % and at 2 % noise.
    rises: [Group; 2],
    /// All rises to plateaus.
    plateaus: Group,
    traces: Group,
    real: Group,
}

fn score(rec: &Recording, s: ForecastSettings) -> Result<LeadReport, String> {
    let stream = run(rec, s).ok_or_else(|| format!("{}: no shipped table", rec.name))?;
    Ok(leads(&stream, s.horizon_s as f64))
}

fn evaluate(
    ramps: &[Recording],
    traces: &[Recording],
    real: &[Recording],
    s: ForecastSettings,
) -> Result<Row, String> {
    let mut row = Row {
        fast: Group::default(),
        slips: Group::default(),
        steady: Default::default(),
        rises: Default::default(),
        plateaus: Group::default(),
        traces: Group::default(),
        real: Group::default(),
    };
    for rec in ramps {
        let r = score(rec, s)?;
        let Some(case) = rec.case else { continue };
        match case.kind {
            RampKind::Slip => {
                row.slips.add(&r);
                if case.slip_time_from_0_3() <= 0.120 + 1e-9 {
                    row.fast.add(&r);
                }
            }
            RampKind::Plateau(p) => {
                row.plateaus.add(&r);
                if p <= 0.9 + 1e-9
                    && let Some(k) = noise_group(case.noise)
                {
                    row.rises[k].add(&r);
                }
            }
            RampKind::Steady(p) => {
                if p <= 0.9 + 1e-9
                    && let Some(k) = noise_group(case.noise)
                {
                    row.steady[k].add(&r);
                }
            }
        }
    }
    for rec in traces {
        row.traces.add(&score(rec, s)?);
    }
    for rec in real {
        row.real.add(&score(rec, s)?);
    }
    Ok(row)
}

/// 0 for 0.5 % noise, 1 for 2 %, else none (the groups the targets name).
fn noise_group(noise: f64) -> Option<usize> {
    [0.005, 0.020].iter().position(|n| (noise - n).abs() < 1e-9)
}

/// Median lead against the ramp's time from `u = 0.3` to slip, default settings and SlipRisk.
fn plot(path: &Path, ramps: &[Recording]) -> Result<(), String> {
    let d = ForecastSettings::default();
    let settings = [
        (d, palette::BLUE, "slip_imminent (defaults)"),
        (
            ForecastSettings {
                horizon_s: 2.0 * d.horizon_s,
                ..d
            },
            palette::GREEN,
            "slip_imminent, twice the horizon",
        ),
    ];
    let mut durations: Vec<f64> = ramps
        .iter()
        .filter_map(|r| r.case)
        .filter(|c| c.kind == RampKind::Slip)
        .map(|c| c.duration_s)
        .collect();
    durations.sort_by(f64::total_cmp);
    durations.dedup();
    let mut series = Vec::new();
    let mut risk = Vec::new();
    for (k, (s, color, name)) in settings.iter().enumerate() {
        let mut pts = Vec::new();
        for &dur in &durations {
            let mut g = Group::default();
            for rec in ramps.iter().filter(|r| {
                r.case
                    .is_some_and(|c| c.kind == RampKind::Slip && c.duration_s == dur)
            }) {
                g.add(&score(rec, *s)?);
            }
            let x = ramps
                .iter()
                .filter_map(|r| r.case)
                .find(|c| c.duration_s == dur)
                .map_or(0.0, |c| c.slip_time_from_0_3() * 1e3);
            if let Some(m) = median(&g.imminent_leads) {
                pts.push((x, m * 1e3));
            }
            if k == 0
                && let Some(m) = median(&g.risk_leads)
            {
                risk.push((x, m * 1e3));
            }
        }
        series.push(Series::new(*name, *color, pts));
    }
    series.push(Series::new("SlipRisk threshold (u ≥ 0.8, 3 ms)", palette::RED, risk).dashed());
    line_chart(
        path,
        "Warning lead before the exact slip, generated ramps (median over noise, rate, seed)",
        "ramp time from u = 0.3 to slip (ms)",
        "lead (ms)",
        &series,
        &[],
    )
    .map_err(|e| format!("{}: {e}", path.display()))
}
