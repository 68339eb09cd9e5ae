//! The replay on recordings it cannot fully judge, written here: values beyond `f32` (every
//! cell, one column, one row), loads the monitor's `f32` overflows; the fault share against
//! `--max-fault-percent` (warning and exit status 4); times from the first sample of a Unix-time
//! CSV; and nothing left in the temporary folder after a normal end, SIGINT, SIGTERM or a kill.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("faults-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The walk trace's rows (`t_s` and six wrench columns), as text cells.
fn walk_rows() -> Vec<Vec<String>> {
    std::fs::read_to_string(repo().join("traces/walk-rect.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

/// Writes `rows` as a CSV named `name` with the walk trace's mounting beside it.
fn write(name: &str, rows: &[Vec<String>]) -> PathBuf {
    let p = dir().join(format!("{name}.csv"));
    let mut text = String::from("t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n");
    for r in rows {
        text.push_str(&r.join(","));
        text.push('\n');
    }
    std::fs::write(&p, text).unwrap();
    std::fs::copy(
        repo().join("traces/walk-rect.mounting.toml"),
        p.with_extension("mounting.toml"),
    )
    .unwrap();
    p
}

const SOLE: [&str; 4] = ["--sole", "rect:0.104x0.0708", "--mu", "0.6"];

fn replay(path: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .arg(path)
        .args(SOLE)
        .args(args)
        .output()
        .unwrap()
}

/// The run's JSON, with its exit status checked.
fn json(path: &Path, args: &[&str], code: i32) -> (Value, String) {
    let out = replay(path, &[args, &["--json"]].concat());
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "{err}");
    (serde_json::from_slice(&out.stdout).unwrap(), err)
}

fn first_warning(v: &Value) -> String {
    v["warnings"][0].as_str().unwrap_or_default().to_string()
}

/// `1e308` in every cell: every loaded sample is a fault (the monitor's `f32` overflows): a
/// loud warning, exit status 4, no maximum reported; the text says so too.
#[test]
fn values_beyond_f32_in_every_cell_fail_the_run() {
    let rows: Vec<Vec<String>> = walk_rows()
        .into_iter()
        .take(500)
        .map(|r| {
            std::iter::once(r[0].clone())
                .chain(std::iter::repeat_n("1e308".to_string(), 6))
                .collect()
        })
        .collect();
    let p = write("all-1e308", &rows);
    let (v, err) = json(&p, &[], 4);
    let w = first_warning(&v);
    assert!(w.starts_with("TOO MANY FAULTS: 100.00 %"), "{w}");
    assert!(w.contains("beyond f32's range"), "{w}");
    assert!(err.contains("TOO MANY FAULTS"), "{err}");
    assert_eq!(v["faults"]["fault_samples"], v["faults"]["loaded_samples"]);
    assert_eq!(v["faults"]["beyond_f32_samples"], 500);
    assert!(v["max_utilization_t_s"].is_null(), "{v}");
    let out = replay(&p, &[]);
    assert_eq!(out.status.code(), Some(4));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("!!! TOO MANY FAULTS"), "{text}");
    let max_u = text
        .lines()
        .find(|l| l.starts_with("max u (loaded)"))
        .unwrap();
    assert!(max_u.trim_end().ends_with('-'), "{max_u}");
    let share = text
        .lines()
        .find(|l| l.starts_with("loaded, not judged"))
        .unwrap();
    assert!(share.contains("(100.00 %)"), "{share}");
}

/// Loads of 6e38 N (finite in f64, beyond f32): every loaded sample a fault, no "max u 0.000".
#[test]
fn loads_the_monitor_cannot_hold_are_faults_not_zero() {
    let rows: Vec<Vec<String>> = walk_rows()
        .into_iter()
        .take(300)
        .map(|r| vec![r[0].clone(), "0".into(), "0".into(), "6e38".into()])
        .map(|mut r| {
            r.extend(["0", "0", "0"].map(String::from));
            r
        })
        .collect();
    let p = write("6e38", &rows);
    let (v, _) = json(&p, &["--frame", "ground"], 4);
    assert_eq!(v["faults"]["loaded_samples"], 300, "{v}");
    assert_eq!(v["faults"]["by_kind"]["Fault(NonFinite)"], 300, "{v}");
    assert!(v["max_utilization_t_s"].is_null(), "{v}");
}

/// `fx = 1e300` on one sample of 5000: a counted warning naming it, exit 0 below the default
/// 1 %; with `--max-fault-percent 0` the same recording fails (status 4); a bad percentage is
/// an error.
#[test]
fn one_faulty_sample_is_counted_and_the_share_is_an_option() {
    let mut rows = walk_rows();
    let k = rows
        .iter()
        .position(|r| r[3].parse::<f64>().unwrap().abs() > 100.0)
        .unwrap();
    rows[k][1] = "1e300".into();
    let p = write("one-1e300", &rows);
    let (v, _) = json(&p, &[], 0);
    assert_eq!(v["faults"]["fault_samples"], 1, "{v}");
    assert_eq!(v["faults"]["beyond_f32_samples"], 1, "{v}");
    let w: Vec<&str> = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let loaded = v["faults"]["loaded_samples"].as_u64().unwrap();
    assert!(
        w.iter().any(|w| w.starts_with(&format!(
            "1 of {loaded} loaded samples (0.04 %) could not be judged (Fault(NonFinite) 1"
        ))),
        "{w:?}"
    );
    let (v, _) = json(&p, &["--max-fault-percent", "0"], 4);
    assert!(first_warning(&v).starts_with("TOO MANY FAULTS"), "{v}");
    for bad in ["-1", "101", "nan"] {
        let out = replay(&p, &[&format!("--max-fault-percent={bad}")]);
        assert_eq!(out.status.code(), Some(1));
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains("--max-fault-percent"), "{e}");
    }
}

/// A CSV in Unix seconds reports times from its first sample (as the same data from 0 does),
/// with the first sample's own time once.
#[test]
fn unix_times_are_reported_from_the_first_sample() {
    let rows = walk_rows();
    let from_zero = write("walk-zero", &rows);
    let epoch: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let mut r = r.clone();
            r[0] = format!("{}", 1_766_394_000.0 + r[0].parse::<f64>().unwrap());
            r
        })
        .collect();
    let unix = write("walk-unix", &epoch);
    let (a, _) = json(&from_zero, &[], 0);
    let (mut b, _) = json(&unix, &[], 0);
    assert_eq!(b["start_time_s"], 1_766_394_000.0);
    assert_eq!(a["start_time_s"], 0.0);
    b["start_time_s"] = a["start_time_s"].clone();
    for k in ["max_utilization_t_s", "exact_max_utilization_t_s"] {
        let (x, y) = (a[k].as_f64().unwrap(), b[k].as_f64().unwrap());
        assert!((x - y).abs() < 1e-6, "{k}: {x} {y}");
    }
    let (x, y) = (
        a["stances"][1]["start_s"].as_f64().unwrap(),
        b["stances"][1]["start_s"].as_f64().unwrap(),
    );
    assert!((x - y).abs() < 1e-6 && y < 10.0, "{x} {y}");
}

/// The replay writes nothing to the temporary folder: after a normal run, and after SIGINT,
/// SIGTERM and SIGKILL in the middle of a long one, `TMPDIR` is empty.
#[test]
fn nothing_is_left_in_the_temporary_folder() {
    let rows = walk_rows();
    let mut long = Vec::with_capacity(rows.len() * 40);
    for rep in 0..40 {
        for r in &rows {
            let mut r = r.clone();
            r[0] = format!("{:.3}", rep as f64 * 5.0 + r[0].parse::<f64>().unwrap());
            long.push(r);
        }
    }
    let p = write("long", &long);
    let tmp = dir().join("tmpdir");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).unwrap();
    let left = || std::fs::read_dir(&tmp).unwrap().count();
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .arg(&p)
        .args(SOLE)
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(left(), 0);
    for signal in ["INT", "TERM", "KILL"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
            .arg(&p)
            .args(SOLE)
            .env("TMPDIR", &tmp)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(700));
        let sent = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        assert!(
            !status.success(),
            "{signal}: the run ended before the signal"
        );
        assert_eq!(left(), 0, "{signal}");
    }
}

/// A bad line late in the file ends the run (exit 1, the line named) before any sample whose
/// stance is not settled is judged: every `--samples` row written has its stance.
#[test]
fn a_late_bad_line_stops_before_unplaced_rows() {
    let mut rows = walk_rows();
    rows.truncate(3000);
    rows.push(vec![
        "3.0".into(),
        "1".into(),
        "2".into(),
        "abc".into(),
        "0".into(),
        "0".into(),
        "0".into(),
    ]);
    let p = write("late-bad", &rows);
    let samples = dir().join("late-bad-samples.csv");
    let out = replay(&p, &["--samples", samples.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("line 3002") && e.contains("`abc`"), "{e}");
    let written = std::fs::read_to_string(&samples).unwrap();
    for line in written.lines().skip(1) {
        let stance = line.split(',').nth(1).unwrap();
        assert!(!stance.is_empty(), "a row without its stance: {line}");
    }
}
