//! Wrenches, the sensor mounting and the sensor → sole transform (paper Eqs. 1–2), and the ZMP (Eqs. 3–4).

use super::real::Real;

/// A force (N) and a moment (N·m) about a stated point, in a stated frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Wrench<T = f64> {
    /// Force `(Fx, Fy, Fz)` (N).
    pub force: [T; 3],
    /// Moment `(Mx, My, Mz)` (N·m).
    pub moment: [T; 3],
}

impl<T: Real> Wrench<T> {
    /// A wrench from its force (N) and moment (N·m).
    pub const fn new(force: [T; 3], moment: [T; 3]) -> Self {
        Self { force, moment }
    }

    /// `true` iff no component is NaN or infinite.
    pub fn is_finite(&self) -> bool {
        self.force
            .iter()
            .chain(self.moment.iter())
            .all(|x| x.is_finite())
    }

    /// The zero-moment point `(px, py) = (-My/Fz, Mx/Fz)` (m) of a ground-reaction wrench about the
    /// sole origin (Eq. 4), or `None` when `Fz ≤ 0` or the result is not finite.
    pub fn zmp(&self) -> Option<[T; 2]> {
        let fz = self.force[2];
        // Written so that a NaN Fz also yields None.
        if fz.partial_cmp(&T::ZERO) != Some(core::cmp::Ordering::Greater) {
            return None;
        }
        let p = [-self.moment[1] / fz, self.moment[0] / fz];
        (p[0].is_finite() && p[1].is_finite()).then_some(p)
    }

    /// Yaw moment about the vertical through the point `p` (N·m): `Mz - (px Fy - py Fx)`.
    pub fn yaw_moment_about(&self, p: [T; 2]) -> T {
        self.moment[2] - (p[0] * self.force[1] - p[1] * self.force[0])
    }
}

/// Cross product `a × b`.
pub fn cross<T: Real>(a: [T; 3], b: [T; 3]) -> [T; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Matrix-vector product `q v` for a row-major 3×3 matrix.
pub fn rotate<T: Real>(q: &[[T; 3]; 3], v: [T; 3]) -> [T; 3] {
    [
        q[0][0] * v[0] + q[0][1] * v[1] + q[0][2] * v[2],
        q[1][0] * v[0] + q[1][1] * v[1] + q[1][2] * v[2],
        q[2][0] * v[0] + q[2][1] * v[1] + q[2][2] * v[2],
    ]
}

/// How the ankle F/T sensor sits on the foot (paper Eqs. 1–2).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Mounting<T = f64> {
    /// Rotation `Q` from sensor axes to sole axes (row-major, orthonormal).
    pub rotation: [[T; 3]; 3],
    /// Sensor origin `r1` in the sole frame (m).
    pub offset: [T; 3],
    /// Mass `m0` of everything below the sensor (kg).
    pub mass_below: T,
    /// Centre of mass `r_cm` of that mass in the sole frame (m).
    pub mass_centre: [T; 3],
}

/// Why a mounting is not usable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum MountingError {
    /// A component is NaN or infinite.
    NonFinite,
    /// The mass below the sensor is negative.
    NegativeMass,
    /// The rotation is not orthonormal with determinant +1 (tolerance 1e-3).
    NotARotation,
}

impl core::fmt::Display for MountingError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            MountingError::NonFinite => {
                "mounting: a rotation, offset or mass_centre component or mass_below is NaN or \
                 infinite"
            }
            MountingError::NegativeMass => {
                "mounting: mass_below is negative (the mass below the sensor, kg, is >= 0)"
            }
            MountingError::NotARotation => {
                "mounting: rotation is not orthonormal with determinant +1 (row i = sole axis i \
                 in sensor axes, sensor -> sole; determinant -1 means a mirrored axis, usually a \
                 sensor's flipped-z or left-handed sign convention)"
            }
        })
    }
}

impl core::error::Error for MountingError {}

impl<T: Real> Mounting<T> {
    /// Sensor axes = sole axes, sensor origin `height` (m) above the sole centre, no mass below.
    pub fn aligned(height: T) -> Self {
        let (o, z) = (T::ONE, T::ZERO);
        Self {
            rotation: [[o, z, z], [z, o, z], [z, z, o]],
            offset: [z, z, height],
            mass_below: z,
            mass_centre: [z, z, z],
        }
    }

    /// Checks finiteness, the mass sign and that `rotation` is a proper rotation.
    pub fn validate(&self) -> Result<(), MountingError> {
        let q = &self.rotation;
        let all = q
            .iter()
            .flatten()
            .chain(self.offset.iter())
            .chain(self.mass_centre.iter())
            .chain(core::iter::once(&self.mass_below));
        if !all.into_iter().all(|x| x.is_finite()) {
            return Err(MountingError::NonFinite);
        }
        if self.mass_below < T::ZERO {
            return Err(MountingError::NegativeMass);
        }
        let tol = T::from_f64(1e-3);
        for i in 0..3 {
            for j in 0..3 {
                let dot = q[i][0] * q[j][0] + q[i][1] * q[j][1] + q[i][2] * q[j][2];
                let want = if i == j { T::ONE } else { T::ZERO };
                if (dot - want).abs() > tol {
                    return Err(MountingError::NotARotation);
                }
            }
        }
        let det = q[0][0] * (q[1][1] * q[2][2] - q[1][2] * q[2][1])
            - q[0][1] * (q[1][0] * q[2][2] - q[1][2] * q[2][0])
            + q[0][2] * (q[1][0] * q[2][1] - q[1][1] * q[2][0]);
        if (det - T::ONE).abs() > tol {
            return Err(MountingError::NotARotation);
        }
        Ok(())
    }

    /// Ground-reaction wrench on the foot about the sole origin, in sole axes, from the wrench the
    /// leg exerts on the foot as the sensor reports it (Eqs. 1–2, foot at rest):
    /// `F = -(Q F' + m0 g)`, `M_o = -(r1 × Q F' + Q M' + r_cm × m0 g)`, `g = (0, 0, -9.80665)` m/s².
    pub fn ground_reaction(&self, sensor: &Wrench<T>) -> Wrench<T> {
        let qf = rotate(&self.rotation, sensor.force);
        let qm = rotate(&self.rotation, sensor.moment);
        let weight = [T::ZERO, T::ZERO, -(self.mass_below * T::G)];
        let arm = cross(self.offset, qf);
        let grav = cross(self.mass_centre, weight);
        Wrench {
            force: [
                -(qf[0] + weight[0]),
                -(qf[1] + weight[1]),
                -(qf[2] + weight[2]),
            ],
            moment: [
                -(arm[0] + qm[0] + grav[0]),
                -(arm[1] + qm[1] + grav[1]),
                -(arm[2] + qm[2] + grav[2]),
            ],
        }
    }

    /// The sensor reading that [`Self::ground_reaction`] maps to `ground` (its inverse; for
    /// synthesising traces): `F' = Qᵀ(-F - m0 g)`, `M' = Qᵀ(-M_o - r1 × Q F' - r_cm × m0 g)`.
    pub fn sensor_reading(&self, ground: &Wrench<T>) -> Wrench<T> {
        let weight = [T::ZERO, T::ZERO, -(self.mass_below * T::G)];
        let qf = [
            -ground.force[0] - weight[0],
            -ground.force[1] - weight[1],
            -ground.force[2] - weight[2],
        ];
        let arm = cross(self.offset, qf);
        let grav = cross(self.mass_centre, weight);
        let qm = [
            -ground.moment[0] - arm[0] - grav[0],
            -ground.moment[1] - arm[1] - grav[1],
            -ground.moment[2] - arm[2] - grav[2],
        ];
        let q = &self.rotation;
        let qt = [
            [q[0][0], q[1][0], q[2][0]],
            [q[0][1], q[1][1], q[2][1]],
            [q[0][2], q[1][2], q[2][2]],
        ];
        Wrench {
            force: rotate(&qt, qf),
            moment: rotate(&qt, qm),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zmp_of_a_pure_push_at_a_point() {
        // Fz = 100 N acting at (0.02, -0.01): M = p × F = (py Fz, -px Fz, 0).
        let w = Wrench::new([0.0, 0.0, 100.0], [-1.0, -2.0, 0.0]);
        let p = w.zmp().unwrap();
        assert!((p[0] - 0.02).abs() < 1e-12 && (p[1] + 0.01).abs() < 1e-12);
        assert_eq!(Wrench::new([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]).zmp(), None);
        assert_eq!(Wrench::new([0.0, 0.0, -5.0], [1.0, 0.0, 0.0]).zmp(), None);
    }

    #[test]
    fn aligned_sensor_above_the_sole() {
        // The leg pushes down 200 N and forward 10 N at a sensor 0.1 m above o; the ground
        // pushes back: F = (-10, 0, 200); the 10 N at 0.1 m height tilts the ZMP.
        let m = Mounting::aligned(0.1);
        m.validate().unwrap();
        let g = m.ground_reaction(&Wrench::new([10.0, 0.0, -200.0], [0.0, 0.0, 0.0]));
        assert_eq!(g.force, [-10.0, 0.0, 200.0]);
        // M_o = -(r1 × F') = -((0,0,0.1) × (10,0,-200)) = -(0, 1, 0)
        assert!((g.moment[1] + 1.0).abs() < 1e-12);
        let back = m.sensor_reading(&g);
        assert!((back.force[0] - 10.0).abs() < 1e-12 && (back.force[2] + 200.0).abs() < 1e-12);
    }

    #[test]
    fn rotation_and_mass_round_trip() {
        let m = Mounting {
            rotation: [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            offset: [0.01, -0.02, 0.08],
            mass_below: 0.4,
            mass_centre: [0.02, 0.0, 0.03],
        };
        m.validate().unwrap();
        let s = Wrench::new([3.0, -4.0, -150.0], [0.5, -0.7, 0.2]);
        let back = m.sensor_reading(&m.ground_reaction(&s));
        for i in 0..3 {
            assert!((back.force[i] - s.force[i]).abs() < 1e-12);
            assert!((back.moment[i] - s.moment[i]).abs() < 1e-12);
        }
        // Standing still with no load from the leg, the ground carries the foot's weight.
        let still = m.ground_reaction(&Wrench::default());
        assert!((still.force[2] - 0.4 * 9.80665).abs() < 1e-12);
        assert!((still.zmp().unwrap()[0] - 0.02).abs() < 1e-12);
    }

    #[test]
    fn bad_mountings_are_rejected() {
        let mut m = Mounting::<f64>::aligned(0.05);
        m.rotation[0][0] = -1.0;
        assert_eq!(m.validate(), Err(MountingError::NotARotation));
        let mut m = Mounting::<f64>::aligned(0.05);
        m.mass_below = f64::NAN;
        assert_eq!(m.validate(), Err(MountingError::NonFinite));
        m.mass_below = -1.0;
        assert_eq!(m.validate(), Err(MountingError::NegativeMass));
    }
}
