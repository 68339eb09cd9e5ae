//! Node values of a table from a limit-surface model: `1/σ` per ZMP node and the face gauge per
//! (ZMP, direction) node, the latter rounded up to `f32` and then up to fixed point (a node value
//! is never below the exact gauge: the premise of the table's conservatism, `docs/guarantees.md`).

use super::direction::from_face;
use super::surface::{LimitSurface, LoadedSurface};
use super::table::{Table, TableShape};

/// Why a table could not be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GenError {
    /// The model gave no answer at this ZMP (reference-sole lengths) and direction `q`.
    Model {
        /// ZMP on the reference sole.
        zmp: [f64; 2],
        /// Normalised wrench direction `(fx, fy, c)`, or zero for the rotation limit.
        direction: [f64; 3],
    },
    /// A buffer has the wrong length.
    Buffer,
    /// A node value does not fit the 16-bit storage.
    Overflow,
}

/// Folded table coordinates of ZMP node `k` (`zmp[0]` major).
pub fn zmp_node(table: &Table, k: usize) -> [f64; 2] {
    let n1 = table.zmp[1].nodes();
    [
        table.zmp[0].node(k / n1) as f64,
        table.zmp[1].node(k % n1) as f64,
    ]
}

/// Chunk `k` of the table's `rotation` data ([`Table::rotation`]) into `out`
/// ([`rotation_chunk`] long): a rectangle's `1/σ` at node `k` of the refined ZMP grid
/// ([`Table::rotation_node`]; a polygon's likewise), or the cubic `σ(w)` of a circle's ZMP cell `k`, through `σ` at
/// `w = 0, 1/3, 2/3, 1`.
pub fn rotation_values<S: LimitSurface>(
    table: &Table,
    model: &S,
    k: usize,
    out: &mut [f32],
) -> Result<(), GenError> {
    let sigma_at = |z: [f64; 2]| {
        let zmp = table.zmp_position(z);
        let err = GenError::Model {
            zmp,
            direction: [0.0; 3],
        };
        model
            .load(zmp)
            .ok_or(err)?
            .rotation_moment()
            .filter(|s| s.is_finite() && *s > 0.0)
            .ok_or(err)
    };
    match table.shape {
        TableShape::Circle => {
            let (lo, hi) = table.zmp[0].cell_bounds(k);
            let (lo, hi) = (lo as f64, hi as f64);
            let mut y = [0.0; 4];
            for (i, yi) in y.iter_mut().enumerate() {
                *yi = sigma_at([lo + (hi - lo) * i as f64 / 3.0, 0.0])?;
            }
            for (o, c) in out.iter_mut().zip(cubic_through_thirds(y)) {
                *o = c as f32;
            }
        }
        TableShape::Rectangle { .. } | TableShape::Polygon { .. } => {
            let [z0, z1] = table.rotation_node(k);
            if let Some(o) = out.first_mut() {
                *o = (1.0 / sigma_at([z0 as f64, z1 as f64])?) as f32;
            }
        }
    }
    Ok(())
}

/// Length of one chunk of [`rotation_values`]: 4 coefficients per circle cell, 1 node value.
pub fn rotation_chunk(table: &Table) -> usize {
    match table.shape {
        TableShape::Circle => 4,
        TableShape::Rectangle { .. } | TableShape::Polygon { .. } => 1,
    }
}

/// Monomial coefficients `[c0, c1, c2, c3]` of the cubic through `y` at `w = 0, 1/3, 2/3, 1`
/// (Newton forward differences in `t = 3w`, expanded).
pub fn cubic_through_thirds(y: [f64; 4]) -> [f64; 4] {
    let d1 = y[1] - y[0];
    let d2 = y[2] - 2.0 * y[1] + y[0];
    let d3 = y[3] - 3.0 * y[2] + 3.0 * y[1] - y[0];
    [
        y[0],
        3.0 * (d1 - d2 / 2.0 + d3 / 3.0),
        9.0 * (d2 / 2.0 - d3 / 2.0),
        27.0 * (d3 / 6.0),
    ]
}

/// The face gauge `g = γ(from_face(face, a, b))` at every direction node `(a, b)` of ZMP node
/// `k` into `out` (length `3 · nd²`), rounded up to `f32`, using the table's interpolated `1/σ`
/// at the node as the moment normalisation (exactly what the lookup will use).
pub fn values_at_zmp_node<S: LimitSurface>(
    table: &Table,
    model: &S,
    k: usize,
    out: &mut [f32],
) -> Result<(), GenError> {
    let nd = table.direction.nodes();
    if out.len() != 3 * nd * nd {
        return Err(GenError::Buffer);
    }
    let z = zmp_node(table, k);
    let zmp = table.zmp_position(z);
    let rot = table
        .rotation_inv_interp([z[0] as f32, z[1] as f32])
        .ok_or(GenError::Buffer)? as f64;
    let loaded = model.load(zmp).ok_or(GenError::Model {
        zmp,
        direction: [0.0; 3],
    })?;
    for (i, slot) in out.iter_mut().enumerate() {
        let (face, j0, j1) = (i / (nd * nd), (i / nd) % nd, i % nd);
        let x = table.direction.node(j0) as f64;
        let y = table.direction.node(j1) as f64;
        let q = from_face(face, x, y);
        let [fx, fy, mz] = wrench_of(zmp, q, rot);
        let u = loaded
            .utilization([fx, fy], mz)
            .filter(|u| u.is_finite() && *u > 0.0)
            .ok_or(GenError::Model { zmp, direction: q })?;
        *slot = round_up(u);
    }
    Ok(())
}

/// The friction wrench `(fx, fy, mz about o)` whose normalised table vector is `q` at ZMP `zmp`
/// with moment normalisation `rotation`.
pub fn wrench_of(zmp: [f64; 2], q: [f64; 3], rotation: f64) -> [f64; 3] {
    let tau = q[2] / rotation;
    [q[0], q[1], tau + zmp[0] * q[1] - zmp[1] * q[0]]
}

/// Euclidean norm.
pub fn norm(q: [f64; 3]) -> f64 {
    libm::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2])
}

/// The 16-bit scale for node values up to `max` with `headroom` (e.g. 0.25) left for refinement.
pub fn value_scale(max: f32, headroom: f32) -> f32 {
    max * (1.0 + headroom) / 65535.0
}

/// The smallest `f32` at or above `x` (`x` finite and positive).
pub fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x { f.next_up() } else { f }
}

/// Rounds `nodes` up to fixed point of `scale`: `raw · scale ≥ node` in `f32` arithmetic, the
/// multiplication the lookup does.
pub fn quantise(nodes: &[f32], scale: f32, out: &mut [u16]) -> Result<(), GenError> {
    if nodes.len() != out.len() {
        return Err(GenError::Buffer);
    }
    for (o, &v) in out.iter_mut().zip(nodes) {
        let mut raw = libm::ceilf(v / scale);
        while raw <= 65535.0 && raw * scale < v {
            raw += 1.0;
        }
        if !(0.0..=65535.0).contains(&raw) {
            return Err(GenError::Overflow);
        }
        *o = raw as u16;
    }
    Ok(())
}
