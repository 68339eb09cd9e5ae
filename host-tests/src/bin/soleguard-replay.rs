//! `soleguard-replay`: runs an F/T trace (CSV, or an OpenSim `.mot`/`.sto` storage file) through
//! the exact model and the firmware's monitor side by side (with the tables, also the same
//! monitor on the exact model, to count where they differ), stance by stance; prints a summary
//! (or `--json`), writes state transitions (`--events`), one row per sample (`--samples`) and
//! PNG plots (`--plots`).

use clap::{Parser, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use soleguard_host_tests::mounting_file::{mounting_path, parse_mounting};
use soleguard_host_tests::replay::{
    InputFrame, LimitChoice, Origin, Replay, ReplayOptions, attach_monitor_with, parse_axes,
    parse_sole,
};
use soleguard_host_tests::trace::{Columns, TraceSample, read_trace_with};
use soleguard_logs::mot::{ExternalLoad, SOLE_AXES, foot_wrenches, read_storage};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Clone, Copy, PartialEq, ValueEnum)]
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
    /// The recording: a CSV trace (comma, tab or semicolon; columns by header name, default
    /// t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm; see --columns) or an OpenSim storage file
    /// (.mot/.sto, recognised by its `endheader`; see --force).
    trace: PathBuf,
    /// Sole: circle:R, rect:LxW (half-length x half-width) or polygon:x1,y1;x2,y2;... (3 to 16
    /// counter-clockwise vertices about the origin, listed from any one), metres.
    #[arg(
        long,
        required_unless_present = "sole_file",
        conflicts_with = "sole_file"
    )]
    sole: Option<String>,
    /// The sole from a file instead: one vertex `x, y` (m) per line, counter-clockwise about the
    /// origin (`#` comments, blank lines skipped), or one line of --sole text.
    #[arg(long)]
    sole_file: Option<PathBuf>,
    /// Friction coefficient.
    #[arg(long)]
    mu: f64,
    /// What the columns are (default: sensor for a CSV, ground for an OpenSim file).
    #[arg(long, value_enum)]
    frame: Option<Frame>,
    /// Mounting TOML for --frame sensor (default: the trace's NAME.mounting.toml next to it).
    #[arg(long)]
    mounting: Option<PathBuf>,
    /// CSV column names: seven names in the order time,fx,fy,fz,mx,my,mz, or pairs like
    /// `t_s=time,fz_n=Fz` for the ones that differ from the default.
    #[arg(long)]
    columns: Option<String>,
    /// OpenSim file: the force identifier of the foot (as in ExternalLoads), e.g.
    /// `ground_force_r_v` (columns ..._vx/vy/vz); needed when the file has more than one.
    #[arg(long)]
    force: Option<String>,
    /// OpenSim file: the point identifier (default: the force's with `v` -> `p`, e.g.
    /// `ground_force_r_p`).
    #[arg(long)]
    point: Option<String>,
    /// OpenSim file: the torque identifier (default: the force's with `force` -> `torque` and
    /// no final `v`, e.g. `ground_torque_r_`), or `none` for a file without a free torque.
    #[arg(long)]
    torque: Option<String>,
    /// For --frame ground: input axes giving sole x (forward), y (left), z (up), e.g. `y,-x,z`
    /// for data whose +y is the walking direction and +x the walker's right [default: x,y,z;
    /// for an OpenSim file x,-z,y (X forward, Y up, Z right)].
    #[arg(long, allow_hyphen_values = true)]
    axes: Option<String>,
    /// For --frame ground: the sole centre relative to the data origin (m, sole axes) as `X,Y`
    /// in every stance, or `auto` (per stance, the centre of the centre of pressure's bounding
    /// box while loaded) [default: 0,0; for an OpenSim file auto].
    #[arg(long, allow_hyphen_values = true)]
    origin: Option<String>,
    /// For --frame ground on a treadmill: the belt speed (m/s), the belt moving along sole -x
    /// (backwards); the sole moves with the belt during each stance.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    belt_speed: f64,
    /// For --frame ground: the file holds the force the foot exerts on the ground (action
    /// force): negate it.
    #[arg(long)]
    negate: bool,
    /// Slip limit for the monitor: `tables` (the firmware's; built at run time for a rectangle
    /// of another aspect ratio or a polygon other than the shipped ones scaled about the
    /// origin, cached on disk) or `exact`.
    #[arg(long, value_enum, default_value = "tables")]
    limit: Limit,
    /// Contact threshold (N): the monitor enters contact above it and leaves below half of it;
    /// the maxima are over the samples above it.
    #[arg(long, default_value_t = 20.0)]
    fz_min: f64,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Write state transitions to this CSV file.
    #[arg(long)]
    events: Option<PathBuf>,
    /// Write one row per sample to this CSV file.
    #[arg(long)]
    samples: Option<PathBuf>,
    /// Draw zmp.png, yaw.png and utilization.png into this folder.
    #[arg(long)]
    plots: Option<PathBuf>,
}

/// `true` when the text is an OpenSim storage file (an `endheader` line near the top).
fn is_storage(text: &str) -> bool {
    text.lines().take(200).any(|l| l.trim() == "endheader")
}

/// Reads the recording: a CSV trace or one foot of an OpenSim storage file.
fn read_input(a: &Args, text: &str, storage: bool) -> Result<Vec<TraceSample>, String> {
    let at = |e: String| format!("{}: {e}", a.trace.display());
    if !storage {
        for (name, given) in [
            ("--force", &a.force),
            ("--point", &a.point),
            ("--torque", &a.torque),
        ] {
            if given.is_some() {
                return Err(format!(
                    "{name} names an OpenSim ExternalLoads identifier, but {} is not an OpenSim \
                     storage file (no `endheader` line)",
                    a.trace.display()
                ));
            }
        }
        let columns = match &a.columns {
            Some(c) => Columns::parse(c)?,
            None => Columns::default(),
        };
        return read_trace_with(text.as_bytes(), &columns).map_err(|e| at(e.to_string()));
    }
    if a.columns.is_some() {
        return Err(format!(
            "--columns is for CSV traces; {} is an OpenSim storage file: choose the foot with \
             --force (and --point, --torque)",
            a.trace.display()
        ));
    }
    let s = read_storage(text.as_bytes()).map_err(|e| at(e.to_string()))?;
    let force = match &a.force {
        Some(f) => f.clone(),
        None => {
            let ids = s.force_identifiers();
            match &ids[..] {
                [one] => one.clone(),
                _ => {
                    let list = if ids.is_empty() {
                        "none (no columns ..._vx, _vy, _vz)".to_string()
                    } else {
                        ids.iter()
                            .map(|i| format!("`{i}`"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    };
                    return Err(at(format!(
                        "choose the foot with --force ID (e.g. --force ground_force_r_v \
                         --point ground_force_r_p --torque ground_torque_r_); the force \
                         identifiers in the file: {list}"
                    )));
                }
            }
        }
    };
    let mut load = ExternalLoad::from_force(&force);
    if let Some(p) = &a.point {
        load.point = p.clone();
    }
    if let Some(t) = &a.torque {
        load.torque = if t == "none" {
            String::new()
        } else {
            t.clone()
        };
    }
    foot_wrenches(&s, &load).map_err(|e| at(e.to_string()))
}

fn parse_origin(text: &str) -> Result<Origin, String> {
    if text.trim() == "auto" {
        return Ok(Origin::Auto);
    }
    let bad = || format!("--origin {text}: expected X,Y (m) or auto");
    let v: Vec<f64> = text
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad())?;
    match v[..] {
        [x, y] if x.is_finite() && y.is_finite() => Ok(Origin::At([x, y])),
        _ => Err(bad()),
    }
}

fn frame_of(a: &Args, storage: bool) -> Result<InputFrame, String> {
    let frame = a.frame.unwrap_or(if storage {
        Frame::Ground
    } else {
        Frame::Sensor
    });
    if storage && frame == Frame::Sensor {
        return Err(
            "--frame sensor: an OpenSim file holds ground reactions (--frame ground)".into(),
        );
    }
    match frame {
        Frame::Sensor => {
            for (name, given) in [
                ("--axes", a.axes.is_some()),
                ("--origin", a.origin.is_some()),
                ("--belt-speed", a.belt_speed != 0.0),
                ("--negate", a.negate),
            ] {
                if given {
                    return Err(format!(
                        "{name} is for --frame ground (force-plate data); --frame sensor takes \
                         the mounting"
                    ));
                }
            }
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
            Ok(InputFrame::Sensor(
                parse_mounting(&text).map_err(|e| format!("{}: {e}", path.display()))?,
            ))
        }
        Frame::Ground => {
            if a.mounting.is_some() {
                return Err("--mounting is for --frame sensor".into());
            }
            let default_origin = if storage { "auto" } else { "0,0" };
            let origin = parse_origin(a.origin.as_deref().unwrap_or(default_origin))?;
            let axes_text = a
                .axes
                .as_deref()
                .unwrap_or(if storage { SOLE_AXES } else { "x,y,z" });
            if !a.belt_speed.is_finite() {
                return Err(format!(
                    "--belt-speed {}: must be a finite speed (m/s)",
                    a.belt_speed
                ));
            }
            Ok(InputFrame::Ground {
                axes: parse_axes(axes_text).map_err(|e| format!("--axes {e}"))?,
                origin,
                belt_speed: a.belt_speed,
                negate: a.negate,
            })
        }
    }
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn run(a: Args) -> Result<(), String> {
    let sole = match (&a.sole, &a.sole_file) {
        (Some(text), _) => parse_sole(text)?,
        (None, Some(path)) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
            soleguard_logs::sole::parse_sole_file(&text, &path.display().to_string())?
        }
        (None, None) => return Err("--sole or --sole-file is required".into()),
    };
    // The options that do not depend on the file first (the mounting is checked below).
    ReplayOptions {
        sole,
        mu: a.mu,
        frame: InputFrame::ground(parse_axes("x,y,z")?, Origin::At([0.0, 0.0])),
        fz_min: a.fz_min,
    }
    .validate()?;
    let text = std::fs::read(&a.trace).map_err(|e| format!("{}: {e}", a.trace.display()))?;
    let text = String::from_utf8(text).map_err(|e| {
        format!(
            "{}: not UTF-8 text (byte {}): save the file as UTF-8 (or ASCII) text",
            a.trace.display(),
            e.utf8_error().valid_up_to()
        )
    })?;
    let storage = is_storage(&text);
    let frame = frame_of(&a, storage)?;
    let options = ReplayOptions {
        sole,
        mu: a.mu,
        frame,
        fz_min: a.fz_min,
    };
    options.validate()?;
    let samples = read_input(&a, &text, storage)?;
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

    let summary = replay.json_summary();
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string(&summary).map_err(|e| e.to_string())?
        );
    } else {
        print!("{}", replay.summary_table());
    }
    if let Some(path) = &a.events {
        write(path, &replay.events_csv())?;
    }
    if let Some(path) = &a.samples {
        write(path, &replay.samples_csv())?;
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
