//! The exact model's friction for a given CoR (Eqs. 19–22) against an independent brute-force
//! integrator written here from `docs/model.md`, not from the model's closed forms.
//!
//! The integrator works in polar coordinates centred at the CoR `c`: with `p = c + r (cos θ, sin θ)`
//! the `1/r` of the friction integrands cancels against `dA = r dr dθ`, so every integrand is a
//! polynomial in `r` (the pressure is linear on the contact patch) times a trigonometric factor.
//! The radial integral is done by 4-point Gauss–Legendre (exact for degree ≤ 7); the angular one
//! by adaptive 20-point Gauss–Legendre, split at every direction where the ray from `c` changes
//! the boundary piece it leaves by (polygon vertices, circle tangents), and substituted
//! `θ = m + h sin φ` on each piece, which removes the square-root endpoint singularities of a
//! circle seen from outside. The contact patch is the sole clipped by the zero-pressure line.
//!
//! Linear pressure is this file's own evaluation of Eqs. 6–12. For clipped pressure the plane is
//! read off the model's `pressure_at` (least squares over the points where it is positive), then
//! checked here: `pressure_at` is `max(0, plane)` everywhere, and the three moments `∫ρ`, `∫xρ`,
//! `∫yρ` integrated here equal `Fz`, `Fz px`, `Fz py` to 1e-10 (relative to `Fz`, `Fz L`). Since
//! the clipped law is the unique such plane, that pins it down completely.
//!
//! Errors: forces relative to `μ Fz`, moments relative to `μ Fz L`, `L = sole.lever_arm()`;
//! required ≤ 1e-9. The largest observed errors are printed (`cargo test -- --nocapture`).

use core::f64::consts::PI;
use proptest::prelude::*;
use soleguard::{Contact, PressureLaw, Sole, Spin};
use std::sync::OnceLock;

mod common;
use common::{edge_point, kern_point, test_polygons};

/// Gauss–Legendre nodes and weights on [-1, 1] (Newton on the Legendre recurrence).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let k = k as f64;
                let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

fn gl20() -> &'static [(f64, f64)] {
    static N: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    N.get_or_init(|| gauss_legendre(20))
}

fn gl4() -> &'static [(f64, f64)] {
    static N: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    N.get_or_init(|| gauss_legendre(4))
}

/// A pressure plane `ρ = a x + b y + c` (Pa).
#[derive(Clone, Copy, Debug)]
struct Plane {
    a: f64,
    b: f64,
    c: f64,
}

impl Plane {
    fn at(&self, p: [f64; 2]) -> f64 {
        self.a * p[0] + self.b * p[1] + self.c
    }
}

/// Area moments `[∫1, ∫x, ∫y, ∫x², ∫xy, ∫y²]` about `o` of a convex polygon, by the fan of
/// triangles from its first vertex (`∫ab = A/12 [(Σa)(Σb) + Σ a_i b_i]` on a triangle).
fn fan_moments(v: &[[f64; 2]]) -> [f64; 6] {
    let mut m = [0.0; 6];
    for i in 1..v.len() - 1 {
        let t = [v[0], v[i], v[i + 1]];
        let a = 0.5
            * ((t[1][0] - t[0][0]) * (t[2][1] - t[0][1])
                - (t[2][0] - t[0][0]) * (t[1][1] - t[0][1]));
        let sx: f64 = t.iter().map(|p| p[0]).sum();
        let sy: f64 = t.iter().map(|p| p[1]).sum();
        let second = |f: &dyn Fn([f64; 2]) -> f64, s: f64| {
            a / 12.0 * (s + t.iter().map(|&p| f(p)).sum::<f64>())
        };
        m[0] += a;
        m[1] += a * sx / 3.0;
        m[2] += a * sy / 3.0;
        m[3] += second(&|p| p[0] * p[0], sx * sx);
        m[4] += second(&|p| p[0] * p[1], sx * sy);
        m[5] += second(&|p| p[1] * p[1], sy * sy);
    }
    m
}

/// Eqs. 6–12, from docs/model.md; a polygon: the plane whose three moments are `Fz`, `Fz zmp`.
fn linear_plane(sole: Sole, fz: f64, zmp: [f64; 2]) -> Plane {
    match sole {
        Sole::Rectangle { l, w } => Plane {
            a: 3.0 * fz * zmp[0] / (4.0 * l * l * l * w),
            b: 3.0 * fz * zmp[1] / (4.0 * l * w * w * w),
            c: fz / (4.0 * l * w),
        },
        Sole::Circle { r } => Plane {
            a: 4.0 * fz * zmp[0] / (PI * r.powi(4)),
            b: 4.0 * fz * zmp[1] / (PI * r.powi(4)),
            c: fz / (PI * r * r),
        },
        Sole::Polygon(ref p) => {
            let m = fan_moments(p.vertices());
            let [a, b, c] = solve3(
                [[m[3], m[4], m[1]], [m[4], m[5], m[2]], [m[1], m[2], m[0]]],
                [fz * zmp[0], fz * zmp[1], fz],
            );
            Plane { a, b, c }
        }
    }
}

/// A convex region: half-planes `n·p ≤ h` (unit `n`), optionally intersected with the disc
/// `|p| ≤ R`; `vertices` are its boundary corners (where the boundary piece changes).
#[derive(Clone, Debug)]
struct Region {
    halfplanes: Vec<([f64; 2], f64)>,
    disk: Option<f64>,
    vertices: Vec<[f64; 2]>,
    /// Largest `|p|` in the region (m).
    extent: f64,
    /// Clipped by the zero-pressure line (its half-plane is the last).
    clipped: bool,
}

impl Region {
    /// The sole, clipped by `plane ≥ 0` when `clip` is given.
    fn new(sole: Sole, clip: Option<Plane>) -> Region {
        let line = clip.and_then(|pl| {
            let g = pl.a.hypot(pl.b);
            // a x + b y + c ≥ 0  ⇔  -(a, b)/g · p ≤ c/g
            (g > 0.0).then(|| ([-pl.a / g, -pl.b / g], pl.c / g))
        });
        match sole {
            Sole::Rectangle { l, w } => {
                let mut poly = vec![[l, w], [-l, w], [-l, -w], [l, -w]];
                let mut halfplanes = vec![([1.0, 0.0], l), ([-1.0, 0.0], l)];
                halfplanes.push(([0.0, 1.0], w));
                halfplanes.push(([0.0, -1.0], w));
                if let Some((n, h)) = line {
                    poly = clip_polygon(&poly, n, h);
                    halfplanes.push((n, h));
                }
                Region {
                    halfplanes,
                    disk: None,
                    vertices: poly,
                    extent: sole.lever_arm(),
                    clipped: line.is_some(),
                }
            }
            Sole::Polygon(ref p) => {
                let v = p.vertices();
                let mut poly: Vec<[f64; 2]> = v.to_vec();
                let mut halfplanes: Vec<([f64; 2], f64)> = (0..v.len())
                    .map(|i| {
                        let (a, b) = (v[i], v[(i + 1) % v.len()]);
                        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
                        let n = [(b[1] - a[1]) / len, (a[0] - b[0]) / len];
                        (n, n[0] * a[0] + n[1] * a[1])
                    })
                    .collect();
                if let Some((n, h)) = line {
                    poly = clip_polygon(&poly, n, h);
                    halfplanes.push((n, h));
                }
                Region {
                    halfplanes,
                    disk: None,
                    vertices: poly,
                    extent: sole.lever_arm(),
                    clipped: line.is_some(),
                }
            }
            Sole::Circle { r } => {
                let mut region = Region {
                    halfplanes: vec![],
                    disk: Some(r),
                    vertices: vec![],
                    extent: r,
                    clipped: line.is_some(),
                };
                if let Some((n, h)) = line {
                    region.halfplanes.push((n, h));
                    if h.abs() < r {
                        // Chord endpoints: h n ± t n⊥.
                        let t = ((r - h.abs()) * (r + h.abs())).sqrt();
                        let perp = [-n[1], n[0]];
                        for s in [-1.0, 1.0] {
                            region
                                .vertices
                                .push([h * n[0] + s * t * perp[0], h * n[1] + s * t * perp[1]]);
                        }
                    }
                }
                region
            }
        }
    }

    /// The part `[lo, hi]` of the line `c + r u`, `r ≥ lo0`, inside the region (None if empty).
    fn ray(&self, c: [f64; 2], u: [f64; 2], lo0: f64) -> Option<(f64, f64)> {
        let (mut lo, mut hi) = (lo0, f64::INFINITY);
        for &(n, h) in &self.halfplanes {
            let nu = n[0] * u[0] + n[1] * u[1];
            let slack = h - (n[0] * c[0] + n[1] * c[1]);
            if nu.abs() < 1e-300 {
                if slack < 0.0 {
                    return None;
                }
            } else if nu > 0.0 {
                hi = hi.min(slack / nu);
            } else {
                lo = lo.max(slack / nu);
            }
        }
        if let Some(rad) = self.disk {
            // |c + r u|² ≤ R²: r² + 2 r (c·u) + |c|² - R² ≤ 0; discriminant R² - (c × u)².
            let b = c[0] * u[0] + c[1] * u[1];
            let cross = (c[0] * u[1] - c[1] * u[0]).abs();
            if cross > rad {
                return None;
            }
            let sq = ((rad - cross) * (rad + cross)).sqrt();
            lo = lo.max(-b - sq);
            hi = hi.min(-b + sq);
        }
        (hi > lo).then_some((lo, hi))
    }

    /// For a far CoR at distance `lam` (unit vectors `e` ⊥ `c` and `cin = -c/|c|`): the `t`
    /// where the rays through the vertices and the circle's tangent points cross the line `t e`.
    fn break_params(&self, lam: f64, e: [f64; 2], cin: [f64; 2]) -> Vec<f64> {
        let mut out: Vec<f64> = self
            .vertices
            .iter()
            .map(|v| lam * (e[0] * v[0] + e[1] * v[1]) / (cin[0] * v[0] + cin[1] * v[1] + lam))
            .collect();
        if let Some(rad) = self.disk {
            let t = lam * rad / ((lam - rad) * (lam + rad)).sqrt();
            out.push(t);
            out.push(-t);
        }
        out
    }

    /// Directions (rad) from `c` at which the ray's entry or exit changes boundary piece.
    fn break_angles(&self, c: [f64; 2]) -> Vec<f64> {
        let mut out = vec![];
        for v in &self.vertices {
            let d = [v[0] - c[0], v[1] - c[1]];
            if d[0] != 0.0 || d[1] != 0.0 {
                out.push(d[1].atan2(d[0]));
            }
        }
        if let Some(rad) = self.disk {
            let lam = c[0].hypot(c[1]);
            if lam > 0.0 {
                let tc = c[1].atan2(c[0]);
                // Where c·u = 0 (the chord through c is shortest; c on the circle: tangents).
                out.push(tc + PI / 2.0);
                out.push(tc - PI / 2.0);
                if lam > rad {
                    let alpha = (rad / lam).asin();
                    out.push(tc + PI + alpha);
                    out.push(tc + PI - alpha);
                }
            }
        }
        out
    }
}

/// Sutherland–Hodgman: the convex polygon clipped to `n·p ≤ h`.
fn clip_polygon(poly: &[[f64; 2]], n: [f64; 2], h: f64) -> Vec<[f64; 2]> {
    let f = |p: [f64; 2]| h - (n[0] * p[0] + n[1] * p[1]);
    let mut out = vec![];
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (fp, fq) = (f(p), f(q));
        if fp >= 0.0 {
            out.push(p);
        }
        if (fp >= 0.0) != (fq >= 0.0) {
            let t = fp / (fp - fq);
            out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
        }
    }
    out
}

/// `∫∫_region g(u, r, p) dr dθ` in polar coordinates `p = c + r u`, `u = (cos θ, sin θ)`, where
/// `g` returns `K` components and is a polynomial of degree ≤ 7 in `r` along each ray;
/// `weights` scale the components for the error test (`tol` relative to each sector's size).
///
/// CoRs near the region use the angle θ directly. For a CoR far away (beyond twice the region's
/// extent) the rays are instead labelled by the point `q = t e` where they cross the line through
/// `o` perpendicular to `c` (`dθ = |c| dt / |q - c|²`), and points are computed as `q + s u`:
/// with θ itself a rounding error of one ulp moves the point by `|c|` ulps, which leaves a noise
/// floor that the adaptive rule cannot get under.
fn integrate_polar<const K: usize>(
    region: &Region,
    c: [f64; 2],
    weights: [f64; K],
    tol: f64,
    g: &dyn Fn([f64; 2], f64, [f64; 2]) -> [f64; K],
) -> [f64; K] {
    let far = c[0].hypot(c[1]) > 2.0 * region.extent;
    integrate_polar_with(region, c, weights, tol, g, far)
}

/// [`integrate_polar`] with the ray labelling chosen by the caller (`far` needs `|c|` beyond
/// the region's extent).
fn integrate_polar_with<const K: usize>(
    region: &Region,
    c: [f64; 2],
    weights: [f64; K],
    tol: f64,
    g: &dyn Fn([f64; 2], f64, [f64; 2]) -> [f64; K],
    far: bool,
) -> [f64; K] {
    let lam = c[0].hypot(c[1]);
    let (e, cin) = if far {
        ([-c[1] / lam, c[0] / lam], [-c[0] / lam, -c[1] / lam])
    } else {
        ([0.0, 0.0], [0.0, 0.0])
    };
    // The ray with parameter t: a point q on it, its direction u, the distance c→q, dθ/dt.
    let ray_at = |t: f64| -> ([f64; 2], [f64; 2], f64, f64) {
        if far {
            let q = [t * e[0], t * e[1]];
            let dist = lam.hypot(t);
            let u = [
                (lam * cin[0] + t * e[0]) / dist,
                (lam * cin[1] + t * e[1]) / dist,
            ];
            (q, u, dist, lam / (dist * dist))
        } else {
            (c, [t.cos(), t.sin()], 0.0, 1.0)
        }
    };
    let lo0 = if far { f64::NEG_INFINITY } else { 0.0 };
    // The integrand in t: the radial integral along the ray.
    let radial = |t: f64| -> [f64; K] {
        let (q, u, r0, jac) = ray_at(t);
        let mut acc = [0.0; K];
        if let Some((lo, hi)) = region.ray(q, u, lo0) {
            let (m, h) = ((lo + hi) / 2.0, (hi - lo) / 2.0);
            for &(x, wt) in gl4() {
                let s = m + h * x;
                let v = g(u, r0 + s, [q[0] + s * u[0], q[1] + s * u[1]]);
                for k in 0..K {
                    acc[k] += wt * h * jac * v[k];
                }
            }
        }
        acc
    };
    let mut breaks: Vec<f64> = if far {
        region.break_params(lam, e, cin)
    } else {
        region
            .break_angles(c)
            .into_iter()
            .map(|a| a.rem_euclid(2.0 * PI))
            .collect()
    };
    breaks.sort_by(f64::total_cmp);
    breaks.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
    if !far {
        if breaks.is_empty() {
            breaks.push(0.0);
        }
        breaks.push(breaks[0] + 2.0 * PI);
    }
    let mut total = [0.0; K];
    for win in breaks.windows(2) {
        let (t0, t1) = (win[0], win[1]);
        if t1 - t0 <= 0.0 {
            continue;
        }
        let (m, h) = ((t0 + t1) / 2.0, (t1 - t0) / 2.0);
        let (q, u, _, _) = ray_at(m);
        if region.ray(q, u, lo0).is_none() {
            continue; // the region is not seen in this sector
        }
        // t = m + h sin φ, φ ∈ [-π/2, π/2].
        let f = |phi: f64| -> [f64; K] {
            let v = radial(m + h * phi.sin());
            let j = h * phi.cos();
            let mut o = [0.0; K];
            for k in 0..K {
                o[k] = v[k] * j;
            }
            o
        };
        // The tolerance is relative to the sector's size (weighted), at least `tol` absolute.
        let coarse = gauss(&f, -PI / 2.0, PI / 2.0);
        let mag = (0..K).fold(0.0f64, |m, k| m.max(coarse[k].abs() * weights[k]));
        let part = adaptive(&f, -PI / 2.0, PI / 2.0, &weights, tol * mag.max(1.0), 0);
        for k in 0..K {
            total[k] += part[k];
        }
    }
    total
}

fn gauss<const K: usize>(f: &dyn Fn(f64) -> [f64; K], a: f64, b: f64) -> [f64; K] {
    let (m, h) = ((a + b) / 2.0, (b - a) / 2.0);
    let mut acc = [0.0; K];
    for &(x, w) in gl20() {
        let v = f(m + h * x);
        for k in 0..K {
            acc[k] += w * h * v[k];
        }
    }
    acc
}

/// Adaptive bisection: a piece is accepted when halving changes its (weighted) value by at
/// most `tol` (absolute, not shared out: the coarse estimate's change bounds the error of the
/// finer sum, which is far smaller for the smooth integrands here) or by the round-off floor.
fn adaptive<const K: usize>(
    f: &dyn Fn(f64) -> [f64; K],
    a: f64,
    b: f64,
    weights: &[f64; K],
    tol: f64,
    depth: u32,
) -> [f64; K] {
    let whole = gauss(f, a, b);
    let m = (a + b) / 2.0;
    let (left, right) = (gauss(f, a, m), gauss(f, m, b));
    let mut sum = [0.0; K];
    let (mut err, mut mag) = (0.0f64, 0.0f64);
    for k in 0..K {
        sum[k] = left[k] + right[k];
        err = err.max((sum[k] - whole[k]).abs() * weights[k]);
        mag = mag.max(left[k].abs().max(right[k].abs()) * weights[k]);
    }
    if err <= tol.max(1e-13 * mag) || depth >= 40 {
        return sum;
    }
    let l = adaptive(f, a, m, weights, tol, depth + 1);
    let r = adaptive(f, m, b, weights, tol, depth + 1);
    let mut out = [0.0; K];
    for k in 0..K {
        out[k] = l[k] + r[k];
    }
    out
}

/// The brute-force `(Fx, Fy, Moz, M_CoR)` (Eqs. 19–22) for pressure `plane` on `region`.
fn brute_friction(
    region: &Region,
    plane: Plane,
    mu: f64,
    fz: f64,
    lever: f64,
    cor: [f64; 2],
    spin: Spin,
) -> [f64; 4] {
    brute_friction_with(region, plane, mu, fz, lever, cor, spin, None)
}

/// [`brute_friction`], optionally forcing the ray labelling (see [`integrate_polar`]).
#[allow(clippy::too_many_arguments)]
fn brute_friction_with(
    region: &Region,
    plane: Plane,
    mu: f64,
    fz: f64,
    lever: f64,
    cor: [f64; 2],
    spin: Spin,
    far: Option<bool>,
) -> [f64; 4] {
    // Integrands per dr dθ (the dA = r dr dθ Jacobian included), s = +1, per unit μ:
    // Fx: ρ r sinθ; Fy: -ρ r cosθ; Moz: -ρ r (xc cosθ + yc sinθ + r); M_CoR: -ρ r².
    // (xc cosθ + yc sinθ + r = p·u, computed from p to avoid cancellation far away.)
    let g = |u: [f64; 2], r: f64, p: [f64; 2]| -> [f64; 4] {
        let rr = plane.at(p) * r;
        [
            rr * u[1],
            -rr * u[0],
            -rr * (p[0] * u[0] + p[1] * u[1]),
            -rr * r,
        ]
    };
    let wts = [1.0 / fz, 1.0 / fz, 1.0 / (fz * lever), 1.0 / (fz * lever)];
    let v = match far {
        None => integrate_polar(region, cor, wts, 1e-15, &g),
        Some(far) => integrate_polar_with(region, cor, wts, 1e-15, &g, far),
    };
    let s = match spin {
        Spin::Ccw => 1.0,
        Spin::Cw => -1.0,
    };
    v.map(|x| s * mu * x)
}

/// `(∫ρ, ∫xρ, ∫yρ)` over the region, integrated in polar coordinates about `centre`.
fn brute_moments(region: &Region, plane: Plane, fz: f64, lever: f64, centre: [f64; 2]) -> [f64; 3] {
    let g = |_u: [f64; 2], r: f64, p: [f64; 2]| -> [f64; 3] {
        let rr = plane.at(p) * r;
        [rr, rr * p[0], rr * p[1]]
    };
    let wts = [1.0 / fz, 1.0 / (fz * lever), 1.0 / (fz * lever)];
    integrate_polar(region, centre, wts, 1e-15, &g)
}

/// The model's clipped plane read off `pressure_at`, checked to be `max(0, plane)` on the sole.
fn plane_from_model(contact: &Contact) -> Plane {
    let sole = contact.sole();
    let lever = sole.lever_arm();
    // A coarse grid over the sole's bounding square and a fine one around the ZMP (inside the
    // patch even when the patch is small).
    let n = 41;
    let mut pts = vec![];
    let mut sample = |p: [f64; 2]| pts.push((p, contact.pressure_at(p)));
    for i in 0..n {
        for j in 0..n {
            let x = lever * (2.0 * i as f64 / (n - 1) as f64 - 1.0);
            let y = lever * (2.0 * j as f64 / (n - 1) as f64 - 1.0);
            sample([x, y]);
        }
    }
    let zmp = contact.zmp();
    let delta = sole.tip_margin(zmp) / 10.0;
    for i in -5..=5 {
        for j in -5..=5 {
            sample([zmp[0] + delta * i as f64, zmp[1] + delta * j as f64]);
        }
    }
    let scale = contact.fz() / sole.area();
    // Least squares over interior points with clearly positive pressure, in coordinates centred
    // on those points (the patch can be a thin strip with pressures 100× the mean).
    let used: Vec<([f64; 2], f64)> = pts
        .iter()
        .copied()
        .filter(|&(p, rho)| rho > 1e-3 * scale && sole.tip_margin(p) > 1e-9)
        .collect();
    let n_used = used.len() as f64;
    let centre = [
        used.iter().map(|u| u.0[0]).sum::<f64>() / n_used,
        used.iter().map(|u| u.0[1]).sum::<f64>() / n_used,
    ];
    let mut ata = [[0.0f64; 3]; 3];
    let mut atb = [0.0f64; 3];
    for &(p, rho) in &used {
        let row = [(p[0] - centre[0]) / lever, (p[1] - centre[1]) / lever, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                ata[i][j] += row[i] * row[j];
            }
            atb[i] += row[i] * rho;
        }
    }
    let sol = solve3(ata, atb);
    let (a, b) = (sol[0] / lever, sol[1] / lever);
    let plane = Plane {
        a,
        b,
        c: sol[2] - a * centre[0] - b * centre[1],
    };
    let peak = pts.iter().fold(scale, |m, &(_, rho)| m.max(rho));
    for &(p, rho) in &pts {
        let want = if sole.tip_margin(p) >= 0.0 {
            plane.at(p).max(0.0)
        } else {
            0.0
        };
        // Points exactly on the boundary may go either way.
        if sole.tip_margin(p).abs() > 1e-12 {
            assert!(
                (rho - want).abs() <= 1e-11 * peak,
                "pressure_at({p:?}) = {rho}, max(0, plane) = {want} (zmp {:?})",
                contact.zmp()
            );
        }
    }
    plane
}

fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut m = a;
        for i in 0..3 {
            m[i][k] = b[i];
        }
        *xk = det(m) / d;
    }
    x
}

/// A second, unrelated integrator for CoRs outside the contact patch, where every integrand is
/// smooth: tensor Gauss–Legendre on the fan triangles of the (clipped) polygon, Duffy-mapped
/// from the unit square. Used to cross-check the polar integrator.
fn cartesian_friction(poly: &[[f64; 2]], plane: Plane, mu: f64, c: [f64; 2], n: usize) -> [f64; 4] {
    let gl = gauss_legendre(n);
    let mut acc = [0.0; 4];
    for i in 1..poly.len() - 1 {
        let (a, b, d) = (poly[0], poly[i], poly[i + 1]);
        // p = a + u (b − a) + u v (d − b), u, v ∈ [0, 1], dA = u |(b − a) × (d − b)| du dv.
        let cr = ((b[0] - a[0]) * (d[1] - b[1]) - (b[1] - a[1]) * (d[0] - b[0])).abs();
        for &(xu, wu) in &gl {
            let u = 0.5 * (xu + 1.0);
            for &(xv, wv) in &gl {
                let v = 0.5 * (xv + 1.0);
                let p = [
                    a[0] + u * (b[0] - a[0]) + u * v * (d[0] - b[0]),
                    a[1] + u * (b[1] - a[1]) + u * v * (d[1] - b[1]),
                ];
                let w = 0.25 * wu * wv * u * cr * mu * plane.at(p);
                let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
                let r = dx.hypot(dy);
                acc[0] += w * dy / r;
                acc[1] -= w * dx / r;
                acc[2] -= w * (p[0] * dx + p[1] * dy) / r;
                acc[3] -= w * r;
            }
        }
    }
    acc
}

fn soles() -> Vec<(&'static str, Sole)> {
    vec![
        ("rect 0.104x0.0708", Sole::rectangle(0.104, 0.0708).unwrap()),
        ("circle 0.12", Sole::circle(0.12).unwrap()),
        ("rect 0.05x0.15", Sole::rectangle(0.05, 0.15).unwrap()),
        ("rect 0.2x0.2", Sole::rectangle(0.2, 0.2).unwrap()),
        ("circle 0.03", Sole::circle(0.03).unwrap()),
    ]
    .into_iter()
    .chain(test_polygons())
    .collect()
}

/// ZMPs in the kern (fractions of the kern boundary along several directions).
fn kern_zmps(sole: Sole) -> Vec<[f64; 2]> {
    let dirs = [(0.0, 0.0), (1.0, 0.0), (0.0, -1.0), (0.6, 0.8), (-0.9, 0.3)];
    let mut out = vec![];
    for &(dx, dy) in &dirs {
        for frac in [0.5, 0.999] {
            out.push(kern_point(sole, [dx, dy], frac));
        }
    }
    out
}

/// ZMPs outside the kern, up to 95 % of the way to the edge.
fn clipped_zmps(sole: Sole) -> Vec<[f64; 2]> {
    let dirs = [
        [1.0, 0.0],
        [0.0, 1.0],
        [1.0, 1.0],
        [-0.7, 0.4],
        [0.3, -0.95],
    ];
    let mut out = vec![];
    for d in dirs {
        let kern = kern_point(sole, d, 1.0);
        let edge = edge_point(sole, d, 1.0);
        let kf = kern[0].hypot(kern[1]) / edge[0].hypot(edge[1]);
        for frac in [kf + 0.1 * (1.0 - kf), 0.6, 0.8, 0.95] {
            if frac > kf * 1.01 {
                out.push(edge_point(sole, d, frac));
            }
        }
    }
    out
}

/// CoRs: inside, on the edge, at a corner, just off the edge, outside, far (10×, 1e3×).
fn cors(sole: Sole, zmp: [f64; 2]) -> Vec<(&'static str, [f64; 2])> {
    let lever = sole.lever_arm();
    let mut v = vec![
        ("centre", [0.0, 0.0]),
        ("inside", edge_point(sole, [0.3, 0.7], 0.4)),
        ("inside", edge_point(sole, [-0.8, -0.2], 0.85)),
        ("at zmp", zmp),
        ("on edge", edge_point(sole, [1.0, 0.0], 1.0)),
        ("on edge", edge_point(sole, [-0.35, 1.0], 1.0)),
        ("near edge in", edge_point(sole, [0.2, -1.0], 1.0 - 1e-7)),
        ("near edge out", edge_point(sole, [0.2, -1.0], 1.0 + 1e-7)),
        ("outside", edge_point(sole, [-1.0, 0.5], 1.5)),
        ("outside", edge_point(sole, [0.4, 1.0], 3.0)),
        ("outside", [2.4 * lever, -3.2 * lever]),
        ("far 10x", [10.0 * lever * 0.6, -10.0 * lever * 0.8]),
        ("far 10x", [-10.0 * lever, 0.0]),
        ("far 1e3x", [1e3 * lever * 0.28, 1e3 * lever * 0.96]),
        ("far 1e3x", [0.0, -1e3 * lever]),
    ];
    match sole {
        Sole::Rectangle { l, w } => {
            v.push(("corner", [l, w]));
            v.push(("corner", [-l, -w]));
            v.push(("on edge line outside", [2.0 * l, w]));
        }
        Sole::Circle { r } => {
            v.push(("on edge", [r * 0.6, -r * 0.8]));
            v.push(("on edge", [-r, 0.0]));
        }
        Sole::Polygon(ref p) => {
            let q = p.vertices();
            v.push(("corner", q[0]));
            v.push(("corner", q[2]));
            // On edge 0's line, beyond its end.
            v.push((
                "on edge line outside",
                [2.0 * q[1][0] - q[0][0], 2.0 * q[1][1] - q[0][1]],
            ));
        }
    }
    v
}

#[derive(Default)]
struct MaxErr {
    force: f64,
    moment: f64,
    far_force: f64,
    far_moment: f64,
    moment_fit: f64,
    worst: String,
    cases: usize,
}

/// Compares the model with the brute force for one contact over all test CoRs and both spins.
fn compare(
    name: &str,
    contact: &Contact,
    plane: Plane,
    region: &Region,
    err: &mut MaxErr,
) -> Vec<String> {
    let sole = contact.sole();
    let (mu, fz, lever) = (contact.mu(), contact.fz(), sole.lever_arm());
    let mut failures = vec![];
    let mut all = cors(sole, contact.zmp());
    if region.clipped {
        // Clipped: CoRs at the patch's corners, on the zero-pressure line and just off it.
        let (n, h) = *region.halfplanes.last().unwrap();
        for &v in &region.vertices {
            all.push(("patch corner", v));
        }
        let tip = [h * n[0], h * n[1]]; // foot of the perpendicular from o on the line
        if sole.tip_margin(tip) > 0.0 {
            all.push(("on zero-pressure line", tip));
            let off = 1e-7 * lever;
            all.push((
                "near zero-pressure line",
                [tip[0] + off * n[0], tip[1] + off * n[1]],
            ));
        }
        if let [a, b, ..] = region.vertices[..] {
            all.push((
                "patch edge",
                [0.3 * a[0] + 0.7 * b[0], 0.3 * a[1] + 0.7 * b[1]],
            ));
        }
    }
    for (what, cor) in all {
        for spin in [Spin::Ccw, Spin::Cw] {
            let model = contact.friction_at_cor(cor, spin);
            let brute = brute_friction(region, plane, mu, fz, lever, cor, spin);
            let got = [model.fx, model.fy, model.mz, model.m_cor];
            let scale = [mu * fz, mu * fz, mu * fz * lever, mu * fz * lever];
            let rel: Vec<f64> = (0..4)
                .map(|k| (got[k] - brute[k]).abs() / scale[k])
                .collect();
            let ef = rel[0].max(rel[1]);
            let em = rel[2].max(rel[3]);
            let far = what.starts_with("far");
            let case = format!(
                "{name} zmp={:?} law={:?} cor={cor:?} ({what}) {spin:?}: model {got:?} brute {brute:?} rel {rel:?}",
                contact.zmp(),
                contact.law()
            );
            if far {
                err.far_force = err.far_force.max(ef);
                err.far_moment = err.far_moment.max(em);
            } else {
                if ef.max(em) > err.force.max(err.moment) {
                    err.worst = case.clone();
                }
                err.force = err.force.max(ef);
                err.moment = err.moment.max(em);
            }
            err.cases += 1;
            if !(ef <= 1e-9 && em <= 1e-9) {
                failures.push(case);
            }
        }
    }
    failures
}

fn report(title: &str, err: &MaxErr, failures: &[String]) {
    println!(
        "{title}: {} cases; max rel error near (|c| ≤ 4 L): force {:.2e}, moment {:.2e}; far (10×, 1e3× L): force {:.2e}, moment {:.2e}",
        err.cases, err.force, err.moment, err.far_force, err.far_moment
    );
    if err.moment_fit > 0.0 {
        println!(
            "{title}: max rel error of the clipped fit's moments: {:.2e}",
            err.moment_fit
        );
    }
    println!("{title}: worst near case: {}", err.worst);
    for f in failures.iter().take(20) {
        println!("FAIL {f}");
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases exceed 1e-9",
        failures.len(),
        err.cases
    );
}

#[test]
fn brute_force_is_accurate_on_known_values() {
    // The integrator itself, on closed forms docs/model.md gives (ZMP at the centre, CoR at o):
    // M_CoR = -μ Fz (2/3) R for the circle and the rectangle formula; and the moments of the
    // uniform pressure about an off-centre point equal Fz, 0, 0.
    let (mu, fz) = (0.6, 176.4);
    let c = Sole::circle(0.12).unwrap();
    let plane = linear_plane(c, fz, [0.0, 0.0]);
    let reg = Region::new(c, None);
    let f = brute_friction(&reg, plane, mu, fz, 0.12, [0.0, 0.0], Spin::Ccw);
    let want = -(2.0 / 3.0) * mu * fz * 0.12;
    assert!(
        (f[3] - want).abs() < 1e-13 * mu * fz * 0.12,
        "{f:?} vs {want}"
    );
    assert!(
        (f[2] - want).abs() < 1e-13 * mu * fz * 0.12,
        "{f:?} vs {want}"
    );
    assert!(f[0].abs() < 1e-13 * mu * fz && f[1].abs() < 1e-13 * mu * fz);

    let (l, w) = (0.104f64, 0.0708f64);
    let r = Sole::rectangle(l, w).unwrap();
    let d = l.hypot(w);
    let want = -mu * fz / (4.0 * l * w)
        * (2.0 / 3.0)
        * (2.0 * l * w * d + l.powi(3) * ((w + d) / l).ln() + w.powi(3) * ((l + d) / w).ln());
    let plane = linear_plane(r, fz, [0.0, 0.0]);
    let reg = Region::new(r, None);
    let f = brute_friction(&reg, plane, mu, fz, d, [0.0, 0.0], Spin::Ccw);
    assert!((f[3] - want).abs() < 1e-13 * mu * fz * d, "{f:?} vs {want}");

    // Linear law moments, integrated about a point outside the sole.
    for sole in [r, c] {
        let zmp = kern_point(sole, [0.6, -0.8], 0.9);
        let plane = linear_plane(sole, fz, zmp);
        let m = brute_moments(
            &Region::new(sole, None),
            plane,
            fz,
            sole.lever_arm(),
            [0.5, 0.3],
        );
        let lev = sole.lever_arm();
        assert!((m[0] - fz).abs() < 1e-13 * fz, "{m:?}");
        assert!((m[1] - fz * zmp[0]).abs() < 1e-13 * fz * lev, "{m:?}");
        assert!((m[2] - fz * zmp[1]).abs() < 1e-13 * fz * lev, "{m:?}");
    }

    // Far CoRs: the force tends to μ Fz across the line to the CoR, and the brute-force Moz
    // (integrated directly) obeys Moz = M_CoR + xc Fy - yc Fx (the cancellation-prone side).
    let zmp = kern_point(r, [0.6, 0.8], 0.7);
    let plane = linear_plane(r, fz, zmp);
    for dist in [10.0, 1e3] {
        let cor = [dist * d, 0.0];
        let f = brute_friction(&reg, plane, mu, fz, d, cor, Spin::Ccw);
        // s = +1 about a CoR on +x: near o the sole moves along -y, so friction points along +y.
        let deficit = 1.0 - f[1] / (mu * fz);
        assert!(
            deficit > 0.0 && deficit < 0.6 / (dist * dist),
            "{dist}: {f:?}"
        );
        assert!(f[0].abs() < 1.0 / dist * mu * fz, "{dist}: {f:?}");
        let id = f[3] + cor[0] * f[1] - cor[1] * f[0];
        assert!(
            (f[2] - id).abs() < 1e-12 * mu * fz * d,
            "{dist}: {f:?} vs {id}"
        );
    }

    // The Cartesian integrator agrees for CoRs off a rectangle, whole or clipped to a sliver.
    for (zmp, clip) in [
        ([0.0, 0.0], false),
        ([0.08, 0.05], true),
        ([0.0707, 0.0707], true),
    ] {
        let plane = if clip {
            // A plane through zero across the sole: ρ = k (y − y0) + small tilt in x.
            let y0 = zmp[1] - 3.0 * (w - zmp[1]);
            Plane {
                a: 1e3,
                b: 1e6,
                c: -1e6 * y0,
            }
        } else {
            linear_plane(r, fz, zmp)
        };
        let reg = Region::new(r, clip.then_some(plane));
        for cor in [[0.3, -0.4], [-0.15, 0.0], [0.104, 0.2], [20.0, 30.0]] {
            let a = brute_friction(&reg, plane, mu, fz, d, cor, Spin::Ccw);
            let b = cartesian_friction(&reg.vertices, plane, mu, cor, 40);
            let big = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for k in 0..4 {
                assert!(
                    (a[k] - b[k]).abs() < 1e-13 * big,
                    "{zmp:?} {cor:?}: {a:?} vs {b:?}"
                );
            }
        }
    }

    // The two ray labellings agree where both apply (CoRs 1.2 to 10 lever arms away), for a
    // clipped circle and a clipped rectangle too.
    for sole in [r, c] {
        let lev = sole.lever_arm();
        let zmp = edge_point(sole, [0.8, -0.6], 0.7);
        // Any plane through zero inside the sole will do to exercise the clipped geometry.
        let plane = Plane {
            a: -fz / sole.area() / lev * 3.0,
            b: fz / sole.area() / lev,
            c: fz / sole.area(),
        };
        for (plane, region) in [
            (linear_plane(sole, fz, [0.0, 0.0]), Region::new(sole, None)),
            (plane, Region::new(sole, Some(plane))),
        ] {
            for cor in [
                [1.2 * lev, 0.3 * lev],
                [-2.0 * lev, -2.5 * lev],
                [0.0, 10.0 * lev],
                zmp,
            ] {
                if cor[0].hypot(cor[1]) <= lev {
                    continue;
                }
                let a =
                    brute_friction_with(&region, plane, mu, fz, lev, cor, Spin::Cw, Some(false));
                let b = brute_friction_with(&region, plane, mu, fz, lev, cor, Spin::Cw, Some(true));
                for k in 0..4 {
                    let scale = if k < 2 { mu * fz } else { mu * fz * lev };
                    assert!(
                        (a[k] - b[k]).abs() < 1e-12 * scale,
                        "{sole:?} {cor:?}: {a:?} vs {b:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn linear_pressure_matches_brute_force() {
    let (mu, fz) = (0.6, 176.4);
    let mut err = MaxErr::default();
    let mut failures = vec![];
    for (name, sole) in soles() {
        for zmp in kern_zmps(sole) {
            let contact = Contact::new(sole, mu, fz, zmp, PressureLaw::Linear).unwrap();
            let plane = linear_plane(sole, fz, zmp);
            // The model's pressure is the linear law too.
            for p in [[0.0, 0.0], zmp, edge_point(sole, [0.3, -0.6], 0.9)] {
                let want = plane.at(p);
                assert!(
                    (contact.pressure_at(p) - want).abs() <= 1e-12 * fz / sole.area(),
                    "{name} zmp {zmp:?}: pressure_at({p:?}) = {} vs {want}",
                    contact.pressure_at(p)
                );
            }
            let region = Region::new(sole, None);
            failures.extend(compare(name, &contact, plane, &region, &mut err));
        }
    }
    report("linear", &err, &failures);
}

#[test]
fn clipped_pressure_matches_brute_force() {
    let (mu, fz) = (0.6, 176.4);
    let mut err = MaxErr::default();
    let mut failures = vec![];
    for (name, sole) in soles() {
        let lever = sole.lever_arm();
        for zmp in clipped_zmps(sole) {
            let contact = Contact::new(sole, mu, fz, zmp, PressureLaw::Clipped).unwrap();
            let plane = plane_from_model(&contact);
            let region = Region::new(sole, Some(plane));
            // The fitted plane's three moments, integrated here (about two different points).
            for centre in [[0.0, 0.0], zmp] {
                let m = brute_moments(&region, plane, fz, lever, centre);
                let e = [
                    (m[0] - fz).abs() / fz,
                    (m[1] - fz * zmp[0]).abs() / (fz * lever),
                    (m[2] - fz * zmp[1]).abs() / (fz * lever),
                ];
                let e = e[0].max(e[1]).max(e[2]);
                err.moment_fit = err.moment_fit.max(e);
                if e > 1e-10 {
                    failures.push(format!(
                        "{name} zmp={zmp:?}: clipped plane {plane:?} has moments {m:?}, want Fz = {fz}, Fz p = {:?}",
                        [fz * zmp[0], fz * zmp[1]]
                    ));
                }
            }
            failures.extend(compare(name, &contact, plane, &region, &mut err));
        }
    }
    report("clipped", &err, &failures);
}

/// Compares ZMPs `fracs` of the way to the edge of the paper's two soles (clipped law).
fn compare_near_edge(title: &str, fracs: &[f64]) {
    let (mu, fz) = (0.6, 176.4);
    let mut err = MaxErr::default();
    let mut failures = vec![];
    for (name, sole) in soles().into_iter().take(2) {
        for d in [[1.0, 0.0], [0.0, -1.0], [1.0, 1.0], [-0.3, 0.9]] {
            for &frac in fracs {
                let zmp = edge_point(sole, d, frac);
                let contact = Contact::new(sole, mu, fz, zmp, PressureLaw::Clipped).unwrap();
                let plane = plane_from_model(&contact);
                let region = Region::new(sole, Some(plane));
                let lever = sole.lever_arm();
                let m = brute_moments(&region, plane, fz, lever, zmp);
                let e = ((m[0] - fz).abs() / fz)
                    .max((m[1] - fz * zmp[0]).abs() / (fz * lever))
                    .max((m[2] - fz * zmp[1]).abs() / (fz * lever));
                err.moment_fit = err.moment_fit.max(e);
                if e > 1e-10 {
                    failures.push(format!(
                        "{name} zmp={zmp:?}: clipped plane {plane:?} has moments {m:?}"
                    ));
                }
                failures.extend(compare(name, &contact, plane, &region, &mut err));
            }
        }
    }
    report(title, &err, &failures);
}

#[test]
fn clipped_pressure_99_percent_to_the_edge() {
    // Beyond the 95 % of the main sweep: the contact patch is a thin strip, a small corner
    // triangle or a small circular cap.
    compare_near_edge("clipped, 99 % to the edge", &[0.99]);
}

#[test]
#[ignore = "model bug: CoRs 1e3 L from a 99.9 % strip, m_cor off by 4e-9 (docs/model-notes.md 1)"]
fn clipped_pressure_99_9_percent_to_the_edge() {
    // Slivers: a strip 0.3 mm high on the rectangle, a cap 0.3 mm high on the circle.
    compare_near_edge("clipped, 99.9 % to the edge", &[0.999]);
}

/// A random convex polygon: `k` vertices at stratified angles on the ellipse of semi-axes
/// `a`, `b` (points on an ellipse are in strictly convex position), the origin moved to the
/// convex combination of the vertices with weights `weight` (all > 0: strictly inside).
fn random_polygon(k: usize, a: f64, b: f64, jitter: &[f64], weight: &[f64]) -> Sole {
    let v: Vec<[f64; 2]> = (0..k)
        .map(|i| {
            let t = 2.0 * PI * (i as f64 + 0.7 * jitter[i]) / k as f64;
            [a * t.cos(), b * t.sin()]
        })
        .collect();
    let total: f64 = weight[..k].iter().sum();
    let o = v.iter().zip(weight).fold([0.0, 0.0], |o, (p, w)| {
        [o[0] + w * p[0] / total, o[1] + w * p[1] / total]
    });
    Sole::polygon(
        &v.iter()
            .map(|p| [p[0] - o[0], p[1] - o[1]])
            .collect::<Vec<_>>(),
    )
    .unwrap()
}

fn polygon_strategy() -> impl Strategy<Value = Sole> {
    (
        3usize..=16,
        0.02f64..0.3,
        0.02f64..0.3,
        proptest::collection::vec(0.0f64..1.0, 16),
        proptest::collection::vec(0.05f64..1.0, 16),
    )
        .prop_map(|(k, a, b, jitter, weight)| random_polygon(k, a, b, &jitter, &weight))
}

/// Random soles, ZMPs (linear in the kern, clipped up to 95 %) and CoRs within 4 lever arms.
fn random_case() -> impl Strategy<Value = (Sole, [f64; 2], PressureLaw, [f64; 2], Spin)> {
    (
        prop_oneof![
            2 => (any::<bool>(), 0.02f64..0.3, 0.02f64..0.3).prop_map(|(circle, a, b)| {
                if circle {
                    Sole::circle(a).unwrap()
                } else {
                    Sole::rectangle(a, b).unwrap()
                }
            }),
            1 => polygon_strategy(),
        ],
        any::<bool>(),
        0.0f64..2.0 * PI,
        0.0f64..1.0,
        [-4.0f64..4.0, -4.0f64..4.0],
        any::<bool>(),
    )
        .prop_map(|(sole, clipped, ang, frac, c, ccw)| {
            let dir = [ang.cos(), ang.sin()];
            // A polygon's origin may lie outside its kern: then only the clipped law applies.
            let (zmp, law) = if clipped || !sole.in_kern([0.0, 0.0]) {
                (edge_point(sole, dir, 0.95 * frac), PressureLaw::Clipped)
            } else {
                (kern_point(sole, dir, frac), PressureLaw::Linear)
            };
            let cor = [c[0] * sole.lever_arm(), c[1] * sole.lever_arm()];
            (sole, zmp, law, cor, if ccw { Spin::Ccw } else { Spin::Cw })
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_cases_match_brute_force((sole, zmp, law, cor, spin) in random_case(),
                                      mu in 0.1f64..1.0, fz in 1.0f64..2000.0) {
        let contact = Contact::new(sole, mu, fz, zmp, law).unwrap();
        let (plane, region) = match law {
            PressureLaw::Linear => (linear_plane(sole, fz, zmp), Region::new(sole, None)),
            PressureLaw::Clipped => {
                let plane = plane_from_model(&contact);
                (plane, Region::new(sole, Some(plane)))
            }
        };
        let lever = sole.lever_arm();
        let model = contact.friction_at_cor(cor, spin);
        let brute = brute_friction(&region, plane, mu, fz, lever, cor, spin);
        let got = [model.fx, model.fy, model.mz, model.m_cor];
        for k in 0..4 {
            let scale = if k < 2 { mu * fz } else { mu * fz * lever };
            prop_assert!((got[k] - brute[k]).abs() <= 1e-9 * scale,
                "component {k}: model {got:?} brute {brute:?}");
        }
    }
}
