//! Friction integrals of the circular sole. Whole disc, linear pressure: paper Appendix B —
//! Green's theorem turns the area integrals into boundary integrals of `|p − c|` times
//! trigonometric polynomials, which are complete elliptic integrals with
//! `m = k² = 4Rλ/(R+λ)²`. Circular segment (clipped pressure): the triangle fan about the CoR,
//! chord in closed form, arc by Gauss–Legendre panels graded towards the point nearest the CoR.

use super::cor_integrals::CorIntegrals;
use super::elliptic::p012;
use super::friction_polygon;
use super::gauss::gl16;

/// Whole disc of radius `r`, pressure `ρ = alpha + beta·(p − c)` (Appendix B).
pub(crate) fn disc_elliptic(r: f64, cor: [f64; 2], alpha: f64, beta: [f64; 2]) -> CorIntegrals {
    let lam = libm::hypot(cor[0], cor[1]);
    let (cs, sn) = if lam > 0.0 {
        (cor[0] / lam, cor[1] / lam)
    } else {
        (1.0, 0.0)
    };
    // Frame rotated so that the CoR lies at (λ, 0).
    let bx = beta[0] * cs + beta[1] * sn;
    let by = -beta[0] * sn + beta[1] * cs;
    let rl = r + lam;
    let m = 4.0 * r * lam / (rl * rl);
    let [p0, p1, p2] = p012(m);
    // C_k = ∫₀^{2π} |q| cos^k θ dθ.
    let c0 = 4.0 * rl * p0;
    let c1 = 4.0 * rl * (2.0 * p1 - p0);
    let c2 = 4.0 * rl * (4.0 * p2 - 4.0 * p1 + p0);
    // ∮|q| n ds, ∮(β·q)|q| n ds, ∫|q| dA, ∮(β·q)|q|(q·n) ds.
    let b1x = r * c1;
    let b2 = [r * bx * (r * c2 - lam * c1), r * r * by * (c0 - c2)];
    let a1 = r / 3.0 * (r * c0 - lam * c1);
    let b3 = r * bx * ((r * r + lam * lam) * c1 - r * lam * (c2 + c0));
    let iux = alpha * b1x + b2[0] - bx * a1;
    let iuy = b2[1] - by * a1;
    CorIntegrals {
        iu: [iux * cs - iuy * sn, iux * sn + iuy * cs],
        ir: alpha * a1 + 0.25 * b3,
        im: 0.0,
        k: [0.0; 3],
    }
}

/// Circular segment `|p| ≤ r`, `p·e ≥ u0` (`u0 ≤ −r`: whole disc), pressure
/// `ρ = alpha + beta·(p − c)`: fan about the CoR, arc by graded Gauss–Legendre panels.
pub(crate) fn segment_fan(
    r: f64,
    e: [f64; 2],
    u0: f64,
    cor: [f64; 2],
    alpha: f64,
    beta: [f64; 2],
    want_k: bool,
) -> CorIntegrals {
    let mut acc = CorIntegrals::default();
    let phi_e = libm::atan2(e[1], e[0]);
    let full = u0 <= -r;
    let half = if full {
        core::f64::consts::PI
    } else {
        libm::acos((u0 / r).clamp(-1.0, 1.0))
    };
    let (t1, t2) = (phi_e - half, phi_e + half);
    let lam = libm::hypot(cor[0], cor[1]);
    // The integrand's nearest complex singularity is |ln(λ/r)| away from the real θ axis.
    let delta = if lam > 0.0 {
        libm::fabs(libm::log(lam / r))
    } else {
        f64::INFINITY
    };
    let theta_c = libm::atan2(cor[1], cor[0]);
    let mut arc = |a: f64, b: f64| {
        gl16(a, b, |th, w| {
            let (s, c) = (libm::sin(th), libm::cos(th));
            let p = [r * c - cor[0], r * s - cor[1]];
            let pn = libm::sqrt(p[0] * p[0] + p[1] * p[1]);
            if pn == 0.0 {
                return;
            }
            let cr = w * (r * r - r * (cor[0] * c + cor[1] * s));
            let bp = beta[0] * p[0] + beta[1] * p[1];
            let f = cr * (0.5 * alpha + bp / 3.0) / pn;
            acc.iu[0] += f * p[0];
            acc.iu[1] += f * p[1];
            acc.ir += cr * (alpha / 3.0 + 0.25 * bp) * pn;
            if want_k {
                let g = cr * (alpha + 0.5 * bp) / (pn * pn * pn);
                acc.k[0] += g * p[1] * p[1];
                acc.k[1] -= g * p[0] * p[1];
                acc.k[2] += g * p[0] * p[0];
            }
        });
    };
    // Split the arc at the point nearest the CoR's angle, grade panels geometrically from it.
    let mut tc = theta_c;
    let two_pi = 2.0 * core::f64::consts::PI;
    // Bring theta_c to the representative closest to the arc's middle.
    // Both angles come from `atan2` (in [−π, π]), so one step suffices.
    if tc - phi_e > core::f64::consts::PI {
        tc -= two_pi;
    }
    if tc - phi_e < -core::f64::consts::PI {
        tc += two_pi;
    }
    // `max`/`min`, not `clamp`: no panic for a NaN bound (a degenerate segment).
    let split = tc.max(t1).min(t2);
    let off = libm::fabs(tc - split);
    let first = delta.max(off).max(1e-12);
    graded(split, t2, first, &mut arc);
    graded(split, t1, first, &mut arc);
    if !full {
        let a = [r * libm::cos(t2) - cor[0], r * libm::sin(t2) - cor[1]];
        let b = [r * libm::cos(t1) - cor[0], r * libm::sin(t1) - cor[1]];
        friction_polygon::edge(a, b, alpha, beta, want_k, &mut acc);
    }
    acc
}

/// Integrates `f` over `[from, to]` (either order, signed) with panels whose length grows
/// geometrically (×3) from `first` at `from`, where the integrand may be nearly singular.
/// Nothing is added for a non-finite interval or `first`; at most [`MAX_PANELS`] panels.
fn graded(from: f64, to: f64, first: f64, f: &mut impl FnMut(f64, f64)) {
    let span = to - from;
    if span == 0.0 || !span.is_finite() || first.is_nan() || first <= 0.0 {
        return;
    }
    let sign = if span > 0.0 { 1.0 } else { -1.0 };
    let len = libm::fabs(span);
    let mut d0 = 0.0;
    let mut d1 = first.min(len);
    for _ in 0..MAX_PANELS {
        // Panels of width ≤ 1 rad away from the singularity keep the rule accurate.
        let (a, b) = (from + sign * d0, from + sign * d1);
        if sign > 0.0 {
            f(a, b)
        } else {
            f(b, a)
        }
        if d1 >= len {
            break;
        }
        d0 = d1;
        d1 = (3.0 * d1).min(d1 + 1.0).min(len);
    }
}

/// Panels of [`graded`]: from a first panel of `1e-12` rad, ×3 up to 1 rad (26 panels), then
/// 1 rad each over at most 2π (7 more); the cap only guards against a bug.
const MAX_PANELS: usize = 64;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn graded_is_bounded_for_any_interval() {
        for (from, to, first) in [
            (0.0, f64::NAN, 1e-12),
            (f64::NAN, 1.0, 1e-12),
            (0.0, f64::INFINITY, 1e-12),
            (0.0, 1e300, 1e-12),
            (0.0, 1.0, f64::NAN),
            (0.0, 1.0, 0.0),
        ] {
            let mut calls = 0;
            graded(from, to, first, &mut |_, _| calls += 1);
            assert!(calls <= MAX_PANELS, "{from} {to} {first}: {calls}");
        }
        // The widest arc the model integrates (2π from a 1e-12 rad first panel) fits the cap.
        let mut panels = 0;
        graded(0.0, 2.0 * core::f64::consts::PI, 1e-12, &mut |_, _| {
            panels += 1
        });
        assert!(panels > 0 && panels <= 40, "{panels}");
        // Degenerate segments (NaN chord angle) give NaN or zero integrals, never a panic.
        let out = segment_fan(
            0.1,
            [1.0, 0.0],
            f64::NAN,
            [0.05, 0.0],
            1.0,
            [0.0, 0.0],
            true,
        );
        assert!(!out.ir.is_infinite());
    }
}
