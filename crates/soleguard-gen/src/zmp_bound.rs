//! The ZMP step of a table's conservatism argument (`docs/guarantees.md`): per ZMP cell `c`, a
//! ratio `ρ_c ≤ 1` with
//!
//! `h_z(v) ≥ ρ_c · Σ_i λ_i(z) h_i(v)` for every twist direction `v`,
//!
//! at the check ZMPs `z` of the cell, where `λ_i(z)` are the lookup's weights of the cell's
//! corner nodes `z_i` (a triangle's 3 corners, a circle's 2) and `h_z`, `h_i` the support
//! functions of the friction sets in the lookup's coordinates `q = (fx, fy, τ/σ̂)` (`τ` about
//! the ZMP, `σ̂` the table's interpolated pure-rotation limit at that ZMP). Then the friction set
//! at `z` holds `ρ_c Σ λ_i Q_i` (Minkowski), so its gauge is at most `Σ λ_i γ_i / ρ_c` (the
//! harmonic–arithmetic mean inequality): node values raised by `1/ρ_c` make the ZMP
//! interpolation of exact node gauges an upper bound at `z`.
//!
//! The support function of a friction set is an explicit integral, the power friction
//! dissipates at twist `t` (`∫ μ p |velocity|`), and its maximiser is the friction wrench of the
//! sliding motion `t` — a forward evaluation of the model, no root finding. Over the twist
//! directions the bound is proven, not sampled: the three cube faces are cut into cells, and on a
//! cell with corner twists `v_k` every `v` is a non-negative combination `Σ β_k v_k`, so
//! `Σ λ_i h_i(v) ≤ Σ β_k H_k` (`H_k = Σ λ_i h_i(v_k)`, each `h_i` sublinear) and
//! `h_z(v) ≥ w_j · t(v) = Σ β_k w_j · t_k` (`w_j` the maximiser at `v_j`, a point of the set):
//! the ratio on the cell is at least `max_j min_k (w_j · t_k) / H_k`. A cell whose bound is more
//! than `tolerance` below its corners' own ratio is split in four, up to `max_depth` times.
//! Over the ZMPs of the cell the ratio is checked at the `(m + 1)²` points of a regular grid of
//! the cell's fractions (edges and diagonal included; `m` a multiple of the `1/σ̂` refinement,
//! so every line where the interpolants kink is on it, [`check_sub`]), not proven between them. The
//! corners' supports at the twist grid's vertices are computed once per cell and shared by its
//! check ZMPs.

use super::direction::from_face;
use super::generate::GenError;
use super::surface::{LimitSurface, LoadedSurface};
use super::table::Table;

/// How densely the ZMP-cell ratio is checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ZmpBoundGrid {
    /// Check ZMPs per cell and ZMP axis at least: the fractions `0, 1/m, …, 1` (`m ≥ 1`; raised
    /// to a multiple of the table's `1/σ̂` refinement, [`check_sub`]).
    pub zmp_sub: usize,
    /// Twist cells per face axis before refinement (`≥ 1`).
    pub twist_cells: usize,
    /// Splits of a twist cell at most.
    pub max_depth: usize,
    /// A twist cell is split while its proven ratio is more than this below its corners' own.
    pub tolerance: f64,
}

impl Default for ZmpBoundGrid {
    fn default() -> Self {
        ZmpBoundGrid {
            zmp_sub: 4,
            twist_cells: 24,
            max_depth: 1,
            tolerance: 1e-3,
        }
    }
}

/// Check ZMPs per cell and ZMP axis for a requested `zmp_sub`: with two ZMP axes the smallest
/// multiple of the table's `1/σ̂` refinement (`rotation_sub`) at least `zmp_sub`, so that the
/// check lattice holds every line where the lookup's interpolants kink (the `1/σ̂` sub-cells'
/// edges, the triangles' diagonal); the ratio's smallest values lie on those lines (measured:
/// `tables/trials.md`). One axis (a circle, `1/σ̂` a cubic per cell): `zmp_sub`.
pub fn check_sub(table: &Table, zmp_sub: usize) -> usize {
    let m = zmp_sub.max(1);
    if table.zmp[1].cells() == 0 {
        return m;
    }
    let r = (table.rotation_sub as usize).max(1);
    m.div_ceil(r) * r
}

/// What the bound of one ZMP cell measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellBound {
    /// The proven ratio `ρ_c` (smallest over the check ZMPs; at most 1).
    pub ratio: f64,
    /// Folded ZMP table coordinates where it is smallest.
    pub at: [f64; 2],
    /// Check ZMPs evaluated.
    pub zmps: usize,
    /// Twist cells bounded (after refinement), over all check ZMPs.
    pub twist_cells: usize,
}

impl CellBound {
    /// A cell not yet bounded (ratio 1, nothing evaluated): the initial value of a buffer.
    pub const NONE: CellBound = CellBound {
        ratio: 1.0,
        at: [0.0; 2],
        zmps: 0,
        twist_cells: 0,
    };
}

/// Number of ZMP cells of `table` (an axis without cells counts as one).
pub fn zmp_cells(table: &Table) -> usize {
    table.zmp[0].cells() * table.zmp[1].cells().max(1)
}

/// The ZMP cells that have node `(i0, i1)` as a corner.
pub fn cells_of_node(table: &Table, i0: usize, i1: usize) -> impl Iterator<Item = usize> {
    let (c0n, c1n) = (table.zmp[0].cells(), table.zmp[1].cells());
    let cc1 = c1n.max(1);
    let r0 = i0.saturating_sub(1)..(i0 + 1).min(c0n);
    let r1 = if c1n == 0 {
        0..1
    } else {
        i1.saturating_sub(1)..(i1 + 1).min(c1n)
    };
    r0.flat_map(move |c0| r1.clone().map(move |c1| c0 * cc1 + c1))
}

/// One side of the comparison at a ZMP: the friction set at `pos` (reference-sole lengths) in
/// the lookup's coordinates with moment normalisation `s = 1/σ̂`.
struct Side<L> {
    loaded: L,
    pos: [f64; 2],
    s: f64,
}

impl<L: LoadedSurface> Side<L> {
    /// The twist (velocity of the origin, angular rate) that pairs with `q` as `v` does.
    fn twist(&self, v: [f64; 3]) -> [f64; 3] {
        let w = v[2] * self.s;
        [v[0] + w * self.pos[1], v[1] - w * self.pos[0], w]
    }

    /// The maximiser `w` of `w · t` over the friction set and the twist `t` of `v`.
    fn support(&self, v: [f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        let t = self.twist(v);
        self.loaded.support_point(t).map(|w| (w, t))
    }

    /// The support function `h(v) = w · t` (positive for a set with interior).
    fn h(&self, v: [f64; 3]) -> Option<f64> {
        self.support(v).map(|(w, t)| dot(w, t))
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The lookup's weights of a ZMP cell's corners (order 00, 10, 01, 11; one ZMP axis: 0, 1) at
/// cell fractions `(w0, w1)`: the triangle the fractions fall in, as `interpolate` in the core's
/// table module chooses it (`w0 ≥ w1`: corners 00, 10, 11), or the segment of one axis.
/// Checked against the lookup by `weights_match_the_lookup` in this crate's tests.
pub fn corner_weights(two: bool, [w0, w1]: [f64; 2]) -> [f64; 4] {
    if !two {
        [1.0 - w0, w0, 0.0, 0.0]
    } else if w0 >= w1 {
        [1.0 - w0, w0 - w1, 0.0, w1]
    } else {
        [1.0 - w1, 0.0, w1 - w0, w0]
    }
}

/// A ZMP cell of a table: its coordinates, its corner nodes and the model there.
struct CellCorners<'t, 'a, S: LimitSurface> {
    table: &'t Table<'a>,
    model: &'t S,
    two: bool,
    lo: [f64; 2],
    hi: [f64; 2],
    /// The corners' sides, in [`corner_weights`]' order (2 for one ZMP axis).
    corners: Vec<Side<S::Loaded>>,
}

impl<'t, 'a, S: LimitSurface> CellCorners<'t, 'a, S> {
    /// Cell `cell` of `table`; `None` where the model or the table's `1/σ̂` fails at a corner.
    fn new(table: &'t Table<'a>, model: &'t S, cell: usize) -> Option<Self> {
        let two = table.zmp[1].cells() > 0;
        let cc1 = table.zmp[1].cells().max(1);
        let (c0, c1) = (cell / cc1, cell % cc1);
        let (lo0, hi0) = table.zmp[0].cell_bounds(c0);
        let (lo1, hi1) = if two {
            table.zmp[1].cell_bounds(c1)
        } else {
            (0.0, 0.0)
        };
        let mut out = CellCorners {
            table,
            model,
            two,
            lo: [lo0 as f64, lo1 as f64],
            hi: [hi0 as f64, hi1 as f64],
            corners: Vec::with_capacity(4),
        };
        for k in 0..if two { 4 } else { 2 } {
            let node = [
                table.zmp[0].node(c0 + (k & 1)) as f64,
                if two {
                    table.zmp[1].node(c1 + (k >> 1)) as f64
                } else {
                    0.0
                },
            ];
            out.corners.push(out.side(node)?);
        }
        Some(out)
    }

    /// The comparison's side at folded ZMP table coordinates `z`.
    fn side(&self, z: [f64; 2]) -> Option<Side<S::Loaded>> {
        let pos = self.table.zmp_position(z);
        let s = self.table.rotation_inv_interp([z[0] as f32, z[1] as f32])? as f64;
        Some(Side {
            loaded: self.model.load(pos)?,
            pos,
            s,
        })
    }

    /// Folded ZMP table coordinates at cell fractions `w`.
    fn zmp(&self, w: [f64; 2]) -> [f64; 2] {
        [
            self.lo[0] + (self.hi[0] - self.lo[0]) * w[0],
            self.lo[1] + (self.hi[1] - self.lo[1]) * w[1],
        ]
    }

    /// The corners' supports `h_i(v)` (0 for a corner without a side: one ZMP axis).
    fn corner_h(&self, v: [f64; 3]) -> Option<[f64; 4]> {
        let mut h = [0.0; 4];
        for (o, c) in h.iter_mut().zip(&self.corners) {
            *o = c.h(v)?;
        }
        Some(h)
    }
}

/// A twist-grid vertex at the check ZMP: twist, maximiser, and the corners' weighted support.
#[derive(Clone, Copy)]
struct Vertex {
    t: [f64; 3],
    w: [f64; 3],
    h: f64,
    big_h: f64,
}

/// The ZMP cell `cell`'s bound for `model` (see the module doc).
pub fn cell_bound<S: LimitSurface>(
    table: &Table,
    model: &S,
    cell: usize,
    grid: &ZmpBoundGrid,
) -> Result<CellBound, GenError> {
    let fail = |pos: [f64; 2], v: [f64; 3]| GenError::Model {
        zmp: pos,
        direction: v,
    };
    let cc = CellCorners::new(table, model, cell).ok_or(GenError::Model {
        zmp: table.zmp_position([0.0; 2]),
        direction: [0.0; 3],
    })?;
    let two = cc.two;
    let m = check_sub(table, grid.zmp_sub);
    let n = grid.twist_cells.max(1);
    let x = |i: usize| -1.0 + 2.0 * i as f64 / n as f64;
    // The corners' supports at the twist grid's vertices, shared by every check ZMP (the
    // vertices a split adds are evaluated where they are needed).
    let mut grid_h = Vec::with_capacity(3 * (n + 1) * (n + 1));
    for face in 0..3 {
        for i in 0..=n {
            for j in 0..=n {
                let v = from_face(face, x(i), x(j));
                grid_h.push(cc.corner_h(v).ok_or(fail(cc.corners[0].pos, v))?);
            }
        }
    }
    let mut out = CellBound {
        ratio: 1.0,
        at: cc.zmp([0.0; 2]),
        zmps: 0,
        twist_cells: 0,
    };
    // First pass: every check ZMP's twist-grid vertices. The smallest ratio `h/H` at any of
    // them is a value of the ratio, so no proven bound is above it: a twist cell whose bound
    // already reaches it cannot lower the result and is not split (the result is the same as
    // with every loose cell split).
    let mut checks = Vec::new();
    let mut floor = f64::INFINITY;
    for a in 0..=m {
        for b in 0..=if two { m } else { 0 } {
            let w = [a as f64 / m as f64, b as f64 / m as f64];
            let lambda = corner_weights(two, w);
            // At a corner the ratio is 1 by definition.
            if lambda.contains(&1.0) {
                continue;
            }
            let z = cc.zmp(w);
            let here = cc.side(z).ok_or(fail(table.zmp_position(z), [0.0; 3]))?;
            let mut rows = Vec::with_capacity(grid_h.len());
            for face in 0..3 {
                for i in 0..=n {
                    for j in 0..=n {
                        let k = (face * (n + 1) + i) * (n + 1) + j;
                        let v = from_face(face, x(i), x(j));
                        let vx = vertex(&cc, &here, &lambda, v, Some(&grid_h[k]))?;
                        floor = floor.min(vx.h / vx.big_h);
                        rows.push(vx);
                    }
                }
            }
            checks.push((z, lambda, here, rows));
        }
    }
    // Second pass: the proven bound of every twist cell, split while loose and below `floor`.
    for (z, lambda, here, rows) in &checks {
        let split = |v: [f64; 3]| vertex(&cc, here, lambda, v, None);
        let mut ratio = f64::INFINITY;
        for face in 0..3 {
            let row = &rows[face * (n + 1) * (n + 1)..];
            for i in 0..n {
                for j in 0..n {
                    let at = |di: usize, dj: usize| row[(i + di) * (n + 1) + j + dj];
                    let r = twist_cell(
                        &split,
                        face,
                        [x(i), x(i + 1), x(j), x(j + 1)],
                        [at(0, 0), at(1, 0), at(0, 1), at(1, 1)],
                        grid,
                        (0, floor),
                        &mut out.twist_cells,
                    )?;
                    if !(r > 0.0) {
                        return Err(fail(here.pos, from_face(face, x(i), x(j))));
                    }
                    ratio = ratio.min(r);
                }
            }
        }
        out.zmps += 1;
        if !(ratio >= out.ratio) {
            out.ratio = ratio;
            out.at = *z;
        }
    }
    Ok(out)
}

/// The twist-grid vertex `v` at the check ZMP `here` with corner weights `lambda`; `corner_h`
/// the corners' supports at `v` where already known.
fn vertex<S: LimitSurface>(
    cc: &CellCorners<S>,
    here: &Side<S::Loaded>,
    lambda: &[f64; 4],
    v: [f64; 3],
    corner_h: Option<&[f64; 4]>,
) -> Result<Vertex, GenError> {
    let fail = || GenError::Model {
        zmp: here.pos,
        direction: v,
    };
    let (w, t) = here.support(v).ok_or_else(fail)?;
    let hs = match corner_h {
        Some(h) => *h,
        None => cc.corner_h(v).ok_or_else(fail)?,
    };
    let big_h: f64 = lambda.iter().zip(&hs).map(|(l, h)| l * h).sum();
    let h = dot(w, t);
    // Both supports are positive for a set with interior; anything else is a failure.
    if !(h > 0.0 && big_h > 0.0 && h.is_finite() && big_h.is_finite()) {
        return Err(fail());
    }
    Ok(Vertex { t, w, h, big_h })
}

/// The proven ratio on the twist cell `[x0, x1] × [y0, y1]` of `face` with corner vertices
/// `c` (order `(x0, y0), (x1, y0), (x0, y1), (x1, y1)`), split while loose and below `floor`.
fn twist_cell(
    vertex: &dyn Fn([f64; 3]) -> Result<Vertex, GenError>,
    face: usize,
    [x0, x1, y0, y1]: [f64; 4],
    c: [Vertex; 4],
    grid: &ZmpBoundGrid,
    (depth, floor): (usize, f64),
    count: &mut usize,
) -> Result<f64, GenError> {
    *count += 1;
    let corners_own = c
        .iter()
        .map(|v| v.h / v.big_h)
        .fold(f64::INFINITY, f64::min);
    let proven = c
        .iter()
        .map(|wj| {
            c.iter()
                .map(|vk| dot(wj.w, vk.t) / vk.big_h)
                .fold(f64::INFINITY, f64::min)
        })
        .fold(f64::NEG_INFINITY, f64::max);
    // Every vertex is finite with positive supports (`vertex`), so `proven` is finite.
    if proven < corners_own - grid.tolerance && proven < floor && depth < grid.max_depth {
        let (xm, ym) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let v = |x: f64, y: f64| vertex(from_face(face, x, y));
        let (b, l, mid, r, t) = (v(xm, y0)?, v(x0, ym)?, v(xm, ym)?, v(x1, ym)?, v(xm, y1)?);
        let mut worst = f64::INFINITY;
        for (bounds, cs) in [
            ([x0, xm, y0, ym], [c[0], b, l, mid]),
            ([xm, x1, y0, ym], [b, c[1], mid, r]),
            ([x0, xm, ym, y1], [l, mid, c[2], t]),
            ([xm, x1, ym, y1], [mid, r, t, c[3]]),
        ] {
            worst = worst.min(twist_cell(
                vertex,
                face,
                bounds,
                cs,
                grid,
                (depth + 1, floor),
                count,
            )?);
        }
        return Ok(worst);
    }
    Ok(proven)
}

/// The ratio `h_z(v) / Σ λ_i h_i(v)` that [`cell_bound`] bounds from below, at one ZMP of
/// cell `cell` (its fractions `w`, each in `[0, 1]`) and one twist direction `v` (the lookup's
/// coordinates): for testing the bound between its check ZMPs. `None` where the model fails.
pub fn support_ratio<S: LimitSurface>(
    table: &Table,
    model: &S,
    cell: usize,
    w: [f64; 2],
    v: [f64; 3],
) -> Option<f64> {
    let cc = CellCorners::new(table, model, cell)?;
    let w = [w[0], if cc.two { w[1] } else { 0.0 }];
    let big_h: f64 = corner_weights(cc.two, w)
        .iter()
        .zip(cc.corner_h(v)?)
        .map(|(l, h)| l * h)
        .sum();
    Some(cc.side(cc.zmp(w))?.h(v)? / big_h)
}

/// Every ZMP cell's bound into `out` ([`zmp_cells`] long), spread by `runner`.
pub fn cell_bounds<S: LimitSurface, R: super::builder::Runner>(
    table: &Table,
    model: &S,
    grid: &ZmpBoundGrid,
    runner: &R,
    out: &mut [CellBound],
) -> Result<(), GenError> {
    if out.len() != zmp_cells(table) {
        return Err(GenError::Buffer);
    }
    runner.chunks(out, 1, &|c, slot: &mut [CellBound]| {
        slot[0] = cell_bound(table, model, c, grid)?;
        Ok(())
    })
}

/// The factor node `(i0, i1)` is raised by: `1/ρ` of the smallest ratio of the cells it corners
/// (at least 1).
pub fn node_factor(table: &Table, bounds: &[CellBound], i0: usize, i1: usize) -> f64 {
    let rho = cells_of_node(table, i0, i1)
        .filter_map(|c| bounds.get(c))
        .map(|b| b.ratio)
        .fold(1.0f64, f64::min);
    1.0 / rho
}
