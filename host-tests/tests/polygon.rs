//! Polygon soles: a polygon equal to the rectangle gives the rectangle's answers and
//! closed form, fine regular polygons approach the circle, bad vertex lists are refused with the
//! named error (never a panic), and the monitor takes polygons (exact limit, shipped tables).
//! The brute-force agreement of friction and pressure is in `exact_vs_bruteforce.rs`.
//!
//! Tolerances: forces relative to `μ Fz`, moments relative to `μ Fz L` (`L = sole.lever_arm()`).

use proptest::prelude::*;
use soleguard::monitor::{Config, ConfigError, Monitor};
use soleguard::{
    Contact, ExactLimit, LimitTable, LimitTableError, Mounting, PolygonMonitor, PressureLaw, Sole,
    SoleError, Spin, tables,
};

mod common;
use common::{edge_point, test_polygons};

const MU: f64 = 0.6;
const FZ: f64 = 176.4;

/// `Mz_max` with the ZMP at the centre and no force (physics.md): the rectangle's closed form.
fn rectangle_mz_max(l: f64, w: f64) -> f64 {
    let d = l.hypot(w);
    MU * FZ / (4.0 * l * w)
        * (2.0 / 3.0)
        * (2.0 * l * w * d + l.powi(3) * ((w + d) / l).ln() + w.powi(3) * ((l + d) / w).ln())
}

#[test]
fn polygon_equal_to_the_rectangle_gives_the_rectangle() {
    let (l, w) = (0.104, 0.0708);
    let rect = Sole::rectangle(l, w).unwrap();
    // Listed from another corner: nothing may depend on where the list starts.
    let poly = Sole::polygon(&[[l, w], [-l, w], [-l, -w], [l, -w]]).unwrap();
    let lever = rect.lever_arm();
    let (fs, ms) = (MU * FZ, MU * FZ * lever);
    let mut worst = [0.0f64; 3];
    let mut zmps = vec![[0.0, 0.0], [0.01, -0.005], [-0.02, 0.008]];
    for d in [[1.0, 0.0], [0.3, -1.0], [-1.0, 0.7]] {
        for frac in [0.5, 0.8, 0.95, 0.99] {
            zmps.push(edge_point(rect, d, frac));
        }
    }
    for zmp in zmps {
        let laws: &[PressureLaw] = if rect.in_kern(zmp) {
            &[PressureLaw::Linear, PressureLaw::Clipped]
        } else {
            &[PressureLaw::Clipped]
        };
        for &law in laws {
            let a = Contact::new(rect, MU, FZ, zmp, law).unwrap();
            let b = Contact::new(poly, MU, FZ, zmp, law).unwrap();
            for p in [[0.0, 0.0], zmp, [0.9 * l, -0.9 * w], [-0.5 * l, 0.99 * w]] {
                let e = (a.pressure_at(p) - b.pressure_at(p)).abs() / (FZ / rect.area());
                assert!(e < 1e-12, "pressure at {p:?}, zmp {zmp:?}: {e:e}");
            }
            for cor in [
                [0.0, 0.0],
                [0.05, 0.02],
                [l, w],
                [-0.3, 0.1],
                [0.02, 5.0],
                [80.0, -60.0],
            ] {
                for spin in [Spin::Ccw, Spin::Cw] {
                    let (x, y) = (a.friction_at_cor(cor, spin), b.friction_at_cor(cor, spin));
                    let e = [
                        (x.fx - y.fx).abs().max((x.fy - y.fy).abs()) / fs,
                        (x.mz - y.mz).abs().max((x.m_cor - y.m_cor).abs()) / ms,
                    ];
                    worst[0] = worst[0].max(e[0]);
                    worst[1] = worst[1].max(e[1]);
                    assert!(
                        e[0] < 1e-9 && e[1] < 1e-9,
                        "{zmp:?} {cor:?}: {x:?} vs {y:?}"
                    );
                }
            }
            for f in [[0.0, 0.0], [30.0, -20.0], [-90.0, 10.0]] {
                let (x, y) = (a.limits(f).unwrap(), b.limits(f).unwrap());
                let e = (x.mz_max - y.mz_max).abs().max((x.mz_min - y.mz_min).abs()) / ms;
                worst[1] = worst[1].max(e);
                assert!(e < 1e-9, "{zmp:?} {f:?}: {x:?} vs {y:?}");
                let mz = 0.5 * (x.mz_max + x.mz_min) + 0.7 * (x.mz_max - x.mz_min);
                let (ua, ub) = (a.utilization(f, mz).unwrap(), b.utilization(f, mz).unwrap());
                worst[2] = worst[2].max((ua - ub).abs());
                assert!(
                    (ua - ub).abs() < 1e-9 * ua.max(1.0),
                    "{zmp:?} {f:?}: {ua} vs {ub}"
                );
            }
        }
    }
    // The closed form (paper Appendix A via physics.md), ZMP at the centre.
    let c = Contact::new(poly, MU, FZ, [0.0, 0.0], PressureLaw::Linear).unwrap();
    let closed = rectangle_mz_max(l, w);
    let e = (c.limits([0.0, 0.0]).unwrap().mz_max - closed).abs() / ms;
    println!(
        "polygon = rectangle: max rel diff force {:.2e}, moment {:.2e}, utilization {:.2e}; \
         Mz_max(0) vs closed form {e:.2e}",
        worst[0], worst[1], worst[2]
    );
    assert!(e < 1e-9, "Mz_max {e:e}");
}

/// The regular `n`-gon inscribed in the circle of radius `r`.
fn regular(n: usize, r: f64) -> Sole {
    let v: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect();
    Sole::polygon(&v).unwrap()
}

#[test]
fn fine_regular_polygons_approach_the_circle() {
    let r = 0.12;
    let circle = Sole::circle(r).unwrap();
    // Pure rotation at the centre, and a coupled load at an off-centre ZMP (in both kerns).
    let zmp = [0.012, -0.008];
    let (f, mz) = ([25.0, 40.0], 3.0);
    let quantities = |sole: Sole| {
        let c0 = Contact::new(sole, MU, FZ, [0.0, 0.0], PressureLaw::Linear).unwrap();
        let c1 = Contact::new(sole, MU, FZ, zmp, PressureLaw::Linear).unwrap();
        [
            c0.limits([0.0, 0.0]).unwrap().mz_max,
            c1.limits(f).unwrap().mz_max,
            c1.utilization(f, mz).unwrap(),
        ]
    };
    let exact = quantities(circle);
    assert!((exact[0] - 2.0 / 3.0 * MU * FZ * r).abs() < 1e-12 * MU * FZ * r);
    let ns = [4usize, 6, 8, 12, 16];
    let values: Vec<[f64; 3]> = ns.iter().map(|&n| quantities(regular(n, r))).collect();
    let mut scaled = vec![];
    for (n, v) in ns.iter().zip(&values) {
        let e: Vec<f64> = (0..3).map(|k| (v[k] - exact[k]).abs() / exact[k]).collect();
        println!(
            "regular {n:2}-gon vs circle: rel error Mz_max(0) {:.3e}, Mz_max(F) {:.3e}, u {:.3e}; \
             times n²: {:.3}, {:.3}, {:.3}",
            e[0],
            e[1],
            e[2],
            e[0] * (n * n) as f64,
            e[1] * (n * n) as f64,
            e[2] * (n * n) as f64
        );
        scaled.push(e.iter().map(|x| x * (n * n) as f64).collect::<Vec<_>>());
    }
    // Second-order convergence: the error times n² settles (within 5 % from 12 to 16 vertices)
    // and the error shrinks with every refinement.
    for k in 0..3 {
        for i in 1..ns.len() {
            let (a, b) = (
                (values[i - 1][k] - exact[k]).abs(),
                (values[i][k] - exact[k]).abs(),
            );
            assert!(b < a, "quantity {k}: not converging at n = {}", ns[i]);
        }
        let (s12, s16) = (scaled[3][k], scaled[4][k]);
        assert!(
            (s16 / s12 - 1.0).abs() < 0.05,
            "quantity {k}: {s12} vs {s16}"
        );
    }
    // Richardson extrapolation of the 8- and 16-gons (error c/n² + O(1/n⁴)) lands on the circle.
    for k in 0..3 {
        let extrapolated = (256.0 * values[4][k] - 64.0 * values[2][k]) / 192.0;
        let e = (extrapolated - exact[k]).abs() / exact[k];
        println!("quantity {k}: Richardson(8, 16) vs circle {e:.2e}");
        assert!(e < 2e-3, "quantity {k}: {e:e}");
    }
}

/// An independent check of a vertex list: counter-clockwise and strictly convex (every other
/// vertex strictly left of each edge), and (`origin`) the origin strictly inside.
fn is_convex_ccw(v: &[[f64; 2]], origin: bool) -> bool {
    let n = v.len();
    if !(3..=16).contains(&n) || v.iter().flatten().any(|x| !x.is_finite()) {
        return false;
    }
    // Unit vectors of halved differences: no overflow for any finite coordinates.
    let unit = |a: [f64; 2], b: [f64; 2]| {
        let d = [0.5 * b[0] - 0.5 * a[0], 0.5 * b[1] - 0.5 * a[1]];
        let h = d[0].hypot(d[1]);
        [d[0] / h, d[1] / h]
    };
    (0..n).all(|i| {
        let (a, b) = (v[i], v[(i + 1) % n]);
        let e = unit(a, b);
        let left = |p: [f64; 2]| {
            let q = unit(a, p);
            e[0] * q[1] - e[1] * q[0] > 0.0
        };
        (!origin || left([0.0, 0.0]))
            && (0..n)
                .filter(|&j| j != i && j != (i + 1) % n)
                .all(|j| left(v[j]))
    })
}

fn is_good_polygon(v: &[[f64; 2]]) -> bool {
    is_convex_ccw(v, true)
}

/// Coordinates that make the bad cases likely: a small grid (repeats, collinear triples),
/// ordinary values, extremes and non-finite ones.
fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (-2i32..=2).prop_map(|k| 0.05 * k as f64),
        4 => -0.3f64..0.3,
        1 => prop::num::f64::ANY,
        1 => Just(f64::NAN),
        1 => prop_oneof![Just(f64::INFINITY), Just(-f64::INFINITY), Just(f64::MAX), Just(1e-300)],
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Any vertex list: no panic; accepted exactly when it is a good polygon (up to the
    /// collinearity threshold); each refusal names a condition that really holds.
    #[test]
    fn bad_polygons_are_refused_with_the_named_error(
        v in prop::collection::vec([coordinate(), coordinate()], 0..=20),
    ) {
        match Sole::polygon(&v) {
            Ok(sole) => {
                prop_assert!(is_good_polygon(&v), "accepted {v:?}");
                prop_assert_eq!(sole.vertices().unwrap(), &v[..]);
                // The model and the monitor's checks take it without panicking.
                let _ = Contact::new(sole, MU, FZ, [0.0, 0.0], PressureLaw::Clipped)
                    .map(|c| c.utilization([1.0, 2.0], 0.01));
                let _ = Config::new((), sole.cast::<f32>(), 0.6, Mounting::aligned(0.05)).validate();
            }
            Err(e) => {
                prop_assert!(!e.to_string().is_empty());
                let n = v.len();
                match e {
                    SoleError::VertexCount { n: m } => {
                        prop_assert!(m == n && !(3..=16).contains(&n))
                    }
                    SoleError::NonFinite => {
                        prop_assert!(v.iter().flatten().any(|x| !x.is_finite()))
                    }
                    SoleError::RepeatedVertex { index } => {
                        prop_assert!(v[..index].contains(&v[index]))
                    }
                    SoleError::Collinear { index } => {
                        let (a, b, c) = (v[(index + n - 1) % n], v[index], v[(index + 1) % n]);
                        let h = |p: [f64; 2], q: [f64; 2]| [0.5 * q[0] - 0.5 * p[0], 0.5 * q[1] - 0.5 * p[1]];
                        let (e1, e2) = (h(a, b), h(b, c));
                        let sine = (e1[0] * e2[1] - e1[1] * e2[0])
                            / (e1[0].hypot(e1[1]) * e2[0].hypot(e2[1]));
                        // The test's sine may overflow where the model's (of unit vectors) does not.
                        prop_assert!(sine.abs() <= 1.000_001e-6 || !sine.is_finite(), "{sine}");
                    }
                    SoleError::Clockwise => {
                        let mut r = v.clone();
                        r.reverse();
                        prop_assert!(is_convex_ccw(&r, false), "{v:?}");
                    }
                    SoleError::NonConvex { .. } | SoleError::OriginOutside => {
                        prop_assert!(!is_good_polygon(&v))
                    }
                    SoleError::NonPositive => prop_assert!(false, "no size to be non-positive"),
                }
            }
        }
    }
}

#[test]
fn refusals_name_the_problem() {
    let sq = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]];
    let msg = |v: &[[f64; 2]]| Sole::polygon(v).unwrap_err().to_string();
    assert!(msg(&sq[..2]).contains("3 to 16 vertices, got 2"));
    let mut cw = sq;
    cw.reverse();
    assert!(msg(&cw).contains("clockwise"));
    assert!(msg(&[sq[0], sq[1], sq[1], sq[2], sq[3]]).contains("vertex 2 repeats"));
    assert!(msg(&[sq[0], [0.0, -0.1], sq[1], sq[2], sq[3]]).contains("collinear"));
    assert!(msg(&[sq[0], sq[1], [0.0, 0.0], sq[2], sq[3]]).contains("not convex"));
    assert!(msg(&sq.map(|p| [p[0] + 0.2, p[1]])).contains("origin"));
}

#[test]
fn monitor_takes_polygons_with_the_exact_limit_and_their_tables() {
    for (name, sole64) in test_polygons() {
        let sole: Sole<f32> = sole64.cast();
        let config = || Config::new(ExactLimit::new(sole64), sole, 0.6, Mounting::aligned(0.05));
        // The default monitor has no room for vertices: a clear error, not a panic.
        let err = Monitor::<ExactLimit>::new(config()).unwrap_err();
        assert!(
            matches!(err, ConfigError::PolygonCapacity { capacity: 0, .. }),
            "{name}: {err:?}"
        );
        assert!(err.to_string().contains("PolygonMonitor"), "{err}");
        let monitor: PolygonMonitor<ExactLimit> = Monitor::new(config()).unwrap();
        assert_eq!(monitor.sole(), sole, "{name}");
        // The chamfered rectangle and the hexagon have shipped tables; the triangle has none,
        // and the rectangle and circle tables refuse every polygon by shape.
        let shipped = tables::shipped_for(sole);
        assert_eq!(shipped.is_some(), name != "triangle", "{name}");
        if let Some(t) = shipped {
            let c = Config::new(t, sole, 0.6, Mounting::aligned(0.05));
            let m: PolygonMonitor<LimitTable<'static>> = Monitor::new(c).unwrap();
            assert_eq!(m.sole(), sole);
        }
        for t in [&tables::CIRCLE, &tables::RECT_PAPER] {
            let e = LimitTable::for_sole(t, sole).unwrap_err();
            assert_eq!(e, LimitTableError::ShapeMismatch, "{name}");
        }
        for t in [&tables::CHAMFERED_RECT, &tables::SHOE_HEXAGON] {
            if let Err(e) = LimitTable::for_sole(t, sole) {
                assert_eq!(e, LimitTableError::OutlineMismatch, "{name}");
                assert!(e.to_string().contains("polygon"));
            }
        }
    }
}

#[test]
fn polygon_tip_margin_is_the_edge_distance_over_the_inradius() {
    // A 0.2 × 0.1 m rectangle as a polygon, origin 0.03 m behind its centre: the inradius is
    // 0.05 m; at the origin the nearest edge is the long one, 0.05 m away (normalised 1), at
    // (0.06, 0.02) it is the front one, 0.01 m away.
    let sole: Sole =
        Sole::polygon(&[[-0.07, -0.05], [0.13, -0.05], [0.13, 0.05], [-0.07, 0.05]]).unwrap();
    let Sole::Polygon(p) = sole else { panic!() };
    assert!((p.inradius() - 0.05).abs() < 1e-15);
    for (z, m) in [
        ([0.0, 0.0], 0.05),
        ([0.12, 0.02], 0.01),
        ([0.0, 0.06], -0.01),
    ] {
        assert!((sole.tip_margin(z) - m).abs() < 1e-15, "{z:?}");
        assert!(
            (sole.normalized_tip_margin(z) - m / 0.05).abs() < 1e-13,
            "{z:?}"
        );
        assert_eq!(sole.contains(z), m >= 0.0);
    }
    let sole32: Sole<f32> = sole.cast();
    let mut config = Config::new(ExactLimit::new(sole), sole32, 0.6, Mounting::aligned(0.0));
    config.sensor.force_max = [2000.0; 3];
    config.sensor.moment_max = [200.0; 3];
    let monitor: PolygonMonitor<ExactLimit> = Monitor::new(config).unwrap();
    // A load at ZMP (0.12, 0.02): 0.01 m from the front edge, normalised 0.2.
    let mut monitor = monitor;
    let fz = 200.0f32;
    let s = monitor.update(soleguard::Sample {
        t: 0,
        wrench: soleguard::Wrench::new([0.0, 0.0, -fz], [-0.02 * fz, 0.12 * fz, 0.0]),
        saturated: false,
    });
    assert!(
        (s.zmp[0] - 0.12).abs() < 1e-6 && (s.zmp[1] - 0.02).abs() < 1e-6,
        "{s:?}"
    );
    assert!((s.tip_margin - 0.01).abs() < 1e-6, "{s:?}");
    assert!((s.tip_margin_normalized - 0.2).abs() < 1e-5, "{s:?}");
}

/// A polygon with no shipped table (an asymmetric pentagon, no fold: a closed chain of 5
/// segments on uniform cells) gets one built and certified at run time, and it is never below
/// the exact model on random loads over the whole sole, rim band included; the cache gives the
/// same table back.
#[test]
fn a_run_time_polygon_table_is_certified_and_cached() {
    use soleguard_host_tests::replay::runtime_budget;
    use soleguard_host_tests::table_cache::table_for;
    use soleguard_host_tests::validate::{LoadKind, validate};
    let pentagon = Sole::polygon(&[
        [-0.06, -0.04],
        [0.12, -0.05],
        [0.18, 0.0],
        [0.12, 0.055],
        [-0.06, 0.04],
    ])
    .unwrap();
    assert!(tables::shipped_for(pentagon).is_none());
    // Not the system's temporary folder: it is world-writable, and the cache refuses it.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("soleguard-polygon-rt-{}", std::process::id()));
    let path = dir;
    let dir = Ok(path.clone());
    let budget = runtime_budget();
    let (built, notes) = table_for(pentagon, &budget, &dir);
    assert!(
        notes.len() == 2
            && notes[0].starts_with("built and certified in ")
            && notes[1].starts_with("cached as "),
        "{notes:?}"
    );
    let built = built.unwrap();
    assert!(!built.from_cache);
    assert!(
        built.certificate.contains("max_error"),
        "{}",
        built.certificate
    );
    println!("run-time pentagon table: {}", built.certificate);
    let table: &'static soleguard::limit_table::Table<'static> = Box::leak(Box::new(built.table));
    let limit = LimitTable::for_sole(table, pentagon).unwrap();
    for (kind, n) in [(LoadKind::Surface, 40_000), (LoadKind::Direction, 800)] {
        let v = validate(&limit, pentagon, kind, n, 2, 21);
        assert_eq!(v.below_exact, 0, "{kind:?}: {v:?}");
        assert_eq!(v.unanswered, 0, "{kind:?}: {v:?}");
        assert!(v.model_unanswered <= n / 50, "{kind:?}: {v:?}");
    }
    // The cached table is the cache's own (its tag verifies): used after its spot check,
    // without the rebuild an untagged file takes (`check_node_premises`; 266 s measured here).
    let (again, notes) = table_for(pentagon, &budget, &dir);
    assert!(
        notes.len() == 1 && notes[0].contains("the cached table passed its checks"),
        "{notes:?}"
    );
    let again = again.unwrap();
    assert!(again.from_cache);
    assert_eq!(format!("{:?}", again.table), format!("{:?}", built.table));
    let _ = std::fs::remove_dir_all(&path);
}
