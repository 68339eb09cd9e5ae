//! The whole table pipeline: model → node values → fixed point → certification → refinement →
//! guard band → final certification. No allocation: the caller provides every buffer
//! ([`Sizes`]); a [`Runner`] lets a std host spread the per-ZMP work over threads.

use super::certify::{self, CheckGrid, Distribution, Worst};
use super::generate::{self, GenError};
use super::surface::{LimitSurface, LoadedSurface};
use super::table::Table;

/// A job over one chunk of an output buffer: `f(chunk index, chunk)`.
pub type ChunkJob<'f, T, E> = dyn Fn(usize, &mut [T]) -> Result<(), E> + Sync + 'f;

/// Runs the per-ZMP jobs of the pipeline, sequentially or in parallel.
pub trait Runner {
    /// Calls `f(i, chunk_i)` for every `chunk`-long piece of `out`; the first error wins.
    fn chunks<T: Send, E: Send>(
        &self,
        out: &mut [T],
        chunk: usize,
        f: &ChunkJob<'_, T, E>,
    ) -> Result<(), E>;
}

/// One chunk after the other, on the calling thread.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sequential;

impl Runner for Sequential {
    fn chunks<T: Send, E: Send>(
        &self,
        out: &mut [T],
        chunk: usize,
        f: &ChunkJob<'_, T, E>,
    ) -> Result<(), E> {
        for (i, c) in out.chunks_mut(chunk.max(1)).enumerate() {
            f(i, c)?;
        }
        Ok(())
    }
}

/// The accuracy a table must reach.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Largest allowed `u_table − u_exact` at `u_exact = u_max`.
    pub max_error: f64,
    /// Largest utilization the budget is stated for (errors scale linearly with `u`).
    pub u_max: f64,
    /// Check points per table cell and axis (`≥ 4`).
    pub sub: usize,
    /// Node-centring passes before the guard band.
    pub refine_passes: usize,
    /// Extra guard for the points between check points, as a fraction of each cell's error band.
    pub guard_fraction: f32,
    /// Extra guard as a fraction of each node's value (relative to `u`).
    pub guard_relative: f32,
    /// Sweep density per check ZMP, in multiples of the fine points per face axis
    /// ([`LoadedSurface::sweep`] gets `n = sweep · that`).
    pub sweep: usize,
    /// `max_error` holds at check ZMPs whose every folded table coordinate is at most this;
    /// beyond it (the last sliver before the rim) `beyond_max_error` does.
    pub accurate_to: f32,
    /// Largest allowed `u_table − u_exact` at `u_max` beyond `accurate_to` (still `≥ 0`).
    pub beyond_max_error: f64,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_error: 0.01,
            u_max: 2.0,
            sub: 4,
            refine_passes: 2,
            guard_fraction: 0.1,
            guard_relative: 0.0,
            sweep: 2,
            accurate_to: 1.0,
            beyond_max_error: 0.0,
        }
    }
}

/// Buffer lengths the pipeline needs for a table geometry.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sizes {
    /// `rotation`: [`Table::rotation_len`].
    pub rotation: usize,
    /// `values` (and the `f32` scratch `nodes`).
    pub values: usize,
    /// `samples` and `errors`: one per check point.
    pub checks: usize,
    /// `ranges`: one per table cell.
    pub cells: usize,
}

impl Sizes {
    /// Lengths for `geometry` (only its shape and axes are read) checked with `sub` points per cell.
    pub fn of(geometry: &Table, sub: usize) -> Self {
        Sizes {
            rotation: geometry.rotation_len(),
            values: geometry.values_len(),
            checks: CheckGrid::new(geometry, sub).len(),
            cells: certify::cell_count(geometry),
        }
    }
}

/// Caller-provided storage, lengths from [`Sizes`].
pub struct Buffers<'b> {
    /// Output: the `σ` normalisation ([`Table::rotation`]).
    pub rotation: &'b mut [f32],
    /// Output: the fixed-point node values.
    pub values: &'b mut [u16],
    /// Scratch, `Sizes::values` long.
    pub nodes: &'b mut [f32],
    /// Scratch, `Sizes::checks` long.
    pub samples: &'b mut [certify::Sample],
    /// Scratch, `Sizes::checks` long.
    pub errors: &'b mut [f32],
    /// Scratch, `Sizes::cells` long.
    pub ranges: &'b mut [(f32, f32)],
}

/// What the certification measured on the finished table, errors at `u_exact = u_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Certificate {
    /// Check points.
    pub points: usize,
    /// `value_scale` of the table.
    pub value_scale: f32,
    /// Largest `u_table − u_exact` at `u_max` at check ZMPs up to [`Budget::accurate_to`].
    pub max_error: f64,
    /// Largest `u_table − u_exact` at `u_max` at check ZMPs beyond [`Budget::accurate_to`]
    /// (`-∞` when there are none).
    pub beyond_max_error: f64,
    /// 99th percentile of `u_table − u_exact` at `u_max`.
    pub p99_error: f64,
    /// Smallest `u_table − u_exact` at `u_max` (`≥ 0` once certified).
    pub min_error: f64,
    /// The point of the largest error (its `error` at `u_exact = 1`).
    pub worst: Worst,
    /// Error band `max − min` at `u_max` of the plain interpolant, before refinement and guard.
    pub raw_band: f64,
    /// Check points solved exactly because the sweep left their fine cell empty.
    pub solved: usize,
}

/// Why a table could not be built or certified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BuildError {
    /// Node generation failed.
    Generate(GenError),
    /// The model failed at a check point (`error` is NaN).
    Check(Worst),
    /// A buffer has the wrong length, or the geometry is invalid.
    Buffer,
    /// The guard band overflowed the 16-bit storage.
    Overflow,
    /// The certified table misses its budget.
    Budget(Certificate),
}

impl From<GenError> for BuildError {
    fn from(e: GenError) -> Self {
        BuildError::Generate(e)
    }
}

/// Builds and certifies the table of `geometry` (shape and axes; its data slices are ignored)
/// for `model`, into `buf`. Returns the `value_scale` and the certificate.
pub fn build<S: LimitSurface, R: Runner>(
    geometry: &Table,
    model: &S,
    budget: &Budget,
    buf: Buffers,
    runner: &R,
) -> Result<Certificate, BuildError> {
    let sizes = Sizes::of(geometry, budget.sub);
    let ok_len = buf.rotation.len() == sizes.rotation
        && buf.values.len() == sizes.values
        && buf.nodes.len() == sizes.values
        && buf.samples.len() == sizes.checks
        && buf.errors.len() == sizes.checks
        && buf.ranges.len() == sizes.cells;
    // A rectangle's (or polygon's) 1/σ grid must not contain every check point (rotation_sub a multiple of
    // sub), or its interpolation between 1/σ nodes would never be checked.
    let rect = !matches!(geometry.shape, super::table::TableShape::Circle);
    let rot = geometry.rotation_sub as usize;
    let rot_ok = !rect || (rot >= 1 && !rot.is_multiple_of(budget.sub.max(1)));
    if !ok_len || budget.sub < 1 || sizes.checks == 0 || !rot_ok {
        return Err(BuildError::Buffer);
    }
    let Buffers {
        rotation,
        values,
        nodes,
        samples,
        errors,
        ranges,
    } = buf;

    runner.chunks(
        rotation,
        generate::rotation_chunk(geometry),
        &|k, c: &mut [f32]| generate::rotation_values(geometry, model, k, c),
    )?;
    let rotation: &[f32] = rotation;
    let mut table = Table {
        rotation,
        value_scale: 1.0,
        values: &[],
        ..*geometry
    };
    table.validate_geometry().map_err(|_| BuildError::Buffer)?;
    let nd = table.direction.nodes();
    runner.chunks(nodes, 3 * nd * nd, &|k, c: &mut [f32]| {
        generate::values_at_zmp_node(&table, model, k, c)
    })?;
    let max = nodes.iter().fold(0.0f32, |m, &v| m.max(v));
    let scale = generate::value_scale(max, 0.25);
    generate::quantise(nodes, scale, values)?;
    table.value_scale = scale;

    let grid = CheckGrid::new(&table, budget.sub);
    let dn = grid.direction_count();
    let solved = core::sync::atomic::AtomicUsize::new(0);
    let sweep = budget.sweep.max(1) * grid.face_points;
    runner
        .chunks(samples, dn, &|iz, c: &mut [certify::Sample]| {
            let n = certify::samples_at_zmp(&table, &grid, model, iz, sweep, c)?;
            solved.fetch_add(n, core::sync::atomic::Ordering::Relaxed);
            Ok(())
        })
        .map_err(BuildError::Check)?;
    let samples: &[certify::Sample] = samples;

    let pass = |values: &[u16], errors: &mut [f32]| -> Distribution {
        let t = Table { values, ..table };
        let _ = runner.chunks(errors, dn, &|iz, c: &mut [f32]| {
            let s = &samples[iz * dn..(iz + 1) * dn];
            certify::errors_at_zmp(&t, &grid, iz, s, c);
            Ok::<(), ()>(())
        });
        certify::distribution(&t, &grid, samples, errors)
    };
    let band = |d: &Distribution| d.max.error - d.min.error;

    // Refinement: centre each cell's error band on zero, keep the best pass.
    let first = pass(values, errors);
    let raw_band = band(&first) * budget.u_max;
    let mut best = band(&first);
    for (n, v) in nodes.iter_mut().zip(values.iter()) {
        *n = *v as f32;
    }
    for _ in 0..budget.refine_passes {
        certify::cell_ranges(&Table { values, ..table }, &grid, samples, errors, ranges);
        certify::centre_nodes(&table, ranges, values);
        let d = pass(values, errors);
        if band(&d) < best {
            best = band(&d);
            for (n, v) in nodes.iter_mut().zip(values.iter()) {
                *n = *v as f32;
            }
        }
    }
    for (v, n) in values.iter_mut().zip(nodes.iter()) {
        *v = *n as u16;
    }

    // Guard band: lift every node by its cells' worst under-report.
    pass(values, errors);
    certify::cell_ranges(&Table { values, ..table }, &grid, samples, errors, ranges);
    certify::guard_nodes(
        &table,
        ranges,
        budget.guard_fraction,
        budget.guard_relative,
        values,
    )
    .map_err(|_| BuildError::Overflow)?;

    let d = pass(values, errors);
    let (mut within, mut beyond) = (f32::NEG_INFINITY, f32::NEG_INFINITY);
    let rims = table.rim_axes();
    for (i, &e) in errors.iter().enumerate() {
        let (z, _) = grid.zmp(&table, i / dn.max(1));
        let a = budget.accurate_to as f64;
        let slot = if z[0] <= a && (!rims[1] || z[1] <= a) {
            &mut within
        } else {
            &mut beyond
        };
        // NaN (a model failure) must fail the budget: keep it.
        if !(e <= *slot) {
            *slot = e;
        }
    }
    let cert = Certificate {
        points: d.points,
        value_scale: scale,
        max_error: within as f64 * budget.u_max,
        beyond_max_error: beyond as f64 * budget.u_max,
        p99_error: d.p99 * budget.u_max,
        min_error: d.min.error * budget.u_max,
        worst: d.max,
        raw_band,
        solved: solved.load(core::sync::atomic::Ordering::Relaxed),
    };
    let beyond_ok = beyond == f32::NEG_INFINITY || cert.beyond_max_error <= budget.beyond_max_error;
    if !(d.min.error >= 0.0 && cert.max_error <= budget.max_error && beyond_ok) {
        return Err(BuildError::Budget(cert));
    }
    Ok(cert)
}

/// What [`check_rim_bound`] measured: the rim bound's `σ_lb` against the exact `σ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RimCheck {
    /// ZMPs checked (beyond the tables' last nodes, inside the sole).
    pub points: usize,
    /// Smallest `σ_exact / σ_lb` (`≥ 1` means the bound is conservative at every point).
    pub min_ratio: f64,
    /// Folded ZMP table coordinates of the smallest ratio.
    pub at: [f64; 2],
    /// Closest approach to the rim checked, `1 − z` (table units).
    pub closest: f64,
    /// ZMPs where the model gave no `σ` (counted, and a failure of the check).
    pub failed: usize,
}

impl RimCheck {
    /// `σ_lb ≤ σ_exact` at every checked ZMP, none failed (false for a NaN ratio).
    pub fn is_conservative(&self) -> bool {
        self.failed == 0 && self.min_ratio >= 1.0
    }
}

/// Checks the rim bound ([`Table::rim_bound`]) of `table` (with its rim parts) against
/// `model`: at ZMPs beyond the tables' last nodes `e` — along each axis `1 − z = (1 − e) r` for
/// `n` values of `r` log-spaced from 1 to 1e-3, crossed with every node and cell midpoint of the
/// other axis and with the same band points (the corner) — `σ_lb ≤ σ_exact` must hold.
pub fn check_rim_bound<S: LimitSurface>(table: &Table, model: &S, n: usize) -> RimCheck {
    let e = table.coverage_end();
    let rims = table.rim_axes();
    let mut out = RimCheck {
        points: 0,
        min_ratio: f64::INFINITY,
        at: [0.0; 2],
        closest: 1.0,
        failed: 0,
    };
    // Candidate coordinates per axis: every part's nodes and midpoints, then the band beyond e.
    let coords = |i: usize| -> ([f64; 160], usize) {
        let mut v = [0.0f64; 160];
        let mut k = 0;
        let mut push = |x: f64, v: &mut [f64; 160]| {
            if k < v.len() {
                v[k] = x;
                k += 1;
            }
        };
        if table.zmp[i].cells() == 0 || !rims[i] {
            // An axis without a rim (a polygon's chain position): its nodes and midpoints.
            let a = &table.zmp[i];
            if a.cells() > 0 {
                for c in 0..a.cells() {
                    let (lo, hi) = a.cell_bounds(c);
                    push(lo as f64, &mut v);
                    push(0.5 * (lo as f64 + hi as f64), &mut v);
                }
                push(a.end() as f64, &mut v);
                return (v, k);
            }
            push(0.0, &mut v);
            return (v, k);
        }
        for t in core::iter::once(table).chain(table.rim.iter()) {
            let a = &t.zmp[i];
            for c in 0..a.cells() {
                let (lo, hi) = a.cell_bounds(c);
                push(lo as f64, &mut v);
                push(0.5 * (lo as f64 + hi as f64), &mut v);
            }
            push(a.end() as f64, &mut v);
        }
        let ei = e[i] as f64;
        for j in 0..n.max(2) {
            let r = libm::pow(10.0, -3.0 * j as f64 / (n.max(2) - 1) as f64);
            push(1.0 - (1.0 - ei) * r, &mut v);
        }
        (v, k)
    };
    let (c0, n0) = coords(0);
    let (c1, n1) = coords(1);
    let rim1 = n1 > 1 && rims[1];
    for &z0 in &c0[..n0] {
        for &z1 in &c1[..n1] {
            let beyond = z0 > e[0] as f64 || (rim1 && z1 > e[1] as f64);
            // A rim part's grid may not reach an inner point: only points beyond every grid.
            if !beyond || z0 >= 1.0 || (rim1 && z1 >= 1.0) {
                continue;
            }
            let zf = [z0 as f32, z1 as f32];
            let sigma = model
                .load(table.zmp_position([z0, z1]))
                .and_then(|l| l.rotation_moment());
            let inv_lb = table.rim_sigma_inv(zf);
            out.points += 1;
            out.closest = out.closest.min(1.0 - z0.max(if rim1 { z1 } else { 0.0 }));
            match (sigma, inv_lb) {
                (Some(s), Some(inv)) if s.is_finite() && s > 0.0 => {
                    let ratio = s * inv as f64;
                    if ratio < out.min_ratio {
                        out.min_ratio = ratio;
                        out.at = [z0, z1];
                    }
                }
                _ => out.failed += 1,
            }
        }
    }
    out
}
