//! `soleguard-replay`: runs an F/T trace (CSV, or an OpenSim `.mot`/`.sto` storage file) through
//! the exact model and the firmware's monitor side by side (with the tables, also the same
//! monitor on the exact model, to count where they differ), stance by stance; prints a summary
//! (or `--json`), writes state transitions (`--events`), one row per sample (`--samples`) and
//! PNG plots (`--plots`).

use clap::{Parser, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use soleguard_host_tests::mounting_file::{mounting_path, parse_mounting};
use soleguard_host_tests::replay::{
    Bag, DEFAULT_MAX_FAULT_SHARE, EventsCsv, Fan, InputFrame, Kind, McapOut, MonitorLimit, Origin,
    PlotPoints, ReplayOptions, RowSink, RunSpec, SamplesCsv, Source, Summarizer, exit_status,
    kind_of, parse_axes, parse_sole, read_small, summary_table, table_for,
};
use soleguard_host_tests::trace::Columns;
use soleguard_logs::mot::SOLE_AXES;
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

#[derive(Parser)]
#[command(
    version,
    about = "Replay an F/T trace through the soleguard monitor and the exact model",
    after_help = "Exit status: 0 done; 1 an error (bad input or options, named in the message); \
                  3 the tables' guarantee failed on this recording: on some sample the table \
                  monitor's utilization is below the exact-limit monitor's (a GUARANTEE VIOLATED \
                  warning says where; --allow-under-exact exits 0 instead); 4 more than \
                  --max-fault-percent (default 1 %) of the loaded samples could not be judged \
                  (a TOO MANY FAULTS warning counts them by kind; status 3 wins over 4)."
)]
struct Args {
    /// The recording: a CSV trace (comma, tab or semicolon; columns by header name, default
    /// t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm; see --columns), an OpenSim storage file
    /// (.mot/.sto, or recognised by its `endheader`; see --force), or a ROS 2 bag (a folder with
    /// metadata.yaml, a .mcap or a .db3; see --topic).
    trace: PathBuf,
    /// ROS 2 bag: the topic of geometry_msgs/msg/WrenchStamped or Wrench to read (needed when the
    /// bag has more than one; the error lists them).
    #[arg(long)]
    topic: Option<String>,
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
    /// Write the replay as an MCAP recording for Foxglove: the input wrench, the monitor's status
    /// per sample, the exact-limit monitor's, the exact model's verdict and the state changes, on
    /// /soleguard/* topics with JSON schemas.
    #[arg(long)]
    out_mcap: Option<PathBuf>,
    /// Run the monitor on the tables alone, without the exact model (much faster): no exact
    /// figures and no check of the tables' guarantee.
    #[arg(long)]
    no_exact: bool,
    /// Exit with status 0 even when the table's utilization is below the exact model's on some
    /// sample (the warning is still printed).
    #[arg(long)]
    allow_under_exact: bool,
    /// The most loaded samples, in percent, that may be faults (the monitor's Fault(..) or out
    /// of the exact model's range) before the replay warns loudly and exits with status 4.
    #[arg(long, default_value_t = 100.0 * DEFAULT_MAX_FAULT_SHARE)]
    max_fault_percent: f64,
    /// Compute the exact model's utilization on every sample even when no per-sample output
    /// needs it (the summary is the same; for checking that it is).
    #[arg(long)]
    exact_every_sample: bool,
}

/// The recording as a source the replay reads twice: a CSV trace or one foot of an OpenSim
/// storage file.
fn source_of(a: &Args, kind: Kind) -> Result<Source<'static>, String> {
    if kind != Kind::Bag && a.topic.is_some() {
        return Err(format!(
            "--topic chooses a ROS 2 bag's topic; {} is not a bag (a folder with metadata.yaml, a \
             .mcap or a .db3)",
            a.trace.display()
        ));
    }
    if kind == Kind::Bag {
        for (name, given) in [
            ("--force", a.force.is_some()),
            ("--point", a.point.is_some()),
            ("--torque", a.torque.is_some()),
            ("--columns", a.columns.is_some()),
        ] {
            if given {
                return Err(format!(
                    "{name} is for CSV or OpenSim files; {} is a ROS 2 bag: choose its topic \
                     with --topic",
                    a.trace.display()
                ));
            }
        }
        return Bag::open(&a.trace, a.topic.as_deref()).map(Source::Bag);
    }
    if kind == Kind::Csv {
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
        return Ok(Source::Csv {
            path: a.trace.clone(),
            columns,
        });
    }
    if a.columns.is_some() {
        return Err(format!(
            "--columns is for CSV traces; {} is an OpenSim storage file: choose the foot with \
             --force (and --point, --torque)",
            a.trace.display()
        ));
    }
    Source::storage(
        &a.trace,
        a.force.as_deref(),
        a.point.as_deref(),
        a.torque.as_deref(),
    )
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
            let text = read_small(&path, 1 << 20, "mounting file").map_err(|e| {
                format!(
                    "{e} (give the sensor mounting with --mounting FILE, or use --frame ground)"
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

/// A progress bar on stderr for long runs (none with --json or for short files).
fn progress_bar(a: &Args, total: Option<u64>) -> ProgressBar {
    let big = std::fs::metadata(&a.trace).is_ok_and(|m| m.len() > 2_000_000);
    if a.json || !big {
        return ProgressBar::hidden();
    }
    let (bar, template) = match total {
        Some(n) => (ProgressBar::new(n), "{bar:40} {pos}/{len} samples {eta}"),
        None => (ProgressBar::no_length(), "{spinner} {pos} samples"),
    };
    if let Ok(style) = ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    bar
}

fn create(path: &Path) -> Result<std::io::BufWriter<std::fs::File>, String> {
    std::fs::File::create(path)
        .map(std::io::BufWriter::new)
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// Refuses an output that names an input (or a file inside an input bag folder: it would be
/// overwritten before it is read) or that another output writes too.
fn check_outputs(a: &Args) -> Result<(), String> {
    let canon = |p: &Path| std::fs::canonicalize(p).ok();
    // An output not written yet: its folder's canonical path and its name.
    let canon_out = |p: &Path| {
        canon(p).or_else(|| {
            let dir = p.parent().filter(|d| !d.as_os_str().is_empty());
            Some(canon(dir.unwrap_or(Path::new(".")))?.join(p.file_name()?))
        })
    };
    let inputs: Vec<PathBuf> = [Some(&a.trace), a.sole_file.as_ref(), a.mounting.as_ref()]
        .into_iter()
        .flatten()
        .filter_map(|p| canon(p))
        .collect();
    let mut outputs: Vec<PathBuf> = Vec::new();
    for (flag, p) in [
        ("--samples", &a.samples),
        ("--events", &a.events),
        ("--out-mcap", &a.out_mcap),
    ] {
        let Some(c) = p.as_deref().and_then(canon_out) else {
            continue;
        };
        let shown = p.as_deref().unwrap_or(Path::new("")).display();
        if let Some(i) = inputs.iter().find(|i| c.starts_with(i)) {
            return Err(format!(
                "{flag} {shown}: that is the input {} (it would be overwritten)",
                i.display()
            ));
        }
        if outputs.contains(&c) {
            return Err(format!(
                "{flag} {shown}: another output is written there too"
            ));
        }
        outputs.push(c);
    }
    Ok(())
}

/// Stances the text summary lists (all of them are in --json).
const TEXT_STANCES: usize = 1000;

/// Writes one stance summary of the --json object to stdout: the object's start before the
/// first, a comma before the others.
fn write_json_stance(
    written: &std::cell::Cell<usize>,
    st: &soleguard_host_tests::replay::StanceSummary,
) -> Result<(), String> {
    use std::io::Write;
    let text = serde_json::to_string(st).map_err(|e| e.to_string())?;
    let head = if written.get() == 0 {
        "{\"stances\":["
    } else {
        ","
    };
    written.set(written.get() + 1);
    let mut out = std::io::stdout().lock();
    write!(out, "{head}{text}").map_err(|e| format!("stdout: {e}"))
}

/// Ends the --json object: the stances' list, then every other key of `summary`.
fn finish_json(
    written: usize,
    summary: &soleguard_host_tests::replay::JsonSummary,
) -> Result<(), String> {
    use std::io::Write;
    let serde_json::Value::Object(mut rest) =
        serde_json::to_value(summary).map_err(|e| e.to_string())?
    else {
        return Err("internal: the summary is not a JSON object".into());
    };
    rest.remove("stances");
    let mut out = std::io::stdout().lock();
    let head = if written == 0 { "{\"stances\":[" } else { "" };
    write!(out, "{head}]").map_err(|e| format!("stdout: {e}"))?;
    for (k, v) in rest {
        let k = serde_json::to_string(&k).map_err(|e| e.to_string())?;
        write!(out, ",{k}:{v}").map_err(|e| format!("stdout: {e}"))?;
    }
    writeln!(out, "}}").map_err(|e| format!("stdout: {e}"))
}

fn run(a: Args) -> Result<ExitCode, String> {
    let sole = match (&a.sole, &a.sole_file) {
        (Some(text), _) => parse_sole(text)?,
        (None, Some(path)) => {
            let text = read_small(path, soleguard_logs::sole::MAX_SOLE_FILE_BYTES, "sole file")?;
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
    if a.no_exact && matches!(a.limit, Limit::Exact) {
        return Err(
            "--no-exact runs the monitor on the tables alone; --limit exact needs the \
                    exact model"
                .into(),
        );
    }
    check_outputs(&a)?;
    let kind = kind_of(&a.trace)?;
    let frame = frame_of(&a, kind == Kind::Storage)?;
    let options = ReplayOptions {
        sole,
        mu: a.mu,
        frame,
        fz_min: a.fz_min,
    };
    options.validate()?;
    let source = source_of(&a, kind)?;

    if !(a.max_fault_percent.is_finite() && (0.0..=100.0).contains(&a.max_fault_percent)) {
        return Err(format!(
            "--max-fault-percent {}: must be a percentage from 0 to 100",
            a.max_fault_percent
        ));
    }

    let start = source.start()?;

    let exact = !a.no_exact;
    let (monitor, name) = match a.limit {
        Limit::Exact => (MonitorLimit::Exact, "exact limit"),
        Limit::Tables => {
            let (table, name) = table_for(sole)?;
            (MonitorLimit::Table(table), name)
        }
    };
    let compared = matches!(monitor, MonitorLimit::Table(_)) && exact;
    // Without per-sample outputs, the exact model's u is computed only where it can change the
    // summary (the rest decided by bounds): the same summary, bit for bit.
    let summary_only = a.samples.is_none()
        && a.events.is_none()
        && a.out_mcap.is_none()
        && a.plots.is_none()
        && !a.exact_every_sample;
    let spec = RunSpec {
        monitor: Some((monitor, name.to_string())),
        exact,
        summary_only,
    };
    // Stance summaries leave memory as they finish: --json writes them out at once (the object's
    // other keys follow at the end), the text keeps the first TEXT_STANCES for its table.
    let json_stances = std::cell::Cell::new(0usize);
    let text_stances = std::cell::RefCell::new(Vec::new());
    let stream: soleguard_host_tests::replay::StanceOut = if a.json {
        Box::new(|st| write_json_stance(&json_stances, st))
    } else {
        Box::new(|st| {
            let mut kept = text_stances.borrow_mut();
            if kept.len() < TEXT_STANCES {
                kept.push(st.clone());
            }
            Ok(())
        })
    };
    let mut summary = Summarizer::new(&options, Some(name.to_string()), exact, compared)
        .streaming(stream)
        .with_max_fault_share(a.max_fault_percent / 100.0)
        .with_start(start);
    let name_of = |p: &Path| p.display().to_string();
    let mut samples_csv = match &a.samples {
        Some(p) => Some(SamplesCsv::new(create(p)?, &options, &name_of(p))?),
        None => None,
    };
    let mut events_csv = match &a.events {
        Some(p) => Some(EventsCsv::new(create(p)?, options.mu, exact, &name_of(p))?),
        None => None,
    };
    let mut mcap_out = match &a.out_mcap {
        Some(p) => {
            let file = std::fs::File::create(p).map_err(|e| format!("{}: {e}", p.display()))?;
            let start_ns = start.map_or(0, |s| {
                s.epoch_ns
                    .unwrap_or_else(|| (s.t_s * 1e9).round().clamp(0.0, i64::MAX as f64) as i64)
            });
            Some(McapOut::new(file, &options, &name_of(p))?.starting_at(start_ns.max(0) as u64))
        }
        None => None,
    };
    let mut plots = a.plots.as_ref().map(|_| PlotPoints::new(&options));
    let mut sinks: Vec<&mut dyn RowSink> = vec![&mut summary];
    if let Some(s) = samples_csv.as_mut() {
        sinks.push(s);
    }
    if let Some(s) = events_csv.as_mut() {
        sinks.push(s);
    }
    if let Some(s) = plots.as_mut() {
        sinks.push(s);
    }
    if let Some(s) = mcap_out.as_mut() {
        sinks.push(s);
    }
    let bar = progress_bar(&a, None);
    soleguard_host_tests::replay::run(&source, &options, spec, &mut Fan(sinks), &|k| bar.inc(k))?;
    bar.finish_and_clear();
    if let Some(s) = samples_csv {
        s.finish()?;
    }
    if let Some(s) = events_csv {
        s.finish()?;
    }
    if let Some(s) = mcap_out {
        s.finish()?;
    }

    let bag_note = match &source {
        Source::Bag(b) => b.note(),
        _ => None,
    };
    let mut summary = summary.summary();
    summary.warnings.extend(bag_note);
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        for st in &summary.stances {
            write_json_stance(&json_stances, st)?;
        }
        finish_json(json_stances.get(), &summary)?;
    } else {
        let mut kept = text_stances.take();
        let room = TEXT_STANCES.saturating_sub(kept.len());
        kept.extend(summary.stances.iter().take(room).cloned());
        summary.stances = kept;
        print!("{}", summary_table(&summary, &options));
    }
    if let (Some(dir), Some(p)) = (&a.plots, &plots) {
        let title = a
            .trace
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        p.draw(dir, &title, Some(name))
            .map_err(|e| format!("plots in {}: {e}", dir.display()))?;
    }
    Ok(ExitCode::from(exit_status(&summary, a.allow_under_exact)))
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
