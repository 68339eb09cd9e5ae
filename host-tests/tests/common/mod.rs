//! Sole geometry shared by the host tests: points at a fraction of the way to the kern or the
//! sole boundary.
#![allow(dead_code)]

use soleguard::Sole;

/// The point at `frac` of the way from `o` (a polygon: from its centroid, which is always in
/// the kern) to the kern boundary along `dir`.
pub fn kern_point(sole: Sole, dir: [f64; 2], frac: f64) -> [f64; 2] {
    if dir == [0.0, 0.0] {
        return centroid(sole);
    }
    let t = match sole {
        Sole::Rectangle { l, w } => 1.0 / (3.0 * (dir[0].abs() / l + dir[1].abs() / w)),
        Sole::Circle { r } => r / 4.0 / dir[0].hypot(dir[1]),
        Sole::Polygon(_) => {
            // The kern is convex and holds o only if o is in it: bisect on the model's test,
            // from the edge inwards (the points only pick test cases; the pressure they give
            // is checked against the tests' own law).
            let g = centroid(sole);
            let at = |t: f64| [g[0] + t * dir[0], g[1] + t * dir[1]];
            let (mut lo, mut hi) = (0.0, 10.0 * sole.lever_arm() / dir[0].hypot(dir[1]));
            for _ in 0..200 {
                let m = 0.5 * (lo + hi);
                if sole.in_kern(at(m)) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            return at(frac * lo);
        }
    };
    [frac * t * dir[0], frac * t * dir[1]]
}

/// A polygon's centroid (shoelace); `o` for the other shapes.
pub fn centroid(sole: Sole) -> [f64; 2] {
    let Some(v) = sole.vertices() else {
        return [0.0, 0.0];
    };
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    for i in 0..v.len() {
        let (p, q) = (v[i], v[(i + 1) % v.len()]);
        let cr = p[0] * q[1] - q[0] * p[1];
        a += cr;
        cx += (p[0] + q[0]) * cr;
        cy += (p[1] + q[1]) * cr;
    }
    [cx / (3.0 * a), cy / (3.0 * a)]
}

/// The point at `frac` of the way from `o` to the sole boundary along `dir`.
pub fn edge_point(sole: Sole, dir: [f64; 2], frac: f64) -> [f64; 2] {
    let t = match sole {
        Sole::Rectangle { l, w } => {
            let tx = if dir[0] != 0.0 {
                l / dir[0].abs()
            } else {
                f64::INFINITY
            };
            let ty = if dir[1] != 0.0 {
                w / dir[1].abs()
            } else {
                f64::INFINITY
            };
            tx.min(ty)
        }
        Sole::Circle { r } => r / dir[0].hypot(dir[1]),
        Sole::Polygon(ref p) => {
            // The nearest edge line the ray from o crosses: n·(t d) = h, n outward.
            let v = p.vertices();
            let mut t = f64::INFINITY;
            for i in 0..v.len() {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                let n = [b[1] - a[1], a[0] - b[0]];
                let nd = n[0] * dir[0] + n[1] * dir[1];
                if nd > 0.0 {
                    t = t.min((n[0] * a[0] + n[1] * a[1]) / nd);
                }
            }
            t
        }
    };
    [frac * t * dir[0], frac * t * dir[1]]
}

/// Polygon soles for the tests (m): a chamfered rectangle (the paper's 0.104 × 0.0708 half-sizes,
/// 15 mm chamfers), a shoe-like hexagon about the ankle's projection (0.25 m long, 0.10 m wide
/// at the forefoot, 0.07 m at the heel), a triangle with an off-centre origin.
pub fn test_polygons() -> Vec<(&'static str, Sole)> {
    use soleguard_host_tests::figures::{chamfered_rectangle, shoe_hexagon};
    vec![
        ("chamfered rect", chamfered_rectangle()),
        ("shoe hexagon", shoe_hexagon()),
        (
            "triangle",
            Sole::polygon(&[[-0.03, -0.04], [0.15, -0.02], [0.01, 0.09]]).unwrap(),
        ),
    ]
}
