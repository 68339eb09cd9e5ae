//! The friction integrals of one centre of rotation (Eqs. 19–22 with `μ = 1`, `s = +1`), the
//! value every friction routine (polygon fan, circle, area quadrature) returns.

/// The friction integrals of one CoR, `μ = 1`, `s = +1`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct CorIntegrals {
    /// `∫ρ (p−c)/|p−c| dA` (N).
    pub iu: [f64; 2],
    /// `∫ρ |p−c| dA` (N·m).
    pub ir: f64,
    /// `∫ρ p·(p−c)/|p−c| dA` (N·m).
    pub im: f64,
    /// `∫ρ (I − ûûᵀ)/|p−c| dA` as `[kxx, kxy, kyy]` (N/m); zero unless asked for.
    pub k: [f64; 3],
}

impl CorIntegrals {
    /// Accumulates a point contribution `w ρ` at `q = p − c` (used by the quadratures).
    #[inline]
    pub(crate) fn add_point(&mut self, wr: f64, p: [f64; 2], q: [f64; 2], want_k: bool) {
        let r = libm::sqrt(q[0] * q[0] + q[1] * q[1]);
        if r == 0.0 {
            return;
        }
        let inv = 1.0 / r;
        let u = [q[0] * inv, q[1] * inv];
        self.iu[0] += wr * u[0];
        self.iu[1] += wr * u[1];
        self.ir += wr * r;
        self.im += wr * (p[0] * u[0] + p[1] * u[1]);
        if want_k {
            let s = wr * inv;
            self.k[0] += s * u[1] * u[1];
            self.k[1] -= s * u[0] * u[1];
            self.k[2] += s * u[0] * u[0];
        }
    }
}
