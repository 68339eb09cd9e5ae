//! Which friction-limit table a configured sole uses: the library's shipped, certified tables
//! (`soleguard::tables`: any circle, rectangles of the paper's aspect ratio, and the chamfered
//! rectangle and shoe hexagon polygons at any scale).

use soleguard::tables::shipped_for;
use soleguard::{LimitTable, Sole};

use crate::types::SoleguardConfigError;

/// The slip limit behind the C API.
pub(crate) type Limit = LimitTable<'static>;

/// The shipped table for `sole`, or [`SoleguardConfigError::NoTable`].
pub(crate) fn for_sole(sole: &Sole<f32>) -> Result<Limit, SoleguardConfigError> {
    shipped_for(*sole).ok_or(SoleguardConfigError::NoTable)
}
