//! A friction-limit table and its lookup: the utilization `u` of a tangential wrench by
//! piecewise-linear interpolation of the limit surface's gauge on the faces of a direction cube,
//! in `f32`; every interpolation weight is in `[0, 1]`, so the lookup is a convex combination of
//! node values (why that makes it conservative: `docs/guarantees.md`).
//!
//! The firmware and the build script's certification run this very code.

use super::direction::to_face_parts;
use super::grid::Axis;
use super::outline::Outline;
use crate::fastmath::rsqrt;

/// The sole family a table serves (its limit surface depends on nothing else).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TableShape {
    /// Any circular sole.
    Circle,
    /// Rectangles of this aspect ratio `w / l` (half-width over half-length).
    Rectangle {
        /// `w / l`.
        aspect: f32,
    },
    /// Convex polygons similar about the origin to the table's [`Table::outline`].
    Polygon {
        /// The mirror symmetries the lookup folds the ZMP by: `[x → −x, y → −y]`.
        fold: [bool; 2],
    },
}

/// A friction-limit table in flash (or in a host tool's buffers).
///
/// Normalised units: forces in `μ Fz`, moments in `μ Fz L` with `L = l` (rectangle), `R`
/// (circle) or the largest vertex distance from the origin (polygon), the ZMP per axis
/// (`px / l`, `py / w`; circle and polygon `px / L`, `py / L`).
///
/// Tabulated: at ZMP node `z` (rectangle `(px/l, py/w)` folded into the first quadrant by the
/// mirror symmetries; circle `|p|/R` with the load rotated so that the ZMP lies on `+x`;
/// polygon the gauge and chain position of [`Outline::locate`] after its mirror folds),
/// `values` = the face gauge `g_k(a, b) = γ(e_k + a e_u + b e_v)` of the friction set at the
/// direction nodes `(a, b)` of the three cube faces `k` of `q = (fx, fy, τ / σ(z))` (`σ` from
/// [`Table::rotation`]), where `τ = Moz − (px Fy − py Fx)` is the moment about the ZMP and `γ`
/// the gauge (utilization) of the friction set in these coordinates: each node the exact value
/// rounded up and raised by the bound of the ZMP cells it corners (the generator's `zmp_bound`); `u = |q_k| ·
/// g_k(q_u / q_k, q_v / q_k)`, `k` the largest component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Table<'a> {
    /// Sole family.
    pub shape: TableShape,
    /// ZMP axes: rectangle `[px/l, py/w]` on `[0, ≤ 1)`; circle `[|p|/R, single node]`;
    /// polygon `[gauge t on [0, ≤ 1), chain position s on [0, chain segments]]`.
    pub zmp: [Axis<'a>; 2],
    /// In-face coordinate axis of the direction cube, on `[-1, 1]` (both face coordinates).
    pub direction: Axis<'a>,
    /// Rectangle and polygon: `1/σ` is tabulated on the ZMP grid refined `rotation_sub` times
    /// per cell and axis (not used for a circle).
    pub rotation_sub: u16,
    /// The pure-rotation moment limit `σ(z)` (units of `μ Fz L`) that normalises `τ`.
    /// Rectangle and polygon: `1/σ` per node of the refined ZMP grid (`zmp[0]` major), bilinear.
    /// Circle: per ZMP cell the cubic `σ(w) = c0 + w (c1 + w (c2 + w c3))` in the cell fraction
    /// `w`, `[c0, c1, c2, c3]`, through `σ` at `w = 0, 1/3, 2/3, 1` (`σ` is smooth in `|p|`
    /// and cubic cells follow it 20× closer than 5 linear pieces: 2e-4 relative at the edge).
    pub rotation: &'a [f32],
    /// Scale of `values`: face gauge `= raw · value_scale`.
    pub value_scale: f32,
    /// The face gauge in fixed point (rounded up), index `[[[[z0] z1] face] d0] d1`.
    pub values: &'a [u16],
    /// Tables of the same shape for the ZMP band between this table's grid and the sole's rim,
    /// tried in order where this one does not reach ([`Table::utilization`]); empty for a part.
    pub rim: &'a [Table<'a>],
    /// A polygon table's reference polygon and boundary chain ([`Outline::NONE`] otherwise).
    pub outline: Outline<'a>,
}

/// The factor `κ` on the tabulated pure-rotation limit `σ` in the rim bound
/// ([`Table::rim_bound`]): covers the interpolation error of `σ` at the tables' last nodes, so
/// that the bound's `σ_lb ≤ σ_exact` (checked by the build on a fine grid beyond the tables).
pub const RIM_SIGMA_FACTOR: f32 = 0.9;

/// How far (table units) a folded ZMP coordinate may be off the exact one by `f32` rounding
/// (the scaling by `1/l` and a circle's `|p|` from a reciprocal square root): the rim bound
/// takes the distance to the rim as `1 − z − RIM_ROUNDING`, and within that of the rim any yaw
/// moment about the ZMP counts as an unbounded demand ([`Table::rim_bound`]).
pub const RIM_ROUNDING: f32 = 2.0e-6;

/// Where a load falls in a table ([`Table::cell_of`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CellHit {
    /// ZMP cell index and fraction per axis.
    pub zmp: [(usize, f32); 2],
    /// Cube face.
    pub face: usize,
    /// Direction cell index and fraction per in-face axis.
    pub direction: [(usize, f32); 2],
    /// `|q_k|`, the largest component of the normalised load `q` (its cube face's): the lookup's
    /// `u` is `|q_k|` times the face gauge interpolated at the face point.
    pub norm: f32,
    /// [`Table::dims`].
    pub dims: [usize; 3],
}

/// Why a table is inconsistent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableError {
    /// An axis is malformed, or the direction axis does not span `[-1, 1]`.
    Axis,
    /// `rotation` or `values` has the wrong length, or a scale is not finite and positive.
    Data,
}

/// The normalised load the table is indexed by, after the symmetry folds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Folded {
    /// ZMP table coordinates.
    pub zmp: [f32; 2],
    /// Force `(fx, fy)` in the folded frame (units of `μ Fz`).
    pub force: [f32; 2],
    /// Moment about the ZMP in the folded frame (units of `μ Fz L`).
    pub tau: f32,
}

impl Table<'_> {
    /// Number of nodes along each ZMP axis and along the direction axis.
    pub fn dims(&self) -> [usize; 3] {
        [
            self.zmp[0].nodes(),
            self.zmp[1].nodes(),
            self.direction.nodes(),
        ]
    }

    /// Number of ZMP nodes.
    pub fn zmp_nodes(&self) -> usize {
        let [n0, n1, _] = self.dims();
        n0 * n1
    }

    /// Nodes of the refined ZMP grid of a rectangle's `rotation` along each axis.
    pub fn rotation_dims(&self) -> [usize; 2] {
        let k = self.rotation_sub.max(1) as usize;
        [self.zmp[0].cells() * k + 1, self.zmp[1].cells() * k + 1]
    }

    /// Length `rotation` must have: the refined grid (rectangle) or 4 per ZMP cell (circle).
    pub fn rotation_len(&self) -> usize {
        match self.shape {
            TableShape::Circle => 4 * self.zmp[0].cells(),
            TableShape::Rectangle { .. } | TableShape::Polygon { .. } => {
                self.rotation_dims()[0] * self.rotation_dims()[1]
            }
        }
    }

    /// Folded ZMP table coordinates of node `i` of a rectangle's refined ZMP grid (`zmp[0]` major).
    pub fn rotation_node(&self, i: usize) -> [f32; 2] {
        let [_, m1] = self.rotation_dims();
        let k = self.rotation_sub.max(1) as usize;
        let coord = |axis: &Axis, j: usize| {
            let (c, s) = (j / k, j % k);
            if c >= axis.cells() {
                return axis.end();
            }
            let (lo, hi) = axis.cell_bounds(c);
            lo + (hi - lo) * (s as f32 / k as f32)
        };
        [coord(&self.zmp[0], i / m1), coord(&self.zmp[1], i % m1)]
    }

    /// Length `values` must have.
    pub fn values_len(&self) -> usize {
        let [_, _, nd] = self.dims();
        self.zmp_nodes() * 3 * nd * nd
    }

    /// Index in `values` of ZMP node `(i0, i1)`, face `k`, direction node `(j0, j1)`.
    pub fn index(&self, i0: usize, i1: usize, k: usize, j0: usize, j1: usize) -> usize {
        let [_, n1, nd] = self.dims();
        (((i0 * n1 + i1) * 3 + k) * nd + j0) * nd + j1
    }

    /// Checks the shape and the axes (not the data).
    pub fn validate_geometry(&self) -> Result<(), TableError> {
        for a in [&self.zmp[0], &self.zmp[1], &self.direction] {
            a.validate().map_err(|_| TableError::Axis)?;
        }
        let shape_ok = match self.shape {
            TableShape::Circle => self.zmp[1].cells() == 0,
            // Both ZMP axes: the lookup's σ and corner layout assume it.
            TableShape::Rectangle { aspect } => {
                aspect.is_finite() && aspect > 0.0 && self.zmp[1].cells() > 0
            }
            // The chain position spans the whole chain; a closed chain (no fold) ends where
            // it starts.
            // The chain must be the folded region's boundary on the table's polygon, or the
            // folds and the gauge would answer for another sole.
            TableShape::Polygon { fold } => {
                self.outline.is_valid(fold == [false, false])
                    && self.outline.fits(fold)
                    && self.zmp[1].start() == 0.0
                    && self.zmp[1].end() == self.outline.chain.len() as f32
            }
        };
        if !shape_ok
            || self.zmp[0].cells() == 0
            || self.zmp[0].start() < 0.0
            || self.zmp[1].start() < 0.0
            || self.direction.start() != -1.0
            || self.direction.end() != 1.0
        {
            return Err(TableError::Axis);
        }
        Ok(())
    }

    /// Checks geometry and data lengths, so that a table built at run time is safe to use.
    pub fn validate(&self) -> Result<(), TableError> {
        self.validate_geometry()?;
        let scale_ok = self.value_scale.is_finite() && self.value_scale > 0.0;
        let rot_ok = match self.shape {
            // Every cell's cubic positive at both ends.
            TableShape::Circle => self.rotation.chunks(4).all(|c| {
                let (s0, s1) = (c[0], c.iter().sum::<f32>());
                c.iter().all(|x| x.is_finite()) && s0 > 0.0 && s1 > 0.0
            }),
            TableShape::Rectangle { .. } | TableShape::Polygon { .. } => {
                self.rotation_sub != 0 && self.rotation.iter().all(|x| x.is_finite() && *x > 0.0)
            }
        };
        if !scale_ok
            || !rot_ok
            || self.rotation.len() != self.rotation_len()
            || self.values.len() != self.values_len()
        {
            return Err(TableError::Data);
        }
        Ok(())
    }

    /// Applies the symmetry folds: moment about the ZMP, then mirror (rectangle, polygon) or
    /// rotation (circle) so that the ZMP lands in the tabulated range; a polygon's ZMP then
    /// becomes its gauge and chain position ([`Outline::locate`]).
    #[inline]
    pub fn fold(&self, zmp: [f32; 2], force: [f32; 2], mz: f32) -> Folded {
        let [t0, t1] = zmp;
        let [fx, fy] = force;
        match self.shape {
            TableShape::Rectangle { aspect } => {
                // ZMP in units of l: (t0, aspect · t1).
                let tau = mz - (t0 * fy - aspect * t1 * fx);
                mirror([true, true], zmp, force, tau)
            }
            TableShape::Polygon { fold } => {
                let tau = mz - (t0 * fy - t1 * fx);
                let Folded { zmp, force, tau } = mirror(fold, zmp, force, tau);
                Folded {
                    zmp: self.outline.locate(zmp),
                    force,
                    tau,
                }
            }
            TableShape::Circle => {
                let tau = mz - (t0 * fy - t1 * fx);
                let r2 = t0 * t0 + t1 * t1;
                if r2 > 1e-20 {
                    let inv = rsqrt(r2);
                    let (c, s) = (t0 * inv, t1 * inv);
                    Folded {
                        zmp: [r2 * inv, 0.0],
                        force: [c * fx + s * fy, c * fy - s * fx],
                        tau,
                    }
                } else {
                    Folded {
                        zmp: [0.0, 0.0],
                        force,
                        tau,
                    }
                }
            }
        }
    }

    /// Utilization `u` (at `μ = 1`, i.e. `μ_required`) of the normalised load: ZMP `zmp` (table
    /// axes), force `force` (units of `Fz`), moment `mz` about the sole centre (units of `Fz L`).
    ///
    /// Where this table's grid reaches, its lookup; beyond it, the first [`Table::rim`] part
    /// that reaches; beyond every part but strictly inside the sole, the conservative
    /// [`Table::rim_bound`]. `None` for non-finite input, a ZMP outside the sole's boundary
    /// (beyond its `f32` rounding, [`RIM_ROUNDING`]), or a result that overflows `f32`.
    ///
    /// Always inlined: a firmware with two monitor types calls it from two update functions,
    /// and the out-of-line copy LLVM then keeps costs each sample its call and register saves.
    #[inline(always)]
    pub fn utilization(&self, zmp: [f32; 2], force: [f32; 2], mz: f32) -> Option<f32> {
        // Non-finite input cannot give a finite result (a NaN or ±∞ ZMP is outside every axis, a
        // non-finite load makes the norm NaN), so one check of the result covers the input.
        let folded = self.fold(zmp, force, mz);
        match self.utilization_folded(&folded) {
            Some(u) => Some(u),
            None => self.beyond_grid(&folded, tau_rounding(self.shape, zmp, force, mz)),
        }
        .filter(|u| u.is_finite())
    }

    /// The rim parts, then the rim bound, for a load this table's own grid does not reach;
    /// `tau_error` bounds the rounding error of `l.tau`.
    #[cold]
    fn beyond_grid(&self, l: &Folded, tau_error: f32) -> Option<f32> {
        // Only a ZMP past this grid (not a load the grid refused, e.g. NaN), inside the sole.
        let reached =
            self.zmp[0].locate(l.zmp[0]).is_some() && self.zmp[1].locate(l.zmp[1]).is_some();
        if reached || !self.strictly_inside(l.zmp) {
            return None;
        }
        self.rim
            .iter()
            .find_map(|part| part.utilization_folded(l))
            .or_else(|| self.rim_bound(l, tau_error))
    }

    /// `true` iff folded ZMP table coordinates lie inside the sole up to the `f32` rounding of
    /// the coordinates ([`RIM_ROUNDING`]): `|p|/R`, `px/l`, `py/w`, a polygon's gauge below
    /// `1 + RIM_ROUNDING` (and its chain position on the chain); false for NaN.
    pub fn strictly_inside(&self, z: [f32; 2]) -> bool {
        let inside = |x: f32| (0.0..1.0 + RIM_ROUNDING).contains(&x);
        let second = if self.rim_axes()[1] {
            inside(z[1])
        } else {
            z[1] >= 0.0 && z[1] <= self.zmp[1].end()
        };
        inside(z[0]) && second
    }

    /// Which ZMP axes end at the sole's rim: both for a rectangle, the first (`|p|/R`, the
    /// gauge) for a circle and a polygon, whose second axis is an angle-like coordinate.
    pub fn rim_axes(&self) -> [bool; 2] {
        [true, matches!(self.shape, TableShape::Rectangle { .. })]
    }

    /// The largest coordinate along each ZMP axis that this table or one of its rim parts reaches.
    pub fn coverage_end(&self) -> [f32; 2] {
        let mut e = [self.zmp[0].end(), self.zmp[1].end()];
        for p in self.rim {
            e = [e[0].max(p.zmp[0].end()), e[1].max(p.zmp[1].end())];
        }
        e
    }

    /// A utilization that is never below the exact one, for a folded load whose ZMP lies beyond
    /// every tabulated node but strictly inside the sole (the outermost band, 99.95 % to 100 %
    /// of the way to the edge for the shipped tables).
    ///
    /// Why it is conservative: the friction wrench set `W` is convex and contains the unit disk
    /// of pure translations (`|F| ≤ μFz` at `τ = 0`, the moment about the ZMP) and the two
    /// pure rotations `(0, 0, ±σ)`, `σ` the pure-rotation limit at this ZMP. Their convex hull,
    /// a double cone, lies in `W`, so its gauge `|F|/(μFz) + |τ|/(μFz L σ)` is at least the
    /// exact `u`; any `σ_lb ≤ σ` in its place only raises it. `σ_lb` is `κ` ([`RIM_SIGMA_FACTOR`])
    /// times the tabulated `σ` at the ZMP clamped to the tables' edge `e`, times
    /// `(1 − z − RIM_ROUNDING)/(1 − e)` (at least 0) along each axis the ZMP passes `e` on
    /// ([`Table::rim_sigma_inv`]): `σ` falls towards the rim no
    /// faster than linearly (a circle's like `√(1 − z)`, a rectangle's to a line contact's
    /// positive value along an edge, linearly into a corner), which the build checks on a fine
    /// grid from `e` to within `5e-7` of the rim. `None` where no table gives `σ` at the clamped ZMP,
    /// and for a non-finite load.
    ///
    /// `tau_error` bounds the rounding error of `l.tau` (a small difference of two moments where
    /// the load is nearly a translation, [`tau_rounding`]); it is added to `|τ|`, as the rim's
    /// tiny `σ` would otherwise magnify it into an under-report.
    pub fn rim_bound(&self, l: &Folded, tau_error: f32) -> Option<f32> {
        if !self.strictly_inside(l.zmp) {
            return None;
        }
        let force = force_norm(l.force);
        let tau = libm::fabsf(l.tau) + tau_error;
        // A non-finite (or `f32`-overflowed normalised) load has no answer, as inside the grid.
        if !(force.is_finite() && tau.is_finite()) {
            return None;
        }
        // |F| rounded in `f32` (the fold's rotation, the division by `Fz`, `force_norm`): raised
        // by 4 ulp, and by the smallest subnormal, which a subnormal |F| may have lost.
        let force = if force > 0.0 {
            force * (1.0 + 4.0 * f32::EPSILON) + SMALLEST_SUBNORMAL
        } else {
            0.0
        };
        // τ exactly 0 (every term of it a product with a zero factor, [`tau_rounding`]): a pure
        // translation.
        if tau == 0.0 {
            return Some(force);
        }
        let inv_sigma = self.rim_sigma_inv(l.zmp)?;
        let u = force + tau * inv_sigma;
        // `∞ · |τ|` within rounding of the rim: the largest finite demand.
        if u.is_nan() {
            None
        } else {
            Some(u.min(f32::MAX))
        }
    }

    /// `1/σ_lb` of [`Table::rim_bound`] at folded ZMP table coordinates `z` (inside the sole);
    /// `+∞` within [`RIM_ROUNDING`] of the rim.
    pub fn rim_sigma_inv(&self, z: [f32; 2]) -> Option<f32> {
        let e = self.coverage_end();
        let mut decay = RIM_SIGMA_FACTOR;
        let mut clamped = z;
        let rims = self.rim_axes();
        for i in 0..2 {
            if rims[i] && z[i] > e[i] {
                let gap = (1.0 - z[i] - RIM_ROUNDING).max(0.0);
                decay *= gap / (1.0 - e[i]);
                clamped[i] = e[i];
            }
        }
        if decay == 0.0 {
            return Some(f32::INFINITY);
        }
        let inv_sigma = core::iter::once(self)
            .chain(self.rim.iter())
            .find_map(|t| t.rotation_inv_interp(clamped))?;
        Some(inv_sigma / decay)
    }

    /// The table cell a folded load falls in: ZMP cell and fractions, face, direction cell and
    /// fractions, and `|q|`. `None` outside the table or for a zero or NaN load.
    #[inline(always)]
    pub fn cell_of(&self, l: &Folded) -> Option<CellHit> {
        let dims = self.dims();
        let (i0, w0) = self.zmp[0].locate(l.zmp[0])?;
        let (i1, w1) = self.zmp[1].locate(l.zmp[1])?;
        let c = l.tau * self.rotation_inv_at(i0, w0, i1, w1, dims[1])?;
        let q = [l.force[0], l.force[1], c];
        let (face, norm, u, v, inv) = to_face_parts(q)?;
        // Below `2^-100` (about 7.9e-31 of `Fz`, or NaN) a face coordinate could carry the
        // absolute rounding of a subnormal product; above it that rounding is at most `2^-48`
        // of `|q_k|`, within the lookup's arithmetic slack, and the result is a normal `f32`.
        if !(norm >= TINY_LOAD) {
            return None;
        }
        let (j0, v0) = self.direction.locate_near_ratio(u, inv);
        let (j1, v1) = self.direction.locate_near_ratio(v, inv);
        Some(CellHit {
            zmp: [(i0, w0), (i1, w1)],
            face,
            direction: [(j0, v0), (j1, v1)],
            norm,
            dims,
        })
    }

    /// [`Table::utilization`] after [`Table::fold`].
    #[inline(always)]
    pub fn utilization_folded(&self, l: &Folded) -> Option<f32> {
        let Some(hit) = self.cell_of(l) else {
            let zero = l.force[0] == 0.0 && l.force[1] == 0.0 && l.tau == 0.0;
            return if zero
                && self.zmp[0].locate(l.zmp[0]).is_some()
                && self.zmp[1].locate(l.zmp[1]).is_some()
            {
                Some(0.0)
            } else {
                None
            };
        };
        let CellHit {
            zmp: [(i0, w0), (i1, w1)],
            face: k,
            direction: [(j0, v0), (j1, v1)],
            norm,
            dims: [_, n1, nd],
        } = hit;
        let per_zmp = 3 * nd * nd;
        let base = (i0 * n1 + i1) * per_zmp + (k * nd + j0) * nd + j1;
        // One ZMP axis (circle): the second ZMP step is 0 and its corners coincide.
        let step1 = if n1 > 1 { per_zmp } else { 0 };
        let cell = Cell {
            base,
            steps: [n1 * per_zmp, step1, nd],
            fractions: [w0, w1, v0, v1],
        };
        Some(norm * interpolate(self.values, &cell)? * self.value_scale)
    }
}

impl Table<'_> {
    /// Interpolated `1/σ` in ZMP cell `(i0, i1)` at fractions `(w0, w1)`: the cell's cubic
    /// (circle) or the refined grid, bilinear (rectangle).
    #[inline]
    fn rotation_inv_at(&self, i0: usize, w0: f32, i1: usize, w1: f32, n1: usize) -> Option<f32> {
        // One ZMP axis is a circle ([`Table::validate_geometry`] gives a rectangle two); `n1` is
        // at hand where the shape would be one more load and compare on the hot path.
        if n1 <= 1 {
            // The circle cell's cubic in `w0`, one bounds check.
            let &[c0, c1, c2, c3] = self.rotation.get(4 * i0..)?.first_chunk::<4>()?;
            return Some(1.0 / (c0 + w0 * (c1 + w0 * (c2 + w0 * c3))));
        }
        let k = self.rotation_sub as usize;
        let kf = self.rotation_sub as f32;
        let fine = |i: usize, w: f32| {
            let x = w * kf;
            let s = (x as usize).min(k.wrapping_sub(1));
            (i * k + s, x - s as f32)
        };
        let (a0, v0) = fine(i0, w0);
        let (a1, v1) = fine(i1, w1);
        let m1 = (n1 - 1) * k + 1;
        let b = a0 * m1 + a1;
        // One bounds check for the four nodes: a block of `m1 + 2` from the first.
        let (r00, r01, r10, r11) = square(self.rotation, b, m1)?;
        Some(lerp(lerp(r00, r01, v1), lerp(r10, r11, v1), v0))
    }

    /// `1/σ` as the lookup interpolates it at folded ZMP table coordinates `zmp`.
    pub fn rotation_inv_interp(&self, zmp: [f32; 2]) -> Option<f32> {
        let (i0, w0) = self.zmp[0].locate(zmp[0])?;
        let (i1, w1) = self.zmp[1].locate(zmp[1])?;
        self.rotation_inv_at(i0, w0, i1, w1, self.zmp[1].nodes())
    }

    /// ZMP on the reference sole (lengths in `L`) of folded table coordinates `z`.
    pub fn zmp_position(&self, z: [f64; 2]) -> [f64; 2] {
        match self.shape {
            TableShape::Rectangle { aspect } => [z[0], aspect as f64 * z[1]],
            TableShape::Circle => [z[0], 0.0],
            TableShape::Polygon { .. } => self.outline.position(z),
        }
    }
}

/// The mirror folds `fold` (`[x → −x, y → −y]`) of a load at ZMP `zmp`: each one that applies
/// (its coordinate negative) flips that coordinate, that force component and the moment `tau`
/// about the ZMP.
#[inline(always)]
fn mirror(fold: [bool; 2], zmp: [f32; 2], force: [f32; 2], tau: f32) -> Folded {
    let (mut zmp, mut force, mut tau) = (zmp, force, tau);
    for ((z, f), on) in zmp.iter_mut().zip(force.iter_mut()).zip(fold) {
        if on && *z < 0.0 {
            *z = -*z;
            *f = -*f;
            tau = -tau;
        }
    }
    Folded { zmp, force, tau }
}

/// A bound on the `f32` rounding error of the moment about the ZMP that [`Table::fold`]
/// computes from `(zmp, force, mz)`: `τ = mz − (t0 fy − a t1 fx)` (`a` the aspect ratio, 1 for a
/// circle) has at most three roundings of terms no larger than these, plus the input's own.
pub fn tau_rounding(shape: TableShape, zmp: [f32; 2], force: [f32; 2], mz: f32) -> f32 {
    let a = match shape {
        TableShape::Rectangle { aspect } => aspect,
        TableShape::Circle | TableShape::Polygon { .. } => 1.0,
    };
    let terms =
        libm::fabsf(mz) + libm::fabsf(zmp[0] * force[1]) + libm::fabsf(a * zmp[1] * force[0]);
    // Products with a zero factor are exact; otherwise each of the three roundings may also lose
    // up to half the smallest subnormal, which no relative bound holds (for subnormal loads the
    // products can underflow to 0 and the moment about the ZMP vanish).
    let zero = |a: f32, b: f32| a == 0.0 || b == 0.0;
    if mz == 0.0 && zero(zmp[0], force[1]) && zero(zmp[1], force[0]) {
        0.0
    } else {
        4.0 * f32::EPSILON * terms + 3.0 * SMALLEST_SUBNORMAL
    }
}

/// `2^-149`, the smallest positive `f32`: the absolute rounding a subnormal result may carry.
const SMALLEST_SUBNORMAL: f32 = f32::from_bits(1);

/// The smallest `|q_k|` (largest component of `(fx, fy, τ/σ̂)`, units of `Fz`) the lookup
/// resolves: `2^-100`. Smaller non-zero loads have no table answer (`None`).
pub const TINY_LOAD: f32 = 7.888_609e-31;

/// `|F|` of a tangential force, scaled so that neither its square underflows (below about
/// `1e-19`) nor overflows: the rim bound's `|F|` for every finite force.
fn force_norm([fx, fy]: [f32; 2]) -> f32 {
    let m = libm::fabsf(fx).max(libm::fabsf(fy));
    if !(m > 0.0) || !m.is_finite() {
        // Zero, or non-finite (NaN or ±∞ propagate to the caller's finiteness check).
        return m + libm::fabsf(fx) + libm::fabsf(fy);
    }
    let (a, b) = (fx / m, fy / m);
    m * libm::sqrtf(a * a + b * b)
}

/// A table cell for [`interpolate`]: the index of its first node in `values`, the index steps
/// of the ZMP axes and of the first direction axis (the second's is 1), and the fractions.
struct Cell {
    base: usize,
    steps: [usize; 3],
    fractions: [f32; 4],
}

/// Interpolation of `values` in `cell`: bilinear on the direction face at each ZMP corner, then
/// over the ZMP triangle (two ZMP axes: 3 corners, 12 nodes) or segment (one axis: 8 nodes).
#[inline(always)]
fn interpolate(values: &[u16], cell: &Cell) -> Option<f32> {
    let [s0, s1, sd] = cell.steps;
    let [w0, w1, v0, v1] = cell.fractions;
    let corner = |b: usize| corner(values, b, sd, [v0, v1]);
    let b = cell.base;
    let (t0, t1) = if s1 == 0 {
        // One ZMP axis (circle): 8 nodes.
        (corner(b)?, corner(b + s0)?)
    } else {
        // Two ZMP axes: the triangle of the ZMP cell the fractions fall in (3 corners).
        let c00 = corner(b)?;
        let c11 = corner(b + s0 + s1)?;
        return Some(if w0 >= w1 {
            let c10 = corner(b + s0)?;
            c00 + w0 * (c10 - c00) + w1 * (c11 - c10)
        } else {
            let c01 = corner(b + s1)?;
            c00 + w1 * (c01 - c00) + w0 * (c11 - c01)
        });
    };
    Some(lerp(t0, t1, w0))
}

/// Bilinear interpolation on the direction face at one ZMP corner: the nodes `b`, `b + 1`,
/// `b + sd`, `b + sd + 1` of `values` at fractions `[v0, v1]`. A function, not a closure, so that
/// it is inlined wherever the interpolation is.
#[inline(always)]
fn corner(values: &[u16], b: usize, sd: usize, [v0, v1]: [f32; 2]) -> Option<f32> {
    let (a0, a1, b0, b1) = square(values, b, sd)?;
    let [a0, a1, b0, b1] = [a0, a1, b0, b1].map(f32::from);
    Some(lerp(lerp(a0, a1, v1), lerp(b0, b1, v1), v0))
}

/// Nodes `i`, `i + 1`, `i + step` and `i + step + 1` of `data` with one bounds check: the block
/// of `step + 2` from `i`, its first two and its last two.
#[inline(always)]
fn square<T: Copy>(data: &[T], i: usize, step: usize) -> Option<(T, T, T, T)> {
    let block = data.get(i..)?.get(..step.checked_add(2)?)?;
    let &[a, b] = block.first_chunk::<2>()?;
    let &[c, d] = block.last_chunk::<2>()?;
    Some((a, b, c, d))
}

#[inline(always)]
fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}
