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

/// One table axis: consecutive segments (each starts where the previous one ends). An axis with
/// no segment is a single node at 0 (a dimension the table does not resolve).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis<'a> {
    /// The segments, in increasing order.
    pub segments: &'a [Segment],
}

/// Why an axis is unusable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AxisError {
    /// A bound is not finite, a segment is empty or reversed, or segments do not join.
    Malformed,
}

impl<'a> Axis<'a> {
    /// The single-node axis.
    pub const POINT: Axis<'static> = Axis { segments: &[] };

    /// Checks that the segments are finite, non-empty, increasing and contiguous.
    pub fn validate(&self) -> Result<(), AxisError> {
        let mut prev_end: Option<f32> = None;
        for s in self.segments {
            let ok = s.start.is_finite()
                && s.end.is_finite()
                && s.end > s.start
                && s.cells >= 1
                && prev_end.is_none_or(|e| e == s.start);
            if !ok {
                return Err(AxisError::Malformed);
            }
            prev_end = Some(s.end);
        }
        Ok(())
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.cells() + 1
    }

    /// Number of cells (0 for the single-node axis).
    pub fn cells(&self) -> usize {
        self.segments.iter().map(|s| s.cells as usize).sum()
    }

    /// Lowest covered coordinate.
    pub fn start(&self) -> f32 {
        self.segments.first().map_or(0.0, |s| s.start)
    }

    /// Highest covered coordinate.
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

    /// Cell index and fraction in `[0, 1]` of the coordinate `t`; `None` outside the axis or NaN.
    #[inline]
    pub fn locate(&self, t: f32) -> Option<(usize, f32)> {
        let Some(first_seg) = self.segments.first() else {
            return Some((0, 0.0));
        };
        if !(t >= first_seg.start) {
            return None;
        }
        let mut first = 0usize;
        for s in self.segments {
            if t <= s.end {
                let x = (t - s.start) * s.inv_h;
                let last = s.cells as usize - 1;
                // `as usize` floors a non-negative float and saturates; clamp the far end.
                let k = (x as usize).min(last);
                return Some((first + k, x - k as f32));
            }
            first += s.cells as usize;
        }
        None
    }

    /// As [`Axis::locate`], with `t` first clamped into the axis (for coordinates that are in
    /// range by construction but may overshoot by rounding). `None` only for NaN.
    #[inline]
    pub fn locate_clamped(&self, t: f32) -> Option<(usize, f32)> {
        let t = if t < self.start() {
            self.start()
        } else if t > self.end() {
            self.end()
        } else {
            t
        };
        self.locate(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SEGS: [Segment; 2] = [Segment::new(0.0, 0.6, 3), Segment::new(0.6, 0.95, 7)];

    #[test]
    fn nodes_and_cells() {
        let a = Axis { segments: &SEGS };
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

    #[test]
    fn locate_inverts_node() {
        let a = Axis { segments: &SEGS };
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
        assert_eq!(a.locate(0.95), Some((9, 1.0)));
        assert_eq!(a.locate(0.951), None);
        assert_eq!(a.locate(-0.001), None);
        assert_eq!(a.locate(f32::NAN), None);
        assert_eq!(a.locate_clamped(1.5).map(|x| x.0), Some(9));
        assert_eq!(a.locate_clamped(f32::NAN), None);
    }

    #[test]
    fn validate_rejects_gaps_and_reversal() {
        let gap = [Segment::new(0.0, 0.5, 2), Segment::new(0.6, 0.9, 2)];
        assert!(Axis { segments: &gap }.validate().is_err());
        let rev = [Segment::new(0.5, 0.1, 2)];
        assert!(Axis { segments: &rev }.validate().is_err());
        let nan = [Segment::new(0.0, f32::NAN, 2)];
        assert!(Axis { segments: &nan }.validate().is_err());
    }
}
