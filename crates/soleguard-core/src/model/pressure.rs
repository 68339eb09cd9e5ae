//! Normal pressure under the sole: the linear law (Eqs. 6–12) and the clipped partial-contact law
//! `ρ = max(0, a x + b y + c)` fitted to the same three moments `∫ρ = Fz`, `∫xρ = Fz px`,
//! `∫yρ = Fz py` (docs/model.md, "Normal pressure").

use super::gauss::gl16;
use super::region::Region;
use super::sole::Sole;

/// The fitted pressure: `ρ(p) = a x + b y + c` on `region`, zero elsewhere.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Pressure {
    /// Slope along x (Pa/m).
    pub a: f64,
    /// Slope along y (Pa/m).
    pub b: f64,
    /// Value at the sole centre of the affine extension (Pa).
    pub c: f64,
    /// Contact patch.
    pub region: Region,
    /// Area moments of the patch about the ZMP `z`, `[∫1, ∫(x−zx), ∫(y−zy), ∫(x−zx)², …]`.
    pub area_moments: [f64; 6],
    /// Centre (m) of a disc that covers the patch.
    pub centre: [f64; 2],
    /// Radius (m) of that disc.
    pub radius: f64,
}

impl Pressure {
    /// Pressure (Pa) at `p` (m), assuming `p` lies on the sole.
    pub(crate) fn affine(&self, p: [f64; 2]) -> f64 {
        self.a * p[0] + self.b * p[1] + self.c
    }

    /// The linear law (Eqs. 6–12) over the whole sole.
    pub(crate) fn linear(sole: Sole, fz: f64, zmp: [f64; 2]) -> Self {
        let (a, b, c) = sole.linear_coefficients(fz, zmp);
        let region = sole.region();
        Pressure {
            a,
            b,
            c,
            region,
            area_moments: region.moments(zmp),
            centre: region.bounding_disc().0,
            radius: region.bounding_disc().1,
        }
    }

    /// The clipped law for a ZMP strictly inside the sole; equals the linear law inside the kern.
    /// `None` if the fit did not converge (not observed for ZMPs up to 99.9 % of the way to the edge).
    pub(crate) fn clipped(sole: Sole, fz: f64, zmp: [f64; 2]) -> Option<Self> {
        if sole.in_kern(zmp) {
            return Some(Self::linear(sole, fz, zmp));
        }
        let (a, b, c) = match sole {
            // By symmetry, a one-dimensional fit.
            Sole::Circle { r } => fit_circle(r, fz, zmp)?,
            _ => {
                // Fit in units where the lever arm and Fz are 1.
                let s = sole.lever_arm();
                let unit = sole.scaled(1.0 / s);
                let z = [zmp[0] / s, zmp[1] / s];
                let t = fit_clipped(unit, z)?;
                // g = t0 (x − zx) + t1 (y − zy) + t2 in the unit frame.
                let (a, b) = (t[0] * fz / (s * s * s), t[1] * fz / (s * s * s));
                (a, b, t[2] * fz / (s * s) - a * zmp[0] - b * zmp[1])
            }
        };
        let region = sole.clip(a, b, c);
        Some(Pressure {
            a,
            b,
            c,
            region,
            area_moments: region.moments(zmp),
            centre: region.bounding_disc().0,
            radius: region.bounding_disc().1,
        })
    }
}

/// The clipped law on a disc: by symmetry `ρ = κ (p·ê − u0)` on `p·ê ≥ u0`, `ê = z/|z|`;
/// `u0` solves `∫(u − |z|)(u − u0) dA = 0` over the segment (bisection), then `∫ρ = Fz` gives `κ`.
fn fit_circle(r: f64, fz: f64, zmp: [f64; 2]) -> Option<(f64, f64, f64)> {
    let zn = libm::hypot(zmp[0], zmp[1]);
    if !(zn > 0.0 && zn < r) {
        return None;
    }
    let e = [zmp[0] / zn, zmp[1] / zn];
    // (∫(u − u0) dA, ∫(u − |z|)(u − u0) dA) over the segment u ≥ u0.
    let ints = |u0: f64| {
        let th = libm::acos((u0 / r).clamp(-1.0, 1.0));
        let (mut i0, mut i1) = (0.0, 0.0);
        let mut add = |x0: f64, x1: f64| {
            gl16(x0, x1, |ph, w| {
                let sn = libm::sin(ph);
                // u − u0 = r (cos φ − cos θ) without cancellation.
                let d = 2.0 * r * libm::sin(0.5 * (th + ph)) * libm::sin(0.5 * (th - ph));
                let dw = w * 2.0 * r * r * sn * sn;
                i0 += dw * d;
                i1 += dw * d * (r * libm::cos(ph) - zn);
            });
        };
        add(0.0, 0.5 * th);
        add(0.5 * th, th);
        (i0, i1)
    };
    // i1(u0) > 0 for u0 just below |z| (all pressure beyond the ZMP), < 0 at u0 = −r (kern left).
    let (mut lo, mut hi) = (-r, zn);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if m <= lo || m >= hi {
            break;
        }
        if ints(m).1 > 0.0 {
            hi = m;
        } else {
            lo = m;
        }
    }
    let u0 = 0.5 * (lo + hi);
    let (i0, _) = ints(u0);
    if i0.is_nan() || i0 <= 0.0 {
        return None;
    }
    let kappa = fz / i0;
    Some((kappa * e[0], kappa * e[1], -kappa * u0))
}

/// Solves `H x = g` for a symmetric 3×3 matrix by Gaussian elimination with partial pivoting.
fn solve3(mut h: [[f64; 3]; 3], mut g: [f64; 3]) -> Option<[f64; 3]> {
    for k in 0..3 {
        let mut p = k;
        for i in k + 1..3 {
            if h[i][k].abs() > h[p][k].abs() {
                p = i;
            }
        }
        if h[p][k] == 0.0 || !h[p][k].is_finite() {
            return None;
        }
        h.swap(k, p);
        g.swap(k, p);
        let pivot = h[k];
        for i in k + 1..3 {
            let f = h[i][k] / pivot[k];
            for (hij, pj) in h[i].iter_mut().zip(pivot.iter()).skip(k) {
                *hij -= f * pj;
            }
            g[i] -= f * g[k];
        }
    }
    let mut x = [0.0; 3];
    for k in (0..3).rev() {
        let mut s = g[k];
        for j in k + 1..3 {
            s -= h[k][j] * x[j];
        }
        x[k] = s / h[k][k];
    }
    Some(x)
}

/// The fit's convex objective `Φ(θ) = ½ ∫ max(0, g)² − θ2` (Fz = 1) and its
/// gradient and Hessian; `g = θ0 (x − zx) + θ1 (y − zy) + θ2` (relative to the ZMP, so that
/// small patches near the edge stay well conditioned). Its minimiser satisfies the three moment equations.
fn objective(sole: Sole, z: [f64; 2], t: [f64; 3]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
    let c = t[2] - t[0] * z[0] - t[1] * z[1];
    let m = sole.clip(t[0], t[1], c).moments(z);
    let h = [[m[3], m[4], m[1]], [m[4], m[5], m[2]], [m[1], m[2], m[0]]];
    let ht = [
        h[0][0] * t[0] + h[0][1] * t[1] + h[0][2] * t[2],
        h[1][0] * t[0] + h[1][1] * t[1] + h[1][2] * t[2],
        h[2][0] * t[0] + h[2][1] * t[1] + h[2][2] * t[2],
    ];
    let target = [0.0, 0.0, 1.0];
    let phi = 0.5 * (ht[0] * t[0] + ht[1] * t[1] + ht[2] * t[2])
        - (target[0] * t[0] + target[1] * t[1] + target[2] * t[2]);
    let grad = [ht[0] - target[0], ht[1] - target[1], ht[2] - target[2]];
    (phi, grad, h)
}

/// Damped Newton on the convex `Φ`, from the linear law (whose `Φ < 0`, so the patch never empties).
fn fit_clipped(sole: Sole, z: [f64; 2]) -> Option<[f64; 3]> {
    let (a, b, c) = sole.linear_coefficients(1.0, z);
    let mut t = [a, b, c + a * z[0] + b * z[1]];
    let (mut phi, mut grad, mut h) = objective(sole, z, t);
    for _ in 0..200 {
        let gn = libm::sqrt(grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2]);
        if gn <= 1e-15 {
            return Some(t);
        }
        let d = solve3(h, [-grad[0], -grad[1], -grad[2]])?;
        let slope = d[0] * grad[0] + d[1] * grad[1] + d[2] * grad[2];
        let mut step = 1.0;
        loop {
            let tn = [t[0] + step * d[0], t[1] + step * d[1], t[2] + step * d[2]];
            let (pn, gn_vec, hn) = objective(sole, z, tn);
            let gnn =
                libm::sqrt(gn_vec[0] * gn_vec[0] + gn_vec[1] * gn_vec[1] + gn_vec[2] * gn_vec[2]);
            let armijo = pn <= phi + 1e-4 * step * slope + 1e-15 * phi.abs();
            if armijo || (step == 1.0 && gnn < 0.5 * gn) {
                t = tn;
                phi = pn;
                grad = gn_vec;
                h = hn;
                break;
            }
            step *= 0.5;
            if step < 1e-12 {
                // No further progress possible in floating point: accept if already tight.
                return (gn <= STALLED_TOLERANCE).then_some(t);
            }
        }
    }
    let gn = libm::sqrt(grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2]);
    (gn <= STALLED_TOLERANCE).then_some(t)
}

/// The moment mismatch (units of `Fz` and `Fz L`) a fit that can make no more progress in
/// floating point is accepted with. Within about 1e-5 of a polygon's slanted edge the patch is
/// so small against the sole's coordinates that rounding in its moments keeps the mismatch near
/// 1e-11: at 1e-12 such ZMPs had no clipped law (measured on the chamfered rectangle: none
/// from 1 − t = 1e-5 to the rim); 1e-9 is a ZMP error below a nanometre on a 0.2 m sole.
const STALLED_TOLERANCE: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::super::region::segment_moments;
    use super::*;

    /// `∫ρ = Fz` and `∫(p − z)ρ = 0` from the patch's moments about the ZMP.
    fn check_moments(p: &Pressure, fz: f64, zmp: [f64; 2], tol: f64) {
        let m = p.area_moments;
        let rz = p.affine(zmp);
        let f0 = p.a * m[1] + p.b * m[2] + rz * m[0];
        let fx = p.a * m[3] + p.b * m[4] + rz * m[1];
        let fy = p.a * m[4] + p.b * m[5] + rz * m[2];
        assert!((f0 - fz).abs() <= tol * fz, "{f0} vs {fz}");
        assert!(fx.abs() <= tol * fz * 0.1, "{fx}");
        assert!(fy.abs() <= tol * fz * 0.1, "{fy}");
    }

    #[test]
    fn polygon_and_segment_moments_match_closed_forms() {
        let m = Sole::rectangle(0.3, 0.2)
            .unwrap()
            .region()
            .moments([0.0, 0.0]);
        assert!((m[0] - 0.24).abs() < 1e-15);
        assert!((m[3] - 0.24 * 0.09 / 3.0).abs() < 1e-15);
        assert!((m[5] - 0.24 * 0.04 / 3.0).abs() < 1e-15);
        assert!(m[1].abs() < 1e-16 && m[4].abs() < 1e-16);
        let d = segment_moments(0.5, [1.0, 0.0], -1.0, [0.0, 0.0]);
        let pi = core::f64::consts::PI;
        assert!((d[0] - pi * 0.25).abs() < 1e-15);
        assert!((d[3] - pi * 0.0625 / 4.0).abs() < 1e-15);
        assert!((d[5] - pi * 0.0625 / 4.0).abs() < 1e-15);
        // Half disc: centroid at 4r/(3π).
        let h = segment_moments(0.5, [0.0, 1.0], 0.0, [0.0, 0.0]);
        // Moments about another point follow the parallel-axis rule.
        let z = [0.1, -0.2];
        let hz = segment_moments(0.5, [0.6, 0.8], 0.1, z);
        let h0 = segment_moments(0.5, [0.6, 0.8], 0.1, [0.0, 0.0]);
        assert!((hz[1] - (h0[1] - z[0] * h0[0])).abs() < 1e-15);
        assert!(
            (hz[4] - (h0[4] - z[0] * h0[2] - z[1] * h0[1] + z[0] * z[1] * h0[0])).abs() < 1e-15
        );
        assert!((hz[5] - (h0[5] - 2.0 * z[1] * h0[2] + z[1] * z[1] * h0[0])).abs() < 1e-15);
        assert!((h[2] / h[0] - 2.0 / (3.0 * pi)).abs() < 1e-15);
        assert!(h[1].abs() < 1e-16);
    }

    #[test]
    fn linear_law_moments() {
        for sole in [
            Sole::rectangle(0.104, 0.0708).unwrap(),
            Sole::circle(0.12).unwrap(),
        ] {
            let zmp = [0.01, -0.008];
            let p = Pressure::linear(sole, 176.4, zmp);
            check_moments(&p, 176.4, zmp, 1e-13);
        }
    }

    #[test]
    fn clipped_law_fits_moments_up_to_the_edge() {
        let rect = Sole::rectangle(0.104, 0.0708).unwrap();
        let circ = Sole::circle(0.12).unwrap();
        for frac in [0.4, 0.6, 0.9, 0.99, 0.999] {
            for dir in [
                [1.0, 0.0],
                [0.0, -1.0],
                [0.6, 0.8],
                [-0.95, 0.3],
                [1.0, 1.0],
            ] {
                let zr = [dir[0] * 0.104 * frac, dir[1] * 0.0708 * frac];
                let n = libm::hypot(dir[0], dir[1]);
                let zc = [dir[0] / n * 0.12 * frac, dir[1] / n * 0.12 * frac];
                for (sole, z) in [(rect, zr), (circ, zc)] {
                    let Some(p) = Pressure::clipped(sole, 100.0, z) else {
                        panic!("no fit {sole:?} {z:?} frac {frac}");
                    };
                    check_moments(&p, 100.0, z, 1e-11);
                    // Non-negative on the patch's vertices.
                    if let Region::Polygon { ref v, n } = p.region {
                        for q in &v[..n] {
                            assert!(p.affine(*q) >= -1e-9 * p.c.abs().max(1.0));
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn clipped_equals_linear_in_kern() {
        let rect = Sole::rectangle(0.1, 0.05).unwrap();
        let z = [0.02, 0.005];
        assert_eq!(
            Pressure::clipped(rect, 50.0, z),
            Some(Pressure::linear(rect, 50.0, z))
        );
    }
}
