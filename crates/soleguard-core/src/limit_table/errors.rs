//! `Display` and `core::error::Error` for the table errors: each message names what is wrong.

use super::grid::{AxisError, MAX_BINS, MAX_SEGMENTS};
use super::table::TableError;
use core::fmt;

impl fmt::Display for AxisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AxisError::Malformed => write!(
                f,
                "axis segments: each needs finite bounds with start < end, each must start where \
                 the previous one ends, at most {MAX_SEGMENTS} segments, and their ends must fit \
                 a grid of fewer than {MAX_BINS} equal bins"
            ),
        }
    }
}

impl core::error::Error for AxisError {}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            TableError::Axis => {
                "table axes: an axis is malformed, or the direction axis does not span [-1, 1]"
            }
            TableError::Data => {
                "table data: `rotation` or `values` has the wrong length for the axes, or a scale \
                 is not finite and positive"
            }
        })
    }
}

impl core::error::Error for TableError {}
