//! The bundled traces in `traces/` are exactly what the generator writes with the bundled seed,
//! so they cannot drift from the code that documents them.

use soleguard::monitor::SensorRange;
use soleguard::{Config, ExactLimit, Monitor, PolygonMonitor, Sample, SlipKind, State, Wrench};
use soleguard_host_tests::figures::shoe_hexagon;
use soleguard_host_tests::mounting_file::{mounting_f32, parse_generator, parse_mounting};
use soleguard_host_tests::trace::read_trace;
use soleguard_host_tests::tracegen::{
    BUNDLED_SEED, Scenario, Spin, WALK_STANCE, WALK_STANCES, WalkParams, bundled_mounting,
    generate, walk_stance_times,
};
use std::path::PathBuf;

fn traces_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../traces")
}

#[test]
fn committed_traces_equal_the_generator_output() {
    for s in Scenario::ALL {
        let g = generate(s, BUNDLED_SEED);
        let dir = traces_dir();
        let csv = std::fs::read_to_string(dir.join(format!("{}.csv", s.name()))).unwrap();
        let toml =
            std::fs::read_to_string(dir.join(format!("{}.mounting.toml", s.name()))).unwrap();
        assert!(
            csv == g.csv(),
            "traces/{}.csv differs from the generator: run `cargo run -p soleguard-host-tests \
             --bin soleguard-tracegen -- --all traces`",
            s.name()
        );
        assert_eq!(toml, g.mounting_toml(), "traces/{}.mounting.toml", s.name());
        assert_eq!(parse_mounting(&toml).unwrap(), bundled_mounting());
        let samples = read_trace(csv.as_bytes()).unwrap();
        assert_eq!(samples.len(), g.samples.len());
        // 1 kHz, starting at 0.
        assert_eq!(samples[0].t, 0.0);
        assert!((samples[1].t - 0.001).abs() < 1e-12);
    }
}

#[test]
fn another_seed_changes_only_the_noise() {
    let a = generate(Scenario::TurnFastMu025, 1);
    let b = generate(Scenario::TurnFastMu025, 2);
    assert_ne!(a.csv(), b.csv());
    let worst = a
        .ground
        .iter()
        .zip(&b.ground)
        .map(|(x, y)| (x.wrench.moment[2] - y.wrench.moment[2]).abs())
        .fold(0.0, f64::max);
    // Only the vibration phases depend on the seed: at most twice its amplitude.
    assert!(worst <= 0.4 + 1e-9, "{worst}");
}

#[test]
fn the_tool_writes_what_the_library_generates() {
    let dir = std::env::temp_dir().join(format!("soleguard-tracegen-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("w.csv");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_soleguard-tracegen"))
        .args(["--scenario", "walk-rect", "--seed", "9", "--out"])
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success());
    let g = generate(Scenario::WalkRect, 9);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), g.csv());
    assert_eq!(
        std::fs::read_to_string(dir.join("w.mounting.toml")).unwrap(),
        g.mounting_toml()
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The shoe-sole scenario: its spin, and the stance it happens in, from the generator's parameters.
fn shoe_spin() -> (Scenario, Spin, [f64; 2]) {
    let s = Scenario::WalkShoeSpinMu030;
    let spin = WalkParams::for_scenario(s)
        .and_then(|p| p.spin)
        .expect("the shoe walk spins");
    let [t0, _] = walk_stance_times(spin.stance);
    let [a, b] = spin.window;
    (s, spin, [t0 + a * WALK_STANCE, t0 + b * WALK_STANCE])
}

#[test]
fn the_shoe_walk_rolls_heel_to_toe_inside_the_sole_and_the_sensor_range() {
    let (s, spin, _) = shoe_spin();
    let sole = s.sole();
    assert_eq!(sole, shoe_hexagon());
    assert!(s.slip_expected());
    let v = sole.vertices().unwrap();
    let heel = v.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let toe = v.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    let g = generate(s, BUNDLED_SEED);
    for k in 0..WALK_STANCES {
        let [t0, t1] = walk_stance_times(k);
        // The samples above the monitor's default contact-leave threshold (10 N): it judges the
        // ZMP down to there as the foot comes off.
        let loaded: Vec<_> = g
            .ground
            .iter()
            .filter(|x| x.t >= t0 && x.t < t1 && x.wrench.force[2] > 10.0)
            .collect();
        assert!(loaded.len() > 600, "stance {k}: {} loaded", loaded.len());
        let zmp = |w: &soleguard::Wrench| {
            let fz = w.force[2];
            [-w.moment[1] / fz, w.moment[0] / fz]
        };
        let first = zmp(&loaded[0].wrench);
        let last = zmp(&loaded[loaded.len() - 1].wrench);
        assert!(
            first[0] - heel < 0.015,
            "stance {k}: loaded from x = {}",
            first[0]
        );
        assert!(
            toe - last[0] < 0.015,
            "stance {k}: loaded up to x = {}",
            last[0]
        );
        let mut peak_spin = 0.0f64;
        for x in &loaded {
            let w = &x.wrench;
            let p = zmp(w);
            assert!(
                sole.tip_margin(p) > 0.005,
                "stance {k} t = {}: ZMP {p:?}",
                x.t
            );
            // The yaw moment about the ZMP: the free moment plus the spin.
            let free = w.moment[2] - (p[0] * w.force[1] - p[1] * w.force[0]);
            peak_spin = peak_spin.max(free.abs());
        }
        if k == spin.stance {
            assert!(peak_spin > 0.95 * spin.peak, "stance {k}: {peak_spin}");
        } else {
            assert!(peak_spin < 0.5, "stance {k}: {peak_spin}");
        }
    }
    // The sensor readings stay within 90 % of the monitor's default full scales.
    let limits = SensorRange::default();
    for x in &g.samples {
        for c in 0..3 {
            let f = x.wrench.force[c].abs() / f64::from(limits.force_max[c]);
            let m = x.wrench.moment[c].abs() / f64::from(limits.moment_max[c]);
            assert!(f < 0.9 && m < 0.9, "t = {}: {:?}", x.t, x.wrench);
        }
    }
}

#[test]
fn the_shoe_walk_slips_rotationally_during_the_spin_only() {
    let (s, _, [from, to]) = shoe_spin();
    let g = generate(s, BUNDLED_SEED);
    let sole = s.sole().cast::<f32>();
    let config = Config::new(
        ExactLimit::new(sole.cast::<f64>()),
        sole,
        s.mu() as f32,
        mounting_f32(&g.mounting),
    );
    let mut m: PolygonMonitor<ExactLimit> = Monitor::new(config).unwrap();
    let (mut slips, mut max_u) = (0, 0.0f32);
    for x in &g.samples {
        let w = &x.wrench;
        let status = m.update(Sample {
            t: (x.t * 1e6).round() as u32,
            wrench: Wrench::new(w.force.map(|v| v as f32), w.moment.map(|v| v as f32)),
            saturated: false,
        });
        if status.state.in_contact() {
            max_u = max_u.max(status.utilization);
        }
        for e in m.drain_events() {
            let t = f64::from(e.t) * 1e-6;
            match e.to {
                State::Fault(_) | State::Tipping | State::TipRisk => {
                    panic!("t = {t}: {:?} -> {:?}", e.from, e.to)
                }
                State::SlipRisk | State::Slipping(_) => {
                    assert!(
                        (from..to).contains(&t),
                        "t = {t}: {:?} outside the spin",
                        e.to
                    );
                }
                _ => {}
            }
            if let State::Slipping(kind) = e.to {
                assert_eq!(kind, SlipKind::Rotational, "t = {t}");
                slips += 1;
            }
        }
    }
    assert_eq!(slips, 1);
    assert!(max_u > 1.2, "{max_u}");
}

#[test]
fn a_polygon_sole_is_quoted_in_the_replay_line() {
    let g = generate(Scenario::WalkShoeSpinMu030, BUNDLED_SEED);
    let toml = g.mounting_toml();
    let line = toml.lines().find(|l| l.starts_with("# Replay:")).unwrap();
    let sole = Scenario::WalkShoeSpinMu030.sole_arg();
    assert!(sole.starts_with("polygon:") && sole.contains(';'));
    assert!(
        line.contains(&format!("--sole '{sole}' --mu 0.3")),
        "{line}"
    );
    let rect = generate(Scenario::WalkRect, BUNDLED_SEED).mounting_toml();
    assert!(rect.contains("--sole rect:0.104x0.0708 --mu 0.6"), "{rect}");
    // The [generator] table names the polygon as `--sole` reads it.
    let generator = parse_generator(&toml).unwrap().unwrap();
    assert_eq!(generator.sole, shoe_hexagon());
    assert_eq!(generator.mu, 0.3);
    assert!(generator.slip_expected);
}
