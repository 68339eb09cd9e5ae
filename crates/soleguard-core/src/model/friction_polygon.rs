//! Friction integrals over a polygon in closed form: the polygon is the signed triangle fan of
//! its edges about the CoR; each triangle (CoR, edge) integrates in polar coordinates about the
//! CoR to logarithms (`asinh`) and square roots (paper Appendix A, generalised to any straight
//! edge, which also covers the rectangle clipped by the zero-pressure line).

use super::cor_integrals::CorIntegrals;

/// Adds the triangle `(c, a, b)` (`a`, `b` relative to the CoR `c`, m) for the pressure
/// `ρ = alpha + beta·q`; signed by the edge orientation (counter-clockwise polygon: positive).
pub(crate) fn edge(
    a: [f64; 2],
    b: [f64; 2],
    alpha: f64,
    beta: [f64; 2],
    want_k: bool,
    acc: &mut CorIntegrals,
) {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = libm::hypot(d[0], d[1]);
    if len == 0.0 {
        return;
    }
    let t = [d[0] / len, d[1] / len];
    // Outward normal of a counter-clockwise edge; h = signed distance of the edge line from c.
    let n = [t[1], -t[0]];
    let h = a[0] * n[0] + a[1] * n[1];
    if h == 0.0 {
        // CoR on the edge's line: the triangle is flat.
        return;
    }
    let ta = a[0] * t[0] + a[1] * t[1];
    let tb = b[0] * t[0] + b[1] * t[1];
    let h2 = h * h;
    let ah = h.abs();
    let sa = libm::sqrt(h2 + ta * ta);
    let sb = libm::sqrt(h2 + tb * tb);
    let same_side = ta * tb > 0.0;
    // Differences written without cancellation.
    let dt2 = (tb - ta) * (tb + ta);
    let ds = dt2 / (sa + sb); // sb − sa
    let j0 = if same_side {
        libm::asinh(dt2 / (tb * sa + ta * sb))
    } else {
        libm::asinh(tb / ah) - libm::asinh(ta / ah)
    }; // ∫ dτ / s
    let tsd = tb * ds + (tb - ta) * sa; // tb sb − ta sa
    let j1 = ds; // ∫ τ / s
    let j2 = 0.5 * (tsd - h2 * j0); // ∫ τ² / s
    let js = 0.5 * (tsd + h2 * j0); // ∫ s
    let jts = ds * (sb * sb + sa * sb + sa * sa) / 3.0; // ∫ τ s
    let bn = beta[0] * n[0] + beta[1] * n[1];
    let bt = beta[0] * t[0] + beta[1] * t[1];
    let aa = 0.5 * alpha + bn * h / 3.0;
    let iu_n = h2 * (aa * j0 + bt / 3.0 * j1);
    let iu_t = h * (aa * j1 + bt / 3.0 * j2);
    acc.iu[0] += iu_n * n[0] + iu_t * t[0];
    acc.iu[1] += iu_n * n[1] + iu_t * t[1];
    acc.ir += h * ((alpha / 3.0 + bn * h / 4.0) * js + bt / 4.0 * jts);
    if want_k {
        // (I − ûûᵀ)/r = q⊥q⊥ᵀ/r³ with q⊥ = (−τ, h) in the (n, t) basis.
        let dq = if same_side {
            h2 * dt2 / ((tb * sa + ta * sb) * sa * sb)
        } else {
            tb / sb - ta / sa
        }; // h² ∫ dτ / s³
        let l1 = ds / (sa * sb); // ∫ τ / s³
        let l2 = j0 - dq; // ∫ τ² / s³
        let l3 = ds * (1.0 - h2 / (sa * sb)); // ∫ τ³ / s³
        let ap = alpha + 0.5 * h * bn;
        let bp = 0.5 * bt;
        let knn = h * (ap * l2 + bp * l3);
        let knt = -h2 * (ap * l1 + bp * l2);
        let ktt = h * (ap * dq + bp * h2 * l1);
        acc.k[0] += knn * n[0] * n[0] + 2.0 * knt * n[0] * t[0] + ktt * t[0] * t[0];
        acc.k[1] += knn * n[0] * n[1] + knt * (n[0] * t[1] + t[0] * n[1]) + ktt * t[0] * t[1];
        acc.k[2] += knn * n[1] * n[1] + 2.0 * knt * n[1] * t[1] + ktt * t[1] * t[1];
    }
}
