//! A polygon table's gauge `t = 0` nodes are one physical ZMP, the origin, and are made one value.
//!
//! At the origin every chain position is the same ZMP with the same exact node values; the
//! ZMP-cell bound raises each node by its own cells' factor, so the `t = 0` nodes differ by those
//! factors. [`super::outline::Outline::locate`] sends the origin itself to chain position 0.
//! Every interpolation weight is non-negative, so raising a node never lowers a lookup: giving
//! each `t = 0` node the largest value of its row keeps the table conservative and makes the
//! origin one value whichever chain position it is looked up at.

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
