//! The sensor → sole transform of Eqs. 1–2 with its constant parts precomputed once, so the
//! per-sample cost is two rotations and one cross product. Same result as
//! [`Mounting::ground_reaction`] (tested), which stays the reference.

use crate::model::wrench::{Mounting, Wrench, cross, rotate};

/// [`Mounting`] prepared for the hot path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorToSole {
    rotation: [[f32; 3]; 3],
    offset: [f32; 3],
    /// `-m0 g` (N): the ground also carries the mass below the sensor.
    force_bias: [f32; 3],
    /// `-(r_cm × m0 g)` (N·m).
    moment_bias: [f32; 3],
}

impl SensorToSole {
    /// Precomputes the constant terms of `mounting` (assumed validated).
    pub fn new(mounting: &Mounting<f32>) -> Self {
        let weight = [0.0, 0.0, -(mounting.mass_below * 9.806_65)];
        let grav = cross(mounting.mass_centre, weight);
        Self {
            rotation: mounting.rotation,
            offset: mounting.offset,
            force_bias: [-weight[0], -weight[1], -weight[2]],
            moment_bias: [-grav[0], -grav[1], -grav[2]],
        }
    }

    /// Ground-reaction wrench about `o` in sole axes from the sensor's reading (Eqs. 1–2):
    /// `F = -Q F' - m0 g`, `M_o = -r1 × Q F' - Q M' - r_cm × m0 g`.
    #[inline]
    pub fn ground_reaction(&self, sensor: &Wrench<f32>) -> Wrench<f32> {
        let qf = rotate(&self.rotation, sensor.force);
        let qm = rotate(&self.rotation, sensor.moment);
        let arm = cross(self.offset, qf);
        Wrench {
            force: [
                self.force_bias[0] - qf[0],
                self.force_bias[1] - qf[1],
                self.force_bias[2] - qf[2],
            ],
            moment: [
                self.moment_bias[0] - arm[0] - qm[0],
                self.moment_bias[1] - arm[1] - qm[1],
                self.moment_bias[2] - arm[2] - qm[2],
            ],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_transform() {
        let (c, s) = (0.8f32, 0.6f32);
        let m = Mounting {
            rotation: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
            offset: [0.01, -0.02, 0.08],
            mass_below: 0.4,
            mass_centre: [0.02, 0.01, 0.03],
        };
        m.validate().unwrap();
        let fast = SensorToSole::new(&m);
        let w = Wrench::new([3.0, -4.0, -150.0], [0.5, -0.7, 0.2]);
        let (a, b) = (fast.ground_reaction(&w), m.ground_reaction(&w));
        for i in 0..3 {
            assert!((a.force[i] - b.force[i]).abs() < 1e-4, "{a:?} {b:?}");
            assert!((a.moment[i] - b.moment[i]).abs() < 1e-5, "{a:?} {b:?}");
        }
    }
}
