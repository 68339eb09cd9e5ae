//! The part of the sole that touches the ground — the whole sole, or the sole clipped by the
//! half-plane where the clipped pressure law is positive — and its area moments.

use super::gauss::gl16;

/// Vertex capacity of a polygonal contact region: a sole polygon clipped by one half-plane.
pub(crate) const REGION_VERTICES: usize = 17;

/// The part of the sole that touches the ground, where the pressure is the affine `a x + b y + c`.
// The polygon's vertices are held inline (no allocation in the model): the size difference is the price.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Region {
    /// Convex polygon, counter-clockwise vertices (m); only the first `n` are used.
    Polygon {
        /// Vertices (m).
        v: [[f64; 2]; REGION_VERTICES],
        /// Number of vertices in use.
        n: usize,
    },
    /// Disc of radius `r` intersected with the half-plane `p·e ≥ u0` (`u0 ≤ -r`: the whole disc).
    Segment {
        /// Disc radius (m).
        r: f64,
        /// Unit normal of the chord, pointing into the contact patch.
        e: [f64; 2],
        /// Chord offset along `e` (m).
        u0: f64,
    },
}

impl Region {
    /// The polygon with these vertices (at most [`REGION_VERTICES`] are kept).
    pub(crate) fn polygon(vertices: &[[f64; 2]]) -> Region {
        let mut v = [[0.0; 2]; REGION_VERTICES];
        let n = vertices.len().min(REGION_VERTICES);
        v[..n].copy_from_slice(&vertices[..n]);
        Region::Polygon { v, n }
    }

    /// A disc `(centre, radius)` (m) covering the region.
    pub(crate) fn bounding_disc(&self) -> ([f64; 2], f64) {
        match *self {
            Region::Polygon { ref v, n } => {
                let k = n.max(1) as f64;
                let mut c = [0.0; 2];
                for p in &v[..n] {
                    c[0] += p[0] / k;
                    c[1] += p[1] / k;
                }
                let r = v[..n]
                    .iter()
                    .map(|p| libm::hypot(p[0] - c[0], p[1] - c[1]))
                    .fold(0.0, f64::max);
                (c, r)
            }
            Region::Segment { r, e, u0 } => {
                if u0 >= 0.0 {
                    // Thin segment: centred on the chord's midpoint, radius the half chord.
                    let half = libm::sqrt((r * r - u0 * u0).max(0.0));
                    ([u0 * e[0], u0 * e[1]], half.max(r - u0))
                } else {
                    ([0.0, 0.0], r)
                }
            }
        }
    }

    /// Area moments about the point `z`: `[∫1, ∫x', ∫y', ∫x'², ∫x'y', ∫y'²]`, `p' = p − z`
    /// (m², m³, m³, m⁴, m⁴, m⁴), computed without cancellation for small patches near `z`.
    pub(crate) fn moments(&self, z: [f64; 2]) -> [f64; 6] {
        match *self {
            Region::Polygon { ref v, n } => {
                let mut w = [[0.0; 2]; REGION_VERTICES];
                for i in 0..n {
                    w[i] = [v[i][0] - z[0], v[i][1] - z[1]];
                }
                polygon_moments(&w[..n])
            }
            Region::Segment { r, e, u0 } => segment_moments(r, e, u0, z),
        }
    }
}

/// The part of the convex polygon `poly` (counter-clockwise) where `a x + b y + c ≥ 0`: the
/// half-plane clip of each edge, at most one vertex more than `poly`.
pub(crate) fn clip_polygon(poly: &[[f64; 2]], a: f64, b: f64, c: f64) -> Region {
    let k = poly.len();
    let mut v = [[0.0; 2]; REGION_VERTICES];
    let mut n = 0;
    for i in 0..k {
        let p = poly[i];
        let q = poly[(i + 1) % k];
        let gp = a * p[0] + b * p[1] + c;
        let gq = a * q[0] + b * q[1] + c;
        if gp >= 0.0 && n < REGION_VERTICES {
            v[n] = p;
            n += 1;
        }
        if ((gp > 0.0 && gq < 0.0) || (gp < 0.0 && gq > 0.0)) && n < REGION_VERTICES {
            let t = gp / (gp - gq);
            v[n] = [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
            n += 1;
        }
    }
    Region::Polygon { v, n }
}

/// The part of the disc of radius `r` where `a x + b y + c ≥ 0`.
pub(crate) fn clip_disc(r: f64, a: f64, b: f64, c: f64) -> Region {
    let m = libm::hypot(a, b);
    if m == 0.0 {
        let u0 = if c >= 0.0 { -2.0 * r } else { 2.0 * r };
        return Region::Segment {
            r,
            e: [1.0, 0.0],
            u0,
        };
    }
    let u0 = -c / m;
    Region::Segment {
        r,
        e: [a / m, b / m],
        u0: if u0 <= -r { -2.0 * r } else { u0 },
    }
}

/// Area moments of a counter-clockwise polygon (Green's theorem, triangle fan about `o`).
fn polygon_moments(v: &[[f64; 2]]) -> [f64; 6] {
    let mut m = [0.0; 6];
    let n = v.len();
    for i in 0..n {
        let [x0, y0] = v[i];
        let [x1, y1] = v[(i + 1) % n];
        let cr = x0 * y1 - x1 * y0;
        m[0] += cr;
        m[1] += (x0 + x1) * cr;
        m[2] += (y0 + y1) * cr;
        m[3] += (x0 * x0 + x0 * x1 + x1 * x1) * cr;
        m[4] += (x0 * y1 + 2.0 * x0 * y0 + 2.0 * x1 * y1 + x1 * y0) * cr;
        m[5] += (y0 * y0 + y0 * y1 + y1 * y1) * cr;
    }
    [
        m[0] / 2.0,
        m[1] / 6.0,
        m[2] / 6.0,
        m[3] / 12.0,
        m[4] / 24.0,
        m[5] / 12.0,
    ]
}

/// Area moments about `z` of the circular segment `|p| ≤ r`, `p·e ≥ u0`, by Gauss–Legendre in
/// `φ` with `u = r cos φ` (chord length `2 r sin φ`): the integrands are trigonometric
/// polynomials, so the rule is exact to rounding, and nothing cancels for thin segments.
pub(crate) fn segment_moments(r: f64, e: [f64; 2], u0: f64, z: [f64; 2]) -> [f64; 6] {
    let th = libm::acos((u0 / r).clamp(-1.0, 1.0));
    // z in the (e, e⊥) frame.
    let zu = z[0] * e[0] + z[1] * e[1];
    let zv = -z[0] * e[1] + z[1] * e[0];
    let (mut a, mut su, mut sv, mut suu, mut svv) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut suv = 0.0;
    let mut add = |x0: f64, x1: f64| {
        gl16(x0, x1, |ph, w| {
            let (sn, cs) = (libm::sin(ph), libm::cos(ph));
            let half = r * sn; // half chord
            let du = r * cs - zu;
            let dw = w * 2.0 * half * r * sn;
            a += dw;
            su += dw * du;
            sv += dw * (-zv);
            suu += dw * du * du;
            // ∫_{−h}^{h} (v − zv)² dv / (2h) = h²/3 + zv².
            svv += dw * (half * half / 3.0 + zv * zv);
            suv += dw * du * (-zv);
        });
    };
    // Two panels keep the rule exact for the degree of these trigonometric polynomials.
    add(0.0, 0.5 * th);
    add(0.5 * th, th);
    let [ex, ey] = e;
    // Back to x', y': x' = u' ex − v' ey, y' = u' ey + v' ex.
    [
        a,
        su * ex - sv * ey,
        su * ey + sv * ex,
        suu * ex * ex - 2.0 * suv * ex * ey + svv * ey * ey,
        (suu - svv) * ex * ey + suv * (ex * ex - ey * ey),
        suu * ey * ey + 2.0 * suv * ex * ey + svv * ex * ex,
    ]
}
