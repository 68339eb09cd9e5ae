//! Frame order from the frames' sample times: dropped frames (a forward gap of `k` sample
//! periods is `k − 1` missing frames), frames out of order (a time at or before the newest one
//! seen, inside the reorder window), and board resets (the time going back further than that).
//!
//! The frame carries no sequence number, only its sample time (`time_us`, wrapping every
//! 71.6 min; differences are taken modulo 2³²). The sample period is given (`--rate`) or learnt
//! as the median of the first [`LEARN`] forward steps; gaps seen while learning are counted once
//! it is known. A late frame that fills a gap counted as dropped is taken off the dropped count.

/// Forward steps the period is learnt from.
pub const LEARN: usize = 9;
/// A time this many periods or fewer before the newest frame is a late frame, not a reset.
pub const REORDER_PERIODS: i64 = 64;
/// The reorder window while the period is not known (µs).
const REORDER_UNKNOWN_US: i64 = 100_000;

/// What one frame's time says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Order {
    /// The first frame, or the next one after a gap of `missing` frames (0: none).
    Next {
        /// Frames missing before this one.
        missing: u64,
    },
    /// At or before the newest frame seen, inside the reorder window.
    Late,
    /// Further back than the reorder window: the board restarted (time went from `from` to
    /// this frame's).
    Reset {
        /// The newest time before the jump (µs).
        from: u32,
    },
}

/// Counters of frame order, since the tracker was made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OrderCounts {
    /// Frames missing from the sample-time sequence.
    pub dropped: u64,
    /// Frames at or before the newest time seen.
    pub out_of_order: u64,
    /// Times the sample time went back past the reorder window.
    pub resets: u64,
}

/// Tracks the sample-time sequence of the good frames.
#[derive(Debug)]
pub struct Sequence {
    period_us: Option<u32>,
    newest: Option<u32>,
    learning: Vec<u32>,
    counts: OrderCounts,
}

impl Sequence {
    /// A tracker with a known sample period, or one that learns it (`None`).
    pub fn new(period_us: Option<u32>) -> Self {
        Self {
            period_us: period_us.filter(|p| *p > 0),
            newest: None,
            learning: Vec::with_capacity(LEARN),
            counts: OrderCounts::default(),
        }
    }

    /// The sample period (µs), once known.
    pub fn period_us(&self) -> Option<u32> {
        self.period_us
    }

    /// What was counted so far.
    pub fn counts(&self) -> OrderCounts {
        self.counts
    }

    /// Frames missing in a forward step of `step` µs.
    fn missing(step: u32, period: u32) -> u64 {
        let k = (u64::from(step) + u64::from(period) / 2) / u64::from(period);
        k.saturating_sub(1)
    }

    /// Takes the next good frame's sample time.
    pub fn push(&mut self, t: u32) -> Order {
        let Some(newest) = self.newest else {
            self.newest = Some(t);
            return Order::Next { missing: 0 };
        };
        let d = i64::from(t.wrapping_sub(newest) as i32);
        if d > 0 {
            self.newest = Some(t);
            let step = d as u32;
            let missing = match self.period_us {
                Some(p) => Self::missing(step, p),
                None => {
                    self.learning.push(step);
                    if self.learning.len() == LEARN {
                        let mut sorted = self.learning.clone();
                        sorted.sort_unstable();
                        let p = sorted[LEARN / 2];
                        self.period_us = Some(p);
                        self.learning.iter().map(|s| Self::missing(*s, p)).sum()
                    } else {
                        0
                    }
                }
            };
            self.counts.dropped += missing;
            return Order::Next { missing };
        }
        let window = self
            .period_us
            .map_or(REORDER_UNKNOWN_US, |p| REORDER_PERIODS * i64::from(p));
        if -d <= window {
            self.counts.out_of_order += 1;
            if d < 0 {
                // It arrived late: counted as missing when the newer frame came.
                self.counts.dropped = self.counts.dropped.saturating_sub(1);
            }
            Order::Late
        } else {
            self.counts.resets += 1;
            self.newest = Some(t);
            self.learning.clear();
            Order::Reset { from: newest }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_swaps_and_resets() {
        let mut s = Sequence::new(Some(125));
        for t in [0, 125, 250, 625, 500, 750, 750] {
            s.push(t);
        }
        // 625 after 250: 375, 500 missing; 500 arrives late; 750 twice (late, not dropped);
        // then 100 ms back: a reset.
        assert_eq!(
            s.push(750u32.wrapping_sub(100_000)),
            Order::Reset { from: 750 }
        );
        assert_eq!(
            s.counts(),
            OrderCounts {
                dropped: 1,
                out_of_order: 2,
                resets: 1
            }
        );
    }

    #[test]
    fn period_is_learnt_and_early_gaps_counted() {
        let mut s = Sequence::new(None);
        let mut t = 0u32;
        s.push(t);
        for i in 0..LEARN {
            t += if i == 3 { 3000 } else { 1000 };
            s.push(t);
        }
        assert_eq!(s.period_us(), Some(1000));
        assert_eq!(s.counts().dropped, 2);
    }

    #[test]
    fn time_wraps() {
        let mut s = Sequence::new(Some(1000));
        s.push(u32::MAX - 999);
        // To 0 across the wrap.
        assert_eq!(s.push(0), Order::Next { missing: 0 });
        assert_eq!(s.push(2000), Order::Next { missing: 1 });
    }
}
