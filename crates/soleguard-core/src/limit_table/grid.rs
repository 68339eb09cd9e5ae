//! Interpolation axes: a run of uniform segments, so that the runtime finds a cell and its
//! fraction with a compare or two and one multiply — no search loop over knots, no division.

/// `cells` equal cells from `start` to `end` (dimensionless table coordinate).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// First node of the segment.
    pub start: f32,
    /// Last node of the segment.
    pub end: f32,
    /// Number of cells, `≥ 1`.
    pub cells: u16,
    /// `cells / (end - start)`: cells per unit of the coordinate.
    pub inv_h: f32,
}

impl Segment {
    /// A segment of `cells` equal cells over `[start, end]`.
    pub const fn new(start: f32, end: f32, cells: u16) -> Self {
        Segment {
            start,
            end,
            cells,
            inv_h: cells as f32 / (end - start),
        }
    }
}

/// Most segments an axis may have.
/// (8: a polygon's chain position needs a node at each chain vertex and short cells beside
/// it; 4 were enough for the rectangle and the circle.)
pub const MAX_SEGMENTS: usize = 8;

/// Size of the bin → segment map; an axis uses at most `MAX_BINS - 1` bins, so that a bin index
/// of a coordinate in range (up to rounding) is in the map after one mask, without a clamp.
pub const MAX_BINS: usize = 64;

/// Bytes an axis prepared by [`Axis::new`] adds to its segments (bin map, segment lines, span,
/// bin scale and origin, cell count, flag), as counted in a table's flash size.
pub const PREPARED_BYTES: usize = MAX_BINS + 2 * 4 * MAX_SEGMENTS + 4 * 4 + 2 + 2;

/// How far (in axis units) [`Axis::locate`] accepts a coordinate beyond either end, evaluating
/// the end cell there: `f32` rounding of a folded coordinate (a ZMP computed on a part's boundary
/// by rotation or division) must not fall between two tables that share that boundary.
pub const ROUNDING_SLACK: f32 = 2.0e-6;

/// One table axis: consecutive segments (each starts where the previous one ends). An axis with
/// no segment is a single node at 0 (a dimension the table does not resolve).
///
/// Built by [`Axis::new`] (a `const fn`, so the shipped tables' axes are prepared at compile
/// time), which also lays the axis out for the hot path: the axis is cut into equal bins
/// whose edges include every segment end, each bin knows its segment, and the cell coordinate is
/// one multiply-add of the bin coordinate with that segment's slope and intercept — no compare
/// chain, no walk over the segments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis<'a> {
    /// The segments, in increasing order.
    pub segments: &'a [Segment],
    /// Number of cells.
    cells: u16,
    /// `false` when the segments are malformed, more than [`MAX_SEGMENTS`], or their ends do
    /// not fit a grid of fewer than [`MAX_BINS`] equal bins.
    well_formed: bool,
    /// First and last accepted coordinate: the covered span widened by [`ROUNDING_SLACK`].
    span: [f32; 2],
    /// Bins per unit of the coordinate.
    inv_bin: f32,
    /// `-start · inv_bin`: the bin coordinate is `t · inv_bin + bin_origin`.
    bin_origin: f32,
    /// Segment of each bin (the last segment past the axis' last bin).
    bin_segment: [u8; MAX_BINS],
    /// Segment `k`'s line: cell coordinate = `x · line[k][0] + line[k][1]` at bin coordinate `x`.
    line: [[f32; 2]; MAX_SEGMENTS],
}

/// Why an axis is unusable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisError {
    /// A bound is not finite, a segment is empty or reversed, segments do not join, there are
    /// more than [`MAX_SEGMENTS`] of them, or their ends fit no grid of fewer than [`MAX_BINS`] equal bins.
    Malformed,
}

impl<'a> Axis<'a> {
    /// The single-node axis.
    pub const POINT: Axis<'static> = Axis::new(&[]);

    /// The axis over `segments`, prepared for [`Axis::locate`]; [`Axis::validate`] tells whether
    /// the segments are usable.
    pub const fn new(segments: &'a [Segment]) -> Self {
        let mut axis = Axis {
            segments,
            cells: 0,
            well_formed: segments.len() <= MAX_SEGMENTS,
            span: [0.0, 0.0],
            inv_bin: 0.0,
            bin_origin: 0.0,
            bin_segment: [0; MAX_BINS],
            line: [[0.0; 2]; MAX_SEGMENTS],
        };
        if !axis.well_formed || segments.is_empty() {
            return axis;
        }
        let (lo, hi) = (segments[0].start, segments[segments.len() - 1].end);
        let mut cells: u32 = 0;
        let mut i = 0;
        while i < segments.len() {
            let s = &segments[i];
            let joins = i == 0 || segments[i - 1].end == s.start;
            if !(s.start.is_finite()
                && s.end.is_finite()
                && s.end > s.start
                && s.cells >= 1
                && joins)
                || cells + s.cells as u32 > u16::MAX as u32
            {
                axis.well_formed = false;
                return axis;
            }
            cells += s.cells as u32;
            i += 1;
        }
        // The fewest equal bins whose edges hold every segment end (to 1e-4 of a bin).
        let mut bins = 1;
        while bins < MAX_BINS {
            let mut fits = true;
            let mut k = 0;
            while k + 1 < segments.len() {
                let x = (segments[k].end - lo) / (hi - lo) * bins as f32;
                let d = x - (x + 0.5) as u32 as f32;
                if d > 1e-4 || d < -1e-4 {
                    fits = false;
                }
                k += 1;
            }
            if fits {
                break;
            }
            bins += 1;
        }
        if bins >= MAX_BINS {
            axis.well_formed = false;
            return axis;
        }
        let inv_bin = bins as f32 / (hi - lo);
        let mut b = 0;
        while b < MAX_BINS {
            let mid = lo + (b as f32 + 0.5) / inv_bin;
            let mut k = 0;
            while k + 1 < segments.len() && mid > segments[k].end {
                k += 1;
            }
            axis.bin_segment[b] = k as u8;
            b += 1;
        }
        let mut first: u32 = 0;
        let mut k = 0;
        while k < segments.len() {
            let s = &segments[k];
            // cell = first + (t - start) inv_h, t = lo + x / inv_bin.
            axis.line[k] = [s.inv_h / inv_bin, first as f32 + (lo - s.start) * s.inv_h];
            first += s.cells as u32;
            k += 1;
        }
        axis.cells = cells as u16;
        axis.span = [lo - ROUNDING_SLACK, hi + ROUNDING_SLACK];
        axis.inv_bin = inv_bin;
        axis.bin_origin = -lo * inv_bin;
        axis
    }

    /// Checks that the segments are finite, non-empty, increasing, contiguous and at most
    /// [`MAX_SEGMENTS`].
    pub fn validate(&self) -> Result<(), AxisError> {
        let inv_ok = self
            .segments
            .iter()
            .all(|s| s.inv_h.is_finite() && s.inv_h > 0.0);
        if self.well_formed && inv_ok {
            Ok(())
        } else {
            Err(AxisError::Malformed)
        }
    }

    /// Number of nodes.
    #[inline]
    pub fn nodes(&self) -> usize {
        self.cells() + 1
    }

    /// Number of cells (0 for the single-node axis).
    #[inline]
    pub fn cells(&self) -> usize {
        self.cells as usize
    }

    /// Lowest covered coordinate (0 for the single-node axis).
    #[inline]
    pub fn start(&self) -> f32 {
        self.segments.first().map_or(0.0, |s| s.start)
    }

    /// Highest covered coordinate (0 for the single-node axis).
    #[inline]
    pub fn end(&self) -> f32 {
        self.segments.last().map_or(0.0, |s| s.end)
    }

    /// Coordinate of node `i` (`i < nodes()`), computed exactly as [`Axis::locate`] inverts it.
    pub fn node(&self, i: usize) -> f32 {
        let mut first = 0usize;
        for s in self.segments {
            let c = s.cells as usize;
            if i <= first + c {
                let k = i - first;
                if k == c {
                    return s.end;
                }
                return s.start + (s.end - s.start) * (k as f32 / c as f32);
            }
            first += c;
        }
        self.end()
    }

    /// Lower and upper coordinate of cell `i` (`i < cells()`).
    pub fn cell_bounds(&self, i: usize) -> (f32, f32) {
        (self.node(i), self.node(i + 1))
    }

    /// Cell index and fraction in `[0, 1]` of the coordinate `t`; `None` outside the axis (more
    /// than [`ROUNDING_SLACK`] beyond an end; within it, the end node: fractions are clamped) or NaN.
    #[inline]
    pub fn locate(&self, t: f32) -> Option<(usize, f32)> {
        if self.cells == 0 {
            return Some((0, 0.0));
        }
        if !(t >= self.span[0] && t <= self.span[1]) {
            return None;
        }
        Some(self.cell_at(t))
    }

    /// As [`Axis::locate`], with `t` first clamped into the accepted span (for coordinates that are in
    /// range by construction but may overshoot by rounding). `None` only for NaN.
    #[inline]
    pub fn locate_clamped(&self, t: f32) -> Option<(usize, f32)> {
        if t.is_nan() {
            return None;
        }
        if self.cells == 0 {
            return Some((0, 0.0));
        }
        let t = if t < self.span[0] {
            self.span[0]
        } else if t > self.span[1] {
            self.span[1]
        } else {
            t
        };
        Some(self.cell_at(t))
    }

    /// Cell and fraction of the coordinate `u · inv` (a cube-face coordinate from its two
    /// components), for a finite value known to lie in the axis up to rounding: no range check,
    /// a rounding overshoot evaluates the end node (the fraction is clamped to `[0, 1]`). The single-node axis gives
    /// `(0, 0)`.
    #[inline]
    pub fn locate_near_ratio(&self, u: f32, inv: f32) -> (usize, f32) {
        if self.cells == 0 {
            return (0, 0.0);
        }
        self.cell_at_bin(u * (inv * self.inv_bin) + self.bin_origin)
    }

    /// Cell and fraction of `t` in `[start, end]`: bin, its segment's line, floor.
    #[inline(always)]
    fn cell_at(&self, t: f32) -> (usize, f32) {
        self.cell_at_bin(t * self.inv_bin + self.bin_origin)
    }

    /// Cell and fraction at bin coordinate `x` (`0` at the start, the bin count at the end).
    #[inline(always)]
    fn cell_at_bin(&self, x: f32) -> (usize, f32) {
        // `as` floors a non-negative float and saturates; `x` is at most the bin count, below
        // `MAX_BINS`, up to rounding (bins past the last map to the last segment), the mask only
        // proves the index in range.
        let bin = x as usize & (MAX_BINS - 1);
        let k = self.bin_segment[bin] as usize & (MAX_SEGMENTS - 1);
        let [slope, intercept] = self.line[k];
        let g = x * slope + intercept;
        let cell = (g as usize).min(self.cells as usize - 1);
        (cell, unit_clamp(g - cell as f32))
    }
}

/// `x` clamped to `[0, 1]` (NaN stays NaN): a cell fraction that `f32` rounding pushed past its
/// cell's end evaluates the end node rather than extrapolating, so every interpolation weight is
/// in `[0, 1]` and the lookup's interpolation is a convex combination of its nodes (the premise of
/// the table's conservatism argument, `docs/guarantees.md`).
#[inline(always)]
pub fn unit_clamp(x: f32) -> f32 {
    x.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The premise of the lookup's conservatism: every fraction in `[0, 1]`, at every cell edge,
    /// a few ulp either side of it and beyond both ends of the axis (within the accepted slack).
    #[test]
    fn fractions_stay_in_the_unit_interval_at_every_cell_edge() {
        const DIR: [Segment; 3] = [
            Segment::new(-1.0, -0.4, 2),
            Segment::new(-0.4, 0.4, 4),
            Segment::new(0.4, 1.0, 2),
        ];
        extern crate std;
        for segs in [&SEGS[..], &DIR[..]] {
            let a = Axis::new(segs);
            let mut probes = std::vec::Vec::new();
            for c in 0..=a.cells() {
                let edge = if c == a.cells() {
                    a.end()
                } else {
                    a.cell_bounds(c).0
                };
                let mut x = edge;
                let mut y = edge;
                for _ in 0..40 {
                    probes.push(x);
                    probes.push(y);
                    x = x.next_up();
                    y = y.next_down();
                }
            }
            probes.push(a.start() - 0.5 * ROUNDING_SLACK);
            probes.push(a.end() + 0.5 * ROUNDING_SLACK);
            for &t in &probes {
                if let Some((cell, w)) = a.locate(t) {
                    assert!(
                        (0.0..=1.0).contains(&w) && cell < a.cells(),
                        "{t}: {cell} {w}"
                    );
                }
                let (cell, w) = a.locate_near_ratio(t, 1.0);
                assert!(
                    (0.0..=1.0).contains(&w) && cell < a.cells(),
                    "{t}: {cell} {w}"
                );
                // As a face coordinate `u / m` from its two parts.
                for m in [3.0f32, -0.7, 1e-3] {
                    let (cell, w) = a.locate_near_ratio(t * m, 1.0 / m);
                    assert!(
                        (0.0..=1.0).contains(&w) && cell < a.cells(),
                        "{t} {m}: {cell} {w}"
                    );
                }
            }
        }
        assert!(unit_clamp(f32::NAN).is_nan());
    }

    const SEGS: [Segment; 2] = [Segment::new(0.0, 0.6, 3), Segment::new(0.6, 0.95, 7)];

    #[test]
    fn nodes_and_cells() {
        let a = Axis::new(&SEGS);
        assert!(a.validate().is_ok());
        assert_eq!(a.cells(), 10);
        assert_eq!(a.nodes(), 11);
        assert_eq!(a.node(0), 0.0);
        assert_eq!(a.node(3), 0.6);
        assert_eq!(a.node(10), 0.95);
        assert!((a.node(4) - 0.65).abs() < 1e-6);
        assert_eq!(Axis::POINT.nodes(), 1);
        assert_eq!(Axis::POINT.locate(0.3), Some((0, 0.0)));
    }

    /// The segment walk the bin lookup replaces: cell and fraction within the segment of `t`.
    fn walk(segments: &[Segment], t: f32) -> (usize, f32) {
        let mut first = 0;
        for s in segments {
            if t <= s.end {
                let x = (t - s.start) * s.inv_h;
                let k = (x as usize).min(s.cells as usize - 1);
                return (first + k, x - k as f32);
            }
            first += s.cells as usize;
        }
        unreachable!()
    }

    #[test]
    fn bin_lookup_matches_the_segment_walk() {
        let dir = [
            Segment::new(-1.0, -0.2, 5),
            Segment::new(-0.2, 0.2, 4),
            Segment::new(0.2, 1.0, 5),
        ];
        for segs in [&SEGS[..], &dir[..]] {
            let a = Axis::new(segs);
            assert!(a.validate().is_ok());
            let (lo, hi) = (a.start(), a.end());
            for i in 0..=10_000 {
                let t = lo + (hi - lo) * (i as f32 / 10_000.0);
                let (k, w) = a.locate(t).unwrap();
                let (k2, w2) = walk(segs, t);
                // At a node either neighbouring cell is right.
                let same = (k == k2 && (w - w2).abs() < 1e-4)
                    || (k + 1 == k2 && w > 0.9999 && w2 < 1e-4)
                    || (k == k2 + 1 && w < 1e-4 && w2 > 0.9999);
                assert!(same, "t = {t}: ({k}, {w}) vs ({k2}, {w2})");
            }
        }
        // Segment ends on no grid of 64 equal bins.
        let odd = [Segment::new(0.0, 0.3337, 1), Segment::new(0.3337, 1.0, 1)];
        assert!(Axis::new(&odd).validate().is_err());
    }

    #[test]
    fn locate_inverts_node() {
        let a = Axis::new(&SEGS);
        for i in 0..a.cells() {
            let (lo, hi) = a.cell_bounds(i);
            for f in [0.0f32, 0.25, 0.5, 0.9] {
                let t = lo + (hi - lo) * f;
                let (k, w) = a.locate(t).unwrap();
                // A node may be found as the end of the previous cell.
                let (k, w) = if k + 1 == i && w > 0.9999 {
                    (i, 0.0)
                } else {
                    (k, w)
                };
                assert_eq!(k, i, "t = {t}");
                assert!((w - f).abs() < 1e-4, "t = {t}: {w} vs {f}");
            }
        }
        let (k, w) = a.locate(0.95).unwrap();
        assert!(k == 9 && (w - 1.0).abs() < 1e-5, "{k} {w}");
        assert_eq!(a.locate(0.951), None);
        assert_eq!(a.locate(-0.001), None);
        assert_eq!(a.locate(f32::NAN), None);
        assert_eq!(a.locate_clamped(1.5).map(|x| x.0), Some(9));
        assert_eq!(a.locate_clamped(f32::NAN), None);
    }

    #[test]
    fn validate_rejects_gaps_and_reversal() {
        let gap = [Segment::new(0.0, 0.5, 2), Segment::new(0.6, 0.9, 2)];
        assert!(Axis::new(&gap).validate().is_err());
        let rev = [Segment::new(0.5, 0.1, 2)];
        assert!(Axis::new(&rev).validate().is_err());
        let nan = [Segment::new(0.0, f32::NAN, 2)];
        assert!(Axis::new(&nan).validate().is_err());
        let many: [Segment; MAX_SEGMENTS + 1] =
            core::array::from_fn(|i| Segment::new(i as f32, i as f32 + 1.0, 1));
        assert!(Axis::new(&many).validate().is_err());
        assert!(Axis::new(&many[..MAX_SEGMENTS]).validate().is_ok());
    }
}
