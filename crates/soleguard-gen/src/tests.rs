//! The pipeline on stand-in analytic limit surfaces (convex, centrally symmetric, with the
//! sole's mirror or rotation symmetry) whose gauge is known in closed form.

use super::builder::{Budget, Buffers, BuildError, Sequential, Sizes, build};
use super::grid::{Axis, Segment};
use super::outline::Outline;
use super::surface::{LimitSurface, LoadedSurface};
use super::table::{Table, TableShape};
extern crate std;
use std::vec;
use std::vec::Vec;

/// The ellipsoid `{w : wᵀ B w ≤ 1}`: its gauge, and its support point (maximiser of `w · t`),
/// `B⁻¹ t / √(tᵀ B⁻¹ t)`.
fn ellipsoid_support(b: [[f64; 3]; 3], t: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(b);
    // Cramer's rule for B x = t.
    let mut x = [0.0; 3];
    for (i, xi) in x.iter_mut().enumerate() {
        let mut m = b;
        for r in 0..3 {
            m[r][i] = t[r];
        }
        *xi = det(m) / d;
    }
    let n = (x[0] * t[0] + x[1] * t[1] + x[2] * t[2]).sqrt();
    (n > 0.0 && n.is_finite()).then(|| [x[0] / n, x[1] / n, x[2] / n])
}

/// `Mᵀ A M` for the map `M` from `(fx, fy, mz about o)` to `q = (fx, fy, τ/s)` at ZMP `p`.
fn pulled_back(a: [[f64; 3]; 3], p: [f64; 2], s: f64) -> [[f64; 3]; 3] {
    let m = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [p[1] / s, -p[0] / s, 1.0 / s],
    ];
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, o) in row.iter_mut().enumerate() {
            for k in 0..3 {
                for l in 0..3 {
                    *o += m[k][i] * a[k][l] * m[l][j];
                }
            }
        }
    }
    out
}

/// Rectangle stand-in: the ellipsoid `g = √(qᵀ A(p) q)`, `q = (fx, fy, τ / s(p))`.
struct RectStandIn {
    aspect: f64,
}
struct RectLoaded {
    p: [f64; 2],
    s: f64,
}
impl LimitSurface for RectStandIn {
    type Loaded = RectLoaded;
    fn load(&self, p: [f64; 2]) -> Option<RectLoaded> {
        let r2 = p[0] * p[0] + (p[1] / self.aspect).powi(2);
        Some(RectLoaded {
            p,
            s: 0.4 * (1.0 - 0.3 * r2),
        })
    }
}
impl RectLoaded {
    fn form(&self) -> [[f64; 3]; 3] {
        let [px, py] = self.p;
        let a = 1.0 + 0.2 * px * px;
        [
            [1.0, 0.0, 0.15 * py],
            [0.0, a, 0.15 * px],
            [0.15 * py, 0.15 * px, 1.0],
        ]
    }
    fn gauge(&self, f: [f64; 2], mz: f64) -> f64 {
        let [px, py] = self.p;
        let tau = mz - (px * f[1] - py * f[0]);
        let c = tau / self.s;
        let a = 1.0 + 0.2 * px * px;
        let quad =
            f[0] * f[0] + a * f[1] * f[1] + c * c + 0.3 * px * f[1] * c + 0.3 * py * f[0] * c;
        quad.sqrt()
    }
}
impl LoadedSurface for RectLoaded {
    fn rotation_moment(&self) -> Option<f64> {
        Some(self.gauge([0.0, 0.0], 1.0).recip())
    }
    fn utilization(&self, f: [f64; 2], mz: f64) -> Option<f64> {
        Some(self.gauge(f, mz))
    }
    fn sweep(&self, n: usize, f: &mut dyn FnMut([f64; 3])) {
        sweep_dirs(n, self.p, self.s, &|a, b| self.gauge(a, b), f)
    }
    fn support_point(&self, t: [f64; 3]) -> Option<[f64; 3]> {
        ellipsoid_support(pulled_back(self.form(), self.p, self.s), t)
    }
}

/// Circle stand-in: rotation invariant, the ellipsoid `g = √(|f|² + c² + 0.4 (p×f) c)`.
struct CircleStandIn;
struct CircleLoaded {
    p: [f64; 2],
    s: f64,
}
impl LimitSurface for CircleStandIn {
    type Loaded = CircleLoaded;
    fn load(&self, p: [f64; 2]) -> Option<CircleLoaded> {
        let r2 = p[0] * p[0] + p[1] * p[1];
        Some(CircleLoaded {
            p,
            s: 0.6 * (1.0 - 0.5 * r2),
        })
    }
}
impl CircleLoaded {
    fn gauge(&self, f: [f64; 2], mz: f64) -> f64 {
        let [px, py] = self.p;
        let cross = px * f[1] - py * f[0];
        let c = (mz - cross) / self.s;
        (f[0] * f[0] + f[1] * f[1] + c * c + 0.4 * cross * c).sqrt()
    }
}
impl LoadedSurface for CircleLoaded {
    fn rotation_moment(&self) -> Option<f64> {
        Some(self.gauge([0.0, 0.0], 1.0).recip())
    }
    fn utilization(&self, f: [f64; 2], mz: f64) -> Option<f64> {
        Some(self.gauge(f, mz))
    }
    fn sweep(&self, n: usize, f: &mut dyn FnMut([f64; 3])) {
        sweep_dirs(n, self.p, self.s, &|a, b| self.gauge(a, b), f)
    }
    fn support_point(&self, t: [f64; 3]) -> Option<[f64; 3]> {
        // In (fx, fy, c): |f|² + c² + 0.4 (px fy − py fx) c, then pulled back to (fx, fy, mz).
        let [px, py] = self.p;
        let a = [
            [1.0, 0.0, -0.2 * py],
            [0.0, 1.0, 0.2 * px],
            [-0.2 * py, 0.2 * px, 1.0],
        ];
        ellipsoid_support(pulled_back(a, self.p, self.s), t)
    }
}

/// Lat-long directions of `(fx, fy, c)`, `c = τ / s`, scaled onto the surface.
fn sweep_dirs(
    n: usize,
    p: [f64; 2],
    s: f64,
    gauge: &dyn Fn([f64; 2], f64) -> f64,
    f: &mut dyn FnMut([f64; 3]),
) {
    for i in 0..2 * n {
        let lat = core::f64::consts::PI * ((i as f64 + 0.5) / (2 * n) as f64 - 0.5);
        for j in 0..2 * n {
            let lon = core::f64::consts::PI * (j as f64 + 0.5) / n as f64;
            let q = [lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin()];
            let mz = q[2] * s + p[0] * q[1] - p[1] * q[0];
            let g = gauge([q[0], q[1]], mz);
            f([q[0] / g, q[1] / g, mz / g]);
        }
    }
}

struct Owned {
    rotation: Vec<f32>,
    values: Vec<u16>,
}

fn run<S: LimitSurface>(
    geometry: &Table,
    model: &S,
    budget: &Budget,
) -> (Owned, Result<super::builder::Certificate, BuildError>) {
    let sz = Sizes::of(geometry, budget.sub);
    let mut o = Owned {
        rotation: vec![0.0; sz.rotation],
        values: vec![0; sz.values],
    };
    let mut nodes = vec![0.0; sz.values];
    let mut samples = vec![[0.0; 4]; sz.checks];
    let mut errors = vec![0.0; sz.checks];
    let mut bounds = vec![crate::zmp_bound::CellBound::NONE; sz.zmp_cells];
    let r = build(
        geometry,
        model,
        budget,
        Buffers {
            rotation: &mut o.rotation,
            values: &mut o.values,
            nodes: &mut nodes,
            samples: &mut samples,
            errors: &mut errors,
            bounds: &mut bounds,
        },
        &Sequential,
    );
    (o, r)
}

/// Deterministic pseudo-random numbers in `[0, 1)`.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sym(&mut self) -> f64 {
        2.0 * self.next() - 1.0
    }
}

const RECT_X: [Segment; 2] = [Segment::new(0.0, 0.6, 3), Segment::new(0.6, 0.95, 3)];
const RECT_Y: [Segment; 1] = [Segment::new(0.0, 0.95, 5)];
const DIR: [Segment; 1] = [Segment::new(-1.0, 1.0, 10)];
const CIRC_R: [Segment; 1] = [Segment::new(0.0, 0.95, 6)];

/// The stand-ins' budget: 10 direction cells per face axis leave about 2 % at `u = 2` (chords
/// of the curved gauge on each face).
const STAND_IN_BUDGET: Budget = Budget {
    max_error: 0.06,
    u_max: 2.0,
    sub: 4,
    sweep: 2,
    accurate_to: 1.0,
    beyond_max_error: 0.0,
    bound: crate::zmp_bound::ZmpBoundGrid {
        zmp_sub: 4,
        twist_cells: 6,
        max_depth: 4,
        tolerance: 2e-4,
    },
};

#[test]
fn rectangle_stand_in_certifies_and_never_under_reports() {
    let aspect = 0.68f32;
    let geometry = Table {
        shape: TableShape::Rectangle { aspect },
        zmp: [Axis::new(&RECT_X), Axis::new(&RECT_Y)],
        direction: Axis::new(&DIR),
        rotation_sub: 5,
        rotation: &[],
        value_scale: 1.0,
        values: &[],
        rim: &[],
        outline: Outline::NONE,
    };
    let model = RectStandIn {
        aspect: aspect as f64,
    };
    let budget = STAND_IN_BUDGET;
    let (o, cert) = run(&geometry, &model, &budget);
    let cert = cert.expect("stand-in table within budget");
    assert!(cert.min_error >= 0.0, "{cert:?}");
    assert!(
        cert.max_error <= budget.max_error && cert.p99_error <= cert.max_error + 1e-4,
        "{cert:?}"
    );
    // The ZMP cells' bound raised nodes (the stand-in's set is not affine in the ZMP).
    assert!(cert.zmp_ratio < 1.0 && cert.zmp_ratio > 0.9, "{cert:?}");
    let t = Table {
        rotation: &o.rotation,
        value_scale: cert.value_scale,
        values: &o.values,
        ..geometry
    };
    t.validate().unwrap();
    // Random points off the check grid, anywhere in the covered range, any quadrant, u in [0.2, 2].
    let mut rng = Lcg(7);
    let mut worst_low = 0.0f64;
    let mut worst_high = 0.0f64;
    for _ in 0..20000 {
        let z = [0.95 * rng.sym(), 0.95 * rng.sym()];
        let p = [z[0], aspect as f64 * z[1]];
        let loaded = model.load(p).unwrap();
        let w = [rng.sym(), rng.sym(), 0.3 * rng.sym()];
        let g = loaded.gauge([w[0], w[1]], w[2]);
        let scale = (0.2 + 1.8 * rng.next()) / g;
        let w = [w[0] * scale, w[1] * scale, w[2] * scale];
        let ue = loaded.gauge([w[0], w[1]], w[2]);
        let ut = t
            .utilization(
                [z[0] as f32, z[1] as f32],
                [w[0] as f32, w[1] as f32],
                w[2] as f32,
            )
            .unwrap() as f64;
        worst_low = worst_low.min(ut - ue);
        worst_high = worst_high.max(ut - ue);
    }
    // Conservative by construction, anywhere (not only at check points); over-report within
    // the certified error at u = 2.
    assert!(worst_low >= -1e-6, "under-report {worst_low}");
    assert!(worst_high <= cert.max_error, "over-report {worst_high}");
    // Beyond the grid but inside the sole (no rim parts here): the rim bound, which is at
    // least the translational utilization and grows as the yaw capacity shrinks to the edge.
    let ut = t.utilization([0.96, 0.0], [0.1, 0.0], 0.0).unwrap();
    assert!((0.1..1.0001e-1).contains(&ut), "{ut}");
    let near = t.utilization([0.0, -0.97], [0.0, 0.0], 0.01).unwrap();
    let nearer = t.utilization([0.0, -0.999], [0.0, 0.0], 0.01).unwrap();
    assert!(near > 0.0 && nearer > near, "{near} {nearer}");
    // On or outside the edge: no answer.
    assert_eq!(t.utilization([1.0001, 0.0], [0.1, 0.0], 0.0), None);
    assert_eq!(t.utilization([0.0, -1.0001], [0.1, 0.0], 0.0), None);
    // On the edge itself, within rounding: any yaw moment is an unbounded demand.
    assert_eq!(t.utilization([1.0, 0.0], [0.1, 0.0], 0.01), Some(f32::MAX));
    assert_eq!(t.utilization([1.2, 0.3], [0.1, 0.0], 0.0), None);
    assert_eq!(t.utilization([0.0, 0.0], [f32::NAN, 0.0], 0.0), None);
    assert_eq!(t.utilization([0.0, 0.0], [0.0, 0.0], 0.0), Some(0.0));
}

#[test]
fn circle_stand_in_certifies_and_is_rotation_invariant() {
    let geometry = Table {
        shape: TableShape::Circle,
        zmp: [Axis::new(&CIRC_R), Axis::POINT],
        direction: Axis::new(&DIR),
        rotation_sub: 4,
        rotation: &[],
        value_scale: 1.0,
        values: &[],
        rim: &[],
        outline: Outline::NONE,
    };
    let (o, cert) = run(&geometry, &CircleStandIn, &STAND_IN_BUDGET);
    let cert = cert.expect("stand-in table within budget");
    assert!(
        cert.min_error >= 0.0 && cert.max_error <= STAND_IN_BUDGET.max_error,
        "{cert:?}"
    );
    let t = Table {
        rotation: &o.rotation,
        value_scale: cert.value_scale,
        values: &o.values,
        ..geometry
    };
    let mut rng = Lcg(11);
    let mut worst_low = 0.0f64;
    for _ in 0..20000 {
        let (r, th) = (
            0.95 * rng.next().sqrt(),
            core::f64::consts::TAU * rng.next(),
        );
        let p = [r * th.cos(), r * th.sin()];
        let loaded = CircleStandIn.load(p).unwrap();
        let w = [rng.sym(), rng.sym(), 0.5 * rng.sym()];
        let ue = loaded.gauge([w[0], w[1]], w[2]);
        let ut = t
            .utilization(
                [p[0] as f32, p[1] as f32],
                [w[0] as f32, w[1] as f32],
                w[2] as f32,
            )
            .unwrap() as f64;
        worst_low = worst_low.min((ut - ue) / ue);
    }
    assert!(worst_low >= -1e-6, "relative under-report {worst_low}");
    // Inside the sole past the grid: the rim bound (a pure translation, moment about the ZMP
    // zero, gives the translational u); on or outside the rim: no answer.
    let diag = t.utilization([0.7, 0.7], [0.1, 0.0], -0.07).unwrap();
    assert!((0.1..1.0001e-1).contains(&diag), "{diag}");
    assert_eq!(t.utilization([0.8, 0.7], [0.1, 0.0], 0.0), None);
    let rim = t.utilization([0.97, 0.0], [0.0, 0.0], 0.01).unwrap();
    assert!(rim > 0.0 && rim.is_finite(), "{rim}");
    assert_eq!(t.utilization([0.0, 1.01], [0.1, 0.0], 0.0), None);
}

#[test]
fn impossible_budget_fails_with_the_worst_point() {
    const ONE_CELL_PAIR: [Segment; 1] = [Segment::new(-1.0, 1.0, 2)];
    let geometry = Table {
        shape: TableShape::Circle,
        zmp: [Axis::new(&CIRC_R), Axis::POINT],
        direction: Axis::new(&ONE_CELL_PAIR),
        rotation_sub: 4,
        rotation: &[],
        value_scale: 1.0,
        values: &[],
        rim: &[],
        outline: Outline::NONE,
    };
    let budget = Budget {
        max_error: 1e-4,
        ..Budget::default()
    };
    match run(&geometry, &CircleStandIn, &budget).1 {
        Err(BuildError::Budget(c)) => {
            assert!(c.max_error > 1e-4);
            assert!(c.worst.error * budget.u_max == c.max_error);
            assert!(c.worst.zmp[0] > 0.0 && c.worst.zmp[0] < 0.95);
        }
        other => panic!("expected a budget failure, got {other:?}"),
    }
}

#[test]
fn lookup_reproduces_node_values() {
    let geometry = Table {
        shape: TableShape::Circle,
        zmp: [Axis::new(&CIRC_R), Axis::POINT],
        direction: Axis::new(&DIR),
        rotation_sub: 4,
        rotation: &[],
        value_scale: 1.0,
        values: &[],
        rim: &[],
        outline: Outline::NONE,
    };
    let (o, cert) = run(&geometry, &CircleStandIn, &STAND_IN_BUDGET);
    let cert = cert.unwrap();
    let t = Table {
        rotation: &o.rotation,
        value_scale: cert.value_scale,
        values: &o.values,
        ..geometry
    };
    // At a ZMP node on +x and a direction node on face 0 the lookup returns |q_0| · raw · scale.
    let (i0, j0, j1) = (2, 1, 4);
    let z = t.zmp[0].node(i0);
    let rot = t.rotation_inv_interp([z, 0.0]).unwrap();
    let (x, y) = (t.direction.node(j0), t.direction.node(j1));
    let q = [1.0f32, x, y];
    let tau = y / rot;
    let mz = tau + z * x;
    let u = t.utilization([z, 0.0], [1.0, x], mz).unwrap();
    let expect = q[0] * o.values[t.index(i0, 0, 0, j0, j1)] as f32 * cert.value_scale;
    assert!((u - expect).abs() < 1e-5 * expect, "{u} vs {expect}");
}

/// The ZMP bound's corner weights are the lookup's: at a direction node (where the direction
/// interpolation returns the node) the lookup over a ZMP cell equals `Σ λ_i node_i`.
#[test]
fn weights_match_the_lookup() {
    let mut t = Table {
        shape: TableShape::Rectangle { aspect: 0.68 },
        zmp: [Axis::new(&RECT_X), Axis::new(&RECT_Y)],
        direction: Axis::new(&DIR),
        rotation_sub: 2,
        rotation: &[],
        value_scale: 1.0 / 64.0,
        values: &[],
        rim: &[],
        outline: Outline::NONE,
    };
    let rotation = vec![1.0f32; t.rotation_len()];
    // Node values that differ at every corner of every cell.
    let values: Vec<u16> = (0..t.values_len())
        .map(|i| 1000 + ((i * 7919) % 3001) as u16)
        .collect();
    t.rotation = &rotation;
    t.values = &values;
    let mut rng = Lcg(7);
    let (j0, j1) = (3, 6);
    let (x, y) = (t.direction.node(j0), t.direction.node(j1));
    let cc1 = t.zmp[1].cells();
    let mut checked = 0;
    for cell in 0..crate::zmp_bound::zmp_cells(&t) {
        let (c0, c1) = (cell / cc1, cell % cc1);
        let (lo0, hi0) = t.zmp[0].cell_bounds(c0);
        let (lo1, hi1) = t.zmp[1].cell_bounds(c1);
        for _ in 0..20 {
            let w = [rng.next(), rng.next()];
            let z = [
                lo0 + (hi0 - lo0) * w[0] as f32,
                lo1 + (hi1 - lo1) * w[1] as f32,
            ];
            // The fractions the lookup sees (f32 rounding of z).
            let (_, f0) = t.zmp[0].locate(z[0]).unwrap();
            let (_, f1) = t.zmp[1].locate(z[1]).unwrap();
            let lambda = crate::zmp_bound::corner_weights(true, [f0 as f64, f1 as f64]);
            let expect: f64 = (0..4)
                .map(|k| {
                    let v = values[t.index(c0 + (k & 1), c1 + (k >> 1), 0, j0, j1)];
                    lambda[k] * v as f64 / 64.0
                })
                .sum();
            // A load along the direction node (1, x, y) at ZMP z: τ about the ZMP = y (1/σ = 1).
            let mz = y + (z[0] * x - 0.68 * z[1]);
            let u = t.utilization(z, [1.0, x], mz).unwrap() as f64;
            assert!(
                (u - expect).abs() <= 1e-5 * expect,
                "cell {cell} w {w:?}: lookup {u} vs weights {expect}"
            );
            checked += 1;
        }
    }
    assert!(checked > 100);
}

#[test]
fn rectangle_rotation_grid_holding_every_check_point_is_refused() {
    // rotation_sub a multiple of check_sub: every check ZMP would sit on a 1/σ node.
    let aspect = 0.68f32;
    let geometry = Table {
        shape: TableShape::Rectangle { aspect },
        zmp: [Axis::new(&RECT_X), Axis::new(&RECT_Y)],
        direction: Axis::new(&DIR),
        rotation_sub: 4,
        rotation: &[],
        value_scale: 1.0,
        values: &[],
        rim: &[],
        outline: Outline::NONE,
    };
    let model = RectStandIn {
        aspect: aspect as f64,
    };
    let budget = Budget::default();
    assert_eq!(budget.sub, 4);
    assert_eq!(run(&geometry, &model, &budget).1, Err(BuildError::Buffer));
}

/// Builds every part of the spec `$SOLEGUARD_TRIAL_SPEC` with its budget lifted and prints what
/// each certificate measured: for tuning a spec (`cargo test -p soleguard-gen --release --lib
/// trial_spec -- --ignored --nocapture`).
#[test]
#[ignore]
fn trial_spec() {
    let Ok(path) = std::env::var("SOLEGUARD_TRIAL_SPEC") else {
        return;
    };
    let text = std::fs::read_to_string(&path).unwrap();
    let mut j = crate::spec::job(std::path::Path::new(&path), &text);
    for p in j.parts.iter_mut() {
        p.budget.max_error = 1e9;
        p.budget.beyond_max_error = p.budget.beyond_max_error.map(|_| 1e9);
        p.budget.max_bytes = usize::MAX;
    }
    let mut built = Vec::new();
    for p in &j.parts {
        let b = crate::built::build_part(&j, p, 0);
        std::println!(
            "{}: {} B, {:.1} s, max {:.4} beyond {:.4} p99 {:.4} min {:.2e} (u = 2); ZMP factor {:.4} at {:?}, checks {:?}",
            p.name,
            b.bytes,
            b.seconds,
            b.cert.max_error,
            b.cert.beyond_max_error,
            b.cert.p99_error,
            b.cert.min_error,
            1.0 / b.cert.zmp_ratio - 1.0,
            b.cert.zmp_ratio_at,
            b.cert.bound_checks
        );
        built.push(b);
    }
    let v = crate::built::validate_built(&j, &built);
    std::println!("validation: {v:?}");
}

/// Times the ZMP-cell bound of the first part of `$SOLEGUARD_TRIAL_SPEC` for a few check grids
/// (`twist_cells`, `max_depth`, `tolerance` from `$SOLEGUARD_TRIAL_GRIDS`, `;`-separated triples).
#[test]
#[ignore]
fn trial_bound_grids() {
    let Ok(path) = std::env::var("SOLEGUARD_TRIAL_SPEC") else {
        return;
    };
    let grids = std::env::var("SOLEGUARD_TRIAL_GRIDS").unwrap_or_default();
    let text = std::fs::read_to_string(&path).unwrap();
    let j = crate::spec::job(std::path::Path::new(&path), &text);
    let part: usize = std::env::var("SOLEGUARD_TRIAL_PART")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(0);
    let p = &j.parts[part];
    let g = crate::spec::geometry(&j, p);
    let model = crate::surface::ExactSurface::new(&g).unwrap();
    let mut rotation = vec![0.0f32; g.rotation_len()];
    crate::builder::Runner::chunks(
        &crate::Threads(2),
        &mut rotation,
        crate::generate::rotation_chunk(&g),
        &|k, c: &mut [f32]| crate::generate::rotation_values(&g, &model, k, c),
    )
    .unwrap();
    let t = Table {
        rotation: &rotation,
        ..g
    };
    for triple in grids.split(';').filter(|s| !s.is_empty()) {
        let v: Vec<f64> = triple
            .split(',')
            .map(|x| x.trim().parse().unwrap())
            .collect();
        let grid = crate::zmp_bound::ZmpBoundGrid {
            zmp_sub: v.get(3).map_or(4, |x| *x as usize),
            twist_cells: v[0] as usize,
            max_depth: v[1] as usize,
            tolerance: v[2],
        };
        let mut out = vec![crate::zmp_bound::CellBound::NONE; crate::zmp_bound::zmp_cells(&t)];
        let t0 = std::time::Instant::now();
        crate::zmp_bound::cell_bounds(&t, &model, &grid, &crate::Threads(2), &mut out).unwrap();
        let worst = out.iter().map(|b| b.ratio).fold(1.0f64, f64::min);
        let mean = out.iter().map(|b| 1.0 / b.ratio - 1.0).sum::<f64>() / out.len() as f64;
        let cells: usize = out.iter().map(|b| b.twist_cells).sum();
        std::println!(
            "{}: grid {grid:?}: largest factor {:.5}, mean {:.5}, {cells} twist cells, {:.1} s",
            p.name,
            1.0 / worst - 1.0,
            mean,
            t0.elapsed().as_secs_f64()
        );
        // `$SOLEGUARD_TRIAL_PROBE=N`: the N cells of smallest ratio, searched between their
        // check ZMPs (random pairs, then a climb) for a support ratio below the cell's bound.
        let probe: usize = std::env::var("SOLEGUARD_TRIAL_PROBE")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0);
        let mut order: Vec<usize> = (0..out.len()).collect();
        order.sort_by(|&a, &b| out[a].ratio.total_cmp(&out[b].ratio));
        let mut rng = Lcg(11);
        let mut gap = f64::INFINITY;
        for &c in order.iter().take(probe) {
            let two = t.zmp[1].cells() > 0;
            let ratio = |w: [f64; 2], v: [f64; 3]| {
                let w = [
                    w[0].clamp(0.0, 1.0),
                    if two { w[1].clamp(0.0, 1.0) } else { 0.0 },
                ];
                crate::zmp_bound::support_ratio(&t, &model, c, w, v).unwrap_or(f64::INFINITY)
            };
            let mut low = (f64::INFINITY, [0.0; 2], [0.0; 3]);
            for _ in 0..400 {
                let (w, v) = ([rng.next(), rng.next()], [rng.sym(), rng.sym(), rng.sym()]);
                let r = ratio(w, v);
                if r < low.0 {
                    low = (r, w, v);
                }
            }
            let mut step = 0.2;
            for k in 0..400 {
                let w = [
                    low.1[0] + step * (rng.next() - 0.5),
                    low.1[1] + step * (rng.next() - 0.5),
                ];
                let v = low.2.map(|x| x + step * (rng.next() - 0.5));
                let r = ratio(w, v);
                if r < low.0 {
                    low = (r, w, v);
                }
                if k % 50 == 49 {
                    step *= 0.5;
                }
            }
            gap = gap.min(low.0 - out[c].ratio);
            std::println!(
                "  cell {c}: bound {:.6}, lowest found {:.6} at w {:?} v {:?} (gap {:+.2e})",
                out[c].ratio,
                low.0,
                low.1,
                low.2,
                low.0 - out[c].ratio
            );
        }
        if probe > 0 {
            std::println!("  smallest gap over {probe} cells: {gap:+.2e}");
        }
    }
}
