//! Interim slip limit until the build-time `LimitTable` (issue 3) is on main: the ellipsoid limit
//! surface (Howe & Cutkosky 1996) `μ_req = √((|F|/Fz)² + (M_zmp/(k Fz))²)` about the ZMP, with
//! `k Fz` the rectangle's exact yaw capacity at `μ = 1` with the ZMP at the centre
//! (`../shared/docs/physics.md`). It ignores how an off-centre ZMP shrinks the yaw capacity: the
//! README's Baselines table measures it calling about a third of the exact model's slips safe.

use soleguard::{SlipLimit, SlipQuery};

/// The ellipsoid slip limit of a rectangular sole.
#[derive(Clone, Copy, Debug)]
pub struct Ellipsoid {
    /// Yaw capacity per unit normal force at `μ = 1`, ZMP at the centre (m).
    k: f32,
}

impl Ellipsoid {
    /// For a rectangle of half-length `l` and half-width `w` (m):
    /// `k = 1/(4lw) · 2/3 · [2lwd + l³ ln((w+d)/l) + w³ ln((l+d)/w)]`, `d = √(l² + w²)`.
    pub fn rectangle(l: f32, w: f32) -> Self {
        let d = libm::sqrtf(l * l + w * w);
        let bracket = 2.0 * l * w * d
            + l * l * l * libm::logf((w + d) / l)
            + w * w * w * libm::logf((l + d) / w);
        Self {
            k: bracket * (2.0 / 3.0) / (4.0 * l * w),
        }
    }
}

impl SlipLimit for Ellipsoid {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        if !(q.fz > 0.0 && self.k > 0.0) {
            return None;
        }
        let [px, py] = q.zmp;
        let m_zmp = q.mz - (px * q.force[1] - py * q.force[0]);
        let f = (q.force[0] * q.force[0] + q.force[1] * q.force[1]) / (q.fz * q.fz);
        let m = m_zmp / (self.k * q.fz);
        let r = libm::sqrtf(f + m * m);
        r.is_finite().then_some(r)
    }
}
