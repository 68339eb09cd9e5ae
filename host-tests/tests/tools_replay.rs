//! The replay tool on the bundled synthetic traces (expected outcomes under the exact model) and
//! on real human force-plate data.
//!
//! Real data: `data/real/walk_*.csv`, single-foot ground-reaction wrenches from the
//! Kinetics Toolkit sample trial `data/walk.c3d` (GitHub `kineticstoolkit/kineticstoolkit`,
//! Félix Chénier, Apache-2.0), converted to CSV as described in that folder's README.
//! Its axes: +y walking direction, +x the walker's right, +z up, moments about the plate centre;
//! our sole frame is x forward, y left, z up, so `--axes y,-x,z`.

use serde_json::Value;
use soleguard::{Contact, PressureLaw, Sole};
use soleguard_host_tests::mounting_file::parse_mounting;
use soleguard_host_tests::replay::{
    ExactState, InputFrame, LimitChoice, Origin, Replay, ReplayOptions, UNDER_EXACT_SLACK,
    attach_monitor_with, parse_axes,
};
use soleguard_host_tests::trace::{TraceSample, read_trace};
use soleguard_host_tests::tracegen::Scenario;
use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The `--json` keys, exactly.
const JSON_KEYS: [&str; 27] = [
    "samples",
    "monitor_limit",
    "loaded_above_fz_n",
    "origin",
    "belt_speed_m_s",
    "first_slip_s",
    "first_tip_s",
    "max_utilization",
    "max_utilization_t_s",
    "max_mu_required",
    "seconds_in_state",
    "exact_first_slip_s",
    "exact_first_tip_s",
    "exact_max_utilization",
    "exact_max_utilization_t_s",
    "exact_max_mu_required",
    "exact_seconds_in_state",
    "exact_out_of_range_samples",
    "table_exact_disagreements",
    "table_under_exact_samples",
    "table_missed_slip_samples",
    "table_guarantee_held",
    "faults",
    "start_time_s",
    "start_time_epoch_ns",
    "stances",
    "warnings",
];

fn replay_json(args: &[&str]) -> Value {
    replay_json_exit(args, 0)
}

/// [`replay_json`] of a run that must end with exit status `code` (4: too many faults).
fn replay_json_exit(args: &[&str], code: i32) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(code),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    let mut want = JSON_KEYS.to_vec();
    want.sort();
    let mut got = keys.clone();
    got.sort();
    assert_eq!(got, want, "--json keys");
    // Every number is finite (serde_json writes a non-finite f64 as null) and every time is a
    // number or null.
    for k in [
        "max_utilization",
        "max_mu_required",
        "exact_max_utilization",
    ] {
        assert!(v[k].as_f64().is_some_and(f64::is_finite), "{k}: {v}");
    }
    for (k, x) in v["seconds_in_state"].as_object().unwrap() {
        assert!(x.as_f64().is_some_and(f64::is_finite), "{k}: {v}");
    }
    v
}

/// Writes `rows` (CSV data lines) under the trace header into a fresh file in a temp folder.
fn write_csv(name: &str, rows: &[String]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("soleguard-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.csv"));
    let mut text = String::from("t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n");
    for r in rows {
        text.push_str(r);
        text.push('\n');
    }
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs the tool and returns its `--events` CSV.
fn replay_events(csv: &Path, args: &[&str]) -> String {
    let events = csv.with_extension(format!("events-{}.csv", args.join("_").replace(':', "")));
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .arg(csv)
        .args(args)
        .arg("--events")
        .arg(&events)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(&events).unwrap()
}

/// The monitor's state at each of `times`, rebuilt from the `--events` transitions.
fn states_from_events(events: &str, times: &[f64]) -> Vec<String> {
    let transitions: Vec<(f64, String)> = events
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|c| c[1] == "monitor")
        .map(|c| (c[0].parse().unwrap(), c[3].to_string()))
        .collect();
    times
        .iter()
        .map(|&t| {
            transitions
                .iter()
                .rev()
                .find(|(te, _)| *te <= t + 1e-9)
                .map_or(String::new(), |(_, s)| s.clone())
        })
        .collect()
}

/// Samples whose states differ in two per-sample state lists.
fn differing(a: &[String], b: &[String]) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|(x, y)| x != y).count()
}

/// The table monitor and the exact-limit monitor through the library, and the three comparison
/// counts recomputed here from their per-sample records.
fn recount(samples: &[TraceSample], options: ReplayOptions) -> (Replay, [usize; 3]) {
    let mut r = Replay::exact(samples, options);
    attach_monitor_with(&mut r, samples, LimitChoice::Tables).unwrap();
    let table = r.monitor.as_ref().unwrap();
    let exact = r.exact_monitor.as_ref().unwrap();
    assert_eq!((table.len(), exact.len()), (samples.len(), samples.len()));
    let mut counts = [0; 3];
    for (t, e) in table.iter().zip(exact) {
        if t.state != e.state {
            counts[0] += 1;
        }
        if t.u < e.u * (1.0 - UNDER_EXACT_SLACK) {
            counts[1] += 1;
        }
        if e.state.starts_with("Slipping") && !t.state.starts_with("Slipping") {
            counts[2] += 1;
        }
    }
    (r, counts)
}

fn count(v: &Value, key: &str) -> usize {
    v[key]
        .as_u64()
        .unwrap_or_else(|| panic!("{key} is not a count: {v}")) as usize
}

fn bundled(s: Scenario) -> (PathBuf, ReplayOptions) {
    let csv = repo().join("traces").join(format!("{}.csv", s.name()));
    let toml = std::fs::read_to_string(repo().join(format!("traces/{}.mounting.toml", s.name())));
    let options = ReplayOptions {
        sole: s.sole(),
        mu: s.mu(),
        frame: InputFrame::Sensor(parse_mounting(&toml.unwrap()).unwrap()),
        fz_min: 20.0,
    };
    (csv, options)
}

#[test]
fn bundled_traces_have_the_expected_outcome_under_the_exact_model() {
    for s in Scenario::ALL {
        let (csv, options) = bundled(s);
        let samples =
            read_trace(std::io::BufReader::new(std::fs::File::open(&csv).unwrap())).unwrap();
        let r = Replay::exact(&samples, options).exact_summary();
        assert_eq!(
            r.first_tip_s,
            None,
            "{}: no tipping in any bundled trace",
            s.name()
        );
        if s.slip_expected() {
            // Sect. 4.3: the fast turn on μ = 0.25 exceeds the friction limit, in both the
            // acceleration and the deceleration phase; the shoe walk on μ = 0.3 in its spin on
            // the ball of the foot (stance 3, 45 % to 80 % of the stance: 2.915 s to 3.16 s), and
            // the chamfered-rectangle walk likewise.
            assert!(
                r.max_utilization > 1.2,
                "{}: u = {}",
                s.name(),
                r.max_utilization
            );
            let (window, slipping) = match s {
                Scenario::WalkShoeSpinMu030 | Scenario::WalkChamferSpinMu030 => (2.915..3.16, 50),
                _ => (1.3..1.8, 100),
            };
            let first = r.first_slip_s.unwrap();
            assert!(
                window.contains(&first),
                "{}: first slip at {first}",
                s.name()
            );
            assert!(
                r.slipping_samples > slipping,
                "{}: {}",
                s.name(),
                r.slipping_samples
            );
        } else {
            // Comfortably inside: the slow turn (μ = 0.6), the compensated fast turn (Eq. 41)
            // and the walk.
            assert_eq!(r.first_slip_s, None, "{}", s.name());
            assert!(
                r.max_utilization < 0.5,
                "{}: u = {}",
                s.name(),
                r.max_utilization
            );
        }
    }
}

#[test]
fn bundled_traces_through_the_tool() {
    for s in Scenario::ALL {
        let (csv, _) = bundled(s);
        let sole = s.sole_arg();
        let mu = s.mu().to_string();
        // The mounting defaults to NAME.mounting.toml next to the trace.
        let v = replay_json(&[csv.to_str().unwrap(), "--sole", &sole, "--mu", &mu]);
        let n = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
        assert_eq!(v["samples"].as_u64().unwrap() as usize, n);
        assert_eq!(
            v["first_slip_s"].is_null(),
            !s.slip_expected(),
            "{}: {v}",
            s.name()
        );
        assert!(v["first_tip_s"].is_null(), "{}", s.name());
        let total: f64 = v["seconds_in_state"]
            .as_object()
            .unwrap()
            .values()
            .map(|x| x.as_f64().unwrap())
            .sum();
        assert!(
            (total - n as f64 * 0.001).abs() < 1e-6,
            "{}: {total}",
            s.name()
        );
        // The table monitor's states agree with the exact-limit monitor's (tables are certified
        // conservative, so they may only change state a sample or two earlier around u = 1),
        // and on these traces (ZMP well inside) its u is never below the exact one.
        assert_eq!(v["monitor_limit"], "tables", "{}", s.name());
        let k = count(&v, "table_exact_disagreements");
        assert!(k * 100 <= n, "{}: {k} disagreements", s.name());
        assert_eq!(
            count(&v, "table_under_exact_samples"),
            0,
            "{}: {v}",
            s.name()
        );
        assert_eq!(
            count(&v, "table_missed_slip_samples"),
            0,
            "{}: {v}",
            s.name()
        );
        assert_eq!(
            count(&v, "exact_out_of_range_samples"),
            0,
            "{}: {v}",
            s.name()
        );
        // The exact model's own figures match its per-sample verdicts.
        let (csv_path, options) = bundled(s);
        let samples = read_trace(std::io::BufReader::new(
            std::fs::File::open(&csv_path).unwrap(),
        ))
        .unwrap();
        let e = Replay::exact(&samples, options).exact_summary();
        assert_eq!(
            v["exact_first_slip_s"].as_f64(),
            e.first_slip_s,
            "{}",
            s.name()
        );
        assert_eq!(
            v["exact_first_tip_s"].as_f64(),
            e.first_tip_s,
            "{}",
            s.name()
        );
        let eu = v["exact_max_utilization"].as_f64().unwrap();
        assert_eq!(eu, e.max_utilization, "{}", s.name());
        let em = v["exact_max_mu_required"].as_f64().unwrap();
        assert!(
            (em - eu * s.mu()).abs() <= 1e-12,
            "{}: {em} vs {eu}",
            s.name()
        );
        assert_eq!(v["loaded_above_fz_n"].as_f64(), Some(20.0));
        let u = v["max_utilization"].as_f64().unwrap();
        let m = v["max_mu_required"].as_f64().unwrap();
        assert!(
            (m - u * s.mu()).abs() < 0.02 * m.max(1e-3),
            "{}: {u} {m}",
            s.name()
        );
    }
}

#[test]
fn events_and_plots_are_written() {
    let (csv, _) = bundled(Scenario::TurnFastMu025);
    let dir = std::env::temp_dir().join(format!("soleguard-replay-{}", std::process::id()));
    let events = dir.join("events.csv");
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .arg(&csv)
        .args(["--sole", "circle:0.12", "--mu", "0.25", "--events"])
        .arg(&events)
        .arg("--plots")
        .arg(dir.join("plots"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(
        table.contains("first slip") && table.contains("max u"),
        "{table}"
    );
    let ev = std::fs::read_to_string(&events).unwrap();
    assert!(ev.starts_with("t_s,source,from,to,zmp_x_m,zmp_y_m,utilization,mu_required\n"));
    let to_slip: Vec<&str> = ev
        .lines()
        .filter(|l| l.contains("exact,Stable,Slipping"))
        .collect();
    assert_eq!(to_slip.len(), 2, "acceleration and deceleration: {ev}");
    for p in ["zmp.png", "yaw.png", "utilization.png"] {
        let b = std::fs::read(dir.join("plots").join(p)).unwrap();
        assert_eq!(&b[1..4], b"PNG");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn real_files() -> Vec<PathBuf> {
    let dir = repo().join("data/real");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    v.sort();
    assert_eq!(v.len(), 3, "the three stance files");
    v
}

fn rows_of(f: &std::path::Path) -> usize {
    std::fs::read_to_string(f).unwrap().lines().count() - 1
}

fn ground_options() -> ReplayOptions {
    ReplayOptions {
        // A shod adult foot: 20 cm x 10 cm (pyCGM2 FootLength 198 mm; width not measured).
        sole: soleguard::Sole::Rectangle { l: 0.10, w: 0.05 },
        mu: 0.6,
        frame: InputFrame::ground(parse_axes("y,-x,z").unwrap(), Origin::Auto),
        fz_min: 20.0,
    }
}

#[test]
fn real_force_plate_stances_through_the_tool() {
    for (k, f) in real_files().into_iter().enumerate() {
        let path = f.to_str().unwrap();
        // The first file with the firmware's tables (a 20 cm x 10 cm sole has no shipped table:
        // one is built and certified at run time, ~30 s), the others with the exact limit.
        let limit = if k == 0 { "tables" } else { "exact" };
        let v = replay_json(&[
            path,
            "--frame",
            "ground",
            "--axes",
            "y,-x,z",
            "--origin",
            "auto",
            "--sole",
            "rect:0.1x0.05",
            "--mu",
            "0.6",
            "--fz-min",
            "20",
            "--limit",
            limit,
        ]);
        if limit == "tables" {
            let k = count(&v, "table_exact_disagreements");
            assert!(k * 100 <= rows_of(&f), "{path}: {k} disagreements");
        } else {
            // No table monitor ran: nothing to compare.
            assert!(v["table_exact_disagreements"].is_null(), "{path}: {v}");
            assert!(v["table_under_exact_samples"].is_null(), "{path}: {v}");
        }
        assert_eq!(count(&v, "exact_out_of_range_samples"), 0, "{path}: {v}");
        // Independent facts from the raw file.
        let rows = read_trace(std::io::BufReader::new(std::fs::File::open(&f).unwrap())).unwrap();
        assert_eq!(v["samples"].as_u64().unwrap() as usize, rows.len());
        let unloaded = rows.iter().filter(|r| r.wrench.force[2] <= 20.0).count() as f64 * 0.0005;
        let no_contact = v["seconds_in_state"]["NoContact"].as_f64().unwrap();
        // The monitor's contact hysteresis may hold contact a few samples longer.
        assert!(
            (no_contact - unloaded).abs() < 0.005,
            "{path}: {no_contact} vs {unloaded}"
        );
        // Coupled utilization is at least the translational one: μ_req >= max |F|/Fz.
        let trans = rows
            .iter()
            .filter(|r| r.wrench.force[2] > 200.0)
            .map(|r| r.wrench.force[0].hypot(r.wrench.force[1]) / r.wrench.force[2])
            .fold(0.0, f64::max);
        let m = v["max_mu_required"].as_f64().unwrap();
        assert!(m >= trans - 1e-3, "{path}: μ_req {m} < |F|/Fz {trans}");
    }
}

#[test]
fn real_data_axes_mapping_is_right() {
    for f in real_files() {
        let rows = read_trace(std::io::BufReader::new(std::fs::File::open(&f).unwrap())).unwrap();
        let r = Replay::exact(&rows, ground_options());
        let loaded: Vec<_> = r
            .records
            .iter()
            .filter(|x| x.ground.force[2] > 400.0)
            .collect();
        assert!(loaded.len() > 500, "{}", f.display());
        let third = loaded.len() / 3;
        let mean = |s: &[&soleguard_host_tests::replay::Record], k: usize| {
            s.iter().map(|x| x.ground.force[k]).sum::<f64>() / s.len() as f64
        };
        let zmp_x = |s: &[&soleguard_host_tests::replay::Record]| {
            s.iter().map(|x| x.zmp.unwrap()[0]).sum::<f64>() / s.len() as f64
        };
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        if !name.contains("partial") {
            // Braking (ground pushes the foot backwards, -x) early, push-off (+x) late.
            assert!(mean(&loaded[..third], 0) < 0.0, "{name}");
            assert!(mean(&loaded[2 * third..], 0) > 0.0, "{name}");
        }
        // The centre of pressure rolls from heel to toe (forward = +x).
        assert!(
            zmp_x(&loaded[..third]) < zmp_x(&loaded[2 * third..]),
            "{name}"
        );
        // While well loaded the ZMP stays on a 20 cm x 10 cm sole centred on the CoP path.
        assert!(
            loaded.iter().all(|x| x.exact != ExactState::Tipping),
            "{name}"
        );
    }
}

/// The 1 kHz times `0, 0.001, …` of `n` samples.
fn times(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64 * 1e-3).collect()
}

/// A rim-band load that once slipped unseen: ZMP at 96.7 % of a 0.12 m circle's radius (Fz 150 N, My
/// −17.4 N·m), no tangential force, yaw moment 2 N·m: the exact model says it slips
/// (rotationally). The tables' disagreement count must include the samples they do not cover.
#[test]
fn disagreements_count_every_differing_sample_including_fallback() {
    let n = 20;
    let rows: Vec<String> = times(n)
        .iter()
        .map(|t| format!("{t:.3},0,0,150,0,-17.4,2.0"))
        .collect();
    let csv = write_csv("rim-band", &rows);
    let args = ["--frame", "ground", "--sole", "circle:0.12", "--mu", "0.6"];
    let mut with_path = vec![csv.to_str().unwrap()];
    with_path.extend(args);
    let v = replay_json(&with_path);
    assert_eq!(v["monitor_limit"], "tables", "{v}");

    // The exact model's own figures, straight from the model.
    let sole = Sole::circle(0.12).unwrap();
    let zmp = [17.4 / 150.0, 0.0];
    let u = Contact::new(sole, 0.6, 150.0, zmp, PressureLaw::Clipped)
        .unwrap()
        .utilization([0.0, 0.0], 2.0)
        .unwrap();
    assert!(u > 1.0, "the load slips: u = {u}");
    let eu = v["exact_max_utilization"].as_f64().unwrap();
    assert!((eu - u).abs() <= 1e-12 * u, "{eu} vs {u}");
    let em = v["exact_max_mu_required"].as_f64().unwrap();
    assert!((em - 0.6 * u).abs() <= 1e-12 * u, "{em}");
    assert_eq!(v["exact_first_slip_s"].as_f64(), Some(0.0), "{v}");
    assert!(v["exact_first_tip_s"].is_null(), "{v}");

    // The disagreement count is the number of samples whose states differ, rebuilt from the two
    // runs' state transitions.
    let table_states = states_from_events(&replay_events(&csv, &args), &times(n));
    let mut exact_args = args.to_vec();
    exact_args.extend(["--limit", "exact"]);
    let exact_states = states_from_events(&replay_events(&csv, &exact_args), &times(n));
    assert!(
        exact_states[n - 1].starts_with("Slipping"),
        "{exact_states:?}"
    );
    assert_eq!(
        count(&v, "table_exact_disagreements"),
        differing(&table_states, &exact_states),
        "{table_states:?} vs {exact_states:?}"
    );

    // The other two counts, recomputed from the library's per-sample records.
    let samples = read_trace(std::fs::read_to_string(&csv).unwrap().as_bytes()).unwrap();
    let options = ReplayOptions {
        sole,
        mu: 0.6,
        frame: InputFrame::ground(parse_axes("x,y,z").unwrap(), Origin::At([0.0, 0.0])),
        fz_min: 20.0,
    };
    let (r, counts) = recount(&samples, options);
    let per_sample: Vec<String> = r.monitor.unwrap().iter().map(|m| m.state.clone()).collect();
    assert_eq!(per_sample, table_states);
    assert_eq!(
        [
            count(&v, "table_exact_disagreements"),
            count(&v, "table_under_exact_samples"),
            count(&v, "table_missed_slip_samples"),
        ],
        counts,
        "{v}"
    );
}

/// A sweep over the sole (centre to 99.5 % of the radius, both yaw senses, growing tangential
/// force, an unloaded gap and a tipping stretch): the three counts equal their recounts from the
/// per-sample states and utilizations.
#[test]
fn comparison_counts_equal_their_recount_on_a_sweep() {
    let n = 600;
    let rows: Vec<String> = times(n)
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let s = i as f64 / n as f64;
            let fz = if (300..320).contains(&i) { 5.0 } else { 200.0 };
            // ZMP radius: 0 → 0.1194 m (99.5 %), then beyond the edge for the last 30 samples.
            let rho = if i >= n - 30 {
                0.125
            } else {
                (0.1194 * s / 0.95).min(0.1194)
            };
            let angle = 7.0 * s;
            let (px, py) = (rho * angle.cos(), rho * angle.sin());
            let fx = 90.0 * s * (3.0 * s).cos();
            let fy = 60.0 * s;
            let mz = 6.0 * (11.0 * s).sin();
            // Ground reaction about the sole centre: Mx = py Fz, My = −px Fz.
            format!("{t:.3},{fx},{fy},{fz},{},{},{mz}", py * fz, -px * fz)
        })
        .collect();
    let csv = write_csv("sweep", &rows);
    let v = replay_json(&[
        csv.to_str().unwrap(),
        "--frame",
        "ground",
        "--sole",
        "circle:0.12",
        "--mu",
        "0.5",
    ]);
    let samples = read_trace(std::fs::read_to_string(&csv).unwrap().as_bytes()).unwrap();
    let options = ReplayOptions {
        sole: Sole::circle(0.12).unwrap(),
        mu: 0.5,
        frame: InputFrame::ground(parse_axes("x,y,z").unwrap(), Origin::At([0.0, 0.0])),
        fz_min: 20.0,
    };
    let (r, counts) = recount(&samples, options);
    assert_eq!(
        [
            count(&v, "table_exact_disagreements"),
            count(&v, "table_under_exact_samples"),
            count(&v, "table_missed_slip_samples"),
        ],
        counts,
        "{v}"
    );
    // The sweep visits the states it is meant to: the recount is not vacuous.
    let states: Vec<&str> = r
        .exact_monitor
        .as_ref()
        .unwrap()
        .iter()
        .map(|m| m.state.as_str())
        .collect();
    let mut seen = states.clone();
    seen.dedup();
    for want in ["Stable", "NoContact", "Tipping", "Slipping"] {
        assert!(
            states.iter().any(|s| s.starts_with(want)),
            "{want} missing: {seen:?}"
        );
    }
    assert!(v["exact_first_tip_s"].as_f64().is_some(), "{v}");
}

/// An unknown key in a mounting file (a misspelt optional key) is an error naming it and the
/// valid keys, not a silent default.
#[test]
fn unknown_mounting_key_is_named() {
    let csv = write_csv("mounting-typo", &["0,0,0,-150,0,0,0".to_string()]);
    let toml = csv.with_extension("mounting.toml");
    std::fs::write(
        &toml,
        "rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n\
         offset_m = [0.0, 0.0, 0.05]\nmass_below_kg = 0.3\nmass_center_m = [0.0, 0.0, 0.02]\n",
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .arg(&csv)
        .args(["--sole", "circle:0.12", "--mu", "0.6", "--mounting"])
        .arg(&toml)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("unknown key `mass_center_m`"), "{e}");
    for k in ["rotation", "offset_m", "mass_below_kg", "mass_centre_m"] {
        assert!(e.contains(&format!("`{k}`")), "{k}: {e}");
    }
    assert!(e.contains(toml.to_str().unwrap()), "names the file: {e}");
}

/// A wrench that overflows to ±inf in the frame transform (a 45° mounting adds two 1.7e308 N
/// components) cannot be judged by the exact model: the sample is reported as out of its
/// range and counted, and the monitor faults, with every JSON number still finite.
#[test]
fn overflowing_row_is_out_of_the_models_range() {
    let csv = write_csv(
        "overflow",
        &[
            "0.000,0,0,-150,0,0,0".to_string(),
            "0.001,1.7e308,-1.7e308,-150,0,0,0".to_string(),
            "0.002,0,0,-150,0,0,0".to_string(),
        ],
    );
    let c = std::f64::consts::FRAC_1_SQRT_2;
    let toml = csv.with_extension("mounting.toml");
    std::fs::write(
        &toml,
        format!(
            "rotation = [[{c:?}, {:?}, 0.0], [{c:?}, {c:?}, 0.0], [0.0, 0.0, 1.0]]\n\
             offset_m = [0.0, 0.0, 0.0]\nmass_below_kg = 0.0\n",
            -c
        ),
    )
    .unwrap();
    // One of three loaded samples is a fault: more than the 1 % allowed (exit status 4).
    let v = replay_json_exit(
        &[
            csv.to_str().unwrap(),
            "--sole",
            "circle:0.12",
            "--mu",
            "0.6",
            "--mounting",
            toml.to_str().unwrap(),
        ],
        4,
    );
    assert_eq!(count(&v, "exact_out_of_range_samples"), 1, "{v}");
    assert_eq!(v["faults"]["fault_samples"], 1, "{v}");
    assert_eq!(v["faults"]["loaded_samples"], 3, "{v}");
    assert_eq!(v["faults"]["beyond_f32_samples"], 1, "{v}");
    assert!(
        v["warnings"][0]
            .as_str()
            .unwrap()
            .starts_with("TOO MANY FAULTS: 33.33 %"),
        "{v}"
    );
    assert!(
        v["seconds_in_state"]["Fault(NonFinite)"].as_f64().is_some(),
        "{v}"
    );
    let samples = read_trace(std::fs::read_to_string(&csv).unwrap().as_bytes()).unwrap();
    let m = parse_mounting(&std::fs::read_to_string(&toml).unwrap()).unwrap();
    let options = ReplayOptions {
        sole: Sole::circle(0.12).unwrap(),
        mu: 0.6,
        frame: InputFrame::Sensor(m),
        fz_min: 20.0,
    };
    let r = Replay::exact(&samples, options);
    let states: Vec<ExactState> = r.records.iter().map(|x| x.exact).collect();
    assert_eq!(
        states,
        [
            ExactState::Stable,
            ExactState::OutOfRange,
            ExactState::Stable
        ]
    );
    assert!(r.records[1].model_error.is_some());
}

/// The row `0,1e307,0,-1e308,0,0,0.1` (Fz = 1e308 N once the z axis points up)
/// must give a defined per-row result, never a panic: either the exact model judges it or it is
/// counted out of the model's range.
#[test]
fn extreme_row_gives_a_defined_result() {
    let csv = write_csv("extreme", &["0,1e307,0,-1e308,0,0,0.1".to_string()]);
    let toml = csv.with_extension("mounting.toml");
    std::fs::write(
        &toml,
        "rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\n\
         offset_m = [0.0, 0.0, 0.0]\nmass_below_kg = 0.0\n",
    )
    .unwrap();
    let path = csv.to_str().unwrap();
    for sole_arg in ["circle:0.12", "rect:0.104x0.0708"] {
        let sole = soleguard_host_tests::replay::parse_sole(sole_arg).unwrap();
        for frame in [
            vec!["--frame", "ground", "--axes", "x,-y,-z"],
            vec!["--mounting", toml.to_str().unwrap()],
        ] {
            let mut args = vec![path, "--sole", sole_arg, "--mu", "0.6"];
            args.extend(&frame);
            // Beyond f32: the monitor's fault, the recording's only loaded sample (exit 4).
            let v = replay_json_exit(&args, 4);
            assert_eq!(count(&v, "samples"), 1);
            assert_eq!(v["faults"]["by_kind"]["Fault(NonFinite)"], 1, "{v}");
            // The ground reaction about the centre: F = (1e307, 0, 1e308) with axes x,−y,−z,
            // F = (−1e307, 0, 1e308) with the identity mounting (the sensor reads the leg on the
            // foot), Mz = −0.1 in both, ZMP at the centre. Both have the u of F = (−1e307, 0),
            // Mz = 0.1 by the sole's point and mirror symmetry.
            let model = Contact::new(sole, 0.6, 1e308, [0.0, 0.0], PressureLaw::Clipped)
                .and_then(|c| c.utilization([-1e307, 0.0], 0.1));
            match model {
                Ok(u) if u.is_finite() => {
                    assert_eq!(count(&v, "exact_out_of_range_samples"), 0, "{v}");
                    let eu = v["exact_max_utilization"].as_f64().unwrap();
                    assert!((eu - u).abs() <= 1e-9 * u, "{eu} vs {u}");
                }
                _ => assert_eq!(count(&v, "exact_out_of_range_samples"), 1, "{v}"),
            }
        }
    }
}

/// The real stances on a shod foot's outline, the shipped shoe hexagon (heel 6 cm behind the
/// ankle), through the firmware's polygon table: never below the exact model, rarely different.
#[test]
fn real_stances_on_the_shipped_hexagon_table() {
    let hex = soleguard_host_tests::figures::shoe_hexagon();
    let text = format!(
        "polygon:{}",
        hex.vertices()
            .unwrap()
            .iter()
            .map(|[x, y]| format!("{x},{y}"))
            .collect::<Vec<_>>()
            .join(";")
    );
    for f in real_files() {
        let path = f.to_str().unwrap();
        let v = replay_json(&[
            path, "--frame", "ground", "--axes", "y,-x,z", "--origin", "auto", "--sole", &text,
            "--mu", "0.6", "--fz-min", "20", "--limit", "tables",
        ]);
        assert_eq!(count(&v, "table_under_exact_samples"), 0, "{path}: {v}");
        let k = count(&v, "table_exact_disagreements");
        // The table over-reports (up to 6 % inside 95 % of the way to the edge), so a slip episode
        // may start a few samples earlier than the exact monitor's: measured 0, 0 and 28 of
        // 1 265, 1 535 and 1 605 samples (a coupled slip on force plate 4).
        assert!(k * 100 <= 3 * rows_of(&f), "{path}: {k} disagreements");
        assert_eq!(count(&v, "exact_out_of_range_samples"), 0, "{path}: {v}");
    }
}

#[test]
fn a_sole_file_is_the_same_sole_as_its_text() {
    // A chamfered 0.2 m x 0.1 m rectangle (15 mm chamfers), as vertex lines and as --sole text.
    let v: [[f64; 2]; 8] = [
        [0.1, -0.035],
        [0.1, 0.035],
        [0.085, 0.05],
        [-0.085, 0.05],
        [-0.1, 0.035],
        [-0.1, -0.035],
        [-0.085, -0.05],
        [0.085, -0.05],
    ];
    let dir = std::env::temp_dir().join(format!("soleguard-sole-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("chamfered.txt");
    let mut lines = String::from("# chamfered rectangle, metres, counter-clockwise\n");
    for [x, y] in v {
        lines.push_str(&format!("{x}, {y}\n"));
    }
    std::fs::write(&file, lines).unwrap();
    let text = format!("polygon:{}", v.map(|[x, y]| format!("{x},{y}")).join(";"));
    let f = real_files().into_iter().next().unwrap();
    let common = [
        f.to_str().unwrap(),
        "--frame",
        "ground",
        "--axes",
        "y,-x,z",
        "--origin",
        "auto",
        "--mu",
        "0.6",
        "--limit",
        "exact",
    ];
    let by_file = replay_json(&[&common[..], &["--sole-file", file.to_str().unwrap()]].concat());
    let by_text = replay_json(&[&common[..], &["--sole", &text]].concat());
    assert_eq!(by_file, by_text);
    // Both at once, or a bad file, are refused with the reason.
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .args(common)
        .args(["--sole", &text, "--sole-file", file.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    std::fs::write(&file, "0.1, 0\n0, 0.1\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .args(common)
        .args(["--sole-file", file.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("chamfered.txt"),
        "{err}"
    );
}

/// An output that names the input (or another output) is refused before anything is written:
/// the recording is not overwritten.
#[test]
fn outputs_never_overwrite_the_input() {
    let rows: Vec<String> = (0..20)
        .map(|i| format!("{:.3},1,2,300,0,0,0", i as f64 * 1e-3))
        .collect();
    let csv = write_csv("overwrite.csv", &rows);
    let before = std::fs::read(&csv).unwrap();
    let other = csv.with_file_name("overwrite-out.csv");
    let path = csv.to_str().unwrap();
    for args in [
        vec!["--samples", path],
        vec!["--events", path],
        vec!["--out-mcap", path],
        vec![
            "--samples",
            other.to_str().unwrap(),
            "--events",
            other.to_str().unwrap(),
        ],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
            .arg(&csv)
            .args(["--frame", "ground", "--sole", "circle:0.12", "--mu", "0.6"])
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("overwritten") || err.contains("another output"),
            "{err}"
        );
        assert_eq!(std::fs::read(&csv).unwrap(), before, "{args:?}");
    }
}
