//! The slip checks a user would pick instead of soleguard, timed on the same contact samples:
//! the contact wrench cone of Caron, Pham & Nakamura (2015) and the ellipsoid limit
//! surface of Howe & Cutkosky (1996), each behind the same sensor → sole transform as the monitor.
//! The formulas are those of `crates/soleguard-baselines`; `build.rs` runs that crate on the same
//! samples and the firmware requires the same verdict counts (see `main.rs`).

use soleguard::model::wrench::{Mounting, Wrench, cross, rotate};

/// The monitor's sensor → sole transform (`soleguard`'s private `monitor::frame::SensorToSole`,
/// the same `f32` operations in the same order): constants precomputed from the mounting, per
/// sample two rotations and one cross product (Eqs. 1–2).
#[derive(Clone, Copy)]
pub struct Transform {
    rotation: [[f32; 3]; 3],
    offset: [f32; 3],
    force_bias: [f32; 3],
    moment_bias: [f32; 3],
}

impl Transform {
    /// Precomputes the constant terms of `mounting`.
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

    /// Ground-reaction wrench about the sole centre `o`, sole axes:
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

/// Rows of the contact wrench cone's face form.
pub const CWC_ROWS: usize = 16;

/// The face form `U w ≤ 0` of the contact wrench cone of a rectangular sole of half-length `x`
/// (along x) and half-width `y` with friction pyramids of coefficient `mu` at its corners
/// (Caron, Pham & Nakamura 2015, Eq. 7), `w = (fx, fy, fz, τx, τy, τz)` about the sole centre.
/// Rows 0–3: `|fx|, |fy| ≤ μ fz`; 4–7: `|τx| ≤ y fz`, `|τy| ≤ x fz`; 8–15: the yaw bounds
/// `±(y fx ∓ μ τx) ± (x fy ∓ μ τy) ∓ τz ≤ μ (x + y) fz` (`soleguard_baselines::contact_wrench_cone`).
pub const fn cwc_face_matrix(x: f32, y: f32, mu: f32) -> [[f32; 6]; CWC_ROWS] {
    let c = -(x + y) * mu;
    [
        [-1.0, 0.0, -mu, 0.0, 0.0, 0.0],
        [1.0, 0.0, -mu, 0.0, 0.0, 0.0],
        [0.0, -1.0, -mu, 0.0, 0.0, 0.0],
        [0.0, 1.0, -mu, 0.0, 0.0, 0.0],
        [0.0, 0.0, -y, -1.0, 0.0, 0.0],
        [0.0, 0.0, -y, 1.0, 0.0, 0.0],
        [0.0, 0.0, -x, 0.0, -1.0, 0.0],
        [0.0, 0.0, -x, 0.0, 1.0, 0.0],
        [-y, -x, c, mu, mu, -1.0],
        [-y, x, c, mu, -mu, -1.0],
        [y, -x, c, -mu, mu, -1.0],
        [y, x, c, -mu, -mu, -1.0],
        [y, x, c, mu, mu, 1.0],
        [y, -x, c, mu, -mu, 1.0],
        [-y, x, c, -mu, mu, 1.0],
        [-y, -x, c, -mu, -mu, 1.0],
    ]
}

/// `true` iff `w` (ground reaction about `o`, sole axes) is inside the cone `u w ≤ 0`: all 16
/// rows, no early exit (constant time, as a monitor's check must be).
#[inline]
pub fn cwc_contains(u: &[[f32; 6]; CWC_ROWS], w: &Wrench<f32>) -> bool {
    let v = [
        w.force[0],
        w.force[1],
        w.force[2],
        w.moment[0],
        w.moment[1],
        w.moment[2],
    ];
    let mut inside = true;
    for row in u {
        let mut s = 0.0;
        for (a, b) in row.iter().zip(&v) {
            s += a * b;
        }
        inside &= s <= 0.0;
    }
    inside
}

/// The same cone in `soleguard-baselines`' closed form (`contact_wrench_cone`): the 16 rows with their
/// common terms shared, `|·|` for each pair of rows.
#[inline]
pub fn cwc_closed_contains(x: f32, y: f32, mu: f32, w: &Wrench<f32>) -> bool {
    let [fx, fy, fz] = w.force;
    let [tx, ty, tz] = w.moment;
    let cap = mu * (x + y) * fz;
    let tz_min = -cap + (y * fx - mu * tx).abs() + (x * fy - mu * ty).abs();
    let tz_max = cap - (y * fx + mu * tx).abs() - (x * fy + mu * ty).abs();
    let mfz = mu * fz;
    (fz > 0.0)
        & (fx.abs() <= mfz)
        & (fy.abs() <= mfz)
        & (tx.abs() <= y * fz)
        & (ty.abs() <= x * fz)
        & (tz_min <= tz)
        & (tz <= tz_max)
}

/// The ellipsoid limit surface `(|F|/(μ Fz))² + (Mz_p/(k μ Fz))² ≤ 1` (`soleguard-baselines`'
/// `ellipsoid_utilization ≤ 1`), `Mz_p` the yaw moment about the ZMP `p = (-My, Mx)/Fz` and
/// `k μ Fz` the centred pure-spin capacity (`k = mz_max_centred(sole, 1, 1)`, from `build.rs`).
/// Multiplied through by `k² μ² Fz⁴ > 0`, without a division or root:
/// `(Fz Mz + Mx Fx + My Fy)² ≤ k² Fz² (μ² Fz² − Fx² − Fy²)`.
#[inline]
pub fn ellipsoid_contains(mu: f32, k: f32, w: &Wrench<f32>) -> bool {
    let [fx, fy, fz] = w.force;
    let [mx, my, mz] = w.moment;
    let p = fz * mz + mx * fx + my * fy; // Fz · Mz about the ZMP
    let q = fz * fz;
    (fz > 0.0) & (p * p <= k * k * q * (mu * mu * q - (fx * fx + fy * fy)))
}
