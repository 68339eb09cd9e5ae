//! The tip margin of Eq. 5 for the hot path: the sole's sizes and their inverses precomputed,
//! no division and at most one (fast) square root. Same values as [`Sole::tip_margin`] and
//! [`Sole::normalized_tip_margin`] (tested), which stay the reference.

use crate::fastmath::sqrt;
use crate::model::sole::Sole;

/// A sole prepared for the per-sample tip test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SoleGeometry {
    /// Rectangle of half-length `l`, half-width `w` (m) and their inverses (1/m).
    Rectangle {
        /// Half-length (m).
        l: f32,
        /// Half-width (m).
        w: f32,
        /// `1/l` (1/m).
        inv_l: f32,
        /// `1/w` (1/m).
        inv_w: f32,
    },
    /// Disc of radius `r` (m) and `1/r` (1/m).
    Circle {
        /// Radius (m).
        r: f32,
        /// `1/r` (1/m).
        inv_r: f32,
    },
}

impl SoleGeometry {
    /// Precomputes the inverses (sizes assumed validated, > 0).
    pub fn new(sole: &Sole<f32>) -> Self {
        match *sole {
            Sole::Rectangle { l, w } => Self::Rectangle {
                l,
                w,
                inv_l: 1.0 / l,
                inv_w: 1.0 / w,
            },
            Sole::Circle { r } => Self::Circle { r, inv_r: 1.0 / r },
        }
    }

    /// `(margin (m), normalised margin)` of the ZMP `p` (m): positive inside, 0 on the edge (Eq. 5).
    #[inline]
    pub fn tip_margin(&self, p: [f32; 2]) -> (f32, f32) {
        match *self {
            Self::Rectangle { l, w, inv_l, inv_w } => {
                let (mx, my) = (l - p[0].abs(), w - p[1].abs());
                (min(mx, my), min(mx * inv_l, my * inv_w))
            }
            Self::Circle { r, inv_r } => {
                let d = sqrt(p[0] * p[0] + p[1] * p[1]);
                (r - d, 1.0 - d * inv_r)
            }
        }
    }
}

/// Smaller of two finite values; `f32::min` is a `fminf` call on the Cortex-M4F.
#[inline]
fn min(a: f32, b: f32) -> f32 {
    if b < a { b } else { a }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_margins() {
        let soles = [
            Sole::rectangle(0.104f32, 0.0708).unwrap(),
            Sole::circle(0.12f32).unwrap(),
        ];
        for sole in soles {
            let g = SoleGeometry::new(&sole);
            for i in -12..=12 {
                for j in -12..=12 {
                    let p = [i as f32 * 0.011, j as f32 * 0.007];
                    let (m, n) = g.tip_margin(p);
                    assert!((m - sole.tip_margin(p)).abs() < 1e-6, "{sole:?} {p:?}");
                    assert!(
                        (n - sole.normalized_tip_margin(p)).abs() < 1e-5,
                        "{sole:?} {p:?}"
                    );
                    assert_eq!(m >= 0.0, sole.contains(p), "{sole:?} {p:?}");
                }
            }
        }
    }
}
