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

/// The shoe hexagon of `tables/shoe-hexagon.toml` (m), in `f32` as firmware holds it.
fn shoe() -> Sole<f32> {
    soleguard_host_tests::figures::shoe_hexagon().cast()
}

/// A hand-built polygon table whose mirror folds do not match its boundary chain, or whose
/// chain is not on its polygon's boundary, is refused: it once passed `validate()` and then
/// folded the hexagon's heel onto its toe (a heel ZMP answered as if it were deep inside, well
/// below the exact utilization).
#[test]
fn a_polygon_table_whose_fold_or_chain_does_not_fit_its_polygon_is_refused() {
    use soleguard::limit_table::TableShape;
    use soleguard::{LimitTable, LimitTableError, tables};
    let shoe = shoe();
    assert!(LimitTable::for_sole(&tables::SHOE_HEXAGON, shoe).is_ok());
    // The hexagon's chain covers y ≥ 0 (fold y → −y); the chamfered rectangle's the quadrant.
    for (base, fold) in [
        (tables::SHOE_HEXAGON, [true, true]),
        (tables::SHOE_HEXAGON, [true, false]),
        (tables::CHAMFERED_RECT, [false, true]),
        (tables::CHAMFERED_RECT, [true, false]),
    ] {
        let mut t = base;
        t.shape = TableShape::Polygon { fold };
        assert!(t.validate().is_err(), "fold {fold:?} accepted");
        if base == tables::SHOE_HEXAGON {
            assert_eq!(
                LimitTable::for_sole(&t, shoe).unwrap_err(),
                LimitTableError::BadTable
            );
        }
    }
    // The chamfered rectangle's chain (3 segments, as the hexagon's axes are not: use its own
    // axes) with the hexagon's vertices: the chain is not on the polygon's boundary.
    let mut t = tables::CHAMFERED_RECT;
    t.outline.vertices = tables::SHOE_HEXAGON.outline.vertices;
    assert!(t.validate().is_err());
}

/// A load that is not finite, or that overflows `f32` once normalised by `Fz` (e.g. a
/// subnormal `Fz`), gets no answer at a ZMP on the polygon's edge either: the rim bound once
/// turned its infinite demand into `Some(f32::MAX)` there (elsewhere it was already `None`).
#[test]
fn the_rim_bound_answers_nothing_for_non_finite_or_overflowing_loads() {
    use soleguard::{LimitTable, tables};
    let shoe = shoe();
    let t = LimitTable::for_sole(&tables::SHOE_HEXAGON, shoe).unwrap();
    // On the heel edge, at the toe vertex, and a hair inside the side edge.
    for zmp in [[-0.06f32, 0.0], [0.19, 0.03], [0.08, 0.0499999]] {
        let finite = t.utilization(zmp, [30.0, 20.0], 1.0, 400.0);
        assert!(
            finite.is_some_and(|u| u >= 36.0 / 400.0),
            "{zmp:?}: {finite:?}"
        );
        for (force, mz, fz) in [
            ([f32::INFINITY, 0.0], 1.0, 400.0),
            ([0.0, f32::NEG_INFINITY], 0.0, 400.0),
            ([30.0, 20.0], f32::INFINITY, 400.0),
            ([f32::NAN, 0.0], 1.0, 400.0),
            ([30.0, 20.0], 1.0, 1e-40),
            ([3e38, 0.0], 0.0, 0.5),
        ] {
            assert_eq!(
                t.utilization(zmp, force, mz, fz),
                None,
                "{zmp:?} {force:?} {mz} {fz}"
            );
        }
    }
}

/// A polygon listed from another vertex is the same polygon: it binds to its table (it was
/// refused with `OutlineMismatch`) and gets the same answers.
#[test]
fn a_polygon_listed_from_another_vertex_binds_to_its_table() {
    use soleguard::{LimitTable, LimitTableError, tables};
    let vertices = shoe().vertices().unwrap().to_vec();
    let shoe = LimitTable::for_sole(&tables::SHOE_HEXAGON, shoe()).unwrap();
    for k in 1..vertices.len() {
        let mut v: Vec<[f32; 2]> = vertices.iter().map(|p| p.map(|x| x * 1.1)).collect();
        v.rotate_left(k);
        let t = LimitTable::for_sole(&tables::SHOE_HEXAGON, Sole::polygon(&v).unwrap()).unwrap();
        for (zmp, f, mz) in [
            ([0.1f32, 0.01], [30.0f32, 40.0], 0.5f32),
            ([-0.05, -0.02], [0.0, 0.0], -2.0),
        ] {
            let (a, b) = (
                shoe.utilization(zmp, f, mz, 500.0).unwrap(),
                t.utilization(zmp.map(|x| x * 1.1), f, mz * 1.1, 500.0)
                    .unwrap(),
            );
            assert!((a - b).abs() <= 1e-5 * a, "{k}: {a} vs {b}");
        }
    }
    // Another origin is still another polygon.
    let shifted: Vec<[f32; 2]> = vertices.iter().map(|p| [p[0] - 0.01, p[1]]).collect();
    assert_eq!(
        LimitTable::for_sole(&tables::SHOE_HEXAGON, Sole::polygon(&shifted).unwrap()).unwrap_err(),
        LimitTableError::OutlineMismatch
    );
}

/// `limits` from the table a hair inside a polygon's edge (0.1 µm from the hexagon's heel) says
/// that the table resists no moment there; it said the force alone slips (|f| near μ fz), for a
/// force a fifth of μ fz.
#[test]
fn eval_table_limits_at_the_edge_blame_the_edge_not_the_force() {
    // The shipped hexagon as the request's JSON array: `[[-0.06, -0.035], [0.08, -0.05], ...]`.
    let v = format!("{:?}", soleguard::outlines::SHOE_HEXAGON);
    let line = |x: f64| {
        format!(
            r#"{{"sole": {{"polygon": {{"v": {v}}}}}, "model": "table", "pressure": "clipped", "mu": 0.6, "fz": 100, "zmp": [{x}, 0.0], "query": {{"limits": {{"f": [10, 5]}}}}}}"#
        )
    };
    let e = match answer_line(&line(-0.0599999)) {
        Value::Object(o) => o["error"]
            .as_str()
            .unwrap_or_else(|| panic!("{o:?}"))
            .to_string(),
        other => panic!("{other}"),
    };
    assert!(e.contains("no yaw moment") && e.contains("edge"), "{e}");
    // Farther in, the table answers.
    let ok = answer_line(&line(-0.059));
    assert!(ok["mz_max"].as_f64().is_some_and(|m| m > 0.0), "{ok}");
}

/// A reference polygon inradius written the straightforward way: a unit-scaled copy of the
/// vertices (divided by their largest coordinate
/// magnitude `s`), the best equidistant point of every edge triple inside every edge, times `s`.
mod inradius_of_unit_copy {
    use soleguard::Real;

    fn sub<T: Real>(a: [T; 2], b: [T; 2]) -> [T; 2] {
        [a[0] - b[0], a[1] - b[1]]
    }
    fn cross<T: Real>(a: [T; 2], b: [T; 2]) -> T {
        a[0] * b[1] - a[1] * b[0]
    }
    fn norm<T: Real>(a: [T; 2]) -> T {
        (a[0] * a[0] + a[1] * a[1]).sqrt()
    }
    fn coordinate_scale<T: Real>(v: &[[T; 2]]) -> T {
        v.iter()
            .fold(T::ZERO, |m, p| m.max(p[0].abs()).max(p[1].abs()))
    }
    fn direction<T: Real>(a: [T; 2], b: [T; 2]) -> [T; 2] {
        let h = T::from_f64(0.5);
        let d = [b[0] * h - a[0] * h, b[1] * h - a[1] * h];
        let m = d[0].abs().max(d[1].abs());
        if m <= T::ZERO || !m.is_finite() {
            return [T::ZERO; 2];
        }
        let s = [d[0] / m, d[1] / m];
        let n = norm(s);
        [s[0] / n, s[1] / n]
    }
    fn rounding_tolerance<T: Real>() -> T {
        if T::from_f64(1.0 + 1e-12) > T::ONE {
            T::from_f64(1e-12)
        } else {
            T::from_f64(1e-5)
        }
    }
    fn edge<T: Real>(v: &[[T; 2]], i: usize) -> ([T; 2], [T; 2]) {
        let at = |k: usize| v[k % v.len()];
        (at(i), at(i + 1))
    }
    fn edge_distance<T: Real>(v: &[[T; 2]], i: usize, p: [T; 2]) -> T {
        let (a, b) = edge(v, i);
        let h = T::from_f64(0.5);
        let d = [p[0] * h - a[0] * h, p[1] * h - a[1] * h];
        cross(direction(a, b), d) * T::from_f64(2.0)
    }
    fn compute_inradius<T: Real>(v: &[[T; 2]]) -> T {
        let n = v.len();
        let line = |i: usize| {
            let (a, b) = edge(v, i);
            let e = sub(b, a);
            let len = norm(e);
            let m = [-e[1] / len, e[0] / len];
            (m, m[0] * a[0] + m[1] * a[1])
        };
        let scale = coordinate_scale(v);
        let mut best = T::ZERO;
        for i in 0..n {
            for j in i + 1..n {
                for k in j + 1..n {
                    let rows = [line(i), line(j), line(k)];
                    let det3 = |c: [[T; 3]; 3]| {
                        c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1])
                            - c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0])
                            + c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0])
                    };
                    let a = rows.map(|(m, _)| [m[0], m[1], -T::ONE]);
                    let d = rows.map(|(_, d)| d);
                    let det = det3(a);
                    if det == T::ZERO {
                        continue;
                    }
                    let col = |c: usize| {
                        let mut b = a;
                        for (row, di) in b.iter_mut().zip(d) {
                            row[c] = di;
                        }
                        det3(b) / det
                    };
                    let (p, r) = ([col(0), col(1)], col(2));
                    if !r.is_finite() || r <= best {
                        continue;
                    }
                    let tol = rounding_tolerance::<T>() * r.max(scale);
                    if (0..n).all(|s| edge_distance(v, s, p) >= r - tol) {
                        best = r;
                    }
                }
            }
        }
        best
    }

    /// The inradius the polygon `v` was built with.
    pub fn inradius<T: Real>(v: &[[T; 2]]) -> T {
        let s = coordinate_scale(v);
        if s > T::ZERO && s.is_finite() {
            let unit: Vec<[T; 2]> = v.iter().map(|p| [p[0] / s, p[1] / s]).collect();
            compute_inradius(&unit) * s
        } else {
            T::ZERO
        }
    }
}

/// The inradius of a built polygon sole, compared by its bits with the reference computation.
fn same_inradius_as_reference<T: soleguard::Real + std::fmt::Debug>(s: &Sole<T>) -> bool {
    let Sole::Polygon(p) = s else { panic!("{s:?}") };
    let want = inradius_of_unit_copy::inradius(p.vertices());
    let got = p.inradius();
    // Bits for every finite result (NaN never came out of either: `best` starts at 0).
    assert!(
        got.partial_cmp(&want) == Some(std::cmp::Ordering::Equal)
            && format!("{got:?}") == format!("{want:?}"),
        "{got:?} vs {want:?} for {s:?}"
    );
    got > T::ZERO
}

/// A polygon's inradius, computed from its vertices divided as they are read, is bit for bit
/// the one of the unit-scaled copy (the reference above): for random
/// convex polygons of 3 to 16 vertices, slivers down to 1e-12 of their length, every vertex
/// list rotation, scales 1e-300 to 1e300 (`f64`) and subnormal to 1e38 (`f32`), the `f32` casts
/// of those (which overflow to ∞ or underflow to 0: inradius 0, never a panic) and copies
/// scaled by ∞, NaN, 0 or −1 (not validated, still built without panicking).
#[test]
fn polygon_inradius_is_bit_for_bit_the_unit_scaled_copys() {
    let mut x: u64 = 0x2026_1216;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut built, mut positive) = (0usize, 0usize);
    for case in 0..1500 {
        let n = 3 + (next() * 14.0) as usize % 14;
        let mut angle: Vec<f64> = (0..n).map(|_| next() * std::f64::consts::TAU).collect();
        angle.sort_by(f64::total_cmp);
        let squash = match case % 3 {
            0 => 1.0,
            1 => 10f64.powf(-12.0 * next()),
            _ => 0.1 + next(),
        };
        let off = [0.3 * (next() - 0.5), 0.3 * (next() - 0.5) * squash];
        let exp = match case % 4 {
            0 => 0.0,
            1 => -300.0 + 600.0 * next(),
            2 => -46.0 + 84.0 * next(),
            _ => -8.0 + 10.0 * next(),
        };
        let scale = 10f64.powf(exp);
        let mut v: Vec<[f64; 2]> = angle
            .iter()
            .map(|t| {
                [
                    (t.cos() + off[0]) * scale,
                    (t.sin() * squash + off[1]) * scale,
                ]
            })
            .collect();
        v.rotate_left(case % n);
        if let Ok(s) = Sole::polygon(&v) {
            built += 1;
            positive += usize::from(same_inradius_as_reference(&s));
            same_inradius_as_reference(&s.cast::<f32>());
            for k in [f64::INFINITY, f64::NAN, 0.0, -1.0, 1e300, 5e-324] {
                same_inradius_as_reference(&s.scaled(k));
            }
        }
        let w: Vec<[f32; 2]> = v.iter().map(|p| [p[0] as f32, p[1] as f32]).collect();
        if let Ok(s) = Sole::polygon(&w) {
            built += 1;
            positive += usize::from(same_inradius_as_reference(&s));
            same_inradius_as_reference(&s.cast::<f64>());
            for k in [f32::INFINITY, f32::NAN, 1e30, 1e-45] {
                same_inradius_as_reference(&s.scaled(k));
            }
        }
    }
    // The shipped polygons at scales beyond f32 (1e39 converts to ∞, 1e-46 to 0).
    for fig in [
        soleguard_host_tests::figures::shoe_hexagon(),
        Sole::polygon(
            &soleguard::tables::CHAMFERED_RECT
                .outline
                .vertices
                .iter()
                .map(|p| p.map(f64::from))
                .collect::<Vec<_>>(),
        )
        .unwrap(),
    ] {
        for k in [1e39, 3.5e38, 1e-46, 1e-40, 1e-300, 1e300] {
            let s = fig.scaled(k);
            assert!(same_inradius_as_reference(&s), "{k:e}");
            let c = s.cast::<f32>();
            same_inradius_as_reference(&c);
        }
    }
    assert!(
        built > 1500 && positive > 1500,
        "{built} built, {positive} positive"
    );
}

/// Tiny loads: the lookup answers down to `TINY_LOAD` (`2^-100` of `Fz`) on the main grid as the
/// rim band does, and the rim bound's `|F|` does not underflow (it read 0 for `|F| = 5e-23`).
#[test]
fn tiny_loads_get_a_conservative_answer_on_the_grid_and_in_the_rim_band() {
    use soleguard::limit_table::TableShape;
    use soleguard::limit_table::table::TINY_LOAD;
    use soleguard::tables::RECT_PAPER;
    let TableShape::Rectangle { aspect } = RECT_PAPER.shape else {
        panic!("RECT_PAPER is a rectangle")
    };
    // Pure translations (τ about the ZMP = 0): the exact u is |F| (in units of Fz).
    let at = |z: [f32; 2], f: [f32; 2]| {
        let mz = z[0] * f[1] - aspect * z[1] * f[0];
        RECT_PAPER.utilization(z, f, mz)
    };
    for s in [1e-12f32, 1e-20, 1e-28, 2.0 * TINY_LOAD] {
        let f = [0.6 * s, 0.8 * s];
        // Main grid, a rim part, the rim bound (past the rim parts' 99.95 %).
        for z in [[0.3f32, 0.2], [0.97, 0.2], [0.99999, 0.2]] {
            let u = at(z, f).unwrap_or_else(|| panic!("{s:e} at {z:?}: no answer"));
            assert!(u >= s * (1.0 - 1e-5), "{s:e} at {z:?}: {u:e} below |F|");
            assert!(u <= 2.0 * s, "{s:e} at {z:?}: {u:e}");
        }
    }
    // Below TINY_LOAD the grid has no answer (a defined `None`), zero is 0.
    assert_eq!(at([0.3, 0.2], [TINY_LOAD / 4.0, 0.0]), None);
    assert_eq!(at([0.3, 0.2], [0.0, 0.0]), Some(0.0));
    // The rim bound's |F| for forces whose squares underflow.
    for s in [5e-23f32, 1e-30, 1e-38] {
        let u = at([0.99999, 0.2], [0.6 * s, 0.8 * s]).unwrap();
        assert!(u >= s * (1.0 - 1e-5), "{s:e}: {u:e}");
    }
}

/// The rim bound past the rim parts: a pure translation on an axis (τ exactly 0) and subnormal
/// loads (whose moment about the ZMP the `f32` fold can drop) are never below the exact model.
/// They were, by 2e-7 relative (|F| returned unrounded) and by up to the whole answer.
#[test]
fn the_rim_bound_is_not_below_exact_for_pure_translations_or_subnormal_loads() {
    use soleguard::tables::{CIRCLE, RECT_PAPER, SHOE_HEXAGON};
    use soleguard_gen::surface::{ExactSurface, LimitSurface, LoadedSurface};
    // (sole, table, ZMP in table axes, force and moment in units of Fz and Fz·L)
    let cases = [
        (
            "circle",
            CIRCLE,
            [0.999_995_95, 0.0],
            [0.752_034_07, 0.0],
            0.0,
        ),
        ("rectangle", RECT_PAPER, [0.999_98, 0.0], [1.3, 0.0], 0.0),
        (
            "rectangle",
            RECT_PAPER,
            [0.0, 0.998_75],
            [1e-45, 0.0],
            -1e-45,
        ),
        (
            "hexagon",
            SHOE_HEXAGON,
            [0.4159, 0.259_937_58],
            [1e-45, 1e-45],
            0.0,
        ),
        (
            "rectangle",
            RECT_PAPER,
            [-0.999_999_94, 0.999_999_94],
            [-1e-45, -1e-45],
            3e-45,
        ),
    ];
    for (name, t, z, f, mz) in cases {
        let model = ExactSurface::new(&t).unwrap();
        // The ZMP on the reference sole: a rectangle's table axes are (px/l, py/w).
        let pos = match t.shape {
            soleguard::limit_table::TableShape::Rectangle { aspect } => {
                [z[0] as f64, aspect as f64 * z[1] as f64]
            }
            _ => [z[0] as f64, z[1] as f64],
        };
        let exact = model
            .load(pos)
            .and_then(|c| LoadedSurface::utilization(&c, [f[0] as f64, f[1] as f64], mz as f64))
            .unwrap_or_else(|| panic!("{name} {z:?}: no exact answer"));
        let u = t.utilization(z, f, mz).unwrap() as f64;
        assert!(
            u >= exact,
            "{name} {z:?} {f:?} {mz:e}: table {u:e} below exact {exact:e}"
        );
    }
}
