//! `soleguard-replay`: runs an F/T trace through the exact model and the firmware's monitor side
//! by side (with the tables, also the same monitor on the exact model, to count where they
//! differ); prints a summary (or `--json`), writes state transitions (`--events`) and PNG plots
//! (`--plots`).

use clap::{Parser, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use soleguard_host_tests::mounting_file::{mounting_path, parse_mounting};
use soleguard_host_tests::replay::{
    InputFrame, LimitChoice, Origin, Replay, ReplayOptions, attach_monitor_with, parse_axes,
    parse_sole,
};
use soleguard_host_tests::trace::read_trace;
use std::io::BufReader;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Clone, Copy, ValueEnum)]
enum Frame {
    /// Ankle-sensor readings, turned into the sole frame by `--mounting`.
    Sensor,
    /// Ground-reaction wrench on the foot (force plate), mapped by `--axes` and `--origin`.
    Ground,
}

#[derive(Clone, Copy, ValueEnum)]
enum Limit {
    /// The firmware's tables.
    Tables,
    /// The exact model.
    Exact,
}

impl From<Limit> for LimitChoice {
    fn from(l: Limit) -> Self {
        match l {
            Limit::Tables => LimitChoice::Tables,
            Limit::Exact => LimitChoice::Exact,
        }
    }
}

#[derive(Parser)]
#[command(
    version,
    about = "Replay an F/T trace through the soleguard monitor and the exact model"
)]
struct Args {
    /// CSV trace: t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm.
    trace: PathBuf,
    /// Sole: circle:R, rect:LxW (half-length x half-width) or polygon:x1,y1;x2,y2;... (3 to 16
    /// counter-clockwise vertices about the origin; needs --limit exact), metres.
    #[arg(long)]
    sole: String,
    /// Friction coefficient.
    #[arg(long)]
    mu: f64,
    /// What the columns are.
    #[arg(long, value_enum, default_value = "sensor")]
    frame: Frame,
    /// Mounting TOML for --frame sensor (default: the trace's NAME.mounting.toml next to it).
    #[arg(long)]
    mounting: Option<PathBuf>,
    /// For --frame ground: input axes giving sole x (forward), y (left), z (up), e.g. `y,-x,z`
    /// for data whose +y is the walking direction and +x the walker's right.
    #[arg(long, default_value = "x,y,z")]
    axes: String,
    /// For --frame ground: the sole centre relative to the data origin (m, sole axes) as `X,Y`,
    /// or `auto` (centre of the centre-of-pressure's bounding box while loaded).
    #[arg(long, default_value = "0,0")]
    origin: String,
    /// Slip limit for the monitor: `tables` (the firmware's; built at run time for a rectangle
    /// of another aspect ratio) or `exact`.
    #[arg(long, value_enum, default_value = "tables")]
    limit: Limit,
    /// Contact threshold (N).
    #[arg(long, default_value_t = 20.0)]
    fz_min: f64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Write state transitions to this CSV file.
    #[arg(long)]
    events: Option<PathBuf>,
    /// Draw zmp.png, yaw.png and utilization.png into this folder.
    #[arg(long)]
    plots: Option<PathBuf>,
}

fn run(a: Args) -> Result<(), String> {
    let sole = parse_sole(&a.sole)?;
    let frame = match a.frame {
        Frame::Sensor => {
            let path = a
                .mounting
                .clone()
                .unwrap_or_else(|| mounting_path(&a.trace));
            let text = std::fs::read_to_string(&path).map_err(|e| {
                format!(
                    "{}: {e} (give the sensor mounting with --mounting FILE, or use --frame ground)",
                    path.display()
                )
            })?;
            InputFrame::Sensor(
                parse_mounting(&text).map_err(|e| format!("{}: {e}", path.display()))?,
            )
        }
        Frame::Ground => {
            let origin = if a.origin.trim() == "auto" {
                Origin::Auto
            } else {
                let v: Vec<f64> = a
                    .origin
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("--origin {}: expected X,Y (m) or auto", a.origin))?;
                match v[..] {
                    [x, y] if x.is_finite() && y.is_finite() => Origin::At([x, y]),
                    _ => return Err(format!("--origin {}: expected X,Y (m) or auto", a.origin)),
                }
            };
            InputFrame::Ground {
                axes: parse_axes(&a.axes).map_err(|e| format!("--axes {e}"))?,
                origin,
            }
        }
    };
    let options = ReplayOptions {
        sole,
        mu: a.mu,
        frame,
        fz_min: a.fz_min,
    };
    options.validate()?;
    let file = std::fs::File::open(&a.trace).map_err(|e| format!("{}: {e}", a.trace.display()))?;
    let samples =
        read_trace(BufReader::new(file)).map_err(|e| format!("{}: {e}", a.trace.display()))?;
    let bar = if samples.len() > 20_000 && !a.json {
        let b = ProgressBar::new(samples.len() as u64);
        if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} samples {eta}") {
            b.set_style(style);
        }
        b
    } else {
        ProgressBar::hidden()
    };
    let mut replay = Replay::exact_with_progress(&samples, options, |k| bar.inc(k));
    bar.finish_and_clear();
    attach_monitor_with(&mut replay, &samples, a.limit.into())?;

    if a.json {
        println!(
            "{}",
            serde_json::to_string(&replay.json_summary()).map_err(|e| e.to_string())?
        );
    } else {
        print!("{}", replay.summary_table());
    }
    if let Some(path) = &a.events {
        std::fs::write(path, replay.events_csv())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    if let Some(dir) = &a.plots {
        let title = a
            .trace
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        replay
            .draw_plots(dir, &title)
            .map_err(|e| format!("plots in {}: {e}", dir.display()))?;
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
