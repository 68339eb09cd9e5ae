//! Bad input found by attacking the polygon soles and the gait-lab inputs as an outside tester
//! would: each case once gave a wrong value or a misleading message (see the comments); now
//! a clear error that names the real cause.

use serde_json::Value;
use soleguard::Sole;
use soleguard_host_tests::eval::answer_line;
use soleguard_host_tests::replay::{InputFrame, Origin, ReplayOptions, parse_axes};

/// The number after `= ` in an eval error such as `sole.polygon (inradius) = 1e-8 is outside …`.
fn value_after_equals(e: &str) -> f64 {
    let rest = e.split(" = ").nth(1).unwrap_or_else(|| panic!("{e}"));
    rest.split_whitespace()
        .next()
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("{e}"))
}

fn polygon_error(v: &str) -> String {
    let line = format!(
        r#"{{"sole": {{"polygon": {{"v": {v}}}}}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {{"limits": {{"f": [0, 0]}}}}}}"#
    );
    match answer_line(&line) {
        Value::Object(o) => o["error"]
            .as_str()
            .unwrap_or_else(|| panic!("{o:?}"))
            .into(),
        other => panic!("{other}"),
    }
}

/// A polygon out of the model's range is refused naming its inradius: the real one (half the
/// square's side, half the sliver's width), not the 0 an overflowed, underflowed or too
/// tight inradius search gave (`sole.polygon (inradius) = 0e0`).
#[test]
fn eval_names_the_real_inradius_of_extreme_polygons() {
    let square =
        |a: f64| format!("[[-{a:e}, -{a:e}], [{a:e}, -{a:e}], [{a:e}, {a:e}], [-{a:e}, {a:e}]]");
    for a in [1e-200, 1e-30, 1e200, 1e308] {
        let e = polygon_error(&square(a));
        assert!(e.starts_with("sole.polygon (inradius) = "), "{a:e}: {e}");
        let r = value_after_equals(&e);
        assert!((r / a - 1.0).abs() < 1e-9, "{a:e}: {e}");
    }
    // 0.2 m long, 2e-8 m wide: inradius 1e-8 m.
    let e = polygon_error("[[0.1, -1e-8], [0.1, 1e-8], [-0.1, 1e-8], [-0.1, -1e-8]]");
    assert!(e.starts_with("sole.polygon (inradius) = "), "{e}");
    assert!((value_after_equals(&e) / 1e-8 - 1.0).abs() < 1e-6, "{e}");
}

/// A sole valid in `f64` that the monitor's `f32` copy cannot hold says so, instead of calling
/// a finite input "NaN or infinite" or a positive one "zero or negative" (the f32 rounding).
#[test]
fn replay_says_when_the_sole_does_not_fit_the_monitors_f32() {
    let options = |sole: Sole| ReplayOptions {
        sole,
        mu: 0.6,
        frame: InputFrame::ground(parse_axes("x,y,z").unwrap(), Origin::Auto),
        fz_min: 20.0,
    };
    let big = Sole::polygon(&[
        [-1e300, -1e300],
        [1e300, -1e300],
        [1e300, 1e300],
        [-1e300, 1e300],
    ])
    .unwrap();
    for sole in [big, Sole::circle(1e-300).unwrap()] {
        let e = options(sole).validate().unwrap_err();
        assert!(e.starts_with("--sole "), "{e}");
        assert!(e.contains("f32"), "{e}");
        assert!(e.contains("0.001 to 10 m"), "{e}");
    }
    // Representable but too large for the monitor: the range, in words.
    let e = options(Sole::circle(20.0).unwrap()).validate().unwrap_err();
    assert!(
        e.starts_with("--sole circle:20: out of the monitor's range"),
        "{e}"
    );
    assert!(e.contains("0.001 m to 10 m"), "{e}");
}
