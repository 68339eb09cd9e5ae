//! The bundled traces in `traces/` are exactly what the generator writes with the bundled seed,
//! so they cannot drift from the code that documents them.

use soleguard_host_tests::mounting_file::parse_mounting;
use soleguard_host_tests::trace::read_trace;
use soleguard_host_tests::tracegen::{BUNDLED_SEED, Scenario, bundled_mounting, generate};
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
