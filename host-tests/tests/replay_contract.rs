//! The replay's contract and its defences against bad input: a table below the exact model is a
//! loud warning and a failing exit status; `--origin auto` is not moved by an outlier sample;
//! unknown mounting keys, a `.mot` without `endheader` and giant cells give a short, precise
//! error.

use serde_json::Value;
use soleguard::slip_limit::SlipQuery;
use soleguard::{SlipLimit, Sole};
use soleguard_host_tests::mounting_file::parse_mounting;
use soleguard_host_tests::replay::{
    GUARANTEE_VIOLATED, InputFrame, Replay, ReplayOptions, UNDER_EXACT_SLACK, attach_monitor,
    exit_status,
};
use soleguard_host_tests::trace::read_trace;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn write(name: &str, text: impl AsRef<[u8]>) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soleguard-contract-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn replay(path: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .arg(path)
        .args(args)
        .output()
        .unwrap()
}

/// A table weakened on purpose: every answer scaled by `self.1 < 1`.
struct Scaled<L>(L, f32);

impl<L: SlipLimit> SlipLimit for Scaled<L> {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        self.0.mu_required(q).map(|m| m * self.1)
    }
}

fn fast_turn() -> (Vec<soleguard_host_tests::trace::TraceSample>, ReplayOptions) {
    let text = std::fs::read_to_string(repo().join("traces/turn-fast-mu025.csv")).unwrap();
    let mounting = std::fs::read_to_string(repo().join("traces/turn-fast-mu025.mounting.toml"));
    let options = ReplayOptions {
        sole: Sole::circle(0.12).unwrap(),
        mu: 0.25,
        frame: InputFrame::Sensor(parse_mounting(&mounting.unwrap()).unwrap()),
        fz_min: 20.0,
    };
    (read_trace(text.as_bytes()).unwrap(), options)
}

#[test]
fn a_table_below_exact_is_a_loud_failure() {
    let (samples, options) = fast_turn();
    let shipped = soleguard::tables::shipped_for(options.sole).unwrap();
    let mut r = Replay::exact(&samples, options);
    attach_monitor(&mut r, &samples, Scaled(shipped, 0.8), "scaled table").unwrap();
    let j = r.json_summary();
    // The count recomputed from the two monitors' per-sample records.
    let (t, e) = (
        r.monitor.as_ref().unwrap(),
        r.exact_monitor.as_ref().unwrap(),
    );
    let under = t
        .iter()
        .zip(e)
        .filter(|(t, e)| t.u < (1.0 - UNDER_EXACT_SLACK) * e.u)
        .count();
    assert!(under > 100, "the weakened table is below exact: {under}");
    assert_eq!(j.table_under_exact_samples, Some(under));
    assert_eq!(j.table_guarantee_held, Some(false));
    assert!(
        j.warnings[0].starts_with("GUARANTEE VIOLATED"),
        "{:?}",
        j.warnings
    );
    assert!(
        j.warnings[0].contains(&format!("on {under} samples")),
        "{:?}",
        j.warnings
    );
    let json: Value = serde_json::to_value(&j).unwrap();
    assert_eq!(json["table_guarantee_held"], false);
    assert!(r.summary_table().contains("!!! GUARANTEE VIOLATED"));
    assert_eq!(exit_status(&j, false), GUARANTEE_VIOLATED);
    assert_eq!(exit_status(&j, true), 0);

    // The shipped table itself holds on this trace.
    attach_monitor(&mut r, &samples, shipped, "tables").unwrap();
    let j = r.json_summary();
    assert_eq!(j.table_guarantee_held, Some(true));
    assert!(!j.warnings.iter().any(|w| w.contains("GUARANTEE")));
    assert!(!r.summary_table().contains("!!!"));
    assert_eq!(exit_status(&j, false), 0);
}

#[test]
fn help_documents_the_exit_status() {
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .arg("--help")
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("3 the tables' guarantee failed"), "{help}");
    assert!(help.contains("--allow-under-exact"), "{help}");
}

/// One stance on a force plate (ground frame): 600 samples of 700 N, the centre of pressure
/// rolling from 5 cm behind to 5 cm ahead of (0.30, 0.10) m; `spike`: one sample at 3000 N with
/// its centre of pressure 40 cm ahead.
fn stance_csv(spike: bool) -> String {
    let mut s = String::from("t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n");
    let quiet = |s: &mut String, i: usize| {
        s.push_str(&format!("{:.3},0,0,0,0,0,0\n", i as f64 / 1000.0));
    };
    for i in 0..50 {
        quiet(&mut s, i);
    }
    for k in 0..600 {
        let i = 50 + k;
        let (fz, x) = if spike && k == 300 {
            (3000.0, 0.70)
        } else {
            (700.0, 0.30 - 0.05 + 0.1 * k as f64 / 599.0)
        };
        let y = 0.10;
        // Ground reaction about the data origin: Mx = y Fz, My = -x Fz.
        s.push_str(&format!(
            "{:.3},10,5,{fz},{},{},0.1\n",
            i as f64 / 1000.0,
            y * fz,
            -x * fz
        ));
    }
    for i in 650..700 {
        quiet(&mut s, i);
    }
    s
}

fn json(path: &Path, args: &[&str]) -> Value {
    let out = replay(path, &[args, &["--json"]].concat());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn one_outlier_does_not_move_the_automatic_sole_centre() {
    let args = [
        "--frame",
        "ground",
        "--origin",
        "auto",
        "--sole",
        "rect:0.1x0.05",
        "--mu",
        "0.6",
        "--limit",
        "exact",
    ];
    let clean = json(&write("clean.csv", stance_csv(false)), &args);
    let spiked = json(&write("spiked.csv", stance_csv(true)), &args);
    let origin = |v: &Value| {
        let o = &v["stances"][0]["origin_m"];
        [o[0].as_f64().unwrap(), o[1].as_f64().unwrap()]
    };
    let (a, b) = (origin(&clean), origin(&spiked));
    // The clean stance's centre is the middle of its CoP path.
    assert!(
        (a[0] - 0.30).abs() < 1e-9 && (a[1] - 0.10).abs() < 1e-9,
        "{a:?}"
    );
    // The spike moves it by less than a millimetre (the CoP range ends by one sample's step).
    assert!(
        (b[0] - a[0]).abs() < 1e-3 && (b[1] - a[1]).abs() < 1e-9,
        "{a:?} {b:?}"
    );
    assert!(clean["warnings"].as_array().unwrap().is_empty(), "{clean}");
    let w: Vec<&str> = spiked["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert!(
        w.iter()
            .any(|w| w.contains("far from their automatic sole centre") && w.contains("0.3500 s")),
        "{w:?}"
    );
    assert!(
        w.iter()
            .any(|w| w.contains("Fz spike") && w.contains("3000.0 N")),
        "{w:?}"
    );
}

#[test]
fn mounting_keys_after_generator_are_named() {
    let csv = write(
        "gen.csv",
        "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n0,0,0,-150,0,0,0\n",
    );
    let toml = write(
        "gen.mounting.toml",
        "rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n\
         offset_m = [0.0, 0.0, 0.05]\n\n[generator]\nscenario = \"lab\"\n\
         mass_below_kg = 0.3\n",
    );
    let out = replay(
        &csv,
        &[
            "--sole",
            "circle:0.12",
            "--mu",
            "0.6",
            "--mounting",
            toml.to_str().unwrap(),
        ],
    );
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("unknown key `mass_below_kg` in [generator]") && e.contains("above [generator]"),
        "{e}"
    );
    assert!(e.contains("gen.mounting.toml"), "{e}");
}

#[test]
fn a_mot_without_endheader_is_a_header_problem() {
    let mot = write("noheader.mot", "time\tground_force_vx\n0\t1\n0.001\t2\n");
    let out = replay(&mot, &["--sole", "circle:0.12", "--mu", "0.6"]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("no `endheader` line"), "{e}");
    assert!(!e.contains("mounting"), "{e}");
}

#[test]
fn giant_cells_are_quoted_short() {
    let args = ["--frame", "ground", "--sole", "circle:0.12", "--mu", "0.6"];
    // A 200 kB cell: named by line and column, quoted by an excerpt and its size.
    let cell = "7".repeat(200_000) + "x";
    let csv = write(
        "giant.csv",
        format!(
            "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n0,0,0,100,0,0,0\n0.001,{cell},0,100,0,0,0\n"
        ),
    );
    let out = replay(&csv, &args);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        e.contains("line 3, column `fx_n`") && e.contains("(200001 bytes)"),
        "{e}"
    );
    assert!(e.len() < 400, "{} bytes of error", e.len());
    // A line beyond 1 MiB is refused without reading it whole.
    let csv = write(
        "endless.csv",
        format!(
            "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n0,{},0,100,0,0,0\n",
            "1".repeat(3 << 20)
        ),
    );
    let out = replay(&csv, &args);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(e.contains("longer than 1048576 bytes"), "{e}");
    assert!(e.len() < 400, "{} bytes of error", e.len());
    // The same in an OpenSim file's cell and header.
    let mot = write(
        "giant.mot",
        format!(
            "g\nnRows=1\nendheader\ntime\tF_vx\tF_vy\tF_vz\tF_px\tF_py\tF_pz\n0\t{cell}\t0\t0\t0\t0\t0\n"
        ),
    );
    let out = replay(
        &mot,
        &[&args[2..], &["--force", "F_v", "--torque", "none"]].concat(),
    );
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("column `F_vx`") && e.contains("(200001 bytes)"),
        "{e}"
    );
    assert!(e.len() < 400, "{} bytes of error", e.len());
    let mot = write(
        "giant-head.mot",
        format!("g\nnRows={cell}\nendheader\ntime\n0\n"),
    );
    let out = replay(&mot, &args[2..]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("nRows=") && e.contains("(200001 bytes)"), "{e}");
    assert!(e.len() < 400, "{} bytes of error", e.len());
}
