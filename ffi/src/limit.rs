//! Which friction-limit table a configured sole uses.
//!
//! SCRATCH (not for landing): an ellipsoid limit surface stands in for the shipped tables until
//! they are on main; it lets the C API and its tests be built end to end.

use soleguard::{SlipLimit, SlipQuery, Sole};

use crate::types::SoleguardConfigError;

/// The slip limit behind the C API.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Limit {
    /// Pure-spin limit `Mz_max / (μ Fz)` (m).
    spin_arm: f32,
}

impl SlipLimit for Limit {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        if q.fz.is_nan() || q.fz <= 0.0 {
            return None;
        }
        let tau = q.mz - (q.zmp[0] * q.force[1] - q.zmp[1] * q.force[0]);
        let a = (q.force[0] * q.force[0] + q.force[1] * q.force[1]) / (q.fz * q.fz);
        let b = tau / (self.spin_arm * q.fz);
        let u = libm::sqrtf(a + b * b);
        u.is_finite().then_some(u)
    }
}

/// The limit for `sole`, or why there is none.
pub(crate) fn for_sole(sole: &Sole<f32>) -> Result<Limit, SoleguardConfigError> {
    match *sole {
        Sole::Circle { r } => Ok(Limit {
            spin_arm: 2.0 / 3.0 * r,
        }),
        Sole::Rectangle { .. } => Err(SoleguardConfigError::NoTable),
    }
}
