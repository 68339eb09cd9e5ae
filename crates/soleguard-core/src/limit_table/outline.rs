//! A polygon sole's outline as its table indexes the ZMP: the boundary chain of the region the
//! sole's mirror symmetries fold the ZMP into (the whole boundary, a half or a quarter of it),
//! and the ZMP's two table coordinates on that chain, both without trigonometry.
//!
//! A convex polygon is star-shaped about any interior origin: every ZMP `p` lies on the segment
//! from the origin to exactly one boundary point `b`, `p = t b`. The table coordinates are
//! - `t`, the polygon's gauge of `p`: 0 at the origin, 1 on the boundary (the fraction of the
//!   way to the edge, as `px/l` is for a rectangle), the largest of the per-segment linear
//!   functionals `gauge · p` (each is 1 on its segment's line);
//! - `s = k + f`, `k` the chain segment `b` lies on and `f ∈ [0, 1]` the fraction along it,
//!   from the segment's second functional `along · p = t f`.
//!
//! Chain segments meet at grid nodes (`s` integer), so the kink of the map at a vertex's ray is
//! never inside a table cell.

use crate::model::sole::{MAX_VERTICES, Sole, SoleError};

/// Most segments of a chain: the polygon's edges, plus one where a fold's ray splits an edge.
pub const MAX_CHAIN: usize = MAX_VERTICES + 1;

/// One segment of a table's boundary chain (lengths in the table's `L`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// First point of the segment.
    pub start: [f32; 2],
    /// Last point of the segment (the next segment's `start`).
    pub end: [f32; 2],
    /// `gauge · p` is 0 at the origin and 1 on the segment's line.
    pub gauge: [f32; 2],
    /// `along · p = t f` for `p = t (start + f (end − start))`.
    pub along: [f32; 2],
}

impl Edge {
    /// The segment from `a` to `b` (counter-clockwise about the origin, which must not lie on
    /// its line); `None` if it does.
    pub fn between(a: [f64; 2], b: [f64; 2]) -> Option<Edge> {
        let area = a[0] * b[1] - a[1] * b[0];
        if !(area > 0.0) || !area.is_finite() {
            return None;
        }
        let f = |x: [f64; 2]| [x[0] as f32, x[1] as f32];
        Some(Edge {
            start: f(a),
            end: f(b),
            gauge: f([(b[1] - a[1]) / area, -(b[0] - a[0]) / area]),
            along: f([-a[1] / area, a[0] / area]),
        })
    }
}

/// The outline of a polygon table: its reference polygon and the chain the lookup indexes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outline<'a> {
    /// The reference polygon, counter-clockwise, lengths in `L` (its largest vertex distance
    /// from the origin is 1): the table serves every sole similar to it about the origin.
    pub vertices: &'a [[f32; 2]],
    /// The boundary chain of the folded ZMP region, counter-clockwise.
    pub chain: &'a [Edge],
}

impl Outline<'static> {
    /// No outline (rectangle and circle tables).
    pub const NONE: Outline<'static> = Outline {
        vertices: &[],
        chain: &[],
    };
}

impl Outline<'_> {
    /// Table coordinates `[t, s]` of the (folded) ZMP `p` (lengths in `L`): `t` the gauge,
    /// `s` the chain position; NaN in, NaN `t` out.
    #[inline]
    pub fn locate(&self, p: [f32; 2]) -> [f32; 2] {
        let mut best = f32::NEG_INFINITY;
        let mut k = 0;
        for (j, e) in self.chain.iter().enumerate() {
            let g = e.gauge[0] * p[0] + e.gauge[1] * p[1];
            if g > best {
                best = g;
                k = j;
            }
        }
        let Some(e) = self.chain.get(k) else {
            return [f32::NAN, 0.0];
        };
        if best == f32::NEG_INFINITY {
            return [f32::NAN, 0.0];
        }
        let a = e.along[0] * p[0] + e.along[1] * p[1];
        // At the origin every segment's fraction is 0/0; the table's nodes at t = 0 all hold
        // the origin's values, so any fraction serves.
        let f = if best > 0.0 { a / best } else { 0.0 };
        [best, k as f32 + f.clamp(0.0, 1.0)]
    }

    /// The ZMP (lengths in `L`) at table coordinates `z = [t, s]`, in `f64`.
    pub fn position(&self, z: [f64; 2]) -> [f64; 2] {
        let m = self.chain.len();
        let k = (libm::floor(z[1]).max(0.0) as usize).min(m.saturating_sub(1));
        let f = z[1] - k as f64;
        let Some(e) = self.chain.get(k) else {
            return [f64::NAN; 2];
        };
        let (a, b) = (e.start.map(f64::from), e.end.map(f64::from));
        [
            z[0] * (a[0] + f * (b[0] - a[0])),
            z[0] * (a[1] + f * (b[1] - a[1])),
        ]
    }

    /// `true` iff the outline is usable: 3 to 16 finite vertices of largest distance 1, a chain
    /// of 1 to [`MAX_CHAIN`] connected segments whose functionals fit their ends (relative
    /// `1e-5`), and, when `closed`, a chain that ends where it starts.
    pub fn is_valid(&self, closed: bool) -> bool {
        let n = self.vertices.len();
        let m = self.chain.len();
        if !(3..=MAX_VERTICES).contains(&n) || !(1..=MAX_CHAIN).contains(&m) {
            return false;
        }
        let finite = |v: &[f32; 2]| v.iter().all(|x| x.is_finite());
        let radius = self
            .vertices
            .iter()
            .fold(0.0f32, |r, v| r.max(libm::hypotf(v[0], v[1])));
        if !self.vertices.iter().all(finite) || libm::fabsf(radius - 1.0) > 1e-5 {
            return false;
        }
        let dot = |a: [f32; 2], p: [f32; 2]| a[0] * p[0] + a[1] * p[1];
        let near = |x: f32, y: f32| libm::fabsf(x - y) <= 1e-5;
        self.chain.iter().enumerate().all(|(j, e)| {
            let linked = match self.chain.get(j + 1) {
                Some(next) => next.start == e.end,
                None => !closed || self.chain.first().is_some_and(|c| c.start == e.end),
            };
            [e.start, e.end, e.gauge, e.along].iter().all(finite)
                && linked
                && near(dot(e.gauge, e.start), 1.0)
                && near(dot(e.gauge, e.end), 1.0)
                && near(dot(e.along, e.start), 0.0)
                && near(dot(e.along, e.end), 1.0)
        })
    }
}

/// A polygon's outline as its table stores it, built from the sole's vertices ([`reference`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// The vertices scaled to largest distance 1 from the origin, rounded to `f32` (the first
    /// `n`).
    pub vertices: [[f32; 2]; MAX_VERTICES],
    /// Number of vertices.
    pub n: usize,
    /// The boundary chain of the folded ZMP region (the first `m`).
    pub chain: [Edge; MAX_CHAIN],
    /// Number of chain segments.
    pub m: usize,
    /// The mirror folds: `[x → −x, y → −y]`.
    pub fold: [bool; 2],
    /// The lever arm `L` the vertices were divided by (m).
    pub lever_arm: f64,
}

impl Reference {
    /// The outline borrowing this reference's arrays.
    pub fn outline(&self) -> Outline<'_> {
        Outline {
            vertices: &self.vertices[..self.n],
            chain: &self.chain[..self.m],
        }
    }
}

/// Why a polygon has no table outline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OutlineError {
    /// The vertices are not a valid sole.
    Sole(SoleError),
    /// Scaled to largest distance 1 and rounded to `f32`, they are not a valid sole any more.
    F32(SoleError),
    /// A chain segment's line passes through the origin (not observed for a valid sole).
    Chain,
}

impl core::fmt::Display for OutlineError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            OutlineError::Sole(e) => write!(f, "the vertices are not a valid sole: {e}"),
            OutlineError::F32(e) => write!(
                f,
                "the vertices scaled to largest distance 1 are not a valid sole in f32: {e}"
            ),
            OutlineError::Chain => f.write_str("a chain segment passes through the origin"),
        }
    }
}

impl core::error::Error for OutlineError {}

/// The table outline of the polygon `v` (m, sole frame): the vertices scaled to largest
/// distance 1 and rounded to `f32` (the exact model's reference polygon is that rounded one, so
/// model and lookup see the same sole), the mirror folds the vertex set has (within `1e-9` of
/// `L`), and the chain of the folded region. `build.rs` and the host tools both build tables
/// from it.
pub fn reference(v: &[[f64; 2]]) -> Result<Reference, OutlineError> {
    let sole = Sole::polygon(v).map_err(OutlineError::Sole)?;
    let l = sole.lever_arm();
    let n = v.len();
    let mut vertices = [[0.0f32; 2]; MAX_VERTICES];
    let mut unit = [[0.0f64; 2]; MAX_VERTICES];
    for ((o, u), p) in vertices.iter_mut().zip(unit.iter_mut()).zip(v) {
        *o = [(p[0] / l) as f32, (p[1] / l) as f32];
        *u = [o[0] as f64, o[1] as f64];
    }
    let unit = &unit[..n];
    Sole::polygon(unit).map_err(OutlineError::F32)?;
    let fold = mirror_folds(unit, 1e-9);
    let mut points = [[0.0f64; 2]; MAX_CHAIN + 1];
    let count = chain_points(unit, fold, &mut points);
    let mut chain = [Edge {
        start: [0.0; 2],
        end: [0.0; 2],
        gauge: [0.0; 2],
        along: [0.0; 2],
    }; MAX_CHAIN];
    let mut m = 0;
    for w in points[..count].windows(2) {
        let slot = chain.get_mut(m).ok_or(OutlineError::Chain)?;
        *slot = Edge::between(w[0], w[1]).ok_or(OutlineError::Chain)?;
        m += 1;
    }
    Ok(Reference {
        vertices,
        n,
        chain,
        m,
        fold,
        lever_arm: l,
    })
}

impl Outline<'_> {
    /// `true` iff the chain is the boundary of the ZMP region the folds `fold` (`[x → −x,
    /// y → −y]`) leave, on the reference polygon: it starts and ends on the region's bounding
    /// rays ([`chain_points`]; exactly, as the build writes them), each segment turns
    /// counter-clockwise about the origin, the vertices are counter-clockwise and strictly
    /// convex about the origin and every chain point lies on their boundary (gauge within `1e-5`
    /// of 1). [`Outline::is_valid`] checks the chain's own shape.
    pub fn fits(&self, fold: [bool; 2]) -> bool {
        let (Some(first), Some(last)) = (self.chain.first(), self.chain.last()) else {
            return false;
        };
        let (a, b) = (first.start, last.end);
        let rays = match fold {
            [false, false] => true,
            [false, true] => a[1] == 0.0 && a[0] > 0.0 && b[1] == 0.0 && b[0] < 0.0,
            [true, false] => a[0] == 0.0 && a[1] < 0.0 && b[0] == 0.0 && b[1] > 0.0,
            [true, true] => a[1] == 0.0 && a[0] > 0.0 && b[0] == 0.0 && b[1] > 0.0,
        };
        // In `f64` (the build checks the reference polygon in `f64`), iterators only: no
        // panic path on the firmware, which validates a table when it binds it.
        let v = self.vertices;
        let f = |p: &[f32; 2]| p.map(f64::from);
        // The edges straight off the slice ([`ring_edges`] over the mapped iterator costs the
        // firmware's set-up 80 B more stack, measured on the emulated board).
        let edges = || v.iter().map(f).zip(v.iter().cycle().skip(1).map(f));
        // Counter-clockwise and strictly convex about an origin strictly inside.
        let convex = v.len() <= MAX_VERTICES
            && edges()
                .zip(v.iter().cycle().skip(2).map(f))
                .all(|((a, b), c)| {
                    let turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
                    a[0] * b[1] - a[1] * b[0] > 0.0 && turn > 0.0
                });
        // The polygon's gauge: 1 on its boundary.
        let on_boundary = |p: [f32; 2]| libm::fabs(gauge(edges(), p.map(f64::from)) - 1.0) <= 1e-5;
        convex
            && rays
            && self.chain.iter().all(|e| {
                e.start[0] * e.end[1] - e.start[1] * e.end[0] > 0.0
                    && on_boundary(e.start)
                    && on_boundary(e.end)
            })
    }
}

/// The edges `(a, b)` of the ring of `vertices`, the last one closing it (from the last vertex
/// back to the first).
pub fn ring_edges<I>(vertices: I) -> impl Iterator<Item = ([f64; 2], [f64; 2])> + Clone
where
    I: Iterator<Item = [f64; 2]> + Clone,
{
    vertices.clone().zip(vertices.cycle().skip(1))
}

/// The gauge of `p` for the convex polygon of counter-clockwise `edges` about an origin strictly
/// inside (0 at the origin, 1 on the boundary, `t` at `t` times a boundary point): the largest
/// of the edges' functionals `(p × (b − a)) / (a × b)`, each 1 on its edge's line
/// ([`Edge::between`] stores them).
pub fn gauge(edges: impl Iterator<Item = ([f64; 2], [f64; 2])>, p: [f64; 2]) -> f64 {
    edges.fold(f64::NEG_INFINITY, |g, (a, b)| {
        let area = a[0] * b[1] - a[1] * b[0];
        g.max((p[0] * (b[1] - a[1]) - p[1] * (b[0] - a[0])) / area)
    })
}

/// Which mirror symmetries of the polygon `vertices` (sole frame) the table folds:
/// `[x → −x, y → −y]`, each `true` iff the vertex set maps onto itself within `tol` (m).
pub fn mirror_folds(vertices: &[[f64; 2]], tol: f64) -> [bool; 2] {
    let maps = |sx: f64, sy: f64| {
        vertices.iter().all(|v| {
            vertices
                .iter()
                .any(|w| libm::fabs(w[0] - sx * v[0]) <= tol && libm::fabs(w[1] - sy * v[1]) <= tol)
        })
    };
    [maps(-1.0, 1.0), maps(1.0, -1.0)]
}

/// The boundary chain points of the ZMP region after the folds `fold` (`[x → −x, y → −y]`) of
/// the convex polygon `vertices` (counter-clockwise, origin strictly inside): the whole
/// boundary from vertex 0 back to it, or from the boundary point on the folded region's first
/// ray (angle 0 for `y → −y`, −90° for `x → −x` alone) over the vertices strictly inside the
/// region to the point on its last ray. Returns the number of points written to `out`.
pub fn chain_points(
    vertices: &[[f64; 2]],
    fold: [bool; 2],
    out: &mut [[f64; 2]; MAX_CHAIN + 1],
) -> usize {
    let n = vertices.len().min(MAX_VERTICES);
    let v = &vertices[..n];
    if fold == [false, false] {
        out[..n].copy_from_slice(v);
        out[n] = v[0];
        return n + 1;
    }
    // The region's bounding rays and the open test for a vertex inside it.
    let (first, last): ([f64; 2], [f64; 2]) = match fold {
        [false, true] => ([1.0, 0.0], [-1.0, 0.0]),
        [true, false] => ([0.0, -1.0], [0.0, 1.0]),
        _ => ([1.0, 0.0], [0.0, 1.0]),
    };
    const EPS: f64 = 1e-12;
    let inside = |p: &[f64; 2]| match fold {
        [false, true] => p[1] > EPS,
        [true, false] => p[0] > EPS,
        _ => p[0] > EPS && p[1] > EPS,
    };
    // The boundary point on the ray along unit `d`: `d / gauge(d)`.
    let hit = |d: [f64; 2]| {
        let g = gauge(ring_edges(v.iter().copied()), d);
        [d[0] / g, d[1] / g]
    };
    let mut count = 0;
    let mut push = |p: [f64; 2], out: &mut [[f64; 2]; MAX_CHAIN + 1]| {
        if count < out.len() {
            out[count] = p;
            count += 1;
        }
    };
    push(hit(first), out);
    // The vertices inside, counter-clockwise: start after the last vertex not inside that
    // precedes an inside one (the region is one run of consecutive vertices).
    let start = (0..n)
        .find(|&k| inside(&v[k]) && !inside(&v[(k + n - 1) % n]))
        .unwrap_or(0);
    for i in 0..n {
        let p = v[(start + i) % n];
        if inside(&p) {
            push(p, out);
        }
    }
    push(hit(last), out);
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::sole::SHOE_VERTICES;
    extern crate std;
    use std::vec::Vec;

    /// The paper's foot with 15 mm chamfers, the shoe hexagon and an asymmetric triangle (m).
    fn polygons() -> [(&'static str, Vec<[f64; 2]>); 3] {
        let (l, w, c) = (0.104, 0.0708, 0.015);
        [
            (
                "chamfered",
                std::vec![
                    [-l + c, -w],
                    [l - c, -w],
                    [l, -w + c],
                    [l, w - c],
                    [l - c, w],
                    [-l + c, w],
                    [-l, w - c],
                    [-l, -w + c],
                ],
            ),
            ("hexagon", SHOE_VERTICES.to_vec()),
            (
                "triangle",
                std::vec![[-0.03, -0.04], [0.15, -0.02], [0.01, 0.09]],
            ),
        ]
    }

    fn outline_of(v: &[[f64; 2]]) -> (Vec<[f32; 2]>, Vec<Edge>, [bool; 2]) {
        let fold = mirror_folds(v, 1e-12);
        let mut pts = [[0.0; 2]; MAX_CHAIN + 1];
        let n = chain_points(v, fold, &mut pts);
        let chain = pts[..n]
            .windows(2)
            .map(|p| Edge::between(p[0], p[1]).unwrap())
            .collect();
        (v.iter().map(|p| p.map(|x| x as f32)).collect(), chain, fold)
    }

    #[test]
    fn folds_and_chains_follow_the_symmetry() {
        let [c, h, t] = polygons();
        let (_, chain, fold) = outline_of(&c.1);
        assert_eq!(fold, [true, true]);
        // Quadrant x, y ≥ 0: the right edge's upper half, the chamfer, the top edge's half.
        assert_eq!(chain.len(), 3);
        assert_eq!(chain[0].start, [0.104, 0.0]);
        assert_eq!(chain[2].end, [0.0, 0.0708]);
        let (_, chain, fold) = outline_of(&h.1);
        assert_eq!(fold, [false, true]);
        assert_eq!(chain.len(), 4);
        assert_eq!((chain[0].start, chain[3].end), ([0.19, 0.0], [-0.06, 0.0]));
        let (_, chain, fold) = outline_of(&t.1);
        assert_eq!(fold, [false, false]);
        assert_eq!(chain.len(), 3);
        assert_eq!(chain[2].end, chain[0].start);
    }

    #[test]
    fn locate_inverts_position_and_the_gauge_is_one_on_the_edge() {
        for (name, v) in polygons() {
            let (vertices, chain, fold) = outline_of(&v);
            // Scaled to largest distance 1 is not needed for locate / position.
            let o = Outline {
                vertices: &vertices,
                chain: &chain,
            };
            let m = chain.len() as f64;
            for i in 0..=20 {
                for j in 0..=40 {
                    let z = [i as f64 / 20.0, m * j as f64 / 40.0];
                    let p = o.position(z);
                    let back = o.locate([p[0] as f32, p[1] as f32]);
                    assert!(
                        (back[0] as f64 - z[0]).abs() < 1e-6,
                        "{name} {z:?} {back:?}"
                    );
                    if z[0] > 0.05 {
                        // A chain vertex is the end of one segment and the start of the next;
                        // a closed chain (no fold) ends where it starts.
                        let mut ds = (back[1] as f64 - z[1]).abs();
                        if fold == [false, false] {
                            ds = ds.min(m - ds);
                        }
                        assert!(ds < 1e-4, "{name} {z:?} {back:?}");
                    }
                }
            }
            assert_eq!(o.locate([0.0, 0.0]), [0.0, 0.0]);
            assert!(o.locate([f32::NAN, 0.0])[0].is_nan());
            // Outside the polygon the gauge exceeds 1.
            let far = o.position([1.5, 0.5 * m]);
            assert!(o.locate([far[0] as f32, far[1] as f32])[0] > 1.4, "{name}");
        }
    }

    #[test]
    fn validity_needs_a_linked_chain_and_unit_radius() {
        let [c, ..] = polygons();
        let l = 0.104f64.hypot(0.0558);
        let unit: Vec<[f64; 2]> = c.1.iter().map(|p| [p[0] / l, p[1] / l]).collect();
        let (vertices, mut chain, fold) = outline_of(&unit);
        let ok = Outline {
            vertices: &vertices,
            chain: &chain,
        };
        assert!(ok.is_valid(fold == [false, false]));
        // The unscaled polygon (largest distance 0.118) is refused.
        let (raw, _, _) = outline_of(&c.1);
        let unscaled = Outline {
            vertices: &raw,
            chain: &chain,
        };
        assert!(!unscaled.is_valid(false));
        // A chain that is not linked, or whose functionals do not fit its ends.
        chain[1].start[0] += 1e-3;
        assert!(
            !Outline {
                vertices: &vertices,
                chain: &chain
            }
            .is_valid(false)
        );
        assert!(Edge::between([1.0, 0.0], [-1.0, 0.0]).is_none());
    }
}
