//! Sole shapes and everything that depends on the shape, in one place: validation, size, area,
//! the kern of the linear pressure law (Eqs. 6–12), the tip test and tip margin (Eq. 5) and, for
//! the exact model, the contact region and its clip by the zero-pressure line.
//!
//! Adding a shape means a variant here and its arm in each method below (plus, for a shape whose
//! contact region is not a polygon or a circular segment, a region kind in `pressure.rs` and its
//! friction integrals); the model, the monitor and the tools only call these methods.

use super::range::{self, Field};
use super::real::Real;
use super::region::{self, REGION_VERTICES, Region};

/// Largest number of vertices of a polygon sole.
pub const MAX_VERTICES: usize = 16;

// A polygon sole clipped by one half-plane has at most one vertex more.
const _: () = assert!(REGION_VERTICES == MAX_VERTICES + 1);

/// A rigid flat sole in the sole frame (m): the rectangle and the circle are centred on the
/// frame's origin `o`; a polygon's vertices are given about `o`, which may lie anywhere inside.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Sole<T = f64> {
    /// Rectangle `x ∈ [-l, l]`, `y ∈ [-w, w]`: half-length `l` and half-width `w` (m).
    Rectangle {
        /// Half-length along x (m).
        l: T,
        /// Half-width along y (m).
        w: T,
    },
    /// Disc of radius `r` (m).
    Circle {
        /// Radius (m).
        r: T,
    },
    /// Convex polygon (build it with [`Sole::polygon`]).
    Polygon(Polygon<T>),
}

/// The vertices (m, sole frame) of a convex polygon sole: 3 to [`MAX_VERTICES`],
/// counter-clockwise, strictly convex, the origin strictly inside (checked by [`Sole::polygon`]).
#[derive(Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Polygon<T = f64> {
    /// Vertices; those from `n` on are zero.
    v: [[T; 2]; MAX_VERTICES],
    /// Number of vertices in use.
    n: u8,
    /// Radius of the largest inscribed disc (m), computed once from the vertices.
    inradius: T,
}

/// Why a sole could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SoleError {
    /// A size or a vertex coordinate is NaN or infinite.
    NonFinite,
    /// A size is zero or negative.
    NonPositive,
    /// A polygon has fewer than 3 or more than [`MAX_VERTICES`] vertices.
    VertexCount {
        /// The number of vertices given.
        n: usize,
    },
    /// Two vertices of a polygon coincide.
    RepeatedVertex {
        /// Index of the second of the two.
        index: usize,
    },
    /// A polygon's vertex lies on the line through its two neighbours (the edges turn by less
    /// than [`MIN_TURN`] rad there).
    Collinear {
        /// Index of the vertex.
        index: usize,
    },
    /// A polygon's vertices are in clockwise order (they must be counter-clockwise seen from above).
    Clockwise,
    /// A polygon is not convex: a reflex vertex, or edges that cross.
    NonConvex {
        /// Index of a vertex that lies on the wrong side of an edge.
        index: usize,
    },
    /// The sole frame's origin is not strictly inside the polygon.
    OriginOutside,
}

/// Smallest turn (rad, as its sine) of a polygon sole's boundary at a vertex: a vertex whose
/// edges turn by less is refused as collinear with its neighbours.
pub const MIN_TURN: f64 = 1e-6;

impl core::fmt::Display for SoleError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            SoleError::NonFinite => {
                f.write_str("a sole size or vertex coordinate is NaN or infinite")
            }
            SoleError::NonPositive => f.write_str(
                "a sole size is zero or negative (sizes are half-lengths, radii: > 0 m)",
            ),
            SoleError::VertexCount { n } => write!(
                f,
                "a polygon sole needs 3 to {MAX_VERTICES} vertices, got {n}"
            ),
            SoleError::RepeatedVertex { index } => {
                write!(f, "polygon sole: vertex {index} repeats an earlier vertex")
            }
            SoleError::Collinear { index } => write!(
                f,
                "polygon sole: vertex {index} is collinear with its neighbours (drop it)"
            ),
            SoleError::Clockwise => f.write_str(
                "polygon sole: the vertices are clockwise; list them counter-clockwise seen from \
                 above (x forward, y left)",
            ),
            SoleError::NonConvex { index } => write!(
                f,
                "polygon sole: not convex (vertex {index} lies on the wrong side of an edge)"
            ),
            SoleError::OriginOutside => f.write_str(
                "polygon sole: the sole frame's origin is not strictly inside the polygon \
                 (vertices are relative to the origin, e.g. the ankle's projection)",
            ),
        }
    }
}

impl core::error::Error for SoleError {}

fn check<T: Real>(x: T) -> Result<T, SoleError> {
    if !x.is_finite() {
        Err(SoleError::NonFinite)
    } else if x <= T::ZERO {
        Err(SoleError::NonPositive)
    } else {
        Ok(x)
    }
}

fn sub<T: Real>(a: [T; 2], b: [T; 2]) -> [T; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross<T: Real>(a: [T; 2], b: [T; 2]) -> T {
    a[0] * b[1] - a[1] * b[0]
}

fn norm<T: Real>(a: [T; 2]) -> T {
    (a[0] * a[0] + a[1] * a[1]).sqrt()
}

/// `|a|` without overflow or underflow of the squares for any finite `a` (norm of the
/// max-scaled vector).
fn safe_norm<T: Real>(a: [T; 2]) -> T {
    let m = a[0].abs().max(a[1].abs());
    let n = norm(a);
    // Plain when nothing overflowed or underflowed (|a| ≥ its largest component).
    if m <= T::ZERO || !m.is_finite() || (n.is_finite() && n >= m) {
        return n.max(m);
    }
    m * norm([a[0] / m, a[1] / m])
}

/// `true` iff `x` is NaN.
fn is_nan<T: Real>(x: T) -> bool {
    x.partial_cmp(&x).is_none()
}

/// Largest vertex coordinate magnitude: the scale the polygon's geometry is computed at.
fn coordinate_scale<T: Real>(v: &[[T; 2]]) -> T {
    v.iter()
        .fold(T::ZERO, |m, p| m.max(p[0].abs()).max(p[1].abs()))
}

/// Radius (m) of the largest disc inside the polygon `vertices` (the Chebyshev centre's
/// distance to the edges; 0 for a degenerate one): the best, over every triple of edges, of the
/// point equidistant from their lines that lies inside (a linear programme in `(x, y, r)` whose
/// optimum is at such a point). At most 560 triples of 16 edges: run once, when the polygon is
/// built. Computed at unit scale (each vertex divided by the largest coordinate magnitude as it
/// is read: no overflow of the squares for huge soles nor underflow for tiny ones, and no scaled
/// copy of the polygon on the stack, which the firmware's set-up runs on).
fn inradius<T: Real>(vertices: &[[T; 2]]) -> T {
    let s = coordinate_scale(vertices);
    if !(s > T::ZERO && s.is_finite()) {
        return T::ZERO;
    }
    let n = vertices.len();
    let vertex = |k: usize| {
        let p = at(vertices, k);
        [p[0] / s, p[1] / s]
    };
    let edge = |i: usize| (vertex(i), vertex(i + 1));
    // Each edge line as (unit inward normal m, offset d): distance of p = m·p − d.
    let line = |i: usize| {
        let (a, b) = edge(i);
        let e = sub(b, a);
        let len = norm(e);
        let m = [-e[1] / len, e[0] / len];
        (m, m[0] * a[0] + m[1] * a[1])
    };
    let mut best = T::ZERO;
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                // m_s·p − r = d_s for s = i, j, k (Cramer's rule on the 3×3 system).
                let (li, lj, lk) = (line(i), line(j), line(k));
                let rows = [li, lj, lk];
                let det3 = |c: [[T; 3]; 3]| {
                    c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1])
                        - c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0])
                        + c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0])
                };
                let a = rows.map(|(m, _)| [m[0], m[1], -T::ONE]);
                let d = rows.map(|(_, d)| d);
                let det = det3(a);
                if det == T::ZERO {
                    continue;
                }
                let col = |c: usize| {
                    let mut b = a;
                    for (row, di) in b.iter_mut().zip(d) {
                        row[c] = di;
                    }
                    det3(b) / det
                };
                let (p, r) = ([col(0), col(1)], col(2));
                if !r.is_finite() || r <= best {
                    continue;
                }
                // Inside every edge, up to rounding at the polygon's scale (1 here: its largest
                // coordinate); relative to r alone, a sliver whose inradius is far below its
                // size would find no centre.
                let tol = rounding_tolerance::<T>() * r.max(T::ONE);
                if (0..n).all(|e| {
                    let (a, b) = edge(e);
                    line_distance(a, b, p) >= r - tol
                }) {
                    best = r;
                }
            }
        }
    }
    best * s
}

/// Signed distance of `p` from the line through `a` towards `b`, positive on its left; no
/// intermediate overflow for any finite points (unit direction, halved differences).
fn line_distance<T: Real>(a: [T; 2], b: [T; 2], p: [T; 2]) -> T {
    let h = T::from_f64(0.5);
    let d = [p[0] * h - a[0] * h, p[1] * h - a[1] * h];
    cross(direction(a, b), d) * T::from_f64(2.0)
}

/// A polygon's lever arm `L` (m): its largest vertex distance from the origin, without
/// overflow (as [`Sole::lever_arm`], for vertices given one by one, e.g. converted on the fly).
pub fn polygon_lever_arm<T: Real>(vertices: impl Iterator<Item = [T; 2]>) -> T {
    vertices.fold(T::ZERO, |m, v| m.max(safe_norm(v)))
}

/// `(b − a)/|b − a|` without overflow for any finite `a`, `b` (halved differences, norm of the
/// max-scaled vector); zero for `a = b`. Its cross products are sines: signs never overflow.
fn direction<T: Real>(a: [T; 2], b: [T; 2]) -> [T; 2] {
    let h = T::from_f64(0.5);
    let d = [b[0] * h - a[0] * h, b[1] * h - a[1] * h];
    let m = d[0].abs().max(d[1].abs());
    if m <= T::ZERO || !m.is_finite() {
        return [T::ZERO; 2];
    }
    let s = [d[0] / m, d[1] / m];
    let n = norm(s);
    [s[0] / n, s[1] / n]
}

/// A relative tolerance of a few hundred rounding errors of `T` (1e-12 for `f64`, 1e-5 for `f32`).
fn rounding_tolerance<T: Real>() -> T {
    if T::from_f64(1.0 + 1e-12) > T::ONE {
        T::from_f64(1e-12)
    } else {
        T::from_f64(1e-5)
    }
}

/// Vertex `k` of the ring `v`, the index taken modulo its length. Never panics (the monitor's
/// construction runs this code on the firmware, where no panic path may survive).
fn at<T: Real>(v: &[[T; 2]], k: usize) -> [T; 2] {
    v.get(k % v.len().max(1)).copied().unwrap_or([T::ZERO; 2])
}

/// `true` iff every vertex other than `v[i]`, `v[i+1]` lies strictly left of each edge `i`.
/// Returns the first offending vertex.
fn strictly_left_of_every_edge<T: Real>(v: &[[T; 2]], reversed: bool) -> Result<(), usize> {
    let n = v.len();
    // `max(1)`: no division by zero, even for an empty slice (no panic path).
    let m = n.max(1);
    let index = |k: usize| if reversed { m - 1 - k % m } else { k % m };
    for i in 0..n {
        let (a, b) = (at(v, index(i)), at(v, index(i + 1)));
        let e = direction(a, b);
        for j in 0..n {
            if j == i || j == (i + 1) % m {
                continue;
            }
            if cross(e, direction(a, at(v, index(j)))) <= T::ZERO {
                return Err(index(j));
            }
        }
    }
    Ok(())
}

fn validate_polygon<T: Real>(v: &[[T; 2]]) -> Result<(), SoleError> {
    let n = v.len();
    if !(3..=MAX_VERTICES).contains(&n) {
        return Err(SoleError::VertexCount { n });
    }
    if !v.iter().all(|p| p[0].is_finite() && p[1].is_finite()) {
        return Err(SoleError::NonFinite);
    }
    for j in 1..n {
        let q = at(v, j);
        if v.iter().take(j).any(|p| *p == q) {
            return Err(SoleError::RepeatedVertex { index: j });
        }
    }
    // The turn at each vertex: collinear below MIN_TURN; all right turns is clockwise.
    let mut right_turns = 0;
    let mut first_reflex = None;
    for i in 0..n {
        let sine = cross(
            direction(at(v, i + n - 1), at(v, i)),
            direction(at(v, i), at(v, i + 1)),
        );
        if sine.abs() <= T::from_f64(MIN_TURN) {
            return Err(SoleError::Collinear { index: i });
        }
        if sine < T::ZERO {
            right_turns += 1;
            first_reflex.get_or_insert(i);
        }
    }
    if right_turns == n {
        return match strictly_left_of_every_edge(v, true) {
            Ok(()) => Err(SoleError::Clockwise),
            Err(index) => Err(SoleError::NonConvex { index }),
        };
    }
    if let Some(index) = first_reflex {
        return Err(SoleError::NonConvex { index });
    }
    strictly_left_of_every_edge(v, false).map_err(|index| SoleError::NonConvex { index })?;
    for i in 0..n {
        let a = at(v, i);
        if cross(direction(a, at(v, i + 1)), direction(a, [T::ZERO; 2])) <= T::ZERO {
            return Err(SoleError::OriginOutside);
        }
    }
    Ok(())
}

/// Area, centroid and second moments about the centroid of a polygon (m², m, m⁴).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct AreaMoments<T> {
    /// Area (m²).
    pub area: T,
    /// Centroid (m).
    pub centroid: [T; 2],
    /// `[∫x'², ∫x'y', ∫y'²]` about the centroid (m⁴).
    pub second: [T; 3],
}

/// Shows the vertices in use only.
impl<T: core::fmt::Debug> core::fmt::Debug for Polygon<T> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let v: &[[T; 2]] = self.v.get(..self.n as usize).unwrap_or(&[]);
        f.debug_struct("Polygon").field("v", &v).finish()
    }
}

impl<T: Real> Polygon<T> {
    /// The vertices (m), counter-clockwise.
    pub fn vertices(&self) -> &[[T; 2]] {
        self.v.get(..self.n as usize).unwrap_or(&[])
    }

    /// A polygon from vertices already checked (or about to be): no validation here.
    fn from_slice_unchecked(vertices: &[[T; 2]]) -> Self {
        let n = vertices.len().min(MAX_VERTICES);
        let vertices = vertices.get(..n).unwrap_or_default();
        let mut p = Polygon {
            v: [[T::ZERO; 2]; MAX_VERTICES],
            n: n as u8,
            inradius: inradius(vertices),
        };
        for (o, i) in p.v.iter_mut().zip(vertices) {
            *o = *i;
        }
        p
    }

    /// The vertices divided by `s`, inradius not computed.
    fn unit_scaled(&self, s: T) -> Self {
        let mut q = *self;
        for v in q.v.iter_mut() {
            *v = [v[0] / s, v[1] / s];
        }
        q
    }

    /// Radius (m) of the largest disc inside the polygon (0 for a degenerate one).
    pub fn inradius(&self) -> T {
        self.inradius
    }

    /// Edge `i` as `(start, end)`.
    fn edge(&self, i: usize) -> ([T; 2], [T; 2]) {
        let v = self.vertices();
        (at(v, i), at(v, i + 1))
    }

    /// Signed distance (m) of `p` from edge `i`'s line, positive inside; no intermediate
    /// overflow for any finite vertices and `p` (unit edge direction, halved differences).
    fn edge_distance(&self, i: usize, p: [T; 2]) -> T {
        let (a, b) = self.edge(i);
        line_distance(a, b, p)
    }

    /// Area (m²), centroid (m) and central second moments (m⁴), by the triangle fan (Green's
    /// theorem) about a vertex mean, then about the centroid: no cancellation for any origin.
    pub(crate) fn area_moments(&self) -> AreaMoments<T> {
        let s = coordinate_scale(self.vertices());
        if !(s > T::ZERO && s.is_finite()) {
            return self.area_moments_at_scale();
        }
        // At unit scale (no overflow or underflow of the fourth powers), then back.
        let m = self.unit_scaled(s).area_moments_at_scale();
        let s2 = s * s;
        AreaMoments {
            area: m.area * s2,
            centroid: [m.centroid[0] * s, m.centroid[1] * s],
            second: m.second.map(|x| x * s2 * s2),
        }
    }

    /// [`Self::area_moments`] computed at the vertices' own scale.
    fn area_moments_at_scale(&self) -> AreaMoments<T> {
        let v = self.vertices();
        let k = T::from_f64(v.len() as f64);
        let mut q = [T::ZERO; 2];
        for p in v {
            q[0] += p[0] / k;
            q[1] += p[1] / k;
        }
        let fan = |q: [T; 2]| {
            let mut m = [T::ZERO; 6];
            for i in 0..v.len() {
                let [x0, y0] = sub(at(v, i), q);
                let [x1, y1] = sub(at(v, i + 1), q);
                let cr = x0 * y1 - x1 * y0;
                m[0] += cr;
                m[1] += (x0 + x1) * cr;
                m[2] += (y0 + y1) * cr;
                m[3] += (x0 * x0 + x0 * x1 + x1 * x1) * cr;
                m[4] += (x0 * y1 + T::from_f64(2.0) * (x0 * y0 + x1 * y1) + x1 * y0) * cr;
                m[5] += (y0 * y0 + y0 * y1 + y1 * y1) * cr;
            }
            let area = m[0] / T::from_f64(2.0);
            let c = [
                q[0] + m[1] / (T::from_f64(3.0) * m[0]),
                q[1] + m[2] / (T::from_f64(3.0) * m[0]),
            ];
            let second = [
                m[3] / T::from_f64(12.0),
                m[4] / T::from_f64(24.0),
                m[5] / T::from_f64(12.0),
            ];
            (area, c, second)
        };
        let (_, g, _) = fan(q);
        // About the centroid the first moments vanish (to rounding): the second moments are central.
        let (area, _, second) = fan(g);
        AreaMoments {
            area,
            centroid: g,
            second,
        }
    }

    /// The kern gauge of the ZMP `p`: `max_i −A (v_i − g)ᵀ I⁻¹ (p − g)`, `≤ 1` iff the linear
    /// law is non-negative at every vertex (`ρ(v_i)/ρ0 = 1 + A (v_i − g)ᵀ I⁻¹ (p − g)`).
    fn kern_gauge(&self, p: [T; 2]) -> T {
        let s = coordinate_scale(self.vertices());
        if s > T::ZERO && s.is_finite() {
            // The gauge is scale-free: at unit scale nothing overflows.
            let q = self.unit_scaled(s);
            return q.kern_gauge_at_scale([p[0] / s, p[1] / s]);
        }
        self.kern_gauge_at_scale(p)
    }

    /// [`Self::kern_gauge`] at the vertices' own scale; `+∞` (outside) when it is not a number.
    fn kern_gauge_at_scale(&self, p: [T; 2]) -> T {
        let m = self.area_moments_at_scale();
        let [ixx, ixy, iyy] = m.second;
        let det = ixx * iyy - ixy * ixy;
        let d = sub(p, m.centroid);
        // k = A I⁻¹ (p − g).
        let k = [
            m.area * (iyy * d[0] - ixy * d[1]) / det,
            m.area * (ixx * d[1] - ixy * d[0]) / det,
        ];
        let mut g = -T::from_f64(f64::MAX);
        for v in self.vertices() {
            let e = sub(*v, m.centroid);
            let gi = -(e[0] * k[0] + e[1] * k[1]);
            if is_nan(gi) {
                return T::from_f64(f64::INFINITY);
            }
            g = g.max(gi);
        }
        g
    }
}

impl<T: Real> Sole<T> {
    /// A rectangle of half-length `l` and half-width `w` (m).
    pub fn rectangle(l: T, w: T) -> Result<Self, SoleError> {
        let sole = Sole::Rectangle { l, w };
        sole.validate().map(|()| sole)
    }

    /// A circle of radius `r` (m).
    pub fn circle(r: T) -> Result<Self, SoleError> {
        Ok(Sole::Circle { r: check(r)? })
    }

    /// A convex polygon from its vertices (m, sole frame): 3 to [`MAX_VERTICES`] of them,
    /// counter-clockwise seen from above, strictly convex (each vertex turns the boundary by at
    /// least [`MIN_TURN`]), the sole frame's origin strictly inside. Moments are taken about
    /// that origin (e.g. the ankle's projection), which need not be the centroid.
    ///
    /// ```
    /// use soleguard_core::model::sole::{Sole, SoleError};
    /// // A hexagonal shoe: heel 0.07 m wide, forefoot 0.10 m, origin at the ankle (m).
    /// let shoe = Sole::polygon(&[
    ///     [-0.06, -0.035], [0.08, -0.05], [0.19, -0.03],
    ///     [0.19, 0.03], [0.08, 0.05], [-0.06, 0.035],
    /// ])?;
    /// assert!(shoe.contains([0.1, 0.0]));
    /// let clockwise = [[0.1, 0.0], [0.0, -0.1], [-0.1, 0.0], [0.0, 0.1]];
    /// assert_eq!(Sole::polygon(&clockwise), Err(SoleError::Clockwise));
    /// # Ok::<(), SoleError>(())
    /// ```
    pub fn polygon(vertices: &[[T; 2]]) -> Result<Self, SoleError> {
        validate_polygon(vertices)?;
        Ok(Sole::Polygon(Polygon::from_slice_unchecked(vertices)))
    }

    /// Checks the sole as the constructors do (the enum's variants can be written directly):
    /// first non-finite values, then the shape's own conditions.
    pub fn validate(&self) -> Result<(), SoleError> {
        match *self {
            Sole::Rectangle { l, w } => {
                if !(l.is_finite() && w.is_finite()) {
                    return Err(SoleError::NonFinite);
                }
                check(l).and(check(w)).map(|_| ())
            }
            Sole::Circle { r } => check(r).map(|_| ()),
            Sole::Polygon(ref p) => validate_polygon(p.vertices()),
        }
    }

    /// The same sole in another float type (not re-validated: a polygon that is barely convex
    /// may not be in the other type; [`Sole::validate`] tells).
    pub fn cast<U: Real>(self) -> Sole<U> {
        let c = |x: T| U::from_f64(x.to_f64());
        match self {
            Sole::Rectangle { l, w } => Sole::Rectangle { l: c(l), w: c(w) },
            Sole::Circle { r } => Sole::Circle { r: c(r) },
            Sole::Polygon(ref p) => {
                let mut v = [[U::ZERO; 2]; MAX_VERTICES];
                for (o, i) in v.iter_mut().zip(p.vertices()) {
                    *o = [c(i[0]), c(i[1])];
                }
                let n = p.vertices().len();
                Sole::Polygon(Polygon::from_slice_unchecked(v.get(..n).unwrap_or(&[])))
            }
        }
    }

    /// The sole scaled by `s > 0` about the origin.
    pub fn scaled(self, s: T) -> Self {
        match self {
            Sole::Rectangle { l, w } => Sole::Rectangle { l: l * s, w: w * s },
            Sole::Circle { r } => Sole::Circle { r: r * s },
            Sole::Polygon(mut p) => {
                for v in p.v.iter_mut() {
                    *v = [v[0] * s, v[1] * s];
                }
                let n = p.vertices().len();
                Sole::Polygon(Polygon::from_slice_unchecked(p.v.get(..n).unwrap_or(&[])))
            }
        }
    }

    /// The polygon's vertices, `None` for the other shapes.
    pub fn vertices(&self) -> Option<&[[T; 2]]> {
        match self {
            Sole::Polygon(p) => Some(p.vertices()),
            _ => None,
        }
    }

    /// Smallest and largest size (m) of the sole: `min(l, w)` and `max(l, w)` of a rectangle,
    /// `r` and `r` of a circle, the inradius and the largest vertex distance of a polygon.
    pub fn extent(&self) -> (T, T) {
        match *self {
            Sole::Rectangle { l, w } => (l.min(w), l.max(w)),
            Sole::Circle { r } => (r, r),
            Sole::Polygon(ref p) => (p.inradius(), self.lever_arm()),
        }
    }

    /// Largest distance from `o` to a point of the sole (m): the moment arm used to normalise moments.
    pub fn lever_arm(&self) -> T {
        match *self {
            Sole::Rectangle { l, w } => (l * l + w * w).sqrt(),
            Sole::Circle { r } => r,
            Sole::Polygon(ref p) => polygon_lever_arm(p.vertices().iter().copied()),
        }
    }

    /// `true` iff the point `p` (m) lies in the closed sole: no tipping (Eq. 5).
    pub fn contains(&self, p: [T; 2]) -> bool {
        self.tip_margin(p) >= T::ZERO
    }

    /// Signed distance (m) from `p` to the sole boundary: positive inside, negative outside (Eq. 5).
    ///
    /// Outside a rectangle or polygon the value is minus the distance to the nearest edge line,
    /// which is the distance to the boundary except beyond a corner; the sign is exact everywhere.
    pub fn tip_margin(&self, p: [T; 2]) -> T {
        match *self {
            Sole::Rectangle { l, w } => (l - p[0].abs()).min(w - p[1].abs()),
            Sole::Circle { r } => r - (p[0] * p[0] + p[1] * p[1]).sqrt(),
            // A NaN distance (a NaN `p`) makes the margin NaN: never "inside".
            Sole::Polygon(ref g) => (0..g.vertices().len()).map(|i| g.edge_distance(i, p)).fold(
                T::from_f64(f64::MAX),
                |m, d| if is_nan(d) { d } else { m.min(d) },
            ),
        }
    }

    /// Tip margin normalised to 0 on the edge (negative outside) and 1 at the centre:
    /// rectangle `min(1 − |px|/l, 1 − |py|/w)`, circle `1 − |p|/r`, polygon the margin divided
    /// by the inradius (1 at the centre of the largest inscribed disc).
    pub fn normalized_tip_margin(&self, p: [T; 2]) -> T {
        match *self {
            Sole::Rectangle { l, w } => (T::ONE - p[0].abs() / l).min(T::ONE - p[1].abs() / w),
            Sole::Circle { r } => self.tip_margin(p) / r,
            Sole::Polygon(ref g) => self.tip_margin(p) / g.inradius(),
        }
    }

    /// Area of the sole (m²).
    pub fn area(&self) -> T {
        match *self {
            Sole::Rectangle { l, w } => T::from_f64(4.0) * l * w,
            Sole::Circle { r } => T::from_f64(core::f64::consts::PI) * r * r,
            Sole::Polygon(ref p) => p.area_moments().area,
        }
    }

    /// `true` iff the linear pressure law (Eqs. 6–12) is non-negative on the whole sole for ZMP `p`:
    /// the kern, rectangle `|px|/l + |py|/w ≤ 1/3`, circle `|p| ≤ R/4`, polygon: the pressure at
    /// every vertex `≥ 0`. Exact (no slack): `Contact::new` accepts linear pressure up to a
    /// rounding error (8 ε) beyond it.
    pub fn in_kern(&self, p: [T; 2]) -> bool {
        self.in_kern_within(p, T::ZERO)
    }

    /// [`Sole::in_kern`] with the kern grown by `slack` (relative).
    pub(crate) fn in_kern_within(&self, p: [T; 2], slack: T) -> bool {
        match *self {
            Sole::Rectangle { l, w } => {
                T::from_f64(3.0) * (p[0].abs() / l + p[1].abs() / w) <= T::ONE + slack
            }
            // Squares double the relative slack of |p|.
            Sole::Circle { r } => {
                T::from_f64(16.0) * (p[0] * p[0] + p[1] * p[1])
                    <= r * r * (T::ONE + T::from_f64(2.0) * slack)
            }
            Sole::Polygon(ref g) => g.kern_gauge(p) <= T::ONE + slack,
        }
    }
}

/// The exact model's view of the shape.
impl Sole<f64> {
    /// The first input outside the model's supported [`range`], if any.
    pub(crate) fn out_of_range(&self) -> Option<Field> {
        match *self {
            Sole::Rectangle { l, w } => {
                if !Field::SoleL.contains(l) {
                    Some(Field::SoleL)
                } else if !Field::SoleW.contains(w) {
                    Some(Field::SoleW)
                } else if l > range::ASPECT_MAX * w || w > range::ASPECT_MAX * l {
                    Some(Field::SoleAspect)
                } else {
                    None
                }
            }
            Sole::Circle { r } => (!Field::SoleR.contains(r)).then_some(Field::SoleR),
            Sole::Polygon(_) => {
                let (small, large) = self.extent();
                if !(Field::PolygonSize.contains(small) && Field::PolygonSize.contains(large)) {
                    Some(Field::PolygonSize)
                } else if large > range::ASPECT_MAX * small {
                    Some(Field::PolygonAspect)
                } else {
                    None
                }
            }
        }
    }

    /// Linear-law coefficients `(a, b, ρ0)` of `ρ = a x + b y + ρ0` (Eqs. 6–12, docs/model.md):
    /// `∫ρ = Fz`, `∫(x, y) ρ = Fz zmp`.
    pub(crate) fn linear_coefficients(&self, fz: f64, zmp: [f64; 2]) -> (f64, f64, f64) {
        match *self {
            Sole::Rectangle { l, w } => (
                3.0 * fz * zmp[0] / (4.0 * l * l * l * w),
                3.0 * fz * zmp[1] / (4.0 * l * w * w * w),
                fz / (4.0 * l * w),
            ),
            Sole::Circle { r } => {
                let r4 = r * r * r * r;
                let pi = core::f64::consts::PI;
                (
                    4.0 * fz * zmp[0] / (pi * r4),
                    4.0 * fz * zmp[1] / (pi * r4),
                    fz / (pi * r * r),
                )
            }
            Sole::Polygon(ref p) => {
                // ρ = Fz/A + βᵀ(p − g) with I β = Fz (zmp − g).
                let m = p.area_moments();
                let [ixx, ixy, iyy] = m.second;
                let det = ixx * iyy - ixy * ixy;
                let d = sub(zmp, m.centroid);
                let a = fz * (iyy * d[0] - ixy * d[1]) / det;
                let b = fz * (ixx * d[1] - ixy * d[0]) / det;
                (a, b, fz / m.area - a * m.centroid[0] - b * m.centroid[1])
            }
        }
    }

    /// The whole sole as a contact region.
    pub(crate) fn region(&self) -> Region {
        match *self {
            Sole::Rectangle { l, w } => Region::polygon(&rectangle_corners(l, w)),
            Sole::Circle { r } => Region::Segment {
                r,
                e: [1.0, 0.0],
                u0: -2.0 * r,
            },
            Sole::Polygon(ref p) => Region::polygon(p.vertices()),
        }
    }

    /// The part of the sole where `a x + b y + c ≥ 0`.
    pub(crate) fn clip(&self, a: f64, b: f64, c: f64) -> Region {
        match *self {
            Sole::Rectangle { l, w } => region::clip_polygon(&rectangle_corners(l, w), a, b, c),
            Sole::Circle { r } => region::clip_disc(r, a, b, c),
            Sole::Polygon(ref p) => region::clip_polygon(p.vertices(), a, b, c),
        }
    }
}

/// A rectangle's corners, counter-clockwise from `(-l, -w)`.
fn rectangle_corners(l: f64, w: f64) -> [[f64; 2]; 4] {
    [[-l, -w], [l, -w], [l, w], [-l, w]]
}

/// The vertices (m, counter-clockwise) of a shoe-like hexagon about the ankle's projection: the
/// polygon of the shipped `SHOE_HEXAGON` table (`tables/shoe-hexagon.toml`) and of the bundled
/// shoe trace.
pub const SHOE_VERTICES: [[f64; 2]; 6] = [
    [-0.06, -0.035],
    [0.08, -0.05],
    [0.19, -0.03],
    [0.19, 0.03],
    [0.08, 0.05],
    [-0.06, 0.035],
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_reject_bad_sizes() {
        assert_eq!(Sole::circle(0.0), Err(SoleError::NonPositive));
        assert_eq!(Sole::circle(-1.0), Err(SoleError::NonPositive));
        assert_eq!(Sole::circle(f64::NAN), Err(SoleError::NonFinite));
        assert_eq!(
            Sole::rectangle(0.1, f64::INFINITY),
            Err(SoleError::NonFinite)
        );
        assert_eq!(Sole::rectangle(-0.1, f64::NAN), Err(SoleError::NonFinite));
        assert_eq!(Sole::rectangle(0.1f32, -0.0), Err(SoleError::NonPositive));
        assert!(Sole::rectangle(0.104, 0.0708).is_ok());
    }

    #[test]
    fn tip_margin_signs_and_normalisation() {
        let s = Sole::rectangle(0.1, 0.05).unwrap();
        assert!((s.tip_margin([0.0, 0.0]) - 0.05).abs() < 1e-12);
        assert!((s.normalized_tip_margin([0.0, 0.0]) - 1.0).abs() < 1e-12);
        assert!(s.tip_margin([0.11, 0.0]) < 0.0);
        assert!(!s.contains([0.0, -0.051]));
        let c = Sole::circle(0.12).unwrap();
        assert!((c.normalized_tip_margin([0.06, 0.0]) - 0.5).abs() < 1e-12);
        assert!(c.contains([0.12, 0.0]));
        assert!(!c.contains([0.09, 0.09]));
    }

    #[test]
    fn polygon_validation_names_the_problem() {
        assert!(Sole::polygon(&SHOE_VERTICES).is_ok());
        let sq = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]];
        let err = |v: &[[f64; 2]]| Sole::polygon(v).unwrap_err();
        assert_eq!(err(&sq[..2]), SoleError::VertexCount { n: 2 });
        assert_eq!(err(&[[0.0, 0.0]; 17]), SoleError::VertexCount { n: 17 });
        let mut cw = sq;
        cw.reverse();
        assert_eq!(err(&cw), SoleError::Clockwise);
        assert_eq!(
            err(&[sq[0], sq[1], sq[1], sq[2], sq[3]]),
            SoleError::RepeatedVertex { index: 2 }
        );
        assert_eq!(
            err(&[sq[0], [0.0, -0.1], sq[1], sq[2], sq[3]]),
            SoleError::Collinear { index: 1 }
        );
        // A dent at vertex 2.
        assert_eq!(
            err(&[sq[0], sq[1], [0.0, 0.0], sq[2], sq[3]]),
            SoleError::NonConvex { index: 2 }
        );
        // A pentagram: every turn to the left, but the edges cross.
        let star: [[f64; 2]; 5] = core::array::from_fn(|k| {
            let a = 4.0 * core::f64::consts::PI * k as f64 / 5.0;
            [0.1 * libm::cos(a), 0.1 * libm::sin(a)]
        });
        assert!(matches!(err(&star), SoleError::NonConvex { .. }));
        let shifted = sq.map(|p| [p[0] + 0.1, p[1]]);
        assert_eq!(err(&shifted), SoleError::OriginOutside);
        let mut nan = sq;
        nan[3][1] = f64::NAN;
        assert_eq!(err(&nan), SoleError::NonFinite);
        let msg = alloc_free_display(SoleError::Clockwise);
        assert!(msg.contains("clockwise"));
    }

    /// `Display` into a fixed buffer (the library has no `alloc`).
    fn alloc_free_display(e: SoleError) -> heapless_string::Buf {
        use core::fmt::Write;
        let mut b = heapless_string::Buf::default();
        write!(b, "{e}").unwrap();
        b
    }

    mod heapless_string {
        /// A 256-byte string buffer.
        pub struct Buf {
            b: [u8; 256],
            n: usize,
        }
        impl Default for Buf {
            fn default() -> Self {
                Buf { b: [0; 256], n: 0 }
            }
        }
        impl Buf {
            pub fn contains(&self, s: &str) -> bool {
                core::str::from_utf8(&self.b[..self.n]).unwrap().contains(s)
            }
        }
        impl core::fmt::Write for Buf {
            fn write_str(&mut self, s: &str) -> core::fmt::Result {
                let end = self.n + s.len();
                self.b
                    .get_mut(self.n..end)
                    .ok_or(core::fmt::Error)?
                    .copy_from_slice(s.as_bytes());
                self.n = end;
                Ok(())
            }
        }
    }

    #[test]
    fn polygon_geometry_matches_closed_forms() {
        // The rectangle as a polygon, listed from another corner.
        let (l, w) = (0.104, 0.0708);
        let rect = Sole::rectangle(l, w).unwrap();
        let poly = Sole::polygon(&[[l, -w], [l, w], [-l, w], [-l, -w]]).unwrap();
        assert!((poly.area() - rect.area()).abs() < 1e-16);
        assert!((poly.lever_arm() - rect.lever_arm()).abs() < 1e-16);
        assert_eq!(poly.extent(), (w, rect.lever_arm()));
        let Sole::Polygon(p) = poly else { panic!() };
        assert!((p.inradius() - w).abs() < 1e-15);
        for z in [[0.0, 0.0], [0.02, -0.01], [-0.03, 0.005], [0.09, 0.06]] {
            assert_eq!(poly.in_kern(z), rect.in_kern(z), "{z:?}");
            assert!((poly.tip_margin(z) - rect.tip_margin(z)).abs() < 1e-16);
            let (a, b, c) = poly.linear_coefficients(100.0, z);
            let (ar, br, cr) = rect.linear_coefficients(100.0, z);
            let s = 100.0 / rect.area();
            assert!((a - ar).abs() < 1e-12 * s / l && (b - br).abs() < 1e-12 * s / l);
            assert!((c - cr).abs() < 1e-12 * s, "{c} {cr}");
        }
        // The regular hexagon of circumradius 1: inradius √3/2.
        let hex: [[f64; 2]; 6] = core::array::from_fn(|k| {
            let a = core::f64::consts::PI * k as f64 / 3.0;
            [libm::cos(a), libm::sin(a)]
        });
        let Sole::Polygon(h) = Sole::polygon(&hex).unwrap() else {
            panic!()
        };
        assert!((h.inradius() - 3f64.sqrt() / 2.0).abs() < 1e-15);
        // An origin off the centroid: the moments are about the origin.
        let shoe = Sole::polygon(&SHOE_VERTICES).unwrap();
        let Sole::Polygon(s) = shoe else { panic!() };
        let m = s.area_moments();
        assert!(m.centroid[0] > 0.05 && m.centroid[1].abs() < 1e-15);
        assert!(shoe.in_kern(m.centroid) && !shoe.in_kern([0.0, 0.0]));
    }

    /// Accepted polygons at extreme scales and slivers: the geometry is the scaled geometry
    /// (square of half-side `a`: inradius `a`, area `4a²`, vertex distance `√2 a`), never a
    /// zero inradius, a NaN area or a margin that calls every point inside.
    #[test]
    fn extreme_scales_and_slivers_keep_their_geometry() {
        let sq = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
        for a in [1e-200, 1e-30, 1.0, 1e30, 1e155, 1e200, 1e300] {
            let v = sq.map(|p| [p[0] * a, p[1] * a]);
            let s = Sole::polygon(&v).unwrap();
            let Sole::Polygon(p) = s else { panic!() };
            assert!(
                (p.inradius() / a - 1.0).abs() < 1e-12,
                "{a:e}: {:e}",
                p.inradius()
            );
            let lever = s.lever_arm();
            assert!((lever / a - 2f64.sqrt()).abs() < 1e-12, "{a:e}: {lever:e}");
            if (1e-150..=1e150).contains(&a) {
                assert!((s.area() / (4.0 * a * a) - 1.0).abs() < 1e-12, "{a:e}");
            } else {
                assert!(!is_nan(s.area()), "{a:e}: area {}", s.area());
            }
            // Inside, outside, far outside; the kern is |x| + |y| <= a/3.
            assert!(
                (s.tip_margin([0.5 * a, 0.0]) / a - 0.5).abs() < 1e-12,
                "{a:e}"
            );
            assert!(
                s.contains([0.0, 0.0]) && !s.contains([1.5 * a, 0.0]),
                "{a:e}"
            );
            assert!(!s.contains([0.0, -2.0 * a]), "{a:e}");
            assert!(
                s.in_kern([0.3 * a, 0.0]) && !s.in_kern([0.2 * a, 0.2 * a]),
                "{a:e}"
            );
            let n = s.normalized_tip_margin([0.25 * a, 0.0]);
            assert!((n - 0.75).abs() < 1e-12, "{a:e}: {n}");
        }
        // A NaN point is never inside (the rectangle's answer).
        let s = Sole::polygon(&sq).unwrap();
        assert!(!s.contains([f64::NAN, 0.0]) && !s.in_kern([0.0, f64::NAN]));
        // A 0.2 m × 2e-8 m sliver: inradius 1e-8 m (its half-width), not 0.
        for h in [1e-7, 1e-8] {
            let v = [[-0.1, -h], [0.1, -h], [0.1, h], [-0.1, h]];
            let Sole::Polygon(p) = Sole::polygon(&v).unwrap() else {
                panic!()
            };
            assert!(
                (p.inradius() / h - 1.0).abs() < 1e-6,
                "{h:e}: {:e}",
                p.inradius()
            );
        }
    }

    #[test]
    fn kern() {
        let s = Sole::rectangle(0.3, 0.3).unwrap();
        assert!(s.in_kern([0.05, 0.05]));
        assert!(!s.in_kern([0.06, 0.05]));
        let c = Sole::circle(0.4).unwrap();
        assert!(c.in_kern([0.1, 0.0]));
        assert!(!c.in_kern([0.08, 0.07]));
    }
}
