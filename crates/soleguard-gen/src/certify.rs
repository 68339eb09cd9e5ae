//! The error measurement of a table against the model on a grid `m ≥ 4` times finer than the
//! table in every dimension (each cell split `m` ways: the nodes and `m − 1` off-grid points, the
//! midpoint among them for even `m`, where the interpolation is furthest above the model). The
//! table is conservative by construction ([`super::builder::build`]); this grid measures how
//! much it over-reports, and a point below exact fails the build as a broken premise.
//!
//! Every check point is a point of the limit surface itself (`u_exact = 1`) at a fine-grid ZMP:
//! for each fine-grid direction, the nearest point of a dense sweep of forward model evaluations
//! (friction for a CoR: closed form, cheap) within half a fine spacing, or else the fine-grid
//! direction scaled by `1/u_exact` (a root-finding solve, costly, so only where the sweep leaves
//! a gap). By homogeneity the error at load scale `u` is `u` times the error there. Each point is fed through the full lookup
//! ([`Table::utilization`]), after a symmetry transform that sends it to another quadrant
//! (rectangle, a symmetric polygon) or another ZMP angle (circle), so the folds are certified
//! too; a polygon's point enters as its ZMP, so the gauge and chain position are certified.

use super::direction::from_face;
use super::generate::{norm, wrench_of};
use super::surface::{LimitSurface, LoadedSurface};
use super::table::Table;

/// The fine check grid of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CheckGrid {
    /// Sub-points per table cell along every axis.
    pub sub: usize,
    /// Fine ZMP points along each ZMP axis (1 for an axis without cells).
    pub zmp_points: [usize; 2],
    /// Fine points along each in-face direction axis.
    pub face_points: usize,
}

/// Where the error was largest.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Worst {
    /// Folded ZMP table coordinates.
    pub zmp: [f64; 2],
    /// Unit direction of the normalised wrench `(fx, fy, c)`.
    pub direction: [f64; 3],
    /// Error `u_table − u_exact` at `u_exact = 1`.
    pub error: f64,
}

/// The error distribution over all check points, at `u_exact = 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distribution {
    /// Number of check points.
    pub points: usize,
    /// Largest `u_table − u_exact`.
    pub max: Worst,
    /// Smallest `u_table − u_exact` (negative: under-report).
    pub min: Worst,
    /// 99th percentile of `u_table − u_exact` (histogram resolution `HIST_BIN`).
    pub p99: f64,
}

/// Histogram bin width of [`Distribution::p99`] (at `u = 1`).
pub const HIST_BIN: f64 = 2e-5;
const HIST_BINS: usize = 16384;
const HIST_LO: f64 = -(HIST_BINS as f64) * HIST_BIN / 2.0;

impl CheckGrid {
    /// The grid with `sub` points per table cell and axis.
    pub fn new(table: &Table, sub: usize) -> Self {
        let fine = |cells: usize| if cells == 0 { 1 } else { cells * sub + 1 };
        CheckGrid {
            sub,
            zmp_points: [fine(table.zmp[0].cells()), fine(table.zmp[1].cells())],
            face_points: fine(table.direction.cells()),
        }
    }

    /// Number of fine ZMP points.
    pub fn zmp_count(&self) -> usize {
        self.zmp_points[0] * self.zmp_points[1]
    }

    /// Number of fine directions per ZMP.
    pub fn direction_count(&self) -> usize {
        3 * self.face_points * self.face_points
    }

    /// Total number of check points.
    pub fn len(&self) -> usize {
        self.zmp_count() * self.direction_count()
    }

    /// `true` when there is no check point.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn fine(&self, axis: &super::grid::Axis, i: usize) -> (usize, f64) {
        if axis.cells() == 0 {
            return (0, 0.0);
        }
        let (cell, s) = (i / self.sub, i % self.sub);
        if cell >= axis.cells() {
            return (axis.cells() - 1, axis.end() as f64);
        }
        let (lo, hi) = axis.cell_bounds(cell);
        if s == 0 {
            return (cell, lo as f64);
        }
        let f = s as f64 / self.sub as f64;
        (cell, lo as f64 + (hi as f64 - lo as f64) * f)
    }

    /// Folded ZMP table coordinates of fine ZMP `iz`, and its table cell `(c0, c1)`.
    pub fn zmp(&self, table: &Table, iz: usize) -> ([f64; 2], [usize; 2]) {
        let (c0, z0) = self.fine(&table.zmp[0], iz / self.zmp_points[1]);
        let (c1, z1) = self.fine(&table.zmp[1], iz % self.zmp_points[1]);
        ([z0, z1], [c0, c1])
    }

    /// Face, in-face coordinates and direction cell `(face, a, b)` of fine direction `id`.
    pub fn direction(&self, table: &Table, id: usize) -> (usize, [f64; 2], [usize; 2]) {
        let n = self.face_points;
        let face = id / (n * n);
        let (a, x) = self.fine(&table.direction, (id / n) % n);
        let (b, y) = self.fine(&table.direction, id % n);
        (face, [x, y], [a, b])
    }

    /// Table cell index of check point `(iz, id)` (see [`cell_count`]).
    pub fn cell(&self, table: &Table, iz: usize, id: usize) -> usize {
        let (_, [c0, c1]) = self.zmp(table, iz);
        let (face, _, [a, b]) = self.direction(table, id);
        let cc1 = table.zmp[1].cells().max(1);
        let cd = table.direction.cells();
        (((c0 * cc1 + c1) * 3 + face) * cd + a) * cd + b
    }
}

/// Number of table cells (the ZMP axis without cells counts as one).
pub fn cell_count(table: &Table) -> usize {
    let cd = table.direction.cells();
    table.zmp[0].cells() * table.zmp[1].cells().max(1) * 3 * cd * cd
}

/// A check point in the canonical frame: ZMP table coordinates, reference-sole ZMP, wrench
/// `(fx, fy, mz)` and normalised direction `d`.
type Canonical = ([f64; 2], [f64; 2], [f64; 3], [f64; 3]);

/// The check point `(iz, id)` in the canonical frame: ZMP table coordinates, reference-sole
/// ZMP, the wrench `(fx, fy, mz)` along the fine direction (not yet on the surface) and its
/// normalised direction vector `d`.
fn canonical(table: &Table, grid: &CheckGrid, iz: usize, id: usize) -> Option<Canonical> {
    let (z, _) = grid.zmp(table, iz);
    let pos = table.zmp_position(z);
    let rot = table.rotation_inv_interp([z[0] as f32, z[1] as f32])? as f64;
    let (face, [x, y], _) = grid.direction(table, id);
    let d = from_face(face, x, y);
    Some((z, pos, wrench_of(pos, d, rot), d))
}

/// A check point: the canonical-frame surface wrench `(fx, fy, mz about o)` on the reference
/// sole (`u_exact = 1`), and its squared distance from its fine grid point in units of the fine
/// spacing (0 for a point solved exactly at the fine grid point).
pub type Sample = [f32; 4];

/// Nearest fine index along the direction axis and the offset from it (fine-spacing units);
/// a coordinate slightly beyond the axis maps to the end point with its true offset.
fn fine_index(axis: &super::grid::Axis, sub: usize, x: f32) -> Option<(usize, f32)> {
    let segs = axis.segments;
    let (first, last) = (segs.first()?, segs.last()?);
    if x < first.start {
        return Some((0, (x - first.start) * first.inv_h * sub as f32));
    }
    if x > last.end {
        let n = axis.cells() * sub;
        return Some((n, (x - last.end) * last.inv_h * sub as f32));
    }
    let (cell, frac) = axis.locate(x)?;
    let f = frac * sub as f32;
    let s = libm::roundf(f);
    Some((cell * sub + s as usize, f - s))
}

/// The check points of check ZMP `iz` into `out` (length `direction_count`): for every fine
/// direction, the surface point of the model's sweep ([`LoadedSurface::sweep`], cheap forward
/// evaluations) nearest to it in table coordinates; where no sweep point falls within half a fine
/// spacing of it along both face axes, the exact surface point at the fine direction itself
/// (one `utilization` solve). Returns how many were solved exactly.
pub fn samples_at_zmp<S: LimitSurface>(
    table: &Table,
    grid: &CheckGrid,
    model: &S,
    iz: usize,
    sweep: usize,
    out: &mut [Sample],
) -> Result<usize, Worst> {
    let (z, _) = grid.zmp(table, iz);
    let pos = table.zmp_position(z);
    let fail = |d: [f64; 3]| Worst {
        zmp: z,
        direction: d,
        error: f64::NAN,
    };
    let loaded = model.load(pos).ok_or(fail([0.0; 3]))?;
    let rot = table
        .rotation_inv_interp([z[0] as f32, z[1] as f32])
        .ok_or(fail([0.0; 3]))? as f64;
    for o in out.iter_mut() {
        *o = [f32::NAN, f32::NAN, f32::NAN, f32::INFINITY];
    }
    let n = grid.face_points;
    loaded.sweep(sweep, &mut |w: [f64; 3]| {
        let tau = w[2] - (pos[0] * w[1] - pos[1] * w[0]);
        let q = [w[0] as f32, w[1] as f32, (tau * rot) as f32];
        // Bin on every face whose edge region the point reaches (edges belong to two faces).
        for face in 0..3 {
            let (m, u, v) = match face {
                0 => (q[0], q[1], q[2]),
                1 => (q[1], q[2], q[0]),
                _ => (q[2], q[0], q[1]),
            };
            if m == 0.0 {
                continue;
            }
            let (x, y) = (u / m, v / m);
            let (Some((a, da)), Some((b, db))) = (
                fine_index(&table.direction, grid.sub, x),
                fine_index(&table.direction, grid.sub, y),
            ) else {
                continue;
            };
            let d2 = da * da + db * db;
            if da.abs() <= 0.5
                && db.abs() <= 0.5
                && let Some(o) = out.get_mut((face * n + a) * n + b)
                && d2 < o[3]
            {
                *o = [w[0] as f32, w[1] as f32, w[2] as f32, d2];
            }
        }
    });
    let mut solved = 0;
    for (id, o) in out.iter_mut().enumerate() {
        // Within half a fine spacing along each axis: inside the fine point's own cell.
        if o[3] <= 0.5 {
            continue;
        }
        let (_, _, w, d) = canonical(table, grid, iz, id).ok_or(fail([0.0; 3]))?;
        let u = loaded
            .utilization([w[0], w[1]], w[2])
            .filter(|u| u.is_finite() && *u > 0.0)
            .ok_or(fail(d))?;
        *o = [(w[0] / u) as f32, (w[1] / u) as f32, (w[2] / u) as f32, 0.0];
        solved += 1;
    }
    Ok(solved)
}

/// The lookup input `(zmp, force, mz)` of check point `(iz, id)` with canonical surface wrench
/// `sample`, after the symmetry transform of that point.
fn lookup_input(
    table: &Table,
    grid: &CheckGrid,
    iz: usize,
    id: usize,
    sample: &Sample,
) -> ([f32; 2], [f32; 2], f32) {
    let nd = grid.direction_count();
    let (z, _) = grid.zmp(table, iz);
    let (fx, fy, mz) = (sample[0] as f64, sample[1] as f64, sample[2] as f64);
    let h = iz * nd + id;
    let (zmp, f, m) = match table.shape {
        super::table::TableShape::Rectangle { .. } => {
            let (sx, sy) = (
                if h & 1 == 0 { 1.0 } else { -1.0 },
                if h & 2 == 0 { 1.0 } else { -1.0 },
            );
            ([sx * z[0], sy * z[1]], [sx * fx, sy * fy], sx * sy * mz)
        }
        super::table::TableShape::Polygon { fold } => {
            // The reference-sole ZMP, mirrored by a fold the table has (the folds certified).
            let p = table.zmp_position(z);
            let sx = if fold[0] && h & 1 == 1 { -1.0 } else { 1.0 };
            let sy = if fold[1] && h & 2 == 2 { -1.0 } else { 1.0 };
            ([sx * p[0], sy * p[1]], [sx * fx, sy * fy], sx * sy * mz)
        }
        super::table::TableShape::Circle => {
            // Golden-angle sequence of ZMP directions: the rotation fold is exercised.
            let th = (h % 7919) as f64 * 2.399_963_229_728_653;
            let (s, c) = (libm::sin(th), libm::cos(th));
            ([c * z[0], s * z[0]], [c * fx - s * fy, s * fx + c * fy], mz)
        }
    };
    (
        [zmp[0] as f32, zmp[1] as f32],
        [f[0] as f32, f[1] as f32],
        m as f32,
    )
}

/// Lookup error `u_table − 1` at the check points `samples` of check ZMP `iz` into `out`.
/// A point the lookup rejects scores `+∞`.
pub fn errors_at_zmp(
    table: &Table,
    grid: &CheckGrid,
    iz: usize,
    samples: &[Sample],
    out: &mut [f32],
) {
    for (id, (slot, s)) in out.iter_mut().zip(samples).enumerate() {
        let (z, f, m) = lookup_input(table, grid, iz, id, s);
        *slot = table
            .utilization(z, f, m)
            .map_or(f32::INFINITY, |u| u - 1.0);
    }
}

/// The error distribution of `errors` (from [`errors_at_zmp`] over all check ZMPs).
pub fn distribution(
    table: &Table,
    grid: &CheckGrid,
    samples: &[Sample],
    errors: &[f32],
) -> Distribution {
    let mut hist = [0u32; HIST_BINS];
    let nd = grid.direction_count();
    let mut max = (f32::NEG_INFINITY, 0usize);
    let mut min = (f32::INFINITY, 0usize);
    for (i, &e) in errors.iter().enumerate() {
        if !(e <= max.0) {
            max = (e, i);
        }
        if !(e >= min.0) {
            min = (e, i);
        }
        let b = ((e as f64 - HIST_LO) / HIST_BIN).clamp(0.0, (HIST_BINS - 1) as f64) as usize;
        hist[b] += 1;
    }
    let target = libm::ceil(errors.len() as f64 * 0.99) as u64;
    let (mut acc, mut p99) = (0u64, f64::INFINITY);
    for (b, &c) in hist.iter().enumerate() {
        acc += c as u64;
        if acc >= target {
            p99 = HIST_LO + (b + 1) as f64 * HIST_BIN;
            break;
        }
    }
    let worst = |(e, i): (f32, usize)| {
        let iz = i / nd.max(1);
        let (z, _) = grid.zmp(table, iz);
        let pos = table.zmp_position(z);
        let rot = table
            .rotation_inv_interp([z[0] as f32, z[1] as f32])
            .unwrap_or(f32::NAN) as f64;
        let w = samples
            .get(i)
            .map_or([f64::NAN; 3], |s| [s[0] as f64, s[1] as f64, s[2] as f64]);
        let d = [w[0], w[1], (w[2] - (pos[0] * w[1] - pos[1] * w[0])) * rot];
        let n = norm(d);
        Worst {
            zmp: z,
            direction: [d[0] / n, d[1] / n, d[2] / n],
            error: e as f64,
        }
    };
    Distribution {
        points: errors.len(),
        max: worst(max),
        min: worst(min),
        p99,
    }
}
