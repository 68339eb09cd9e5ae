//! Direction of a normalised tangential wrench `q = (fx, fy, c)` as a point on one of three cube
//! faces (central symmetry `W = -W` folds the six faces onto three): no trigonometry, one division.
//! Face `k` is the one where `|q_k|` is largest; its two coordinates are the other components
//! divided by `q_k`, in cyclic order, so they lie in `[-1, 1]` and the face edges are grid lines.

/// Face index and in-face coordinates `(x, y) ∈ [-1, 1]²` of `q`; `None` for the zero vector or NaN.
#[inline]
#[cfg_attr(not(test), allow(dead_code))] // the lookup uses `to_face_parts`; the tests this
pub fn to_face(q: [f32; 3]) -> Option<(usize, f32, f32)> {
    to_face_parts(q).map(|(k, _, u, v, inv)| (k, u * inv, v * inv))
}

/// As [`to_face`] without the final division: face `k`, `|q_k|`, the two other components
/// `(u, v)` in cyclic order and `1 / q_k`, so that the in-face coordinates are `(u / q_k, v / q_k)`
/// and `q = |q_k| · (±1, u / q_k, v / q_k)` in the face's cyclic order.
#[inline]
pub fn to_face_parts(q: [f32; 3]) -> Option<(usize, f32, f32, f32, f32)> {
    let a = [libm::fabsf(q[0]), libm::fabsf(q[1]), libm::fabsf(q[2])];
    let (k, m, u, v) = if a[0] >= a[1] && a[0] >= a[2] {
        (0, q[0], q[1], q[2])
    } else if a[1] >= a[2] {
        (1, q[1], q[2], q[0])
    } else {
        (2, q[2], q[0], q[1])
    };
    if !(m != 0.0) {
        return None;
    }
    Some((k, libm::fabsf(m), u, v, 1.0 / m))
}

/// The vector on face `k` at in-face coordinates `(x, y)` (inverse of [`to_face`], `f64`).
pub fn from_face(k: usize, x: f64, y: f64) -> [f64; 3] {
    match k {
        0 => [1.0, x, y],
        1 => [y, 1.0, x],
        _ => [x, y, 1.0],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_central_symmetry() {
        for k in 0..3 {
            for &(x, y) in &[(0.0, 0.0), (0.5, -0.25), (-0.99, 0.99), (0.3, 1.0)] {
                let q = from_face(k, x, y);
                for s in [1.0, -2.5] {
                    let qs = [(q[0] * s) as f32, (q[1] * s) as f32, (q[2] * s) as f32];
                    let (k2, x2, y2) = to_face(qs).unwrap();
                    if x.abs() < 1.0 && y.abs() < 1.0 {
                        assert_eq!(k2, k);
                    }
                    let back = from_face(k2, x2 as f64, y2 as f64);
                    // Same direction up to the sign folded away.
                    let cross = [
                        back[1] * q[2] - back[2] * q[1],
                        back[2] * q[0] - back[0] * q[2],
                        back[0] * q[1] - back[1] * q[0],
                    ];
                    assert!(cross.iter().all(|c| c.abs() < 1e-6), "{k} {x} {y}");
                }
            }
        }
        assert_eq!(to_face([0.0; 3]), None);
        assert_eq!(to_face([f32::NAN, 0.0, 0.0]), None);
    }
}
