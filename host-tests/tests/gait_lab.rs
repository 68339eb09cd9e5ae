//! The replay on the files gait labs have: delimited text in any layout, OpenSim
//! storage files, several stances per file, treadmills, the action-force sign; per-stance JSON,
//! `--samples`, warnings, and an error naming the problem for each bad input.
//!
//! Expectations are built here by hand: small files with known wrenches (the sole-frame wrench
//! derived on paper, `u` from `soleguard::Contact`), or the bundled real recording in another
//! layout (the same numbers must come out). Real data: `data/real/` (Kinetics Toolkit sample
//! trial, GitHub `kineticstoolkit/kineticstoolkit`, Félix Chénier, Apache-2.0; see its README).

use serde_json::Value;
use soleguard::{Contact, PressureLaw, Sole};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn tmp_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("soleguard-gait-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, text: impl AsRef<[u8]>) -> PathBuf {
    let p = tmp_dir().join(name);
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

/// The `--json` object and the stderr of a successful run.
fn json(path: &Path, args: &[&str]) -> (Value, String) {
    let out = replay(path, &[args, &["--json"]].concat());
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{}: {err}", path.display());
    (serde_json::from_slice(&out.stdout).unwrap(), err)
}

/// The stderr of a run that must fail.
fn fails(path: &Path, args: &[&str]) -> String {
    let out = replay(path, args);
    assert!(
        !out.status.success(),
        "must fail: {} {args:?}",
        path.display()
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The `--samples` CSV of a run, as one map per row.
fn samples(path: &Path, args: &[&str]) -> Vec<HashMap<String, String>> {
    // One output file per path and arguments: the tests run in parallel.
    let mut h = std::collections::hash_map::DefaultHasher::new();
    std::hash::Hash::hash(&(path, args), &mut h);
    let out_path = tmp_dir().join(format!("{:x}.samples.csv", std::hash::Hasher::finish(&h)));
    let out = replay(
        path,
        &[args, &["--samples", out_path.to_str().unwrap()]].concat(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&out_path).unwrap();
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            assert_eq!(cells.len(), head.len(), "{l}");
            head.iter()
                .cloned()
                .zip(cells.iter().map(|c| c.to_string()))
                .collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, k: &str) -> Option<f64> {
    let c = &row[k];
    (!c.is_empty()).then(|| c.parse().unwrap())
}

/// The real data's mapping: +y walking, +x the walker's right, moments about the plate centre.
const REAL: [&str; 6] = ["--frame", "ground", "--axes", "y,-x,z", "--origin", "auto"];

fn real(name: &str) -> PathBuf {
    repo().join("data/real").join(name)
}

/// The rows of a trace CSV as numbers (header skipped).
fn csv_rows(path: &Path) -> Vec<[f64; 7]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            v.try_into().unwrap()
        })
        .collect()
}

#[test]
fn csv_layouts_give_the_same_answer() {
    let base = real("walk_fp2_left_stance.csv");
    let args = [
        &REAL[..],
        &["--sole", "circle:0.12", "--mu", "0.6", "--limit", "exact"],
    ]
    .concat();
    let (want, _) = json(&base, &args);
    let rows = csv_rows(&base);
    let names = ["t_s", "fx_n", "fy_n", "fz_n", "mx_nm", "my_nm", "mz_nm"];
    // Shuffled columns with two extra ones (one text), per delimiter; decimal commas where the
    // delimiter allows; a BOM and CRLF line ends.
    let order = [2usize, 0, 6, 3, 1, 5, 4];
    for (tag, d) in [("tab", '\t'), ("semicolon", ';'), ("comma", ',')] {
        let mut head: Vec<&str> = order.iter().map(|&k| names[k]).collect();
        head.insert(1, "event");
        head.push("plate");
        let mut text = format!("\u{feff}{}\r\n", head.join(&d.to_string()));
        for r in &rows {
            let mut cells: Vec<String> = order
                .iter()
                .map(|&k| {
                    let s = r[k].to_string();
                    if d == ',' { s } else { s.replace('.', ",") }
                })
                .collect();
            cells.insert(1, "none".into());
            cells.push("FP2".into());
            text.push_str(&cells.join(&d.to_string()));
            text.push_str("\r\n");
        }
        let (got, _) = json(&write(&format!("layout-{tag}.csv"), text), &args);
        assert_eq!(got, want, "{tag}");
    }
    // Other column names, mapped by --columns (both forms).
    let mut text = String::from("Time\tFX\tFY\tFZ\tMX\tMY\tMZ\n");
    for r in &rows {
        let cells: Vec<String> = r.iter().map(f64::to_string).collect();
        text.push_str(&cells.join("\t"));
        text.push('\n');
    }
    let p = write("layout-names.tsv", text);
    for columns in [
        "Time,FX,FY,FZ,MX,MY,MZ",
        "t_s=Time,fx_n=FX,fy_n=FY,fz_n=FZ,mx_nm=MX,my_nm=MY,mz_nm=MZ",
    ] {
        let (got, _) = json(&p, &[&args[..], &["--columns", columns]].concat());
        assert_eq!(got, want, "{columns}");
    }
    let e = fails(&p, &args);
    assert!(
        e.contains("column `t_s`: missing from the header (split on tab: `Time` `FX`")
            && e.contains("--columns"),
        "{e}"
    );
}

/// One OpenSim file row: time, then the given foot's force, point, torque (9 numbers).
fn mot_text(ids: &[&str], rows: &[(f64, Vec<[f64; 9]>)]) -> String {
    let mut cols = vec!["time".to_string()];
    for id in ids {
        for a in ["x", "y", "z"] {
            cols.push(format!("ground_force_{id}_v{a}"));
        }
        for a in ["x", "y", "z"] {
            cols.push(format!("ground_force_{id}_p{a}"));
        }
        for a in ["x", "y", "z"] {
            cols.push(format!("ground_torque_{id}_{a}"));
        }
    }
    let mut s = format!(
        "hand.mot\nversion=1\nnRows={}\nnColumns={}\ninDegrees=yes\nendheader\n{}\n",
        rows.len(),
        cols.len(),
        cols.join("\t")
    );
    for (t, feet) in rows {
        let mut cells = vec![t.to_string()];
        for f in &feet[..ids.len()] {
            cells.extend(f.iter().map(f64::to_string));
        }
        s.push_str(&cells.join("\t"));
        s.push('\n');
    }
    s
}

/// Two stances of the right foot at known places, a known wrench each (OpenSim axes: X forward,
/// Y up, Z right): `(t0, force, CoP X centre, CoP Z, free torque)`, the CoP running ±5 cm in X.
type Step = (f64, [f64; 3], f64, f64, f64);
const STEPS: [Step; 2] = [
    (0.1, [30.0, 600.0, -20.0], 1.0, 0.3, 2.0),
    (0.6, [-25.0, 650.0, 10.0], 1.7, 0.1, -1.5),
];
const STANCE_ROWS: usize = 301;

fn hand_rows(negate: bool) -> Vec<(f64, Vec<[f64; 9]>)> {
    let sign = if negate { -1.0 } else { 1.0 };
    let mut rows = Vec::new();
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        let mut v = [0.0; 9];
        for (t0, f, x, z, tq) in STEPS {
            let i = (t - t0) * 1e3;
            let i = i.round();
            if (0.0..STANCE_ROWS as f64).contains(&i) {
                let s = -1.0 + 2.0 * i / (STANCE_ROWS - 1) as f64;
                v = [
                    sign * f[0],
                    sign * f[1],
                    sign * f[2],
                    x + 0.05 * s,
                    0.0,
                    z,
                    0.0,
                    sign * tq,
                    0.0,
                ];
            }
        }
        // A left foot that never loads, so --force must choose.
        rows.push((t, vec![v, [0.0; 9]]));
    }
    rows
}

#[test]
fn opensim_file_with_known_wrenches() {
    let p = write("hand.mot", mot_text(&["r", "l"], &hand_rows(false)));
    let sole = Sole::circle(0.12).unwrap();
    let mu = 0.5;
    let args = [
        "--force",
        "ground_force_r_v",
        "--sole",
        "circle:0.12",
        "--mu",
        "0.5",
        "--limit",
        "exact",
    ];
    let (v, err) = json(&p, &args);
    assert!(!err.contains("warning"), "{err}");
    assert_eq!(v["origin"], "auto");
    let stances = v["stances"].as_array().unwrap();
    assert_eq!(stances.len(), 2);
    // Sole axes: x = X, y = -Z; the CoP's bounding-box centre is the step's (x, -z).
    for (st, (t0, _, x, z, _)) in stances.iter().zip(STEPS) {
        let o = &st["origin_m"];
        assert!((o[0].as_f64().unwrap() - x).abs() < 1e-12, "{st}");
        assert!((o[1].as_f64().unwrap() + z).abs() < 1e-12, "{st}");
        assert!((st["start_s"].as_f64().unwrap() - t0).abs() < 1e-9, "{st}");
        assert_eq!(st["loaded_samples"], STANCE_ROWS);
        assert!(
            (st["cop_travel_x_m"].as_f64().unwrap() - 0.1).abs() < 1e-9,
            "{st}"
        );
    }
    // Every loaded row against the model fed with the wrench derived by hand.
    let rows = samples(&p, &args);
    let mut max_u = [0.0f64; 2];
    let mut checked = 0;
    for r in &rows {
        let t = num(r, "t_s").unwrap();
        let Some((k, (t0, f, _, _, tq))) = STEPS.iter().enumerate().find(|(_, s)| {
            ((t - s.0) * 1e3).round() >= 0.0 && ((t - s.0) * 1e3).round() < STANCE_ROWS as f64
        }) else {
            assert_eq!(r["exact_state"], "NoContact", "{r:?}");
            continue;
        };
        let i = ((t - t0) * 1e3).round();
        let zmp = [0.05 * (-1.0 + 2.0 * i / (STANCE_ROWS - 1) as f64), 0.0];
        let fs = [f[0], -f[2]]; // sole (x, y) = (X, -Z)
        let fz = f[1];
        // Yaw moment about the sole centre: the free torque plus zmp × F.
        let mz = tq + zmp[0] * fs[1] - zmp[1] * fs[0];
        let u = Contact::new(sole, mu, fz, zmp, PressureLaw::Clipped)
            .unwrap()
            .utilization(fs, mz)
            .unwrap();
        assert_eq!(r["stance"], k.to_string());
        assert!((num(r, "fz_n").unwrap() - fz).abs() < 1e-9);
        assert!((num(r, "zmp_x_m").unwrap() - zmp[0]).abs() < 1e-9, "{r:?}");
        assert!(num(r, "zmp_y_m").unwrap().abs() < 1e-9, "{r:?}");
        let margin = sole.tip_margin(zmp);
        assert!((num(r, "tip_margin_m").unwrap() - margin).abs() < 1e-9);
        let ue = num(r, "u_exact").unwrap();
        assert!((ue - u).abs() <= 1e-9 * u, "{t}: {ue} vs {u}");
        assert!((num(r, "mu_required_exact").unwrap() - u * mu).abs() <= 1e-9 * u);
        let ut = libm::hypot(fs[0], fs[1]) / (mu * fz);
        assert!((num(r, "u_t").unwrap() - ut).abs() < 1e-12);
        max_u[k] = max_u[k].max(u);
        checked += 1;
    }
    assert_eq!(checked, 2 * STANCE_ROWS);
    for (st, m) in stances.iter().zip(max_u) {
        let e = st["exact_max_utilization"].as_f64().unwrap();
        assert!((e - m).abs() <= 1e-9 * m, "{e} vs {m}");
    }
    let overall = v["exact_max_utilization"].as_f64().unwrap();
    assert!((overall - max_u[0].max(max_u[1])).abs() <= 1e-9 * overall);

    // A fixed origin far from both stances: every loaded sample tips, and the warning says why.
    let (v, err) = json(&p, &[&args[..], &["--origin", "5,5"]].concat());
    let w = v["warnings"][0].as_str().unwrap();
    assert!(w.contains("2 of 2 stances are mostly Tipping"), "{w}");
    assert!(w.contains("301 of 301 loaded samples"), "{w}");
    assert!(w.contains("--origin auto"), "{w}");
    assert!(err.contains("warning: 2 of 2 stances"), "{err}");
    assert_eq!(v["stances"][1]["origin_m"][0], 5.0);
    // One fixed centre for the file, on the first stance: the second is misplaced, and named.
    let (v, _) = json(&p, &[&args[..], &["--origin", "1,-0.3"]].concat());
    let w = v["warnings"][0].as_str().unwrap();
    assert!(
        w.contains("1 of 2 stances are mostly Tipping") && w.contains("stance 1 (0.600-0.900 s"),
        "{w}"
    );
    assert_eq!(v["stances"][0]["exact_seconds_in_state"]["Tipping"], 0.0);
}

#[test]
fn action_force_sign_is_hinted_and_negate_restores_it() {
    let args = [
        "--force",
        "ground_force_r_v",
        "--sole",
        "circle:0.12",
        "--mu",
        "0.5",
        "--limit",
        "exact",
    ];
    let good = write("sign-good.mot", mot_text(&["r", "l"], &hand_rows(false)));
    let bad = write("sign-bad.mot", mot_text(&["r", "l"], &hand_rows(true)));
    let (want, _) = json(&good, &args);
    let (v, err) = json(&bad, &args);
    let w = v["warnings"][0].as_str().unwrap();
    assert!(w.contains("602 of 602") && w.contains("Fz < 0"), "{w}");
    assert!(w.contains("--negate"), "{w}");
    assert!(err.contains("--negate"), "{err}");
    assert_eq!(v["stances"].as_array().unwrap().len(), 0);
    let (back, _) = json(&bad, &[&args[..], &["--negate"]].concat());
    assert_eq!(back, want);
}

#[test]
fn bundled_mot_matches_the_csv_stances() {
    let mot = real("walk_grf.mot");
    let common = ["--sole", "rect:0.1x0.05", "--mu", "0.6", "--limit", "exact"];
    let (v, _) = json(
        &mot,
        &[&["--force", "ground_force_r_v"][..], &common].concat(),
    );
    let stances = v["stances"].as_array().unwrap();
    assert_eq!(stances.len(), 2, "{v}");
    let mot_start = v["start_time_s"].as_f64().unwrap();
    // Nexus time of each file's first row, and its plate centre in the lab (m): README table.
    for (st, (file, t0, plate)) in stances.iter().zip([
        ("walk_fp4_right_stance.csv", 1.611, [0.0, -0.259]),
        ("walk_fp1_right_partial.csv", 2.697, [0.0, 0.765]),
    ]) {
        let (c, _) = json(&real(file), &[&REAL[..], &common].concat());
        let cs = &c["stances"][0];
        assert_eq!(c["stances"].as_array().unwrap().len(), 1);
        // Sole axes are (lab y, -lab x): the origin moves by the plate centre.
        let o = [
            st["origin_m"][0].as_f64().unwrap(),
            st["origin_m"][1].as_f64().unwrap(),
        ];
        let co = [
            cs["origin_m"][0].as_f64().unwrap(),
            cs["origin_m"][1].as_f64().unwrap(),
        ];
        assert!((o[0] - (co[0] + plate[1])).abs() < 2e-6, "{o:?} {co:?}");
        assert!((o[1] - (co[1] - plate[0])).abs() < 2e-6, "{o:?} {co:?}");
        // Times: the same samples (the .mot's points are rounded to 0.1 µm, so a ZMP within
        // that of the sole's edge could move a first tip by one sample, 0.5 ms).
        for (k, tol) in [
            ("start_s", 1e-9),
            ("end_s", 1e-9),
            ("exact_first_slip_s", 6e-4),
            ("exact_first_tip_s", 6e-4),
        ] {
            // Reported times are from each file's first sample: back to each file's clock.
            let (a, b) = (
                st[k].as_f64().map(|x| x + mot_start),
                cs[k]
                    .as_f64()
                    .map(|x| x + c["start_time_s"].as_f64().unwrap() + t0),
            );
            match (a, b) {
                (Some(a), Some(b)) => assert!((a - b).abs() < tol, "{file} {k}: {a} {b}"),
                _ => assert_eq!(a, b, "{file} {k}"),
            }
        }
        let (a, b) = (
            st["exact_max_utilization"].as_f64().unwrap(),
            cs["exact_max_utilization"].as_f64().unwrap(),
        );
        // The .mot rounds points to 0.1 µm and torques to 0.01 mN·m.
        assert!((a - b).abs() < 1e-4 * b, "{file}: {a} {b}");
    }
    // The left foot: one stance, FP2's.
    let (l, _) = json(
        &mot,
        &[&["--force", "ground_force_l_v"][..], &common].concat(),
    );
    let (c, _) = json(
        &real("walk_fp2_left_stance.csv"),
        &[&REAL[..], &common].concat(),
    );
    assert_eq!(l["stances"].as_array().unwrap().len(), 1);
    let (a, b) = (
        l["exact_max_utilization"].as_f64().unwrap(),
        c["exact_max_utilization"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-4 * b, "{a} {b}");
}

/// The real stance moved onto a treadmill by hand: the CoP carried backwards at `v` from
/// `t_a` (`M' = M + δ × F`, `δ = (0, −v (t − t_a), 0)` in the data's axes).
#[test]
fn treadmill_needs_the_belt_speed() {
    let base = real("walk_fp4_right_stance.csv");
    let (v, t_a) = (1.2, 0.05);
    let mut text = String::from("t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n");
    for r in csv_rows(&base) {
        let d = v * (r[0] - t_a);
        let m = [r[4] - d * r[3], r[5], r[6] + d * r[1]];
        text.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            r[0], r[1], r[2], r[3], m[0], m[1], m[2]
        ));
    }
    let belt = write("treadmill.csv", text);
    let common = [
        &REAL[..],
        &["--sole", "rect:0.1x0.05", "--mu", "0.6", "--limit", "exact"],
    ]
    .concat();
    let (w, err) = json(&belt, &common);
    let warning = w["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .find(|s| s.contains("backwards"))
        .unwrap_or_else(|| panic!("no belt hint: {w}"));
    assert!(warning.contains("--belt-speed"), "{warning}");
    println!("{warning}");
    assert!(err.contains("--belt-speed"), "{err}");
    assert!(
        w["exact_seconds_in_state"]["Tipping"].as_f64().unwrap() > 0.3,
        "{w}"
    );

    // With the belt speed the stance is the overground one again, sample by sample.
    let belt_args = [&common[..], &["--belt-speed", "1.2"]].concat();
    let (b, _) = json(&belt, &belt_args);
    let (g, _) = json(&base, &common);
    assert_eq!(b["warnings"].as_array().unwrap().len(), 0, "{b}");
    assert_eq!(b["belt_speed_m_s"], 1.2);
    for k in [
        "exact_first_slip_s",
        "exact_first_tip_s",
        "exact_seconds_in_state",
    ] {
        assert_eq!(b[k], g[k], "{k}");
    }
    let (ub, ug) = (
        b["exact_max_utilization"].as_f64().unwrap(),
        g["exact_max_utilization"].as_f64().unwrap(),
    );
    assert!((ub - ug).abs() < 1e-9 * ug, "{ub} {ug}");
    // The sole centre at the stance's start sits where the belt has carried the overground one.
    let start = g["stances"][0]["start_s"].as_f64().unwrap();
    let (ob, og) = (
        b["stances"][0]["origin_m"][0].as_f64().unwrap(),
        g["stances"][0]["origin_m"][0].as_f64().unwrap(),
    );
    assert!((ob - (og - v * (start - t_a))).abs() < 1e-9, "{ob} {og}");
    let sb = samples(&belt, &belt_args);
    let sg = samples(&base, &common);
    for (x, y) in sb.iter().zip(&sg) {
        assert_eq!(x["exact_state"], y["exact_state"]);
        for k in ["zmp_x_m", "zmp_y_m", "u_exact"] {
            match (num(x, k), num(y, k)) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "{k}"),
                (a, b) => assert_eq!(a, b, "{k}"),
            }
        }
    }
}

/// The maxima are over samples loaded above `--fz-min`, never down to the monitor's leave
/// threshold; the exact one is recomputed here from the CSV through `Contact`.
#[test]
fn maxima_are_over_loaded_samples() {
    let base = real("walk_fp4_right_stance.csv");
    let args = [&REAL[..], &["--sole", "circle:0.12", "--mu", "0.6"]].concat();
    let (v, _) = json(&base, &args);
    assert_eq!(v["monitor_limit"], "tables");
    assert_eq!(v["loaded_above_fz_n"], 20.0);
    let rows = samples(&base, &args);
    let loaded_max = rows
        .iter()
        .filter(|r| num(r, "fz_n").unwrap() > 20.0)
        .filter_map(|r| num(r, "u_monitor"))
        .fold(0.0, f64::max);
    // The same sample's `u`: the summary keeps it as computed, the sample row prints it and is
    // read back, which may differ in the last bit of the f64.
    let m = v["max_utilization"].as_f64().unwrap();
    assert!(
        (m - loaded_max).abs() <= 1e-12 * loaded_max,
        "{m} vs {loaded_max}"
    );
    let o = [
        v["stances"][0]["origin_m"][0].as_f64().unwrap(),
        v["stances"][0]["origin_m"][1].as_f64().unwrap(),
    ];
    let sole = Sole::circle(0.12).unwrap();
    let mut max_u = 0.0f64;
    for r in csv_rows(&base) {
        // Sole axes (y, -x, z); moments moved from the plate centre to the sole centre o.
        let f = [r[2], -r[1], r[3]];
        let m = [r[5], -r[4], r[6]];
        if f[2] <= 20.0 {
            continue;
        }
        let m = [
            m[0] - o[1] * f[2],
            m[1] + o[0] * f[2],
            m[2] - (o[0] * f[1] - o[1] * f[0]),
        ];
        let zmp = [-m[1] / f[2], m[0] / f[2]];
        if sole.tip_margin(zmp) <= 0.0 {
            continue;
        }
        if let Ok(u) = Contact::new(sole, 0.6, f[2], zmp, PressureLaw::Clipped)
            .and_then(|c| c.utilization([f[0], f[1]], m[2]))
        {
            max_u = max_u.max(u);
        }
    }
    let e = v["exact_max_utilization"].as_f64().unwrap();
    assert!((e - max_u).abs() < 1e-9 * max_u, "{e} vs {max_u}");
}

#[test]
fn bad_inputs_name_the_problem() {
    let sole = ["--sole", "circle:0.12", "--mu", "0.5"];
    let two_feet = write("bad-two.mot", mot_text(&["r", "l"], &hand_rows(false)));
    let e = fails(&two_feet, &sole);
    assert!(
        e.contains("--force") && e.contains("`ground_force_r_v`, `ground_force_l_v`"),
        "{e}"
    );
    let e = fails(
        &two_feet,
        &[&sole[..], &["--force", "ground_force_x_v"]].concat(),
    );
    assert!(
        e.contains("column `ground_force_x_vx`: not in the file (from --force)")
            && e.contains("`ground_force_r_v`"),
        "{e}"
    );
    let e = fails(
        &two_feet,
        &[
            &sole[..],
            &["--force", "ground_force_r_v", "--torque", "moment_"],
        ]
        .concat(),
    );
    assert!(
        e.contains("column `moment_x`: not in the file (from --torque)"),
        "{e}"
    );
    let e = fails(&two_feet, &[&sole[..], &["--frame", "sensor"]].concat());
    assert!(e.contains("--frame sensor") && e.contains("ground"), "{e}");
    let e = fails(
        &two_feet,
        &[&sole[..], &["--columns", "a,b,c,d,e,f,g"]].concat(),
    );
    assert!(e.contains("--columns is for CSV"), "{e}");

    let text = mot_text(&["r"], &hand_rows(false));
    let p = write("bad-rows.mot", text.replace("nRows=1000", "nRows=1200"));
    let e = fails(&p, &sole);
    assert!(
        e.contains("nRows=1200") && e.contains("1000 data rows"),
        "{e}"
    );
    let p = write("bad-cols.mot", text.replace("nColumns=10", "nColumns=19"));
    assert!(fails(&p, &sole).contains("nColumns=19"));
    let p = write("bad-no-names.mot", "walk\nversion=1\nendheader\n\n");
    assert!(fails(&p, &sole).contains("no row of column names"));
    // A cell of a used column that is not a number: line and column named (row 150: line 157).
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut cells: Vec<String> = lines[156].split('\t').map(String::from).collect();
    cells[4] = "1.0.2".into();
    lines[156] = cells.join("\t");
    let p = write("bad-cell.mot", lines.join("\n"));
    let e = fails(&p, &sole);
    assert!(
        e.contains("line 157, column `ground_force_r_px`: `1.0.2` is not a finite number"),
        "{e}"
    );
    let p = write("bad-time.mot", text.replace("\n0.002\t", "\n0.001\t"));
    let e = fails(&p, &sole);
    assert!(e.contains("column `time`") && e.contains("repeats"), "{e}");

    let csv = real("walk_fp4_right_stance.csv");
    let e = fails(
        &csv,
        &[&sole[..], &REAL[..], &["--force", "ground_force_r_v"]].concat(),
    );
    assert!(
        e.contains("--force") && e.contains("not an OpenSim storage file"),
        "{e}"
    );
    let e = fails(
        &csv,
        &[&sole[..], &REAL[..], &["--columns", "t_s=a,b"]].concat(),
    );
    assert!(e.contains("--columns t_s=a,b"), "{e}");
    let e = fails(
        &csv,
        &[&sole[..], &REAL[..], &["--belt-speed", "NaN"]].concat(),
    );
    assert!(e.contains("--belt-speed NaN"), "{e}");
    let e = fails(
        &csv,
        &[&sole[..], &REAL[..4], &["--origin", "middle"]].concat(),
    );
    assert!(e.contains("--origin middle"), "{e}");
    let trace = repo().join("traces/walk-rect.csv");
    let e = fails(
        &trace,
        &[
            "--sole",
            "rect:0.104x0.0708",
            "--mu",
            "0.6",
            "--belt-speed",
            "1",
        ],
    );
    assert!(e.contains("--belt-speed is for --frame ground"), "{e}");
    let e = fails(
        &trace,
        &["--sole", "rect:0.104x0.0708", "--mu", "0.6", "--negate"],
    );
    assert!(e.contains("--negate is for --frame ground"), "{e}");
    let p = write(
        "bad-latin1.csv",
        b"t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n0,\xb5,0,0,0,0,0\n",
    );
    let e = fails(&p, &[&sole[..], &REAL[..]].concat());
    assert!(e.contains("not UTF-8"), "{e}");
    let p = write(
        "bad-semi.csv",
        "t_s;fx_n;fy_n;fz_n;mx_nm;my_nm\n0;0;0;0;0;0\n",
    );
    let e = fails(&p, &[&sole[..], &REAL[..]].concat());
    assert!(
        e.contains("column `mz_nm`: missing from the header (split on semicolon"),
        "{e}"
    );
}

/// The value scale of the main grid in a rectangle's cache file scaled by `factor`, with the
/// file's hash recomputed: a valid file holding a table the generator does not build.
fn scale_cached_table(path: &Path, factor: f32) {
    let mut b = std::fs::read(path).unwrap();
    let len = |b: &[u8], at: usize| u64::from_le_bytes(b[at..at + 8].try_into().unwrap()) as usize;
    // Magic (8), key (u64 length + text), kind (1), certificate (u64 length + text), then the
    // main part: shape (1), aspect (f32), rotation_sub (u16), value scale (f32).
    let mut at = 8;
    at += 8 + len(&b, at);
    at += 1;
    at += 8 + len(&b, at);
    assert_eq!(b[at], 1, "a rectangle");
    at += 1 + 4 + 2;
    let scale = f32::from_le_bytes(b[at..at + 4].try_into().unwrap());
    b[at..at + 4].copy_from_slice(&(scale * factor).to_le_bytes());
    // Then the hash (8) of the body, recomputed here, and the tag (32), kept: only the cache
    // holds the key that would tag the scaled table.
    let body = b.len() - 8 - 32;
    let sum = soleguard_gen::key::Fnv::new().bytes(&b[..body]).0;
    b[body..body + 8].copy_from_slice(&sum.to_le_bytes());
    std::fs::write(path, b).unwrap();
}

/// A non-shipped rectangle: the first run builds and caches its table; a table planted in its
/// place scaled by 0.999 (hash recomputed, so only its tag tells) is caught and rebuilt; the
/// intact one is used again on its tag, without a build. (A relative cache directory is refused and nothing then claims the table
/// was cached: `table_cache`'s unit tests.)
#[test]
fn run_time_tables_are_cached() {
    // Not the system's temporary folder: it is world-writable, and the cache refuses it.
    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("gait-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let p = write("cache.mot", mot_text(&["r"], &hand_rows(false)));
    let run = |dir: &Path| {
        let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
            .arg(&p)
            .args(["--sole", "rect:0.1x0.045", "--mu", "0.5", "--json"])
            .env("SOLEGUARD_CACHE_DIR", dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(out.status.success(), "{err}");
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        (v, err)
    };
    let (first, err1) = run(&dir);
    assert!(err1.contains("building, certifying"), "{err1}");
    assert!(err1.contains("cached as "), "{err1}");
    let files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|f| f.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "bin"))
        .collect();
    assert_eq!(files.len(), 1);
    assert!(dir.join("table-key").is_file(), "the directory's key");
    let intact = std::fs::read(&files[0]).unwrap();
    scale_cached_table(&files[0], 0.999);
    let (second, err2) = run(&dir);
    assert!(
        err2.contains("is not used: it differs from a fresh build"),
        "{err2}"
    );
    assert!(err2.contains("value scale"), "{err2}");
    assert_eq!(first, second);
    assert_eq!(
        std::fs::read(&files[0]).unwrap(),
        intact,
        "rebuilt and cached again"
    );
    let (third, err3) = run(&dir);
    // The intact table, tagged by the cache: used on its tag and spot check, no rebuild.
    assert!(
        err3.contains("the cached table passed its checks (its tag verified"),
        "{err3}"
    );
    assert!(!err3.contains("building"), "{err3}");
    assert_eq!(first, third);
    assert_eq!(third["monitor_limit"], "run-time table");
    let _ = std::fs::remove_dir_all(&dir);
}
