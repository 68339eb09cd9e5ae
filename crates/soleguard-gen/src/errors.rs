//! `Display` and `core::error::Error` for the generator's errors: each message names what is wrong.

use crate::builder::BuildError;
use crate::generate::GenError;
use core::fmt;

impl fmt::Display for GenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GenError::Model { zmp, direction } => write!(
                f,
                "table generation: the model gave no answer at ZMP ({}, {}) m on the reference \
                 sole, direction ({}, {}, {})",
                zmp[0], zmp[1], direction[0], direction[1], direction[2]
            ),
            GenError::Buffer => f.write_str("table generation: a buffer has the wrong length"),
            GenError::Overflow => {
                f.write_str("table generation: a node value does not fit the 16-bit storage")
            }
        }
    }
}

impl core::error::Error for GenError {}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::Generate(e) => write!(f, "{e}"),
            BuildError::Check(w) => write!(
                f,
                "table certification: the model failed at the check point ZMP ({}, {}), \
                 direction ({}, {}, {})",
                w.zmp[0], w.zmp[1], w.direction[0], w.direction[1], w.direction[2]
            ),
            BuildError::Buffer => f.write_str(
                "table build: a buffer has the wrong length for the geometry, or the geometry \
                 (axes, shape) is invalid",
            ),
            BuildError::Overflow => f.write_str(
                "table build: a node raised by its ZMP cells' bound overflowed the 16-bit storage",
            ),
            BuildError::BelowExact(w) => write!(
                f,
                "table build: a check point is below the exact model (a premise of the table's \
                 conservatism failed): ZMP ({}, {}) (table axes), direction ({}, {}, {}), \
                 u_table − u_exact = {:.3e} at u_exact = 1",
                w.zmp[0], w.zmp[1], w.direction[0], w.direction[1], w.direction[2], w.error
            ),
            BuildError::Budget(c) => write!(
                f,
                "table budget: the certified error is {:.5} (worst at ZMP ({}, {}), direction \
                 ({}, {}, {})), above the spec's max_error; refine the grid or raise the budget",
                c.max_error,
                c.worst.zmp[0],
                c.worst.zmp[1],
                c.worst.direction[0],
                c.worst.direction[1],
                c.worst.direction[2]
            ),
        }
    }
}

impl core::error::Error for BuildError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            BuildError::Generate(e) => Some(e),
            _ => None,
        }
    }
}
