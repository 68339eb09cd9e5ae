//! [`SlipLimit`] answered by the exact `f64` model (clipped pressure): the reference for host
//! tests and the firmware's exact-model benchmark.

use crate::model::contact::{Contact, PressureLaw};
use crate::model::sole::Sole;
use crate::slip_limit::{SlipLimit, SlipQuery};

/// The exact model of one sole.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ExactLimit {
    sole: Sole<f64>,
}

impl ExactLimit {
    /// The exact limit of `sole`.
    pub fn new(sole: Sole<f64>) -> Self {
        ExactLimit { sole }
    }

    /// The sole.
    pub fn sole(&self) -> Sole<f64> {
        self.sole
    }
}

/// `None` for a query the model refuses: non-finite values, `fz ≤ 0`, a ZMP on or outside the
/// sole, or any input outside the model's supported range (`crate::model::range`; e.g. `fz` above
/// 1e9 N or a sole size outside 1e-6..=1e3 m).
impl SlipLimit for ExactLimit {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        let zmp = [q.zmp[0] as f64, q.zmp[1] as f64];
        let c = Contact::new(self.sole, 1.0, q.fz as f64, zmp, PressureLaw::Clipped).ok()?;
        let u = c
            .utilization([q.force[0] as f64, q.force[1] as f64], q.mz as f64)
            .ok()?;
        u.is_finite().then_some(u as f32)
    }
}
