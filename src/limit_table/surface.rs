//! What the table generator asks of a limit-surface model, and the adapter to the exact model.
//!
//! Units are those of a reference sole with `μ = 1`, `Fz = 1` and `L = 1` (rectangle `l = 1`,
//! `w = aspect`; circle `R = 1`): forces in `μ Fz`, moments in `μ Fz L`, lengths in `L`.

use super::table::TableShape;
use crate::model::contact::{Contact, PressureLaw};
use crate::model::sole::Sole;

/// A family of limit surfaces indexed by the ZMP.
pub trait LimitSurface: Sync {
    /// The surface for one ZMP.
    type Loaded: LoadedSurface;
    /// The surface at ZMP `zmp` (reference-sole lengths); `None` where the model is undefined.
    fn load(&self, zmp: [f64; 2]) -> Option<Self::Loaded>;
}

/// The limit surface at one ZMP.
pub trait LoadedSurface {
    /// Largest `|Moz|` friction resists with zero tangential force (pure rotation).
    fn rotation_moment(&self) -> Option<f64>;
    /// Utilization (gauge) of the friction wrench `(f, mz)`, `mz` about the sole centre.
    fn utilization(&self, f: [f64; 2], mz: f64) -> Option<f64>;
}

/// The exact model (clipped pressure) on the reference sole of a table shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactSurface {
    sole: Sole<f64>,
}

impl ExactSurface {
    /// The reference sole of `shape` (`None` for a non-positive aspect ratio).
    pub fn new(shape: TableShape) -> Option<Self> {
        let sole = match shape {
            TableShape::Circle => Sole::circle(1.0),
            TableShape::Rectangle { aspect } => Sole::rectangle(1.0, aspect as f64),
        };
        sole.ok().map(|sole| ExactSurface { sole })
    }

    /// The reference sole.
    pub fn sole(&self) -> Sole<f64> {
        self.sole
    }
}

impl LimitSurface for ExactSurface {
    type Loaded = Contact;
    fn load(&self, zmp: [f64; 2]) -> Option<Contact> {
        Contact::new(self.sole, 1.0, 1.0, zmp, PressureLaw::Clipped).ok()
    }
}

impl LoadedSurface for Contact {
    fn rotation_moment(&self) -> Option<f64> {
        self.limits([0.0, 0.0]).ok().map(|l| l.mz_max)
    }
    fn utilization(&self, f: [f64; 2], mz: f64) -> Option<f64> {
        Contact::utilization(self, f, mz).ok()
    }
}
