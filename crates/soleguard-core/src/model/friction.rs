//! The friction integrals for one CoR `c` (Eqs. 19–22, with `μ = 1`, `s = +1` factored out):
//! `iu = ∫ρ (p−c)/|p−c|`, `ir = ∫ρ |p−c|`, `im = ∫ρ p·(p−c)/|p−c|` and the derivative matrix
//! `k = ∫ρ (I − û ûᵀ)/|p−c|` (`∂iu/∂c = −k`). Dispatches to the closed forms (polygon fan,
//! elliptic integrals), the arc quadrature of the circular segment, or, for a far CoR, a smooth
//! area quadrature that avoids the cancellation of the closed forms.

use super::cor_integrals::CorIntegrals;
use super::friction_circle;
use super::friction_polygon;
use super::pressure::Pressure;
use super::region::Region;

/// A CoR farther than this many patch radii from the patch's centre is handled by area
/// quadrature (the closed forms lose ~(distance/size)² ε to cancellation; the quadrature's
/// error is below 1e-16 from 3 radii out).
pub(crate) const FAR_FIELD: f64 = 4.0;

/// The friction integrals of `pressure` for the CoR `cor` (m).
pub(crate) fn cor_integrals(pressure: &Pressure, cor: [f64; 2], want_k: bool) -> CorIntegrals {
    let d = [cor[0] - pressure.centre[0], cor[1] - pressure.centre[1]];
    let reach = FAR_FIELD * pressure.radius;
    let far = d[0] * d[0] + d[1] * d[1] > reach * reach;
    if far {
        far_field(pressure, cor, want_k)
    } else {
        near_field(pressure, cor, want_k)
    }
}

/// The closed forms (and the arc quadrature), valid for any CoR; they lose about
/// `log10(|c|/size)` digits to cancellation for far CoRs.
pub(crate) fn near_field(pressure: &Pressure, cor: [f64; 2], want_k: bool) -> CorIntegrals {
    // ρ = alpha + beta·(p − c) on the patch.
    let alpha = pressure.affine(cor);
    let beta = [pressure.a, pressure.b];
    let mut out = match pressure.region {
        Region::Polygon { ref v, n } => {
            let mut acc = CorIntegrals::default();
            for i in 0..n {
                let a = v[i];
                let b = v[(i + 1) % n];
                friction_polygon::edge(
                    [a[0] - cor[0], a[1] - cor[1]],
                    [b[0] - cor[0], b[1] - cor[1]],
                    alpha,
                    beta,
                    want_k,
                    &mut acc,
                );
            }
            acc
        }
        Region::Segment { r, e, u0 } => {
            if u0 <= -r {
                let mut out = friction_circle::disc_elliptic(r, cor, alpha, beta);
                if want_k {
                    out.k = disc_k_by_differences(pressure, r, cor);
                }
                out
            } else {
                friction_circle::segment_fan(r, e, u0, cor, alpha, beta, want_k)
            }
        }
    };
    out.im = out.ir + cor[0] * out.iu[0] + cor[1] * out.iu[1];
    out
}

/// `k = −∂iu/∂c` for the whole disc by central differences of the elliptic closed form (step
/// `1e-5 r`: relative error ~1e-10 away from the rim, ample for Newton's Jacobian).
fn disc_k_by_differences(pressure: &Pressure, r: f64, cor: [f64; 2]) -> [f64; 3] {
    let h = 1e-5 * r;
    let beta = [pressure.a, pressure.b];
    let iu = |c: [f64; 2]| friction_circle::disc_elliptic(r, c, pressure.affine(c), beta).iu;
    let xp = iu([cor[0] + h, cor[1]]);
    let xm = iu([cor[0] - h, cor[1]]);
    let yp = iu([cor[0], cor[1] + h]);
    let ym = iu([cor[0], cor[1] - h]);
    let s = -0.5 / h;
    let kxx = s * (xp[0] - xm[0]);
    let kyy = s * (yp[1] - ym[1]);
    let kxy = 0.5 * s * ((xp[1] - xm[1]) + (yp[0] - ym[0]));
    [kxx, kxy, kyy]
}

/// Area quadrature for a CoR far from the patch: the integrand is smooth (analytic) there.
pub(crate) fn far_field(pressure: &Pressure, cor: [f64; 2], want_k: bool) -> CorIntegrals {
    let mut acc = CorIntegrals::default();
    match pressure.region {
        Region::Polygon { ref v, n } => {
            if n < 3 {
                return acc;
            }
            // Triangle fan from v[0], each triangle by the collapsed-square (Duffy) map.
            let v0 = v[0];
            for i in 1..n - 1 {
                let (v1, v2) = (v[i], v[i + 1]);
                let e1 = [v1[0] - v0[0], v1[1] - v0[1]];
                let e2 = [v2[0] - v1[0], v2[1] - v1[1]];
                let jac = e1[0] * e2[1] - e1[1] * e2[0];
                if jac == 0.0 {
                    continue;
                }
                super::gauss::gl16(0.0, 1.0, |s, ws| {
                    super::gauss::gl16(0.0, 1.0, |t, wt| {
                        let p = [
                            v0[0] + s * (e1[0] + t * e2[0]),
                            v0[1] + s * (e1[1] + t * e2[1]),
                        ];
                        let wr = ws * wt * s * jac * pressure.affine(p);
                        acc.add_point(wr, p, [p[0] - cor[0], p[1] - cor[1]], want_k);
                    });
                });
            }
        }
        Region::Segment { r, e, u0 } => {
            // u = r cos φ, v = r sin φ · t, φ ∈ [0, θ], t ∈ [−1, 1]; dA = r² sin²φ dφ dt.
            let th = libm::acos((u0 / r).clamp(-1.0, 1.0));
            super::gauss::gl16(0.0, th, |ph, wp| {
                let (sn, cs) = (libm::sin(ph), libm::cos(ph));
                super::gauss::gl16(-1.0, 1.0, |t, wt| {
                    let u = r * cs;
                    let vv = r * sn * t;
                    let p = [u * e[0] - vv * e[1], u * e[1] + vv * e[0]];
                    let wr = wp * wt * r * r * sn * sn * pressure.affine(p);
                    acc.add_point(wr, p, [p[0] - cor[0], p[1] - cor[1]], want_k);
                });
            });
        }
    }
    acc
}
