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

/// Rectangle stand-in: `g = √(qᵀ A(p) q) + 0.1 √(fx² + c²)`, `c = τ / s(p)`.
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
    fn gauge(&self, f: [f64; 2], mz: f64) -> f64 {
        let [px, py] = self.p;
        let tau = mz - (px * f[1] - py * f[0]);
        let c = tau / self.s;
        let a = 1.0 + 0.2 * px * px;
        let quad =
            f[0] * f[0] + a * f[1] * f[1] + c * c + 0.3 * px * f[1] * c + 0.3 * py * f[0] * c;
        quad.sqrt() + 0.1 * (f[0] * f[0] + c * c).sqrt()
    }
}
impl LoadedSurface for RectLoaded {
    fn rotation_moment(&self) -> Option<f64> {
        Some(self.s / 1.1)
    }
    fn utilization(&self, f: [f64; 2], mz: f64) -> Option<f64> {
        Some(self.gauge(f, mz))
    }
    fn sweep(&self, n: usize, f: &mut dyn FnMut([f64; 3])) {
        sweep_dirs(n, self.p, self.s, &|a, b| self.gauge(a, b), f)
    }
}

/// Circle stand-in: rotation invariant, `g = √(|f|² + c² + 0.4 (p×f) c) + 0.1 √((p·f)² + c²)`.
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
        let dot = px * f[0] + py * f[1];
        let c = (mz - cross) / self.s;
        (f[0] * f[0] + f[1] * f[1] + c * c + 0.4 * cross * c).sqrt()
            + 0.1 * (dot * dot + c * c).sqrt()
    }
}
impl LoadedSurface for CircleLoaded {
    fn rotation_moment(&self) -> Option<f64> {
        Some(self.s / 1.1)
    }
    fn utilization(&self, f: [f64; 2], mz: f64) -> Option<f64> {
        Some(self.gauge(f, mz))
    }
    fn sweep(&self, n: usize, f: &mut dyn FnMut([f64; 3])) {
        sweep_dirs(n, self.p, self.s, &|a, b| self.gauge(a, b), f)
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
    let mut ranges = vec![(0.0, 0.0); sz.cells];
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
            ranges: &mut ranges,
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
    let budget = Budget::default();
    let (o, cert) = run(&geometry, &model, &budget);
    let cert = cert.expect("stand-in table within budget");
    assert!(cert.min_error >= 0.0, "{cert:?}");
    assert!(
        cert.max_error <= 0.01 && cert.p99_error <= cert.max_error + 1e-4,
        "{cert:?}"
    );
    assert!(cert.raw_band > 0.0);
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
    // Certified at the check points; between them the guard band still holds to a small slack.
    assert!(worst_low > -1e-3, "under-report {worst_low}");
    assert!(worst_high <= 0.01, "over-report {worst_high}");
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
    let (o, cert) = run(&geometry, &CircleStandIn, &Budget::default());
    let cert = cert.expect("stand-in table within budget");
    assert!(cert.min_error >= 0.0 && cert.max_error <= 0.01, "{cert:?}");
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
    assert!(worst_low > -1e-3, "relative under-report {worst_low}");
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
    let (o, cert) = run(&geometry, &CircleStandIn, &Budget::default());
    let cert = cert.unwrap();
    let t = Table {
        rotation: &o.rotation,
        value_scale: cert.value_scale,
        values: &o.values,
        ..geometry
    };
    // At a ZMP node on +x and a direction node on face 0 the lookup returns |q| · raw · scale.
    let (i0, j0, j1) = (2, 1, 4);
    let z = t.zmp[0].node(i0);
    let rot = t.rotation_inv_interp([z, 0.0]).unwrap();
    let (x, y) = (t.direction.node(j0), t.direction.node(j1));
    let q = [1.0f32, x, y];
    let tau = y / rot;
    let mz = tau + z * x;
    let u = t.utilization([z, 0.0], [1.0, x], mz).unwrap();
    let expect = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt()
        * o.values[t.index(i0, 0, 0, j0, j1)] as f32
        * cert.value_scale;
    assert!((u - expect).abs() < 1e-5 * expect, "{u} vs {expect}");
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
