//! One table built into buffers it owns: the buffer setup and [`build`] call that `build.rs` and
//! the host tools' run-time tables share.

use crate::builder::{Budget, Buffers, BuildError, Certificate, Sizes, build};
use crate::surface::ExactSurface;
use crate::table::Table;

/// A built and certified table's data and certificate.
#[derive(Clone, Debug)]
pub struct Built {
    /// The `1/σ` data ([`Table::rotation`]).
    pub rotation: Vec<f32>,
    /// The `u16` node values ([`Table::values`]).
    pub values: Vec<u16>,
    /// What the certification measured.
    pub certificate: Certificate,
}

impl Built {
    /// `geometry` with this data: the finished table (its rim parts are `geometry`'s).
    pub fn table<'a>(&'a self, geometry: &Table<'a>) -> Table<'a> {
        Table {
            rotation: &self.rotation,
            value_scale: self.certificate.value_scale,
            values: &self.values,
            ..*geometry
        }
    }
}

/// Builds and certifies the table of `geometry` (its axes, shape and outline; data ignored)
/// against the exact model and `budget`, on `threads` (e.g. [`crate::Threads`]).
pub fn build_owned<R: crate::builder::Runner>(
    geometry: &Table,
    budget: &Budget,
    threads: R,
) -> Result<Built, BuildError> {
    let model = ExactSurface::new(geometry).ok_or(BuildError::Buffer)?;
    let sz = Sizes::of(geometry, budget.sub);
    let mut rotation = vec![0.0f32; sz.rotation];
    let mut values = vec![0u16; sz.values];
    let mut nodes = vec![0.0f32; sz.values];
    let mut samples = vec![[0.0f32; 4]; sz.checks];
    let mut errors = vec![0.0f32; sz.checks];
    let mut bounds = vec![crate::zmp_bound::CellBound::NONE; sz.zmp_cells];
    let certificate = build(
        geometry,
        &model,
        budget,
        Buffers {
            rotation: &mut rotation,
            values: &mut values,
            nodes: &mut nodes,
            samples: &mut samples,
            errors: &mut errors,
            bounds: &mut bounds,
        },
        &threads,
    )?;
    Ok(Built {
        rotation,
        values,
        certificate,
    })
}
