//! Every table is conservative by construction (`docs/guarantees.md`): these tests check the
//! argument's premises on shipped and run-time tables (every node at or above the exact gauge,
//! the ZMP-cell ratio between its check ZMPs) and its result (seeded random loads, the origin's
//! neighbourhood and the rim band included, on the issue's polygon kinds); a table below exact
//! at any load is refused (`soleguard_gen::validate`).
//!
//! `cargo test` runs the issue's pentagon and a few random convex polygons on a coarse grid;
//! `big_set_of_random_polygons` (ignored) runs as many as asked:
//! `SOLEGUARD_POLYGONS=100 SOLEGUARD_LOADS=1000000 SOLEGUARD_GRID=coarse|runtime cargo test
//! --release -p soleguard-host-tests --test table_guarantee -- --ignored --nocapture`.

use soleguard::limit_table::{Segment, Table, TableShape};
use soleguard::model::contact::{Contact, PressureLaw, Spin};
use soleguard::{Sole, tables};
use soleguard_gen::Threads;
use soleguard_gen::builder::Budget;
use soleguard_gen::premises::check_nodes;
use soleguard_gen::surface::ExactSurface;
use soleguard_gen::validate::{ORIGIN_BAND, Region, Report, XorShift, validate};
use soleguard_gen::zmp_bound::{self, ZmpBoundGrid};
use soleguard_host_tests::replay::runtime_budget;
use soleguard_host_tests::table_build::{OwnedTable, PolygonGrid, build_for, build_polygon_on};
use std::time::Instant;

/// The pentagon of the issue (m): the origin 6 cm in front of the heel, the toe vertex 18 cm
/// ahead of it.
fn pentagon() -> Sole {
    Sole::polygon(&[
        [-0.06, -0.04],
        [0.12, -0.05],
        [0.18, 0.0],
        [0.12, 0.055],
        [-0.06, 0.04],
    ])
    .unwrap()
}

/// A coarse polygon grid (the run-time grid's gauge axis, 4 direction cells per face axis
/// instead of 6, 2 to 4 chain cells per chain segment, no rim part): cheap to build, far less accurate than the run-time grid, held to
/// the same guarantee.
fn coarse(sole: Sole) -> PolygonGrid {
    // At least 12 chain cells: a triangle's acute vertices need more than two cells a side.
    let n = sole.vertices().map_or(3, <[_]>::len) as u16;
    PolygonGrid {
        gauge: vec![
            Segment::new(0.0, 0.5, 2),
            Segment::new(0.5, 0.8, 2),
            Segment::new(0.8, 0.9, 1),
            Segment::new(0.9, 0.95, 1),
        ],
        direction: vec![
            Segment::new(-1.0, -0.25, 1),
            Segment::new(-0.25, 0.25, 2),
            Segment::new(0.25, 1.0, 1),
        ],
        rotation_sub: 3,
        chain_cells: (12 / n).max(2),
    }
}

/// The coarse grid's budget: any accuracy (conservative by construction), a coarser ZMP-cell
/// check (fewer check ZMPs and twist cells: a looser ratio, still a bound at each check ZMP).
fn coarse_budget() -> Budget {
    Budget {
        max_error: f64::INFINITY,
        beyond_max_error: f64::INFINITY,
        bound: ZmpBoundGrid {
            zmp_sub: 3,
            twist_cells: 12,
            ..ZmpBoundGrid::default()
        },
        ..Budget::default()
    }
}

/// The polygon kinds of the issue that were refused or under-reported before (m, origin at
/// (0, 0)): a 5:1 triangle, a sliver quadrilateral, a pentagon with the origin beside a vertex, a
/// 12-gon and a heptagon with one 3 mm edge.
fn issue_polygons() -> Vec<(&'static str, Sole)> {
    let regular = |n: usize, r: f64| -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64 + 0.1;
                [0.01 + r * a.cos(), 0.004 + 0.7 * r * a.sin()]
            })
            .collect()
    };
    let mut hept = regular(7, 0.08);
    // Move vertex 1 to 3 mm from vertex 0 along the edge between them.
    let (a, b) = (hept[0], hept[1]);
    let d = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
    hept[1] = [
        a[0] + 0.003 * (b[0] - a[0]) / d,
        a[1] + 0.003 * (b[1] - a[1]) / d,
    ];
    vec![
        (
            "triangle 5:1",
            Sole::polygon(&[[-0.05, -0.03], [0.20, 0.0], [-0.05, 0.03]]).unwrap(),
        ),
        (
            "sliver quadrilateral",
            Sole::polygon(&[[-0.1, -0.004], [0.1, -0.006], [0.12, 0.002], [-0.1, 0.004]]).unwrap(),
        ),
        (
            "pentagon, origin beside a vertex",
            Sole::polygon(&[
                [-0.004, -0.003],
                [0.15, -0.05],
                [0.2, 0.0],
                [0.15, 0.05],
                [-0.004, 0.004],
            ])
            .unwrap(),
        ),
        ("12-gon", Sole::polygon(&regular(12, 0.09)).unwrap()),
        ("heptagon, one 3 mm edge", Sole::polygon(&hept).unwrap()),
    ]
}

/// The issue's polygon kinds get a table (never a refusal) on the coarse grid, every node at or
/// above the exact gauge, and 20 000 further seeded loads none below exact.
#[test]
fn the_issue_polygon_kinds_get_conservative_tables() {
    for (i, (name, sole)) in issue_polygons().into_iter().enumerate() {
        let t0 = Instant::now();
        let owned = build_polygon_on(sole, &coarse(sole), &coarse_budget())
            .unwrap_or_else(|e| panic!("{name}: refused: {e}"));
        let built = t0.elapsed().as_secs_f64();
        let table = owned.table();
        let model = ExactSurface::new(&table).unwrap();
        let nodes = check_nodes(&table, &model);
        assert!(nodes.passed(), "{name}: {nodes:?}");
        let v = check(&owned, 20_000, 300 + i as u64);
        println!(
            "{name}: build {built:.1} s, nodes {} (smallest margin {:.2e}), 20 000 loads: {} below, worst {:+.2e}, largest over-report to 95 % {:.4}",
            nodes.nodes, nodes.min_margin, v.below, v.worst.relative, v.max_inner
        );
        assert_eq!(v.below, 0, "{name}: {v:?}");
        assert_eq!(v.unanswered, 0, "{name}: {v:?}");
    }
}

/// Step 2's check between its check ZMPs, on every part of every shipped table (main grids and
/// rim parts): in the outermost row of ZMP cells (where the contact patch shrinks fastest) and
/// in random cells, random (ZMP, twist) pairs, then a climb from the lowest towards a smaller
/// ratio. Each must stay at or above the cell's ratio from its check ZMPs. A numerical check of
/// the premise the argument does not prove (`docs/guarantees.md`), sized as printed.
#[test]
fn the_zmp_cell_ratio_holds_between_its_check_zmps() {
    let mut rng = XorShift::new(20_261_225);
    let grid = ZmpBoundGrid::default();
    let mut worst = (f64::INFINITY, String::new());
    let mut pairs = 0usize;
    for (name, table) in [
        ("CIRCLE", tables::CIRCLE),
        ("RECT_PAPER", tables::RECT_PAPER),
        ("CHAMFERED_RECT", tables::CHAMFERED_RECT),
        ("SHOE_HEXAGON", tables::SHOE_HEXAGON),
    ] {
        for (pi, part) in std::iter::once(&table).chain(table.rim).enumerate() {
            let model = ExactSurface::new(part).unwrap();
            let cells = zmp_bound::zmp_cells(part);
            let cc1 = part.zmp[1].cells().max(1);
            let two = part.zmp[1].cells() > 0;
            // The outermost cell along the gauge axis at a random second coordinate, and a
            // random cell.
            let outer = (part.zmp[0].cells() - 1) * cc1 + (rng.next_u64() % cc1 as u64) as usize;
            let random = (rng.next_u64() % cells as u64) as usize;
            for cell in [outer, random] {
                let b = zmp_bound::cell_bound(part, &model, cell, &grid).unwrap();
                let ratio = |w: [f64; 2], v: [f64; 3]| {
                    let w = [
                        w[0].clamp(0.0, 1.0),
                        if two { w[1].clamp(0.0, 1.0) } else { 0.0 },
                    ];
                    zmp_bound::support_ratio(part, &model, cell, w, v).unwrap()
                };
                let mut low = (f64::INFINITY, [0.0; 2], [0.0; 3]);
                for _ in 0..300 {
                    let w = [rng.unit(), rng.unit()];
                    let v = [
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                        rng.range(-1.0, 1.0),
                    ];
                    let r = ratio(w, v);
                    if r < low.0 {
                        low = (r, w, v);
                    }
                }
                // Climb: random steps from the lowest pair, kept when lower, shrinking.
                let mut step = 0.2;
                for k in 0..200 {
                    let w = [
                        low.1[0] + step * (rng.unit() - 0.5),
                        low.1[1] + step * (rng.unit() - 0.5),
                    ];
                    let v = low.2.map(|x| x + step * (rng.unit() - 0.5));
                    let r = ratio(w, v);
                    if r < low.0 {
                        low = (r, w, v);
                    }
                    if k % 40 == 39 {
                        step *= 0.5;
                    }
                }
                pairs += 500;
                let gap = low.0 - b.ratio;
                let at = format!(
                    "{name} part {pi} cell {cell} at w {:?}, twist {:?}: {:.6} against {:.6}",
                    low.1, low.2, low.0, b.ratio
                );
                if gap < worst.0 {
                    worst = (gap, at.clone());
                }
                assert!(gap >= 0.0, "{at}");
            }
        }
    }
    println!(
        "{pairs} (ZMP, twist) pairs; smallest support ratio minus its cell's bound {:+.2e} ({})",
        worst.0, worst.1
    );
}

/// Step 1's premise on every shipped table: each stored node, as the lookup reads it, is at or
/// above the exact face gauge at its node (main grid and rim parts).
#[test]
fn every_shipped_node_is_at_or_above_the_exact_gauge() {
    for (name, table) in [
        ("CIRCLE", tables::CIRCLE),
        ("RECT_PAPER", tables::RECT_PAPER),
        ("CHAMFERED_RECT", tables::CHAMFERED_RECT),
        ("SHOE_HEXAGON", tables::SHOE_HEXAGON),
    ] {
        let model = ExactSurface::new(&table).unwrap();
        let c = check_nodes(&table, &model);
        println!(
            "{name}: {} nodes, smallest margin {:.2e}",
            c.nodes, c.min_margin
        );
        assert!(c.passed(), "{name}: {c:?}");
        // Scaled down by twice its smallest margin the main grid fails: the check sees what the
        // lookup reads. (A smaller scaling can pass: the node check is a premise of the
        // argument, not an integrity check of the file.)
        let main = Table { rim: &[], ..table };
        let k = (1.0 - 2.0 * check_nodes(&main, &model).min_margin) as f32;
        let low: Vec<u16> = table
            .values
            .iter()
            .map(|&v| (v as f32 * k) as u16)
            .collect();
        let low = Table {
            values: &low,
            ..main
        };
        assert!(!check_nodes(&low, &model).passed(), "{name}");
    }
}

/// A random convex polygon of `n` vertices (m): on an ellipse of semi-axes 5–15 cm and 3–8 cm,
/// turned by a random angle, at sorted random angles at least 0.15 rad apart, shifted so that
/// the origin is a random interior point (a random convex combination of the vertices).
fn random_polygon(rng: &mut XorShift, n: usize) -> Sole {
    loop {
        let (a, b, turn) = (
            rng.range(0.05, 0.15),
            rng.range(0.03, 0.08),
            rng.range(0.0, std::f64::consts::TAU),
        );
        let mut angles: Vec<f64> = (0..n)
            .map(|_| rng.range(0.0, std::f64::consts::TAU))
            .collect();
        angles.sort_by(f64::total_cmp);
        let gaps_ok = (0..n).all(|i| {
            let next = if i + 1 < n {
                angles[i + 1]
            } else {
                angles[0] + std::f64::consts::TAU
            };
            next - angles[i] >= 0.15
        });
        if !gaps_ok {
            continue;
        }
        let (s, c) = turn.sin_cos();
        let v: Vec<[f64; 2]> = angles
            .iter()
            .map(|t| {
                let (x, y) = (a * t.cos(), b * t.sin());
                [c * x - s * y, s * x + c * y]
            })
            .collect();
        let w: Vec<f64> = (0..n).map(|_| rng.unit() + 0.05).collect();
        let sum: f64 = w.iter().sum();
        let o = v.iter().zip(&w).fold([0.0, 0.0], |o, (p, wi)| {
            [o[0] + p[0] * wi / sum, o[1] + p[1] * wi / sum]
        });
        let shifted: Vec<[f64; 2]> = v.iter().map(|p| [p[0] - o[0], p[1] - o[1]]).collect();
        if let Ok(sole) = Sole::polygon(&shifted) {
            return sole;
        }
    }
}

fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `loads` seeded random loads of the built table against the exact model (other loads than
/// the build's own validation).
fn check(owned: &OwnedTable, loads: u64, seed: u64) -> Report {
    let table = owned.table();
    let model = ExactSurface::new(&table).unwrap();
    validate(&table, &model, loads, seed, &Threads(threads()))
}

/// The cause of the issue's under-report, on the shipped hexagon: the lookup sends the origin
/// to chain position 0 whatever the chain position of the check point, so the check points at
/// gauge 0 never read the gauge-0 nodes at other chain positions; a lookup a millimetre from
/// the origin does. A node there lowered (as node refinement may do) changes nothing the
/// check grid sees at the origin and lowers every lookup near it along that chain position.
#[test]
fn the_check_points_at_the_origin_see_only_chain_position_zero() {
    let hex = tables::SHOE_HEXAGON;
    let [_, n1, nd] = hex.dims();
    let per = 3 * nd * nd;
    // The chain node at the forefoot vertex (chain position 2).
    let k = (0..n1).find(|&i| hex.zmp[1].node(i) == 2.0).unwrap();
    let mut lowered = hex.values.to_vec();
    for v in &mut lowered[k * per..(k + 1) * per] {
        *v = (*v as f32 * 0.9) as u16;
    }
    let lowered: &'static [u16] = Box::leak(lowered.into_boxed_slice());
    let low = Table {
        values: lowered,
        ..hex
    };
    assert_eq!(hex.outline.locate([0.0, 0.0]), [0.0, 0.0]);
    let vertex = hex.outline.position([1.0, 2.0]);
    let near = [(1e-3 * vertex[0]) as f32, (1e-3 * vertex[1]) as f32];
    assert!((hex.outline.locate(near)[1] - 2.0).abs() < 1e-4);
    let mut rng = XorShift::new(7);
    for _ in 0..200 {
        let (th, a) = (rng.range(0.0, 6.3), rng.range(-1.0, 1.0));
        let s = (1.0 - a * a).sqrt();
        let (f, mz) = (
            [(s * th.cos()) as f32, (s * th.sin()) as f32],
            a as f32 * 0.3,
        );
        // At the origin (every gauge-0 check point enters here): the same answer.
        assert_eq!(
            hex.utilization([0.0, 0.0], f, mz),
            low.utilization([0.0, 0.0], f, mz)
        );
        // A millimetre from it, towards the vertex: about 10 % lower.
        let (u, ul) = (
            hex.utilization(near, f, mz).unwrap(),
            low.utilization(near, f, mz).unwrap(),
        );
        assert!(ul < 0.91 * u && ul > 0.89 * u, "{u} {ul}");
    }
}

/// The generator's answer: a polygon table's gauge-0 row is one value per direction node (the
/// largest of the row), in every shipped polygon table and every table built at run time.
fn origin_row_is_one_value(t: &Table) -> bool {
    let [_, n1, nd] = t.dims();
    let per = 3 * nd * nd;
    (0..per).all(|d| (0..n1).all(|i| t.values[i * per + d] == t.values[d]))
}

#[test]
fn shipped_polygon_tables_have_one_value_at_the_origin() {
    for t in [tables::SHOE_HEXAGON, tables::CHAMFERED_RECT] {
        assert!(matches!(t.shape, TableShape::Polygon { .. }));
        assert!(origin_row_is_one_value(&t));
    }
}

/// The exact model's loads within 5 mm of the origin of the issue's pentagon, through the
/// firmware's lookup bound to the sole (N, N·m, `f32`), as the issue measured them.
fn below_near_origin(owned: &OwnedTable, sole: Sole, n: usize, seed: u64) -> (usize, f64) {
    let table = owned.table();
    let limit = soleguard::LimitTable::for_sole(&table, sole).unwrap();
    let mut rng = XorShift::new(seed);
    let (mut below, mut worst) = (0, f64::INFINITY);
    for _ in 0..n {
        let (r, th) = (0.005 * rng.unit().sqrt(), rng.range(0.0, 6.3));
        let z = [(r * th.cos()) as f32, (r * th.sin()) as f32];
        let zmp = [z[0] as f64, z[1] as f64];
        let fz = rng.range(50.0, 1000.0) as f32;
        let c = Contact::new(sole, 1.0, fz as f64, zmp, PressureLaw::Clipped).unwrap();
        let rho = 0.18 * (std::f64::consts::FRAC_PI_2 * rng.unit()).tan();
        let a = rng.range(0.0, 6.3);
        let spin = if rng.unit() < 0.5 {
            Spin::Ccw
        } else {
            Spin::Cw
        };
        let w = c.friction_at_cor([zmp[0] + rho * a.cos(), zmp[1] + rho * a.sin()], spin);
        let m = rng.range(0.5, 1.5);
        let wf = [(w.fx * m) as f32, (w.fy * m) as f32, (w.mz * m) as f32];
        let ue = c
            .utilization([wf[0] as f64, wf[1] as f64], wf[2] as f64)
            .unwrap();
        let ut = limit.utilization(z, [wf[0], wf[1]], wf[2], fz).unwrap() as f64;
        let rel = (ut - ue) / ue;
        if rel < -1e-6 {
            below += 1;
        }
        worst = worst.min(rel);
    }
    (below, worst)
}

/// The issue's pentagon and random convex polygons (3–16 vertices, origin anywhere inside,
/// seeded) on the coarse grid: each built table passed its own validation before it was
/// returned, its origin row is one value, and other seeded loads (a fifth of them within 3 %
/// of the way to the edge of the origin) and the issue's 5 mm loads find none below exact.
#[test]
fn the_issue_pentagon_and_random_polygons_are_never_below_exact() {
    let mut rng = XorShift::new(20_261_222);
    let soles = [pentagon(), random_polygon(&mut rng, 4)];
    let mut refused = 0;
    for (i, sole) in soles.into_iter().enumerate() {
        let t0 = Instant::now();
        let owned = match build_polygon_on(sole, &coarse(sole), &coarse_budget()) {
            Ok(o) => o,
            // Refused (never used), with what failed: counted, and a failure of this test.
            Err(e) => {
                println!("polygon {i} {:?}: refused: {e}", sole.vertices());
                refused += 1;
                continue;
            }
        };
        let built = t0.elapsed().as_secs_f64();
        assert!(owned.validation.report.passed());
        assert!(origin_row_is_one_value(&owned.table()));
        let t1 = Instant::now();
        let v = check(&owned, 20_000, 100 + i as u64);
        println!(
            "polygon {i} ({} vertices): build {built:.1} s (attempt {}), 20 000 loads {:.1} s: {} below, {} near the origin, {} in the rim band, worst {:+.2e}",
            sole.vertices().unwrap().len(),
            owned.validation.attempt + 1,
            t1.elapsed().as_secs_f64(),
            v.below,
            v.origin_loads,
            v.rim_loads,
            v.worst.relative
        );
        assert!(v.origin_loads >= 3_000 && v.rim_loads >= 6_000, "{v:?}");
        assert_eq!(v.below, 0, "polygon {i}: {v:?}");
        assert_eq!(v.unanswered, 0, "polygon {i}: {v:?}");
        assert!(v.model_unanswered <= v.loads / 50, "{v:?}");
        if i == 0 {
            let (below, worst) = below_near_origin(&owned, sole, 10_000, 5);
            assert_eq!(below, 0, "the issue's loads: worst {worst:e}");
            // The issue's replayed sample (ground frame, about the sole centre): the exact
            // model slips (u 1.0015 at μ 0.6), the run-time table said 0.998.
            let (f, fz, m) = (
                [-118.336465, -94.466557],
                333.030543,
                [-0.00606833, -0.11390178, 5.35193134],
            );
            let zmp = [-m[1] / fz, m[0] / fz];
            let z = [zmp[0] as f32, zmp[1] as f32];
            let c = Contact::new(
                sole,
                1.0,
                fz,
                [z[0] as f64, z[1] as f64],
                PressureLaw::Clipped,
            )
            .unwrap();
            let wf = [f[0] as f32, f[1] as f32, m[2] as f32];
            let ue = c
                .utilization([wf[0] as f64, wf[1] as f64], wf[2] as f64)
                .unwrap();
            let table = owned.table();
            let limit = soleguard::LimitTable::for_sole(&table, sole).unwrap();
            let ut = limit
                .utilization(z, [wf[0], wf[1]], wf[2], fz as f32)
                .unwrap() as f64;
            println!("the issue's sample: u_table {ut} u_exact {ue} (μ = 1)");
            assert!(ue / 0.6 > 1.0 && ut >= ue * (1.0 - 1e-6), "{ut} {ue}");
        }
    }
    assert_eq!(refused, 0);
}

/// A table that fails its validation is not returned: a validation that always finds a load
/// below exact makes the loop build `attempts` times (the shipped setting is one), then refuse,
/// naming the worst load.
#[test]
fn a_table_below_exact_is_rebuilt_then_refused() {
    use soleguard_gen::validate::{Load, Refusal, build_validated};
    let mut builds = Vec::new();
    let bad = Report {
        loads: 10,
        below: 1,
        worst: Load {
            zmp: [0.01, 0.0],
            region: Region::Origin,
            u_table: 0.99,
            u_exact: 1.0,
            relative: -0.01,
            ..Load::default()
        },
        ..Report::EMPTY
    };
    let r = build_validated(
        3,
        |attempt| {
            builds.push(attempt);
            Ok::<u32, std::convert::Infallible>(attempt)
        },
        |_| bad,
    );
    assert_eq!(builds, [0, 1, 2]);
    let Err(e @ Refusal::Below { attempts: 3, .. }) = r else {
        panic!("{r:?}");
    };
    let text = e.to_string();
    assert!(
        text.contains("1 of 10") && text.contains("ZMP (0.01, 0)"),
        "{text}"
    );
    // The second attempt passes: its table is returned, the attempt noted.
    let good = Report {
        loads: 10,
        ..Report::EMPTY
    };
    let (t, v) = build_validated(3, Ok::<u32, std::convert::Infallible>, |&t| {
        if t == 0 { bad } else { good }
    })
    .unwrap();
    assert_eq!((t, v.attempt), (1, 1));
}

/// The big set of the issue, as much of it as asked (see the module docs); prints one line per
/// polygon and fails on any load below exact.
#[test]
#[ignore]
fn big_set_of_random_polygons() {
    let env = |k: &str, d: u64| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let (polygons, loads) = (
        env("SOLEGUARD_POLYGONS", 100),
        env("SOLEGUARD_LOADS", 1_000_000),
    );
    let runtime = std::env::var("SOLEGUARD_GRID").is_ok_and(|g| g == "runtime");
    let mut rng = XorShift::new(env("SOLEGUARD_SEED", 20_261_223));
    let mut failures = 0;
    for i in 0..=polygons {
        let sole = if i == 0 {
            pentagon()
        } else {
            let n = 3 + (rng.next_u64() % 14) as usize;
            random_polygon(&mut rng, n)
        };
        let t0 = Instant::now();
        let built = if runtime {
            build_for(sole, &runtime_budget())
        } else {
            build_polygon_on(sole, &coarse(sole), &coarse_budget())
        };
        let secs = t0.elapsed().as_secs_f64();
        let owned = match built {
            Ok(o) => o,
            Err(e) => {
                println!(
                    "polygon {i} {:?}: refused after {secs:.1} s: {e}",
                    sole.vertices()
                );
                continue;
            }
        };
        let t1 = Instant::now();
        let v = check(&owned, loads, 1_000 + i);
        failures += v.below + v.unanswered;
        println!(
            "polygon {i} ({} vertices): build {secs:.1} s attempt {}, {} loads in {:.1} s: {} below, {} unanswered, {} model-unanswered, {} near origin, {} rim band, worst {:+.3e} at {:?}; vertices {:?}",
            sole.vertices().unwrap().len(),
            owned.validation.attempt + 1,
            v.loads,
            t1.elapsed().as_secs_f64(),
            v.below,
            v.unanswered,
            v.model_unanswered,
            v.origin_loads,
            v.rim_loads,
            v.worst.relative,
            v.worst,
            sole.vertices().unwrap()
        );
        let _ = ORIGIN_BAND;
    }
    assert_eq!(failures, 0);
}
