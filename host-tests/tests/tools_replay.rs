//! The replay tool on the bundled synthetic traces (expected outcomes under the exact model) and
//! on real human force-plate data.
//!
//! Real data: `data/real/walk_*.csv`, single-foot ground-reaction wrenches from the
//! Kinetics Toolkit sample trial `data/walk.c3d` (GitHub `kineticstoolkit/kineticstoolkit`,
//! Félix Chénier, Apache-2.0), converted to CSV as described in that folder's README.
//! Its axes: +y walking direction, +x the walker's right, +z up, moments about the plate centre;
//! our sole frame is x forward, y left, z up, so `--axes y,-x,z`.

use serde_json::Value;
use soleguard_host_tests::mounting_file::parse_mounting;
use soleguard_host_tests::replay::{
    ExactState, InputFrame, Origin, Replay, ReplayOptions, parse_axes,
};
use soleguard_host_tests::trace::read_trace;
use soleguard_host_tests::tracegen::Scenario;
use std::path::PathBuf;
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn replay_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    let mut want = vec![
        "samples",
        "first_slip_s",
        "first_tip_s",
        "max_utilization",
        "max_mu_required",
        "seconds_in_state",
        "table_exact_disagreements",
    ];
    want.sort();
    let mut got = keys.clone();
    got.sort();
    assert_eq!(got, want, "--json keys");
    v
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
            // acceleration and the deceleration phase.
            assert!(
                r.max_utilization > 1.2,
                "{}: u = {}",
                s.name(),
                r.max_utilization
            );
            let first = r.first_slip_s.unwrap();
            assert!(
                (1.3..1.8).contains(&first),
                "{}: first slip at {first}",
                s.name()
            );
            assert!(r.slipping_samples > 100);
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
        // The monitor's slip-limit verdicts agree with the exact model's (tables are certified
        // conservative, so they may only flag a few samples right at u = 1).
        let k = v["table_exact_disagreements"].as_u64().unwrap() as usize;
        assert!(k * 100 <= n, "{}: {k} disagreements", s.name());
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
        frame: InputFrame::Ground {
            axes: parse_axes("y,-x,z").unwrap(),
            origin: Origin::Auto,
        },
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
        let k = v["table_exact_disagreements"].as_u64().unwrap() as usize;
        assert!(k * 100 <= rows_of(&f), "{path}: {k} disagreements");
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
