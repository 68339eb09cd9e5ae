//! Swing-foot yaw compensation (paper Sect. 4.3, Eqs. 39–41): turning the robot about its
//! supporting foot demands a yaw moment from that foot's friction; spinning the swing foot the
//! other way cancels it.
//!
//! Convention: yaw angles and accelerations are counter-clockwise positive seen from above
//! (about the sole frame's `z`). The yaw moment the motion demands from the supporting foot is
//! `T = J_b θ̈1 + J_s θ̈2` (Eq. 40) with `θ̈1` the body's and `θ̈2` the swing foot's angular
//! acceleration about the vertical through the supporting foot's centre `o`.
//!
//! Note on Eq. 39: the paper prints `T_b = M d θ̈1` for the body (mass `M`, centre of mass at
//! distance `d` from `o`); that is a force, not a moment. For the paper's point-mass model the
//! moment is `T_b = M d² θ̈1` (the rate of the angular momentum `M d² θ̇1`), which is what
//! [`YawModel::point_mass`] uses; give the body's yaw inertia directly with [`YawModel::new`].

/// The rotating robot as seen from the supporting foot (Fig. 25).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct YawModel {
    body_inertia: f32,
    swing_inertia: f32,
    max_swing_acceleration: f32,
}

/// Why a [`YawModel`] cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum YawError {
    /// A parameter is NaN or infinite.
    NonFinite,
    /// The body inertia is negative, or the swing-foot inertia or acceleration limit is `≤ 0`.
    NonPositive,
}

/// The swing-foot acceleration to command and what remains on the supporting foot.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct YawCompensation {
    /// Swing-foot angular acceleration `θ̈2` (rad/s²), within the joint limit (Eq. 41, capped).
    pub swing_acceleration: f32,
    /// Yaw moment the supporting foot still has to resist, `J_b θ̈1 + J_s θ̈2` (N·m, Eq. 40).
    pub residual_moment: f32,
    /// `true` when the joint limit capped `θ̈2`.
    pub limited: bool,
}

impl core::fmt::Display for YawError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            YawError::NonFinite => {
                "yaw model: body_inertia, swing_inertia or max_swing_acceleration is NaN or \
                 infinite"
            }
            YawError::NonPositive => {
                "yaw model: need body_inertia >= 0, swing_inertia > 0 (kg m^2) and \
                 max_swing_acceleration > 0 (rad/s^2)"
            }
        })
    }
}

impl core::error::Error for YawError {}

impl YawModel {
    /// From the body's yaw inertia about `o`, `J_b` (kg·m², ≥ 0), the swing foot's inertia about
    /// its own rotation axis, `J_s` (kg·m², > 0), and the swing-foot joint's acceleration limit (rad/s², > 0).
    pub fn new(
        body_inertia: f32,
        swing_inertia: f32,
        max_swing_acceleration: f32,
    ) -> Result<Self, YawError> {
        let all = [body_inertia, swing_inertia, max_swing_acceleration];
        if !all.iter().all(|x| x.is_finite()) {
            return Err(YawError::NonFinite);
        }
        if body_inertia < 0.0 || swing_inertia <= 0.0 || max_swing_acceleration <= 0.0 {
            return Err(YawError::NonPositive);
        }
        Ok(Self {
            body_inertia,
            swing_inertia,
            max_swing_acceleration,
        })
    }

    /// The paper's three-point-mass model: body plus swing foot of mass `mass` (kg) with its
    /// centre of mass `distance` (m) from `o`, so `J_b = M d²` (Eq. 39, see the module note).
    pub fn point_mass(
        mass: f32,
        distance: f32,
        swing_inertia: f32,
        max_swing_acceleration: f32,
    ) -> Result<Self, YawError> {
        if !(mass.is_finite() && distance.is_finite()) {
            return Err(YawError::NonFinite);
        }
        if mass < 0.0 {
            return Err(YawError::NonPositive);
        }
        Self::new(
            mass * distance * distance,
            swing_inertia,
            max_swing_acceleration,
        )
    }

    /// Moment of the body's rotation about `o`, `T_b = J_b θ̈1` (N·m, Eq. 39).
    pub fn body_moment(&self, body_acceleration: f32) -> f32 {
        self.body_inertia * body_acceleration
    }

    /// Total yaw moment on the supporting foot, `T = J_b θ̈1 + J_s θ̈2` (N·m, Eq. 40).
    pub fn total_moment(&self, body_acceleration: f32, swing_acceleration: f32) -> f32 {
        self.body_moment(body_acceleration) + self.swing_inertia * swing_acceleration
    }

    /// The swing-foot acceleration that cancels `T` (Eq. 41: `θ̈2 = -J_b θ̈1 / J_s`), capped at
    /// the joint limit, and the residual moment.
    pub fn compensate(&self, body_acceleration: f32) -> YawCompensation {
        self.compensate_to(body_acceleration, 0.0)
    }

    /// The smallest swing-foot acceleration that brings `|T|` down to `allowed_moment` (N·m,
    /// e.g. the friction limit with a margin; negative counts as 0), capped at the joint limit.
    /// Non-finite inputs give zero acceleration and a zero residual flagged `limited`.
    pub fn compensate_to(&self, body_acceleration: f32, allowed_moment: f32) -> YawCompensation {
        let tb = self.body_moment(body_acceleration);
        let allowed = if allowed_moment > 0.0 {
            allowed_moment
        } else {
            0.0
        };
        if !(tb.is_finite() && allowed.is_finite()) {
            return YawCompensation {
                swing_acceleration: 0.0,
                residual_moment: 0.0,
                limited: true,
            };
        }
        let target = clamp(tb, allowed);
        let wanted = (target - tb) / self.swing_inertia;
        let cap = self.max_swing_acceleration;
        let swing = clamp(wanted, cap);
        YawCompensation {
            swing_acceleration: swing,
            residual_moment: self.total_moment(body_acceleration, swing),
            limited: wanted.abs() > cap,
        }
    }
}

/// `x` limited to `[-bound, bound]` for `bound ≥ 0` (unlike `f32::clamp`, without a panic path).
fn clamp(x: f32, bound: f32) -> f32 {
    if x > bound {
        bound
    } else if x < -bound {
        -bound
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() <= 1e-5 * (1.0 + b.abs())
    }

    #[test]
    fn full_compensation_cancels_the_moment() {
        // 18 kg robot, CoM 0.1 m from the supporting foot, 0.01 kg·m² swing foot.
        let m = YawModel::point_mass(18.0, 0.1, 0.01, 1.0e4).unwrap();
        let c = m.compensate(2.0);
        // Eq. 41 with J_b = M d².
        assert!(close(c.swing_acceleration, -18.0 * 0.01 * 2.0 / 0.01));
        assert!(c.residual_moment.abs() < 1e-5 && !c.limited);
        // The swing foot turns the other way (clockwise, as in Fig. 25).
        assert!(c.swing_acceleration < 0.0);
    }

    #[test]
    fn joint_limit_leaves_a_residual() {
        let m = YawModel::new(0.5, 0.02, 30.0).unwrap();
        let c = m.compensate(4.0); // T_b = 2 N·m, wants θ̈2 = -100 rad/s²
        assert!(c.limited);
        assert_eq!(c.swing_acceleration, -30.0);
        assert!(close(c.residual_moment, 2.0 - 0.02 * 30.0));
        // Symmetric for the other sense of turning.
        let d = m.compensate(-4.0);
        assert_eq!(d.swing_acceleration, 30.0);
        assert!(close(d.residual_moment, -(2.0 - 0.6)));
    }

    #[test]
    fn compensating_down_to_an_allowed_moment_uses_the_least_acceleration() {
        let m = YawModel::new(0.5, 0.02, 1000.0).unwrap();
        // T_b = 3 N·m, the floor resists 2.25 N·m (the paper's low-friction limit).
        let c = m.compensate_to(6.0, 2.25);
        assert!(close(c.residual_moment, 2.25) && !c.limited);
        assert!(close(c.swing_acceleration, -0.75 / 0.02));
        // Already within the limit: no motion.
        let c = m.compensate_to(1.0, 2.25);
        assert_eq!(c.swing_acceleration, 0.0);
        assert!(close(c.residual_moment, 0.5));
    }

    #[test]
    fn point_mass_moment_is_the_rate_of_angular_momentum() {
        // First principles, independent of Eq. 39: a point mass at radius d on a rotating arm;
        // the moment about o is r × (M a) with the tangential acceleration a = d θ̈.
        let (mass, d, acc) = (12.0f32, 0.15f32, 3.0f32);
        let (r, a) = ([d, 0.0], [0.0, d * acc]);
        let moment = r[0] * mass * a[1] - r[1] * mass * a[0];
        let m = YawModel::point_mass(mass, d, 0.01, 1.0).unwrap();
        assert!(close(m.body_moment(acc), moment));
    }

    #[test]
    fn bad_parameters_and_inputs() {
        assert_eq!(YawModel::new(1.0, 0.0, 1.0), Err(YawError::NonPositive));
        assert_eq!(YawModel::new(-1.0, 0.1, 1.0), Err(YawError::NonPositive));
        assert_eq!(YawModel::new(1.0, 0.1, f32::NAN), Err(YawError::NonFinite));
        assert_eq!(
            YawModel::point_mass(f32::INFINITY, 0.1, 0.1, 1.0),
            Err(YawError::NonFinite)
        );
        let m = YawModel::new(1.0, 0.1, 1.0).unwrap();
        let c = m.compensate(f32::NAN);
        assert_eq!(c.swing_acceleration, 0.0);
        assert!(c.limited && c.residual_moment == 0.0);
    }
}
