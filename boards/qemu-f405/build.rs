//! Puts `memory.x` on the linker path and compiles the replay traces into flash
//! (`$OUT_DIR/traces.rs`), each with the events the monitor must produce on it.
//!
//! Traces: every `traces/<name>.csv` of the repository (`t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm`,
//! sensor frame) with its `traces/<name>.mounting.toml` (the mounting, and under `[generator]`
//! the sole, `μ` and whether a slip is expected). Channels are stored as `i16` with a per-channel
//! `f32` scale (see `src/trace.rs`).
//!
//! Expected events: the same dequantised `f32` samples, the same `Monitor` and configuration as
//! the firmware, but with the exact `f64` model (`ExactLimit`) answering the slip question
//! instead of the tables. Computed here on the host, at build time, never written by hand.

use std::{
    env,
    fmt::Write as _,
    fs,
    path::{Path, PathBuf},
};

use soleguard::{
    Config, ExactLimit, Fault, Monitor, Mounting, Sample, SlipKind, Sole, State, Wrench,
};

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
}

/// Reads a trace CSV: `#` comment lines, the header, then 7 numbers per line.
fn read_csv(path: &Path) -> Vec<[f64; 7]> {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (_, header) = lines.next().expect("trace has a header");
    assert_eq!(
        header.trim(),
        "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm",
        "{}: unexpected header",
        path.display()
    );
    lines
        .map(|(n, l)| {
            let v: Vec<f64> = l
                .split(',')
                .map(|c| {
                    c.trim()
                        .parse()
                        .unwrap_or_else(|e| panic!("{}:{}: {c:?}: {e}", path.display(), n + 1))
                })
                .collect();
            v.try_into()
                .unwrap_or_else(|_| panic!("{}:{}: expected 7 values", path.display(), n + 1))
        })
        .collect()
}

/// `circle:R` or `rect:LxW` (half-length × half-width), metres.
fn parse_sole(s: &str) -> Sole<f64> {
    let sole = if let Some(r) = s.strip_prefix("circle:") {
        Sole::circle(r.parse().expect("circle radius"))
    } else if let Some(lw) = s.strip_prefix("rect:") {
        let (l, w) = lw.split_once('x').expect("rect:LxW");
        Sole::rectangle(l.parse().expect("l"), w.parse().expect("w"))
    } else {
        panic!("unknown sole {s:?}")
    };
    sole.unwrap_or_else(|e| panic!("sole {s:?}: {e:?}"))
}

fn floats<const N: usize>(v: &toml::Value) -> [f64; N] {
    let a = v.as_array().expect("array");
    let f: Vec<f64> = a
        .iter()
        .map(|x| {
            x.as_float()
                .or(x.as_integer().map(|i| i as f64))
                .expect("number")
        })
        .collect();
    f.try_into().expect("array length")
}

/// The mounting file: `rotation`, `offset_m`, `mass_below_kg`, `mass_centre_m`, and
/// `[generator]` `sole`, `mu`, `slip_expected`.
fn read_mounting(path: &Path) -> Setup {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let t: toml::Table = text
        .parse()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let rows: [[f64; 3]; 3] = {
        let r = t["rotation"].as_array().expect("rotation rows");
        [floats(&r[0]), floats(&r[1]), floats(&r[2])]
    };
    let mounting = Mounting {
        rotation: rows,
        offset: floats(&t["offset_m"]),
        mass_below: t["mass_below_kg"].as_float().expect("mass_below_kg"),
        mass_centre: t.get("mass_centre_m").map_or([0.0; 3], floats),
    };
    let g = t["generator"].as_table().expect("[generator] table");
    let sole = parse_sole(g["sole"].as_str().expect("generator.sole"));
    let mu = g["mu"].as_float().expect("generator.mu");
    let slip_expected = g.get("slip_expected").and_then(toml::Value::as_bool);
    Setup {
        mounting,
        sole,
        mu,
        slip_expected,
    }
}

/// Quantises channels to i16 with scale `max|x| / 32767` per channel.
fn quantize(rows: &[[f64; 7]]) -> (Vec<u32>, Vec<[i16; 6]>, [f32; 6]) {
    let mut scale = [0f32; 6];
    for (c, s) in scale.iter_mut().enumerate() {
        let max = rows.iter().map(|r| r[c + 1].abs()).fold(0.0, f64::max);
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
                (r[c + 1] / f64::from(scale[c]))
                    .round()
                    .clamp(-32767.0, 32767.0) as i16
            })
        })
        .collect();
    let t_us = rows.iter().map(|r| (r[0] * 1e6).round() as u32).collect();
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

fn cast_mounting(m: &Mounting) -> Mounting<f32> {
    Mounting {
        rotation: m.rotation.map(|r| r.map(|x| x as f32)),
        offset: m.offset.map(|x| x as f32),
        mass_below: m.mass_below as f32,
        mass_centre: m.mass_centre.map(|x| x as f32),
    }
}

fn prepare(name: &str, rows: &[[f64; 7]], setup: Setup) -> Prepared {
    let Setup {
        mounting,
        sole,
        mu,
        slip_expected,
    } = setup;
    let (t_us, raw, scale) = quantize(rows);
    let (sole32, mu32, mounting32) = (sole.cast::<f32>(), mu as f32, cast_mounting(&mounting));
    // The firmware builds its exact monitor from the f32 sole too (`install_exact`).
    let config = Config::new(
        ExactLimit::new(sole32.cast::<f64>()),
        sole32,
        mu32,
        mounting32,
    );
    let mut monitor: Monitor<ExactLimit> =
        Monitor::new(config).unwrap_or_else(|e| panic!("{name}: config rejected: {e:?}"));
    let mut expected = Vec::new();
    for (t, r) in t_us.iter().zip(&raw) {
        monitor.update(sample(*t, r, &scale));
        expected.extend(monitor.drain_events());
    }
    assert_eq!(monitor.dropped_events(), 0, "{name}: event queue overflow");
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
    }
}

/// The trace used when the repository has no `traces/` yet: 2 s at 1 kHz, Fz = 176.4 N, the ZMP
/// spiralling from the centre of an R = 0.12 m sole to r = 0.14 m (it leaves the sole at
/// t ≈ 1.71 s), a small yaw moment; sensor aligned 5 cm above the sole centre.
fn analytic_trace() -> (Vec<[f64; 7]>, Setup) {
    let mounting = Mounting::aligned(0.05);
    let rows = (0..2000)
        .map(|i| {
            let t = f64::from(i) * 1e-3;
            let (r, a) = (0.07 * t, 2.0 * core::f64::consts::PI * t);
            let fz = 176.4;
            let p = [r * a.cos(), r * a.sin()];
            let ground = Wrench::new([2.0, -1.0, fz], [p[1] * fz, -p[0] * fz, 0.5 * a.sin()]);
            let s = mounting.sensor_reading(&ground);
            [
                t,
                s.force[0],
                s.force[1],
                s.force[2],
                s.moment[0],
                s.moment[1],
                s.moment[2],
            ]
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

fn sole_src(s: Sole<f32>) -> String {
    match s {
        Sole::Circle { r } => format!("Sole::Circle {{ r: {r:?} }}"),
        Sole::Rectangle { l, w } => format!("Sole::Rectangle {{ l: {l:?}, w: {w:?} }}"),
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
            "slip_expected: {:?}, scale: {:?},",
            p.slip_expected, p.scale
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
        let toml = csv.with_file_name(format!("{stem}.mounting.toml"));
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
