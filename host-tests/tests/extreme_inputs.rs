//! No panic and no hang for any finite input: property tests over extreme
//! finite values — every float class (zero, −0, subnormal, normal, ±1e-300 .. ±f64::MAX), mixed
//! with physically plausible ones so that accepted contacts are exercised too — for `Contact`,
//! `ExactLimit`, the shipped tables' `LimitTable::utilization` and the `soleguard-eval` line
//! protocol. Every loop in the model and the tool has a fixed iteration bound, so these tests
//! finish by construction (no timeouts): a hang would show as a test that never ends.
//!
//! Each answer must be a clear `Err` or a finite, meaningful value.

use proptest::prelude::*;
use serde_json::{Value, json};
use soleguard::model::range;
use soleguard::{
    Contact, ContactError, ExactLimit, LimitTable, PressureLaw, SlipLimit, SlipQuery, Sole, Spin,
    tables,
};
use soleguard_host_tests::eval;

/// Any finite `f64`: zero, −0, subnormals, normals of every exponent, both signs.
fn any_finite() -> impl Strategy<Value = f64> {
    use proptest::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    prop_oneof![
        (POSITIVE | NEGATIVE | NORMAL | SUBNORMAL | ZERO),
        prop_oneof![
            Just(0.0),
            Just(-0.0),
            Just(f64::from_bits(1)),
            Just(-f64::from_bits(1)),
            Just(f64::MIN_POSITIVE),
            Just(f64::MAX),
            Just(-f64::MAX),
            Just(1e-300),
            Just(-1e-300),
            Just(1e308),
            Just(-1e308),
        ],
        // ±m·10^e, e uniform over the whole exponent range.
        (any::<bool>(), 1.0..10.0f64, -324i32..=307).prop_map(|(neg, m, e)| {
            let x = m * 10f64.powi(e);
            let x = if x.is_finite() { x } else { f64::MAX };
            if neg { -x } else { x }
        }),
    ]
}

/// Log-uniform magnitude in `[lo, hi]` (a plausible, possibly out-of-range, value), either sign.
fn log_uniform(lo: f64, hi: f64, signed: bool) -> impl Strategy<Value = f64> {
    (any::<bool>(), lo.log10()..=hi.log10()).prop_map(move |(neg, e)| {
        let x = 10f64.powf(e);
        if signed && neg { -x } else { x }
    })
}

/// One in five extreme, else plausible (`[lo, hi]`, log-uniform), so that a good share of the
/// cases passes every range check and exercises the solvers.
fn mixed(lo: f64, hi: f64, signed: bool) -> impl Strategy<Value = f64> {
    prop_oneof![1 => any_finite(), 4 => log_uniform(lo, hi, signed)]
}

fn sole_strategy() -> impl Strategy<Value = Sole> {
    prop_oneof![
        mixed(1e-7, 1e4, false).prop_map(|r| Sole::Circle { r }),
        // Half-width as drawn when extreme, else as an aspect ratio times the half-length.
        (mixed(1e-7, 1e4, false), mixed(1e-4, 1e4, false)).prop_map(|(l, a)| Sole::Rectangle {
            l,
            w: if (1e-4..=1e4).contains(&a) { l * a } else { a },
        }),
        // A shoe-like hexagon about its ankle point, at any scale that still builds.
        mixed(1e-7, 1e4, false).prop_filter_map("a valid polygon", |s| {
            let shoe = [
                [-0.3, -0.175],
                [0.4, -0.25],
                [0.95, -0.15],
                [0.95, 0.15],
                [0.4, 0.25],
                [-0.3, 0.175],
            ];
            Sole::polygon(&shoe.map(|[x, y]| [s * x, s * y])).ok()
        }),
    ]
}

/// A ZMP either extreme or a fraction (−1.2 .. 1.2 per axis) of the sole's size.
fn zmp_strategy(sole: Sole) -> impl Strategy<Value = [f64; 2]> {
    let (sx, sy) = match sole {
        Sole::Rectangle { l, w } => (l, w),
        Sole::Circle { r } => (r, r),
        Sole::Polygon(_) => (sole.lever_arm(), sole.lever_arm()),
    };
    prop_oneof![
        1 => [any_finite(), any_finite()],
        2 => (-1.2..1.2f64, -1.2..1.2f64).prop_map(move |(a, b)| [a * sx, b * sy]),
        2 => (-1.0..1.0f64, -1.0..1.0f64).prop_map(move |(a, b)| [a * 0.2 * sx, b * 0.2 * sy]),
    ]
}

fn law_strategy() -> impl Strategy<Value = PressureLaw> {
    prop_oneof![Just(PressureLaw::Linear), Just(PressureLaw::Clipped)]
}

/// The sole, μ, Fz, ZMP and law of a contact, extreme or plausible.
fn contact_inputs() -> impl Strategy<Value = (Sole, f64, f64, [f64; 2], PressureLaw)> {
    sole_strategy().prop_flat_map(|sole| {
        (
            Just(sole),
            mixed(1e-4, 1e2, false),
            mixed(1e-8, 1e11, false),
            zmp_strategy(sole),
            law_strategy(),
        )
    })
}

/// A load scaled like `μ Fz` (force) and `μ Fz L` (moment), or extreme.
fn load_strategy() -> impl Strategy<Value = ([f64; 2], f64)> {
    (
        [mixed(1e-3, 1e3, true), mixed(1e-3, 1e3, true)],
        mixed(1e-3, 1e3, true),
    )
}

fn all_finite(xs: &[f64]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

/// Runs `cases` cases of `strategy` through `check`, which says which outcome each case had;
/// returns the count of each outcome (for coverage asserts and the printed summary).
fn run_counted<S: Strategy>(
    name: &str,
    cases: u32,
    strategy: S,
    check: impl Fn(S::Value) -> Result<usize, TestCaseError>,
    outcomes: &[&str],
) -> Vec<usize> {
    use std::cell::RefCell;
    let counts = RefCell::new(vec![0usize; outcomes.len()]);
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    });
    let result = runner.run(&strategy, |v| {
        let k = check(v)?;
        counts.borrow_mut()[k] += 1;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    let counts = counts.into_inner();
    let summary: Vec<String> = outcomes
        .iter()
        .zip(&counts)
        .map(|(o, n)| format!("{o} {n}"))
        .collect();
    eprintln!("{name}: {cases} cases: {}", summary.join(", "));
    counts
}

/// `Contact::new` and every query on extreme inputs: an `Err` with a message, or finite values.
#[test]
fn contact_answers_or_refuses_extreme_inputs() {
    let strategy = (
        contact_inputs(),
        load_strategy(),
        prop_oneof![Just(1.0), log_uniform(1e-12, 1e12, false)],
        [mixed(1e-3, 1e3, true), mixed(1e-3, 1e3, true)],
        [any_finite(), any_finite()],
        any::<bool>(),
    );
    let counts = run_counted(
        "contact",
        40_000,
        strategy,
        |((sole, mu, fz, zmp, law), (f, mz), scale, cor, v, ccw)| {
            let c = match Contact::new(sole, mu, fz, zmp, law) {
                Ok(c) => c,
                Err(e) => {
                    prop_assert!(!e.to_string().is_empty());
                    return Ok(0);
                }
            };
            check_contact(&c, (f, mz), scale, cor, v, ccw)?;
            Ok(1)
        },
        &["refused", "accepted (all queries checked)"],
    );
    assert!(counts[1] >= 3_000, "too few accepted contacts: {counts:?}");
}

fn check_contact(
    c: &Contact,
    (f, mz): ([f64; 2], f64),
    scale: f64,
    cor: [f64; 2],
    v: [f64; 2],
    ccw: bool,
) -> Result<(), TestCaseError> {
    let (sole, mu, fz) = (c.sole(), c.mu(), c.fz());
    // Accepted only inside the documented range.
    prop_assert!(range::Field::Fz.contains(fz) && range::Field::Mu.contains(mu));
    // Loads relative to this contact's capacity, and raw extreme ones.
    let mf = mu * fz;
    let l = sole.lever_arm();
    let rel = ([f[0] * mf * scale, f[1] * mf * scale], mz * mf * l * scale);
    for (f, mz) in [rel, (f, mz)] {
        if !all_finite(&[f[0], f[1], mz]) {
            // The scaled load overflowed: not a finite input.
            prop_assert_eq!(c.utilization(f, mz), Err(ContactError::NonFinite));
            continue;
        }
        match c.utilization(f, mz) {
            Ok(u) => {
                prop_assert!(u.is_finite() && u >= 0.0, "u = {u} for {f:?} {mz}");
                // u ≥ |f|/(μ Fz) (to rounding), except where that ratio underflows.
                let tf = f[0].hypot(f[1]) / mf;
                prop_assert!(u >= tf * (1.0 - 1e-9) - 1e-300, "u {u} < |f|/(μFz) {tf}");
            }
            Err(e) => prop_assert!(
                matches!(e, ContactError::OutOfRange { .. }),
                "{e:?} for a finite load"
            ),
        }
        match c.limits(f) {
            Ok(lim) => {
                let parts = [
                    lim.mz_min,
                    lim.mz_max,
                    lim.cor_min[0],
                    lim.cor_min[1],
                    lim.cor_max[0],
                    lim.cor_max[1],
                ];
                prop_assert!(all_finite(&parts), "{lim:?}");
                prop_assert!(lim.mz_min <= lim.mz_max, "{lim:?}");
            }
            Err(e) => prop_assert_eq!(e, ContactError::ForceAtLimit),
        }
    }
    let spin = if ccw { Spin::Ccw } else { Spin::Cw };
    let fr = c.friction_at_cor(cor, spin);
    let parts = [fr.fx, fr.fy, fr.mz, fr.m_cor];
    if range::Field::Cor.contains(cor[0]) && range::Field::Cor.contains(cor[1]) {
        prop_assert!(all_finite(&parts), "{cor:?}: {fr:?}");
    } else {
        prop_assert!(parts.iter().all(|x| x.is_nan()), "{cor:?}: {fr:?}");
    }
    match c.translation(v) {
        Ok(w) => {
            prop_assert!(all_finite(&[w.fx, w.fy, w.mz]), "{v:?}: {w:?}");
            let n = w.fx.hypot(w.fy);
            prop_assert!((n - mf).abs() <= 1e-12 * mf, "{v:?}: {w:?}");
        }
        Err(e) => prop_assert_eq!(e, ContactError::ZeroVelocity),
    }
    Ok(())
}

/// An `f32` from an extreme `f64` (overflow to ±inf is folded back to ±f32::MAX: finite input).
fn to_f32(x: f64) -> f32 {
    (x as f32).clamp(-f32::MAX, f32::MAX)
}

fn query_strategy() -> impl Strategy<Value = SlipQuery> {
    (
        [mixed(1e-4, 1.0, true), mixed(1e-4, 1.0, true)],
        [mixed(1e-2, 1e4, true), mixed(1e-2, 1e4, true)],
        mixed(1e-3, 1e3, true),
        mixed(1e-3, 1e5, false),
    )
        .prop_map(|(z, f, mz, fz)| SlipQuery {
            zmp: [to_f32(z[0]), to_f32(z[1])],
            force: [to_f32(f[0]), to_f32(f[1])],
            mz: to_f32(mz),
            fz: to_f32(fz),
        })
}

/// `ExactLimit::mu_required` on extreme soles and queries: `None` or a finite `μ_required ≥ 0`.
#[test]
fn exact_limit_answers_or_refuses_extreme_queries() {
    let counts = run_counted(
        "ExactLimit",
        20_000,
        (sole_strategy(), query_strategy()),
        |(sole, q)| {
            // The ZMP as drawn (extreme, or metres) and as a fraction of the sole's size.
            let size = sole.lever_arm() as f32;
            let scaled = SlipQuery {
                zmp: [q.zmp[0] * size, q.zmp[1] * size],
                ..q
            };
            let mut answered = 0;
            for q in [q, scaled] {
                if let Some(m) = ExactLimit::new(sole).mu_required(&q) {
                    prop_assert!(m.is_finite() && m >= 0.0, "{m} for {sole:?} {q:?}");
                    answered = 1;
                }
            }
            Ok(answered)
        },
        &["None", "Some"],
    );
    assert!(counts[1] >= 2_000, "too few answered queries: {counts:?}");
}

/// The shipped tables (`CIRCLE`, `RECT_PAPER`) on extreme soles and loads: no panic, and an
/// answer is never NaN or negative.
#[test]
fn tables_answer_or_refuse_extreme_queries() {
    let aspect = match tables::RECT_PAPER.shape {
        soleguard::limit_table::TableShape::Rectangle { aspect } => aspect,
        _ => panic!("RECT_PAPER is a rectangle"),
    };
    let counts = run_counted(
        "tables",
        200_000,
        (mixed(1e-4, 1e2, false), any::<bool>(), query_strategy()),
        |(size, rect, q)| {
            let size = to_f32(size);
            let (table, sole) = if rect {
                let w = size * aspect;
                (&tables::RECT_PAPER, Sole::Rectangle { l: size, w })
            } else {
                (&tables::CIRCLE, Sole::Circle { r: size })
            };
            let Ok(t) = LimitTable::for_sole(table, sole) else {
                // A size that does not bind (w/l not representable): refused, fine.
                return Ok(0);
            };
            let mut answered = 0;
            let z = [q.zmp[0] * size, q.zmp[1] * size];
            for zmp in [q.zmp, z] {
                if let Some(m) = t.utilization(zmp, q.force, q.mz, q.fz) {
                    prop_assert!(!m.is_nan() && m >= 0.0, "{m} for {sole:?} {zmp:?} {q:?}");
                    answered = 1;
                }
            }
            Ok(1 + answered)
        },
        &["sole refused", "all None", "answered"],
    );
    assert!(counts[2] >= 10_000, "too few answered queries: {counts:?}");
}

/// The request of one eval line, with extreme numbers in any field.
fn eval_line() -> impl Strategy<Value = String> {
    // (sole JSON, size for the ZMP, model): any sole with the exact model; the shipped shapes
    // (any size) with either model, so that the table model answers too without building
    // run-time tables for random aspect ratios.
    let paper = 0.0708 / 0.104;
    let sole = prop_oneof![
        (mixed(1e-7, 1e4, false), Just("exact")).prop_map(|(r, m)| (
            json!({"circle": {"r": r}}),
            r,
            m
        )),
        (
            mixed(1e-7, 1e4, false),
            mixed(1e-4, 1e4, false),
            Just("exact")
        )
            .prop_map(|(l, a, m)| (json!({"rect": {"l": l, "w": l * a}}), l, m)),
        (
            mixed(1e-4, 1e2, false),
            prop_oneof![Just("exact"), Just("table")]
        )
            .prop_map(|(r, m)| (json!({"circle": {"r": r}}), r, m)),
        (
            mixed(1e-4, 1e2, false),
            prop_oneof![Just("exact"), Just("table")]
        )
            .prop_map(move |(l, m)| (json!({"rect": {"l": l, "w": l * paper}}), l, m)),
        // The shipped shoe hexagon at any scale (its table serves every similar polygon).
        (
            mixed(1e-2, 1e2, false),
            prop_oneof![Just("exact"), Just("table")]
        )
            .prop_map(|(k, m)| {
                let shoe = soleguard_host_tests::figures::shoe_hexagon();
                let v: Vec<[f64; 2]> = shoe
                    .vertices()
                    .unwrap()
                    .iter()
                    .map(|[x, y]| [x * k, y * k])
                    .collect();
                (json!({"polygon": {"v": v}}), 0.1 * k, m)
            }),
    ];
    let query = prop_oneof![
        (
            [mixed(1e-3, 1.0, true), mixed(1e-3, 1.0, true)],
            prop_oneof![Just(1.0), Just(-1.0), any_finite()]
        )
            .prop_map(|(c, s)| json!({"cor": {"c": c, "s": s}})),
        [any_finite(), any_finite()].prop_map(|v| json!({"translation": {"v": v}})),
        [mixed(1e-2, 1e3, true), mixed(1e-2, 1e3, true)].prop_map(|f| json!({"limits": {"f": f}})),
        (
            [mixed(1e-2, 1e3, true), mixed(1e-2, 1e3, true)],
            mixed(1e-3, 1e2, true)
        )
            .prop_map(|(f, mz)| json!({"utilization": {"f": f, "mz": mz}})),
    ];
    (
        sole,
        mixed(1e-4, 1e2, false),
        mixed(1e-7, 1e10, false),
        [mixed(1e-4, 0.6, true), mixed(1e-4, 0.6, true)],
        prop_oneof![Just("linear"), Just("clipped")],
        query,
    )
        .prop_map(|((sole, size, model), mu, fz, z, pressure, query)| {
            // The ZMP as drawn when extreme, else as a fraction of the sole's size.
            let zmp = z.map(|x| if x.abs() <= 0.6 { x * size } else { x });
            json!({
                "sole": sole, "mu": mu, "fz": fz, "zmp": zmp,
                "pressure": pressure, "model": model, "query": query,
            })
            .to_string()
        })
}

/// One answer: an object with a non-empty `"error"` string, or with only finite numbers.
fn check_answer(line: &str, v: &Value) -> Result<(), TestCaseError> {
    let obj = v.as_object();
    prop_assert!(obj.is_some(), "{line} → {v}");
    if let Some(e) = v.get("error") {
        prop_assert!(e.as_str().is_some_and(|s| !s.is_empty()), "{line} → {v}");
        prop_assert!(!e.as_str().unwrap().starts_with("internal"), "{line} → {v}");
    } else {
        fn finite(v: &Value) -> bool {
            match v {
                Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
                Value::Array(a) => a.iter().all(finite),
                Value::Object(o) => o.values().all(finite),
                _ => false,
            }
        }
        prop_assert!(finite(v), "{line} → {v}");
    }
    Ok(())
}

/// `soleguard-eval`: every line of a batch of extreme requests gets its own answer (an error
/// or finite numbers, never an internal error), in order, one per line; `answer_line` is called
/// unguarded so that a panic fails the test rather than being caught.
#[test]
fn eval_answers_every_extreme_line() {
    let counts = run_counted(
        "eval batches",
        1_000,
        proptest::collection::vec(eval_line(), 1..16),
        |lines| {
            let mut want = vec![];
            let mut answered = 0;
            for line in &lines {
                let v = eval::answer_line(line);
                check_answer(line, &v)?;
                answered += usize::from(v.get("error").is_none());
                want.push(v);
            }
            let input: String = lines.iter().map(|l| format!("{l}\n")).collect();
            let mut out = vec![];
            eval::run(input.as_bytes(), &mut out).unwrap();
            let text = String::from_utf8(out).unwrap();
            // Compared as text: serde_json's default float parsing does not round-trip every digit.
            let got: Vec<&str> = text.lines().collect();
            let want: Vec<String> = want.iter().map(Value::to_string).collect();
            prop_assert_eq!(got, want);
            Ok(usize::from(answered > 0))
        },
        &["only errors", "some answers"],
    );
    assert!(counts[1] >= 100, "too few answered lines: {counts:?}");
}

/// The issue's own cases, through the eval protocol: each names its field.
#[test]
fn issue_cases_are_clear_errors() {
    let util = r#""query": {"utilization": {"f": [10, 0], "mz": 0.5}}"#;
    let lim = r#""query": {"limits": {"f": [0, 0]}}"#;
    for (line, field) in [
        (
            format!(
                r#"{{"sole": {{"circle": {{"r": 1e300}}}}, "mu": 0.6, "fz": 100, "zmp": [0, 0], {util}}}"#
            ),
            "sole.circle.r = 1e300",
        ),
        (
            format!(
                r#"{{"sole": {{"rect": {{"l": 1e-100, "w": 1e-100}}}}, "mu": 0.6, "fz": 100, "zmp": [0, 0], {util}}}"#
            ),
            "sole.rect.l = 1e-100",
        ),
        (
            format!(
                r#"{{"sole": {{"circle": {{"r": 0.12}}}}, "mu": 0.6, "fz": 1e308, "zmp": [0, 0], {util}}}"#
            ),
            "fz = 1e308",
        ),
        (
            format!(
                r#"{{"sole": {{"circle": {{"r": 0.12}}}}, "mu": 1e308, "fz": 100, "zmp": [0, 0], {util}}}"#
            ),
            "mu = 1e308",
        ),
        (
            format!(
                r#"{{"sole": {{"circle": {{"r": 0.12}}}}, "mu": 1e306, "fz": 100, "zmp": [0, 0], "model": "table", {util}}}"#
            ),
            "mu = 1e306",
        ),
        (
            format!(
                r#"{{"sole": {{"circle": {{"r": 0.12}}}}, "mu": 5e-324, "fz": 100, "zmp": [0, 0], "model": "table", {lim}}}"#
            ),
            "mu = 5e-324",
        ),
        (
            format!(
                r#"{{"sole": {{"circle": {{"r": 0.12}}}}, "mu": 0.6, "fz": 1e-12, "zmp": [0, 0], "model": "table", {lim}}}"#
            ),
            "fz = 1e-12",
        ),
        (
            format!(
                r#"{{"sole": {{"circle": {{"r": 0.12}}}}, "mu": 0.6, "fz": 1e39, "zmp": [0, 0], "model": "table", {util}}}"#
            ),
            "fz = 1e39",
        ),
        (
            format!(
                r#"{{"sole": {{"circle": {{"r": 0.12}}}}, "mu": 0.6, "fz": -150, "zmp": [0, 0], {util}}}"#
            ),
            "action-force sign",
        ),
        (
            format!(
                r#"{{"sole": {{"circle": {{"r": 0.12}}}}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "model": "table", {}}}"#,
                r#""query": {"utilization": {"f": [1e39, 0], "mz": 0}}"#
            ),
            "query.utilization.f[0] = 1e39",
        ),
    ] {
        let v = eval::answer_line(&line);
        let e = v["error"]
            .as_str()
            .unwrap_or_else(|| panic!("{line} → {v}"));
        assert!(e.contains(field), "{line} → {e}");
    }
    // The table model's f32 check, called directly (the model's range refuses such fz first).
    let e = soleguard_host_tests::eval_table::answer(
        Sole::circle(0.12).unwrap(),
        0.6,
        1e39,
        [0.0, 0.0],
        &eval::Query::Utilization(eval::UtilizationQuery {
            f: [1.0, 0.0],
            mz: 0.0,
        }),
    )
    .unwrap_err();
    assert!(e.contains("fz = 1e39 does not fit f32"), "{e}");
}
