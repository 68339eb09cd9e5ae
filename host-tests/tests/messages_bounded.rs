//! Error messages quote unbounded input by a short escaped excerpt: a 50 MB sole string in an
//! eval request, a 10 MB sole file, 17 polygon vertices on the command line; range errors name
//! both limits; a vertex beyond any sole is named as such, not as "collinear".

use std::path::Path;
use std::process::Command;

fn replay_error(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .args(args)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "must fail: {args:?}");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn trace() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../traces/walk-rect.csv")
        .to_string_lossy()
        .into_owned()
}

#[test]
fn a_huge_sole_string_in_eval_gives_a_short_error() {
    let sole = "x".repeat(50 << 20);
    let line = format!(
        r#"{{"sole": "{sole}", "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {{"limits": {{"f": [1, 0]}}}}}}"#
    );
    let v = soleguard_host_tests::eval::answer_line(&line);
    let e = v["error"].as_str().unwrap();
    assert!(e.len() < 600, "{} bytes", e.len());
    assert!(e.contains(&format!("({} bytes)", sole.len())), "{e}");
}

#[test]
fn a_vertex_beyond_any_sole_is_named() {
    let line = r#"{"sole": {"polygon": {"v": [[1e300, 0], [0, 0.05], [-0.05, 0], [0, -0.05]]}}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {"limits": {"f": [1, 0]}}}"#;
    let v = soleguard_host_tests::eval::answer_line(line);
    let e = v["error"].as_str().unwrap();
    assert!(e.contains("vertex 1") && e.contains("beyond"), "{e}");
    assert!(!e.contains("collinear"), "{e}");
    let t = trace();
    let e = replay_error(&[
        &t,
        "--sole",
        "polygon:1e300,0;0,0.05;-0.05,0;0,-0.05",
        "--mu",
        "0.6",
    ]);
    assert!(e.contains("vertex 1") && !e.contains("collinear"), "{e}");
}

#[test]
fn replay_option_errors_are_short_and_name_the_limits() {
    let t = trace();
    let many: Vec<String> = (0..17)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 17.0;
            format!("{:.12},{:.12}", 0.1 * a.cos(), 0.05 * a.sin())
        })
        .collect();
    let sole = format!("polygon:{}", many.join(";"));
    let e = replay_error(&[&t, "--sole", &sole, "--mu", "0.6"]);
    assert!(e.len() < 300, "{} characters: {e}", e.len());
    let e = replay_error(&[&t, "--sole", "circle:0.12", "--mu", "11"]);
    assert!(e.contains("from 0.001 to 10"), "{e}");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let big = dir.join(format!("big-sole-{}.txt", std::process::id()));
    std::fs::write(&big, "0.1, 0.0\n".repeat(10 << 20 >> 4)).unwrap();
    let e = replay_error(&[&t, "--sole-file", big.to_str().unwrap(), "--mu", "0.6"]);
    assert!(e.len() < 300 && e.contains("longer than"), "{e}");
    let line = dir.join(format!("long-line-{}.txt", std::process::id()));
    std::fs::write(&line, "9".repeat(60_000)).unwrap();
    let e = replay_error(&[&t, "--sole-file", line.to_str().unwrap(), "--mu", "0.6"]);
    assert!(e.len() < 300, "{} characters: {e}", e.len());
    let _ = std::fs::remove_file(&big);
    let _ = std::fs::remove_file(&line);
}
