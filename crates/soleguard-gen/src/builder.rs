//! The whole table pipeline: model → exact node values → ZMP-cell bound → raised, rounded-up
//! fixed point → error measurement on a check grid. No allocation: the caller provides every buffer
//! ([`Sizes`]); a [`Runner`] lets a std host spread the per-ZMP work over threads.

use super::certify::{self, CheckGrid, Worst};
use super::generate::{self, GenError};
use super::surface::{LimitSurface, LoadedSurface};
use super::table::Table;
use super::zmp_bound::{self, CellBound, ZmpBoundGrid};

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

/// The accuracy a table must reach, and how densely its premises and errors are checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Budget {
    /// Largest allowed `u_table − u_exact` at `u_exact = u_max`.
    pub max_error: f64,
    /// Largest utilization the budget is stated for (errors scale linearly with `u`).
    pub u_max: f64,
    /// Check points per table cell and axis (`≥ 4`) of the error measurement.
    pub sub: usize,
    /// Sweep density per check ZMP, in multiples of the fine points per face axis
    /// ([`LoadedSurface::sweep`] gets `n = sweep · that`).
    pub sweep: usize,
    /// `max_error` holds at check ZMPs whose every folded table coordinate is at most this;
    /// beyond it (the last sliver before the rim) `beyond_max_error` does.
    pub accurate_to: f32,
    /// Largest allowed `u_table − u_exact` at `u_max` beyond `accurate_to` (still `≥ 0`).
    pub beyond_max_error: f64,
    /// The ZMP-cell bound's check grid ([`zmp_bound`]).
    pub bound: ZmpBoundGrid,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_error: 0.01,
            u_max: 2.0,
            sub: 4,
            sweep: 2,
            accurate_to: 1.0,
            beyond_max_error: 0.0,
            bound: ZmpBoundGrid::default(),
        }
    }
}

/// Relative slack every node value is raised by for the lookup's `f32` arithmetic: about 30
/// roundings of at most `2^-24` each on the way from the folded load to `u` (the face point, the
/// fractions, 9 interpolations, two products), amplified at most 4× by the gauge's relative
/// slope on a face (the friction set holds the double cone of `|F| ≤ 1` and `±σ`: inner radius
/// `≥ 1/√2`, outer `≤ √2` in these coordinates), `≤ 7.2e-6`.
pub const ARITHMETIC_SLACK: f64 = 1e-5;

/// How far the ZMP the lookup evaluates may be from the query's: a folded table coordinate
/// carries a few ulp of `f32` rounding (a circle's `|p|` from a reciprocal square root), and an
/// axis accepts [`ROUNDING_SLACK`](soleguard_core::limit_table::ROUNDING_SLACK) beyond its ends,
/// evaluating its end node there (where two parts meet, and at the last rim node). With the exact
/// gauge's relative change per unit of ZMP taken as at most `1/(1 − z)` (the pure-rotation limit
/// falls no faster than linearly into the rim, the rim bound's premise), a table part that
/// reaches `z_end` raises its nodes by this over `1 − z_end`.
pub const ZMP_ROUNDING: f64 = soleguard_core::limit_table::ROUNDING_SLACK as f64;

/// The relative slack of a table part's nodes: [`ARITHMETIC_SLACK`] and its ZMP rounding
/// ([`ZMP_ROUNDING`] over `1 −` the part's farthest rim-axis node).
pub fn node_slack(table: &Table) -> f64 {
    let rims = table.rim_axes();
    let mut end = 0.0f64;
    for (i, a) in table.zmp.iter().enumerate() {
        if rims[i] && a.cells() > 0 {
            end = end.max(a.end() as f64);
        }
    }
    ARITHMETIC_SLACK + ZMP_ROUNDING / (1.0 - end).max(1e-6)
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
    /// `bounds`: one per ZMP cell ([`zmp_bound::zmp_cells`]).
    pub zmp_cells: usize,
}

impl Sizes {
    /// Lengths for `geometry` (only its shape and axes are read) checked with `sub` points per cell.
    pub fn of(geometry: &Table, sub: usize) -> Self {
        Sizes {
            rotation: geometry.rotation_len(),
            values: geometry.values_len(),
            checks: CheckGrid::new(geometry, sub).len(),
            zmp_cells: zmp_bound::zmp_cells(geometry),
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
    /// Output: each ZMP cell's bound, `Sizes::zmp_cells` long.
    pub bounds: &'b mut [CellBound],
}

/// What the build proved and measured on the finished table, errors at `u_exact = u_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Certificate {
    /// Check points of the error measurement.
    pub points: u32,
    /// `value_scale` of the table.
    pub value_scale: f32,
    /// Largest `u_table − u_exact` at `u_max` at check ZMPs up to [`Budget::accurate_to`].
    pub max_error: f64,
    /// Largest `u_table − u_exact` at `u_max` at check ZMPs beyond [`Budget::accurate_to`]
    /// (`-∞` when there are none).
    pub beyond_max_error: f64,
    /// 99th percentile of `u_table − u_exact` at `u_max`.
    pub p99_error: f64,
    /// Smallest `u_table − u_exact` at `u_max` (`≥ 0`: the argument's result, measured).
    pub min_error: f64,
    /// The point of the largest error (its `error` at `u_exact = 1`).
    pub worst: Worst,
    /// The smallest ZMP-cell ratio `ρ` (its nodes raised by `1/ρ`).
    pub zmp_ratio: f64,
    /// Folded ZMP table coordinates where it is smallest.
    pub zmp_ratio_at: [f32; 2],
    /// Check ZMPs and twist cells of the ZMP-cell bound, over all cells.
    pub bound_checks: [u32; 2],
    /// Check points solved exactly because the sweep left their fine cell empty.
    pub solved: usize,
}

/// Why a table could not be built or certified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BuildError {
    /// Node generation or the ZMP-cell bound failed.
    Generate(GenError),
    /// The model failed at a check point (`error` is NaN).
    Check(Worst),
    /// A buffer has the wrong length, or the geometry is invalid.
    Buffer,
    /// A raised node does not fit the 16-bit storage.
    Overflow,
    /// A check point is below exact: a premise of the argument failed (the ZMP-cell bound
    /// between its check ZMPs, or the rounding slack); the point is named.
    BelowExact(Worst),
    /// The table misses its accuracy budget.
    Budget(Certificate),
}

impl From<GenError> for BuildError {
    fn from(e: GenError) -> Self {
        BuildError::Generate(e)
    }
}

/// Builds the table of `geometry` (shape and axes; its data slices are ignored) for `model`,
/// into `buf`, conservative by construction: node values are the exact face gauges rounded up,
/// raised by the bound of the ZMP cells they corner ([`zmp_bound`]) and by [`node_slack`], then
/// rounded up to fixed point. Then measures its error on the check grid (every point must be at
/// or above exact) and holds it to `budget`. Returns the certificate.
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
        && buf.bounds.len() == sizes.zmp_cells;
    let rect = !matches!(geometry.shape, super::table::TableShape::Circle);
    let rot = geometry.rotation_sub as usize;
    // A rectangle's (or polygon's) 1/σ grid must not contain every check point (rotation_sub a
    // multiple of sub), or the error measurement would never see its interpolation.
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
        bounds,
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
    let per_zmp = 3 * nd * nd;
    runner.chunks(nodes, per_zmp, &|k, c: &mut [f32]| {
        generate::values_at_zmp_node(&table, model, k, c)
    })?;
    zmp_bound::cell_bounds(&table, model, &budget.bound, runner, bounds)?;
    let bounds: &[CellBound] = bounds;
    let slack = 1.0 + node_slack(&table);
    let n1 = table.zmp[1].nodes();
    for (k, chunk) in nodes.chunks_mut(per_zmp).enumerate() {
        let factor = zmp_bound::node_factor(&table, bounds, k / n1, k % n1) * slack;
        for v in chunk.iter_mut() {
            *v = generate::round_up(*v as f64 * factor);
        }
    }
    let max = nodes.iter().fold(0.0f32, |m, &v| m.max(v));
    let scale = generate::value_scale(max, 1e-4);
    generate::quantise(nodes, scale, values)?;
    table.value_scale = scale;
    super::interior::unify_origin_row(&table, values);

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
    let t = Table {
        values: &*values,
        ..table
    };
    let _ = runner.chunks(errors, dn, &|iz, c: &mut [f32]| {
        let s = &samples[iz * dn..(iz + 1) * dn];
        certify::errors_at_zmp(&t, &grid, iz, s, c);
        Ok::<(), ()>(())
    });
    let d = certify::distribution(&t, &grid, samples, errors);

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
    let worst_bound =
        bounds.iter().copied().fold(
            CellBound::NONE,
            |a, b| if b.ratio < a.ratio { b } else { a },
        );
    let cert = Certificate {
        points: d.points as u32,
        value_scale: scale,
        max_error: within as f64 * budget.u_max,
        beyond_max_error: beyond as f64 * budget.u_max,
        p99_error: d.p99 * budget.u_max,
        min_error: d.min.error * budget.u_max,
        worst: d.max,
        zmp_ratio: worst_bound.ratio,
        zmp_ratio_at: [worst_bound.at[0] as f32, worst_bound.at[1] as f32],
        bound_checks: [
            bounds.iter().map(|b| b.zmps as u32).sum(),
            bounds.iter().map(|b| b.twist_cells as u32).sum(),
        ],
        solved: solved.load(core::sync::atomic::Ordering::Relaxed),
    };
    if !(d.min.error >= 0.0) {
        return Err(BuildError::BelowExact(d.min));
    }
    let beyond_ok = beyond == f32::NEG_INFINITY || cert.beyond_max_error <= budget.beyond_max_error;
    if !(cert.max_error <= budget.max_error && beyond_ok) {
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
