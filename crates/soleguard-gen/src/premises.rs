//! The premises of a table's conservatism that can be checked on the finished table alone
//! (`docs/guarantees.md`): every node value, as the lookup reads it (`raw · value_scale` in
//! `f32`), is at or above the exact face gauge at that node, on the main grid and every rim part.
//! A damaged, stale or scaled-down table fails it; the build, the run-time cache and the tests
//! call it.

use super::direction::from_face;
use super::generate::{wrench_of, zmp_node};
use super::surface::{LimitSurface, LoadedSurface};
use super::table::Table;

/// The node checked last with the smallest margin, or the first below exact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeCheck {
    /// Nodes checked (all parts).
    pub nodes: usize,
    /// Nodes below exact (or where the model gave no value).
    pub below: usize,
    /// Smallest `stored / exact − 1` over the nodes.
    pub min_margin: f64,
    /// Part (0 the main grid, `k` the rim part `k − 1`), ZMP node and direction node of it.
    pub at: (usize, usize, usize),
}

impl NodeCheck {
    /// Every node at or above exact, and at least one checked.
    pub fn passed(&self) -> bool {
        self.below == 0 && self.nodes > 0
    }
}

/// Checks every node of `table` and its rim parts against `model` (the exact model of the
/// table's reference sole, [`super::surface::ExactSurface::new`]).
pub fn check_nodes<S: LimitSurface>(table: &Table, model: &S) -> NodeCheck {
    let mut out = NodeCheck {
        nodes: 0,
        below: 0,
        min_margin: f64::INFINITY,
        at: (0, 0, 0),
    };
    for (part, t) in core::iter::once(table).chain(table.rim.iter()).enumerate() {
        let nd = t.direction.nodes();
        let per_zmp = 3 * nd * nd;
        for k in 0..t.zmp_nodes() {
            let z = zmp_node(t, k);
            let pos = t.zmp_position(z);
            let rot = t.rotation_inv_interp([z[0] as f32, z[1] as f32]);
            let loaded = model.load(pos);
            for d in 0..per_zmp {
                out.nodes += 1;
                let (face, j0, j1) = (d / (nd * nd), (d / nd) % nd, d % nd);
                let stored = t
                    .values
                    .get(k * per_zmp + d)
                    .map(|&raw| (raw as f32 * t.value_scale) as f64);
                let exact = match (&loaded, rot) {
                    (Some(l), Some(rot)) => {
                        let q = from_face(
                            face,
                            t.direction.node(j0) as f64,
                            t.direction.node(j1) as f64,
                        );
                        let [fx, fy, mz] = wrench_of(pos, q, rot as f64);
                        l.utilization([fx, fy], mz)
                    }
                    _ => None,
                };
                let margin = match (stored, exact) {
                    (Some(s), Some(e)) if e.is_finite() && e > 0.0 => s / e - 1.0,
                    _ => f64::NEG_INFINITY,
                };
                if !(margin >= 0.0) {
                    out.below += 1;
                }
                if !(margin >= out.min_margin) {
                    out.min_margin = margin;
                    out.at = (part, k, d);
                }
            }
        }
    }
    out
}
