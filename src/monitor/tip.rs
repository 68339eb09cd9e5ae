//! The tip margin of Eq. 5 for the hot path: the sole's sizes and their inverses precomputed,
//! no division and at most one (fast) square root. Same values as [`Sole::tip_margin`] and
//! [`Sole::normalized_tip_margin`] (tested), which stay the reference.
//!
//! A polygon keeps its vertices and the inverse length of each edge, for up to `V` vertices
//! (`V` is the monitor's const parameter: 12 bytes of RAM per vertex).

use crate::fastmath::sqrt;
use crate::model::sole::Sole;

/// A sole prepared for the per-sample tip test; a polygon of at most `V` vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SoleGeometry<const V: usize> {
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
    /// Convex polygon: the first `n` vertices (m), the inverse length of the edge ending at
    /// each (1/m) and the inverse inradius (1/m).
    Polygon {
        /// Vertices (m), counter-clockwise.
        v: [[f32; 2]; V],
        /// `1/|v[i] − v[i−1]|` (1/m).
        inv_len: [f32; V],
        /// Number of vertices in use.
        n: u8,
        /// `1/inradius` (1/m).
        inv_inradius: f32,
    },
}

impl<const V: usize> SoleGeometry<V> {
    /// Precomputes the inverses (sole assumed validated); `None` for a polygon of more than
    /// `V` vertices.
    pub fn new(sole: &Sole<f32>) -> Option<Self> {
        Some(match *sole {
            Sole::Rectangle { l, w } => Self::Rectangle {
                l,
                w,
                inv_l: 1.0 / l,
                inv_w: 1.0 / w,
            },
            Sole::Circle { r } => Self::Circle { r, inv_r: 1.0 / r },
            Sole::Polygon(ref p) => {
                let vertices = p.vertices();
                if vertices.len() > V {
                    return None;
                }
                let mut v = [[0.0; 2]; V];
                let mut inv_len = [0.0; V];
                let mut prev = *vertices.last()?;
                for ((o, il), q) in v.iter_mut().zip(inv_len.iter_mut()).zip(vertices) {
                    *o = *q;
                    *il = 1.0 / libm::hypotf(q[0] - prev[0], q[1] - prev[1]);
                    prev = *q;
                }
                Self::Polygon {
                    v,
                    inv_len,
                    n: vertices.len() as u8,
                    inv_inradius: 1.0 / p.inradius(),
                }
            }
        })
    }

    /// The sole these were computed from.
    pub fn sole(&self) -> Sole<f32> {
        match *self {
            Self::Rectangle { l, w, .. } => Sole::Rectangle { l, w },
            Self::Circle { r, .. } => Sole::Circle { r },
            Self::Polygon { ref v, n, .. } => {
                // Built from a validated polygon, so this rebuilds the same one.
                let n = (n as usize).min(V);
                Sole::polygon(&v[..n]).unwrap_or(Sole::Circle { r: 0.0 })
            }
        }
    }

    /// `(margin (m), normalised margin)` of the ZMP `p` (m): positive inside, 0 on the edge (Eq. 5).
    ///
    /// Always inlined: LLVM leaves it out of line in the polygon monitor's update, where the
    /// call and its own register saves cost the shoe hexagon's worst sample 25 instructions
    /// (emulated board).
    #[inline(always)]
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
            Self::Polygon {
                ref v,
                ref inv_len,
                n,
                inv_inradius,
            } => {
                // Slices of the `n` vertices in use: iterators over them, no bounds check (and
                // no panic path) per edge.
                let n = (n as usize).min(V);
                let (v, inv_len) = (&v[..n], &inv_len[..n]);
                let Some(&last) = v.last() else {
                    return (0.0, 0.0);
                };
                // With `a = p − v[i−1]` and `b = p − v[i]` the edge is `a − b`, and its cross
                // product with `a` is `a × b`: one difference per vertex, reused by the next
                // edge.
                let mut a = [p[0] - last[0], p[1] - last[1]];
                let mut m = f32::INFINITY;
                let mut edge = |q: &[f32; 2], il: f32| {
                    let b = [p[0] - q[0], p[1] - q[1]];
                    m = min(m, (a[0] * b[1] - a[1] * b[0]) * il);
                    a = b;
                };
                // Two edges a step, then the odd one: a short loop with no remainder to sort.
                let ((v2, v1), (l2, l1)) = (v.as_chunks::<2>(), inv_len.as_chunks::<2>());
                for (q, il) in v2.iter().zip(l2) {
                    edge(&q[0], il[0]);
                    edge(&q[1], il[1]);
                }
                for (q, il) in v1.iter().zip(l1) {
                    edge(q, *il);
                }
                (m, m * inv_inradius)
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
    use crate::model::sole::MAX_VERTICES;
    use crate::model::sole::SHOE_VERTICES;

    #[test]
    fn matches_the_reference_margins() {
        let soles = [
            Sole::rectangle(0.104f32, 0.0708).unwrap(),
            Sole::circle(0.12f32).unwrap(),
            // A shoe-like hexagon, origin behind the centroid.
            Sole::polygon(&SHOE_VERTICES.map(|p| p.map(|x| x as f32))).unwrap(),
        ];
        for sole in soles {
            let g = SoleGeometry::<MAX_VERTICES>::new(&sole).unwrap();
            assert_eq!(g.sole(), sole);
            for i in -12..=12 {
                for j in -12..=12 {
                    let p = [i as f32 * 0.011 + 0.03, j as f32 * 0.007];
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

    #[test]
    fn polygon_beyond_capacity_is_refused() {
        let tri = Sole::polygon(&[[-0.1f32, -0.1], [0.1, -0.1], [0.0, 0.1]]).unwrap();
        assert!(SoleGeometry::<2>::new(&tri).is_none());
        assert!(SoleGeometry::<3>::new(&tri).is_some());
        assert!(SoleGeometry::<0>::new(&Sole::circle(0.1).unwrap()).is_some());
    }
}
