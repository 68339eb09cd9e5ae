//! Puts `memory.x` on the linker path and compiles the replay traces into flash
//! (`$OUT_DIR/traces.rs`), each with the events the monitor must produce on it.
//!
//! Traces: every `traces/<name>.csv` of the repository (`t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm`,
//! sensor frame) with its `traces/<name>.mounting.toml` (the mounting, and under `[generator]`
//! the sole, `μ` and whether a slip is expected), read by `soleguard-logs`, the same reader as
//! `soleguard-replay`'s. Channels are stored as `i16` with a per-channel `f32` scale (see
//! `src/trace.rs`).
//!
//! Expected events: the same dequantised `f32` samples, the same `Monitor` and configuration as
//! the firmware, but with the exact `f64` model (`ExactLimit`) answering the slip question
//! instead of the tables. Computed here on the host, at build time, never written by hand. A
//! polygon sole runs, as on the firmware, on a monitor with room for its vertices
//! (`PolygonMonitor`); rectangles and circles on the default `Monitor`.

use std::{
    env,
    fmt::Write as _,
    fs,
    path::{Path, PathBuf},
};

use soleguard::model::sole::MAX_VERTICES;
use soleguard::monitor::DEFAULT_EVENT_CAPACITY;
use soleguard::{
    Config, Event, ExactLimit, Fault, Monitor, Mounting, Sample, SlipKind, Sole, State, Status,
    Wrench,
};
use soleguard_logs::mounting::{mounting_f32, mounting_path, parse_generator, parse_mounting};
use soleguard_logs::trace::{TraceSample, read_trace};

/// The baselines of `soleguard-baselines` (contact wrench cone, ellipsoid limit surface), as the
/// host tests run them: the firmware's `src/baselines.rs` must give the same verdicts on the same
/// samples.
use soleguard_baselines as baselines;

/// The baseline verdicts are also compared at this fraction of the trace's `μ`, where many
/// contact samples are outside (at the trace's `μ` a walking trace is inside everywhere).
const CHECK_MU_FRACTION: f32 = 0.25;

/// What a trace's mounting file says: the mounting, the sole, `μ`, the generator's slip claim.
struct Setup {
    mounting: Mounting,
    sole: Sole<f64>,
    mu: f64,
    slip_expected: Option<bool>,
}

/// One trace as the firmware stores it, with its configuration and expected events.
struct Prepared {
    name: String,
    sole: Sole<f32>,
    mu: f32,
    mounting: Mounting<f32>,
    slip_expected: Option<bool>,
    t_us: Vec<u32>,
    raw: Vec<[i16; 6]>,
    scale: [f32; 6],
    expected: Vec<soleguard::Event>,
    /// Samples the monitor judged in contact (`Status::state.in_contact()`).
    contact_samples: u32,
    /// Rectangle sole only: contact samples outside host-tests' contact wrench cone and outside
    /// its ellipsoid limit surface, at the trace's `μ` and at [`CHECK_MU_FRACTION`] of it.
    outside: Option<[(u32, u32); 2]>,
}

/// Reads a trace CSV (`soleguard_logs::trace`); the build fails with the file, line and column
/// of any problem.
fn read_csv(path: &Path) -> Vec<TraceSample> {
    let file = fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    read_trace(std::io::BufReader::new(file)).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The mounting file (`soleguard_logs::mounting`): the mounting, and from its `[generator]`
/// table the sole, `μ` and the slip claim.
fn read_mounting(path: &Path) -> Setup {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let fail = |e: String| -> ! { panic!("{}: {e}", path.display()) };
    let mounting = parse_mounting(&text).unwrap_or_else(|e| fail(e));
    let generator = parse_generator(&text)
        .unwrap_or_else(|e| fail(e))
        .unwrap_or_else(|| fail("no [generator] table (the sole and mu of the trace)".into()));
    Setup {
        mounting,
        sole: generator.sole,
        mu: generator.mu,
        slip_expected: Some(generator.slip_expected),
    }
}

/// Quantises channels to i16 with scale `max|x| / 32767` per channel.
/// Channels 0–5: `fx, fy, fz, mx, my, mz`.
fn quantize(rows: &[TraceSample]) -> (Vec<u32>, Vec<[i16; 6]>, [f32; 6]) {
    let channel = |r: &TraceSample, c: usize| {
        let w = &r.wrench;
        if c < 3 { w.force[c] } else { w.moment[c - 3] }
    };
    let mut scale = [0f32; 6];
    for (c, s) in scale.iter_mut().enumerate() {
        let max = rows.iter().map(|r| channel(r, c).abs()).fold(0.0, f64::max);
        *s = if max > 0.0 {
            (max / 32767.0) as f32
        } else {
            1.0
        };
    }
    let raw = rows
        .iter()
        .map(|r| {
            core::array::from_fn(|c| {
                (channel(r, c) / f64::from(scale[c]))
                    .round()
                    .clamp(-32767.0, 32767.0) as i16
            })
        })
        .collect();
    let t_us = rows.iter().map(|r| (r.t * 1e6).round() as u32).collect();
    (t_us, raw, scale)
}

/// Sample `i` exactly as `src/trace.rs` rebuilds it on the MCU (same f32 operations).
fn sample(t_us: u32, raw: &[i16; 6], scale: &[f32; 6]) -> Sample {
    let v = |c: usize| f32::from(raw[c]) * scale[c];
    Sample {
        t: t_us,
        wrench: Wrench::new([v(0), v(1), v(2)], [v(3), v(4), v(5)]),
        saturated: false,
    }
}

/// Runs `samples` through a monitor with room for `V` vertices built from `config`; calls
/// `on_status` with each status and returns the events, in order.
fn exact_events<const V: usize>(
    name: &str,
    config: Config<ExactLimit>,
    samples: impl Iterator<Item = Sample>,
    mut on_status: impl FnMut(&Status),
) -> Vec<Event> {
    let mut monitor: Monitor<ExactLimit, DEFAULT_EVENT_CAPACITY, V> =
        Monitor::new(config).unwrap_or_else(|e| panic!("{name}: config rejected: {e:?}"));
    let mut expected = Vec::new();
    for s in samples {
        let status = monitor.update(s);
        // State transitions only: `slip_imminent` events (`from == to`) are not matched.
        expected.extend(monitor.drain_events().filter(|e| e.from != e.to));
        on_status(&status);
    }
    assert_eq!(monitor.dropped_events(), 0, "{name}: event queue overflow");
    expected
}

fn prepare(name: &str, rows: &[TraceSample], setup: Setup) -> Prepared {
    let Setup {
        mounting,
        sole,
        mu,
        slip_expected,
    } = setup;
    let (t_us, raw, scale) = quantize(rows);
    let (sole32, mu32, mounting32) = (sole.cast::<f32>(), mu as f32, mounting_f32(&mounting));
    // The firmware builds its exact monitor from the f32 sole too (`install_exact`).
    let config = Config::new(
        ExactLimit::new(sole32.cast::<f64>()),
        sole32,
        mu32,
        mounting32,
    );
    let sole64 = sole32.cast::<f64>();
    let is_rectangle = matches!(sole32, Sole::Rectangle { .. });
    let (mut contact_samples, mut outside) = (0, [(0, 0); 2]);
    let on_status = |status: &Status| {
        if !status.state.in_contact() {
            return;
        }
        contact_samples += 1;
        // The baselines are rectangle-only (the contact wrench cone's closed form).
        if !is_rectangle {
            return;
        }
        let f = status.wrench.force.map(f64::from);
        let m = status.wrench.moment.map(f64::from);
        let zmp = [-m[1] / f[2], m[0] / f[2]];
        for (mu, (cwc_out, ellipsoid_out)) in [mu32, mu32 * CHECK_MU_FRACTION]
            .into_iter()
            .zip(&mut outside)
        {
            let mu = f64::from(mu);
            let cwc = baselines::contact_wrench_cone(&sole64, mu, f, m);
            *cwc_out += u32::from(cwc == Some(false));
            let u = baselines::ellipsoid_utilization(&sole64, mu, f[2], zmp, [f[0], f[1]], m[2]);
            // NaN counts as outside, as `u ≤ 1` fails for it.
            *ellipsoid_out += u32::from(u.partial_cmp(&1.0).is_none_or(|o| o.is_gt()));
        }
    };
    let samples = t_us.iter().zip(&raw).map(|(t, r)| sample(*t, r, &scale));
    let expected = if sole32.vertices().is_some() {
        exact_events::<MAX_VERTICES>(name, config, samples, on_status)
    } else {
        exact_events::<0>(name, config, samples, on_status)
    };
    let outside = is_rectangle.then_some(outside);
    Prepared {
        name: name.into(),
        sole: sole32,
        mu: mu32,
        mounting: mounting32,
        slip_expected,
        t_us,
        raw,
        scale,
        expected,
        contact_samples,
        outside,
    }
}

/// The trace used when the repository has no `traces/` yet: 2 s at 1 kHz, Fz = 176.4 N, the ZMP
/// spiralling from the centre of an R = 0.12 m sole to r = 0.14 m (it leaves the sole at
/// t ≈ 1.71 s), a small yaw moment; sensor aligned 5 cm above the sole centre.
fn analytic_trace() -> (Vec<TraceSample>, Setup) {
    let mounting = Mounting::aligned(0.05);
    let rows = (0..2000)
        .map(|i| {
            let t = f64::from(i) * 1e-3;
            let (r, a) = (0.07 * t, 2.0 * core::f64::consts::PI * t);
            let fz = 176.4;
            let p = [r * a.cos(), r * a.sin()];
            let ground = Wrench::new([2.0, -1.0, fz], [p[1] * fz, -p[0] * fz, 0.5 * a.sin()]);
            TraceSample {
                t,
                wrench: mounting.sensor_reading(&ground),
            }
        })
        .collect();
    let sole = Sole::circle(0.12).expect("valid");
    let setup = Setup {
        mounting,
        sole,
        mu: 0.6,
        slip_expected: None,
    };
    (rows, setup)
}

/// Rust source for a state.
fn state_src(s: State) -> String {
    let kind = |k: SlipKind| match k {
        SlipKind::Translational => "Translational",
        SlipKind::Rotational => "Rotational",
        SlipKind::Coupled => "Coupled",
    };
    let fault = |f: Fault| match f {
        Fault::NonFinite => "NonFinite",
        Fault::Saturated => "Saturated",
        Fault::Timestamp => "Timestamp",
        Fault::Stale => "Stale",
        Fault::Pulling => "Pulling",
        Fault::Chatter => "Chatter",
    };
    match s {
        State::NoContact => "soleguard::State::NoContact".into(),
        State::Stable => "soleguard::State::Stable".into(),
        State::TipRisk => "soleguard::State::TipRisk".into(),
        State::Tipping => "soleguard::State::Tipping".into(),
        State::SlipRisk => "soleguard::State::SlipRisk".into(),
        State::Slipping(k) => format!(
            "soleguard::State::Slipping(soleguard::SlipKind::{})",
            kind(k)
        ),
        State::Fault(f) => format!("soleguard::State::Fault(soleguard::Fault::{})", fault(f)),
    }
}

/// Rust source for a trace's sole (`src/trace.rs`'s `TraceSole`): a polygon as its `f32`
/// vertices and the inradius the host computed from them, which the firmware checks its own
/// `Sole::polygon` against.
fn sole_src(s: Sole<f32>) -> String {
    match s {
        Sole::Circle { r } => format!("TraceSole::Circle {{ r: {r:?} }}"),
        Sole::Rectangle { l, w } => format!("TraceSole::Rectangle {{ l: {l:?}, w: {w:?} }}"),
        Sole::Polygon(p) => format!(
            "TraceSole::Polygon {{ vertices: &{:?}, inradius: {:?} }}",
            p.vertices(),
            p.inradius()
        ),
    }
}

fn emit(traces: &[Prepared]) -> String {
    let mut out =
        String::from("// Generated by build.rs: replay traces and their expected events.\n");
    writeln!(out, "pub static TRACES: [Trace; {}] = [", traces.len()).unwrap();
    for p in traces {
        let m = &p.mounting;
        writeln!(
            out,
            "Trace {{ name: {:?}, sole: {}, mu: {:?},",
            p.name,
            sole_src(p.sole),
            p.mu
        )
        .unwrap();
        writeln!(
            out,
            "mounting: Mounting {{ rotation: {:?}, offset: {:?}, mass_below: {:?}, mass_centre: {:?} }},",
            m.rotation, m.offset, m.mass_below, m.mass_centre
        )
        .unwrap();
        writeln!(
            out,
            "slip_expected: {:?}, scale: {:?}, contact_samples: {},",
            p.slip_expected, p.scale, p.contact_samples
        )
        .unwrap();
        out.push_str("expected: &[\n");
        for e in &p.expected {
            writeln!(
                out,
                "Expected {{ t: {}, from: {}, to: {}, utilization: {:?} }},",
                e.t,
                state_src(e.from),
                state_src(e.to),
                e.utilization
            )
            .unwrap();
        }
        out.push_str("],\n");
        writeln!(out, "t_us: &{:?},", p.t_us).unwrap();
        writeln!(out, "raw: &{:?},", p.raw).unwrap();
        out.push_str("},\n");
    }
    out.push_str("];\n");
    // The rectangle trace the baselines are timed on (the first one), with the centred
    // pure-spin capacity of its sole at `μ = Fz = 1` (`soleguard_baselines::mz_max_centred`).
    let rect = traces
        .iter()
        .enumerate()
        .find_map(|(i, p)| match (p.sole, p.outside) {
            (Sole::Rectangle { l, w }, Some(outside)) => Some((i, p, l, w, outside)),
            _ => None,
        });
    match rect {
        Some((i, p, l, w, [(cwc, ellipsoid), (cwc_check, ellipsoid_check)])) => {
            let k = baselines::mz_max_centred(&p.sole.cast::<f64>(), 1.0, 1.0) as f32;
            writeln!(
                out,
                "pub const RECT_BASELINE: Option<RectBaseline> = Some(RectBaseline {{ trace: {i}, l: {l:?}, w: {w:?}, mu: {:?}, k: {k:?}, contact_samples: {}, cwc_outside: {cwc}, ellipsoid_outside: {ellipsoid}, check_mu: {:?}, cwc_outside_check_mu: {cwc_check}, ellipsoid_outside_check_mu: {ellipsoid_check} }});",
                p.mu, p.contact_samples, p.mu * CHECK_MU_FRACTION
            )
            .unwrap();
        }
        None => out.push_str("pub const RECT_BASELINE: Option<RectBaseline> = None;\n"),
    }
    out
}

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    fs::copy(manifest.join("memory.x"), out.join("memory.x")).expect("memory.x is here");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");

    let dir = manifest.join("../../traces");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut csvs: Vec<PathBuf> = fs::read_dir(&dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "csv"))
                .collect()
        })
        .unwrap_or_default();
    csvs.sort();
    let mut traces = Vec::new();
    for csv in &csvs {
        let stem = csv
            .file_stem()
            .and_then(|s| s.to_str())
            .expect("utf-8 name");
        let toml = mounting_path(csv);
        println!("cargo:rerun-if-changed={}", csv.display());
        println!("cargo:rerun-if-changed={}", toml.display());
        traces.push(prepare(stem, &read_csv(csv), read_mounting(&toml)));
    }
    if traces.is_empty() {
        let (rows, setup) = analytic_trace();
        traces.push(prepare("analytic-spiral", &rows, setup));
    }
    fs::write(out.join("traces.rs"), emit(&traces)).expect("OUT_DIR is writable");
}
