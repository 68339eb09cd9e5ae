//! What the certification adds for the points between check points of a polygon table: its
//! gauge `t = 0` nodes are one physical ZMP, the origin, and are made one value.
//!
//! At the origin every chain position is the same ZMP, and [`super::outline::Outline::locate`]
//! sends it to chain position 0, so the check points at `t = 0` only ever test the nodes at
//! `s = 0`. Node refinement and the guard band shift every node by its own cells' errors, which
//! leaves the `t = 0` nodes at other chain positions at values no check point sees; a lookup
//! a few millimetres from the origin interpolates towards them and, where one was shifted down,
//! under-reports. Every interpolation weight is non-negative, so raising a node never lowers a
//! lookup: giving each `t = 0` node the largest value of its row keeps every certified check
//! point certified and makes the origin row the certified `s = 0` value or above.

use super::table::{Table, TableShape};

/// Raises the gauge-`t = 0` nodes of a polygon table (one whose gauge axis starts at the
/// origin) to the largest value of their row, per face and direction node; other tables are
/// left as they are.
pub fn unify_origin_row(table: &Table, values: &mut [u16]) {
    if !matches!(table.shape, TableShape::Polygon { .. }) || table.zmp[0].start() != 0.0 {
        return;
    }
    let [_, n1, nd] = table.dims();
    let per_zmp = 3 * nd * nd;
    if values.len() < n1 * per_zmp {
        return;
    }
    for d in 0..per_zmp {
        let top = (0..n1)
            .map(|i1| values[i1 * per_zmp + d])
            .max()
            .unwrap_or(0);
        for i1 in 0..n1 {
            values[i1 * per_zmp + d] = top;
        }
    }
}
