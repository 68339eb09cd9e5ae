//! The slip tests other people use, side by side with the exact model: the contact
//! wrench cone of Caron, Pham & Nakamura (ICRA 2015) and the ellipsoid limit surface of
//! Howe & Cutkosky (1996). Formulas as in `docs/model.md`, "Other models, for comparison".
//!
//! Used by the host tests and tools (`soleguard-host-tests`, as its `baselines` module) and by
//! `boards/qemu-f405`'s build script, whose counts of their verdicts on the bundled traces the
//! firmware's own `f32` forms must reproduce.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

use soleguard::model::sole::Sole;
use soleguard::{SlipLimit, SlipQuery};

/// Largest friction moment about the sole centre with the ZMP at the centre and no tangential
/// force (N·m; Eq. 37, CoR at `o`; also where the figures' coupled curves start): circle `(2/3) μ Fz R`; rectangle
/// `μ Fz / (4 l w) · (2/3) [2 l w d + l³ ln((w + d)/l) + w³ ln((l + d)/w)]`, `d = √(l² + w²)`;
/// polygon: the exact model's (NaN if it refuses the contact).
pub fn mz_max_centred(sole: &Sole<f64>, mu: f64, fz: f64) -> f64 {
    match *sole {
        Sole::Circle { r } => 2.0 / 3.0 * mu * fz * r,
        Sole::Rectangle { l, w } => {
            let d = (l * l + w * w).sqrt();
            mu * fz / (4.0 * l * w)
                * (2.0 / 3.0)
                * (2.0 * l * w * d
                    + l.powi(3) * ((w + d) / l).ln()
                    + w.powi(3) * ((l + d) / w).ln())
        }
        // No closed form: the exact model's pure-rotation limit (CoR at o, Eq. 37).
        Sole::Polygon(_) => {
            soleguard::Contact::new(*sole, mu, fz, [0.0, 0.0], soleguard::PressureLaw::Clipped)
                .and_then(|c| c.limits([0.0, 0.0]))
                .map_or(f64::NAN, |l| l.mz_max)
        }
    }
}

/// Ellipsoid limit surface (Howe & Cutkosky 1996) gauge:
/// `u = √((|F|/(μFz))² + (Mz_zmp/Mz_max)²)`, with the yaw moment taken about the ZMP (the centre
/// of pressure, where pure translation has zero moment, Eqs. 14–18) and `Mz_max` the centred
/// closed form of [`mz_max_centred`]. `u ≤ 1` is "safe".
pub fn ellipsoid_utilization(
    sole: &Sole<f64>,
    mu: f64,
    fz: f64,
    zmp: [f64; 2],
    f: [f64; 2],
    mz: f64,
) -> f64 {
    let mz_zmp = mz - (zmp[0] * f[1] - zmp[1] * f[0]);
    let a = f[0].hypot(f[1]) / (mu * fz);
    let b = mz_zmp / mz_max_centred(sole, mu, fz);
    a.hypot(b)
}

/// The contact wrench cone of a rectangular sole (Caron, Pham, Nakamura 2015): friction pyramids
/// of coefficient `mu_pyramid` at the four corners. For a wrench about the sole centre `o`
/// (sole axes: force `f`, moment `tau`, N and N·m), `true` iff it lies in the cone:
/// `|fx|, |fy| ≤ μ fz`, `|τx| ≤ Y fz`, `|τy| ≤ X fz`, and
/// `-μ(X+Y)fz + |Y fx - μ τx| + |X fy - μ τy| ≤ τz ≤ μ(X+Y)fz - |Y fx + μ τx| - |X fy + μ τy|`
/// with `X = l`, `Y = w`. `None` for a circular sole (the cone is defined for rectangles).
pub fn contact_wrench_cone(
    sole: &Sole<f64>,
    mu_pyramid: f64,
    f: [f64; 3],
    tau: [f64; 3],
) -> Option<bool> {
    let Sole::Rectangle { l: x, w: y } = *sole else {
        return None;
    };
    let mu = mu_pyramid;
    let [fx, fy, fz] = f;
    let [tx, ty, tz] = tau;
    let tz_min = -mu * (x + y) * fz + (y * fx - mu * tx).abs() + (x * fy - mu * ty).abs();
    let tz_max = mu * (x + y) * fz - (y * fx + mu * tx).abs() - (x * fy + mu * ty).abs();
    Some(
        fz > 0.0
            && fx.abs() <= mu * fz
            && fy.abs() <= mu * fz
            && tx.abs() <= y * fz
            && ty.abs() <= x * fz
            && tz_min <= tz
            && tz <= tz_max,
    )
}

/// The ellipsoid limit surface as a [`SlipLimit`] (at `μ = 1`): a cheap stand-in for the tables in
/// tests, and the ellipsoid baseline on the monitor's own path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EllipsoidLimit {
    sole: Sole<f64>,
}

impl EllipsoidLimit {
    /// The ellipsoid limit of `sole`.
    pub fn new(sole: Sole<f64>) -> Self {
        Self { sole }
    }
}

impl SlipLimit for EllipsoidLimit {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        let fz = q.fz as f64;
        let ok = [q.zmp[0], q.zmp[1], q.force[0], q.force[1], q.mz, q.fz]
            .iter()
            .all(|x| x.is_finite());
        if !ok || fz <= 0.0 {
            return None;
        }
        let u = ellipsoid_utilization(
            &self.sole,
            1.0,
            fz,
            [q.zmp[0] as f64, q.zmp[1] as f64],
            [q.force[0] as f64, q.force[1] as f64],
            q.mz as f64,
        );
        Some(u as f32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cone_at_the_centre_without_force() {
        // Zero force, ZMP at o: τz within ±μ(X+Y)fz.
        let s = Sole::rectangle(0.1, 0.05).unwrap();
        let cap = 0.5 * 0.15 * 100.0;
        assert_eq!(
            contact_wrench_cone(&s, 0.5, [0.0, 0.0, 100.0], [0.0, 0.0, cap * 0.999]),
            Some(true)
        );
        assert_eq!(
            contact_wrench_cone(&s, 0.5, [0.0, 0.0, 100.0], [0.0, 0.0, -cap * 1.001]),
            Some(false)
        );
        // Force at the pyramid limit with the ZMP on the x edge: the yaw interval shrinks to
        // the single value 0 (τz_min = -7.5 + 2.5 + 5 = 0 = τz_max).
        let edge = |fx: f64, tz: f64| {
            contact_wrench_cone(&s, 0.5, [fx, 0.0, 100.0], [0.0, -10.0, tz]).unwrap()
        };
        assert!(edge(50.0, 0.0));
        assert!(!edge(50.0, 0.01) && !edge(50.0, -0.01) && !edge(50.5, 0.0));
        assert_eq!(
            contact_wrench_cone(&s, 0.5, [49.0, 0.0, 100.0], [0.0, 0.0, 0.0]),
            Some(true)
        );
        assert_eq!(
            contact_wrench_cone(&s, 0.5, [0.0, 0.0, 100.0], [0.0, 10.1, 0.0]),
            Some(false)
        );
        assert_eq!(
            contact_wrench_cone(&Sole::circle(0.1).unwrap(), 0.5, [0.0; 3], [0.0; 3]),
            None
        );
    }

    /// `μ Fz` times the mean distance from `o` over the sole: the centred `Mz_max` (CoR at `o`,
    /// uniform pressure), by a midpoint-rule integral independent of the closed forms.
    fn mz_max_numerical(sole: &Sole<f64>, mu: f64, fz: f64) -> f64 {
        let (a, b) = match *sole {
            Sole::Rectangle { l, w } => (l, w),
            Sole::Circle { r } => (r, r),
            Sole::Polygon(_) => (sole.lever_arm(), sole.lever_arm()),
        };
        let n = 600;
        let (mut sum, mut count) = (0.0, 0u32);
        for i in 0..n {
            for j in 0..n {
                let x = -a + (i as f64 + 0.5) * 2.0 * a / n as f64;
                let y = -b + (j as f64 + 0.5) * 2.0 * b / n as f64;
                if sole.contains([x, y]) {
                    sum += x.hypot(y);
                    count += 1;
                }
            }
        }
        mu * fz * sum / count as f64
    }

    #[test]
    fn centred_moment_capacity_matches_a_direct_integral() {
        for sole in [
            Sole::rectangle(0.104, 0.0708).unwrap(),
            Sole::circle(0.12).unwrap(),
        ] {
            let closed = mz_max_centred(&sole, 0.6, 100.0);
            let direct = mz_max_numerical(&sole, 0.6, 100.0);
            assert!(
                (closed - direct).abs() < 1e-4 * direct,
                "{sole:?} {closed} {direct}"
            );
        }
    }

    #[test]
    fn ellipsoid_axes() {
        let c = Sole::circle(0.12).unwrap();
        let mz = mz_max_centred(&c, 0.6, 100.0);
        assert!(
            (ellipsoid_utilization(&c, 0.6, 100.0, [0.0; 2], [0.0; 2], mz) - 1.0).abs() < 1e-12
        );
        assert!(
            (ellipsoid_utilization(&c, 0.6, 100.0, [0.0; 2], [36.0, 48.0], 0.0) - 1.0).abs()
                < 1e-12
        );
        // Pure translation through an off-centre ZMP carries Mz = px Fy - py Fx and is on the rim.
        let (p, f) = ([0.03, -0.02], [30.0, 0.0]);
        let mz = p[0] * f[1] - p[1] * f[0];
        assert!((ellipsoid_utilization(&c, 0.5, 60.0, p, f, mz) - 1.0).abs() < 1e-12);
    }
}
