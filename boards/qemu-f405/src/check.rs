//! Compares the firmware's (table) events with the exact model's events for the same trace.
//!
//! Match rule: the same transitions (`from` → `to`, including the slip kind and fault reason)
//! in the same order, and each at a sample time within [`TOLERANCE_US`] of the exact one.
//! Everything but the slip test is the same `f32` code on both sides (frame transform, contact,
//! ZMP, tip margin, debounce), so only the coupled utilization `u` differs: the tables
//! over-estimate `u` by at most their certified error (conservative), so a threshold on `u`
//! is crossed at most a few samples earlier (entering) or later (leaving) than with the exact model.

use soleguard::Event;

use crate::trace::Expected;

/// Largest allowed |t_table − t_exact| of matched events (µs): 5 samples at 1 kHz.
pub const TOLERANCE_US: u32 = 5_000;

/// Checks a stream of events against the expected ones.
pub struct Checker {
    expected: &'static [Expected],
    next: usize,
    mismatches: u32,
    max_dt_us: u32,
}

impl Checker {
    /// A checker for `expected`.
    pub fn new(expected: &'static [Expected]) -> Self {
        Self {
            expected,
            next: 0,
            mismatches: 0,
            max_dt_us: 0,
        }
    }

    /// Checks the next event; logs and counts a mismatch.
    pub fn check(&mut self, got: &Event) {
        let i = self.next;
        self.next += 1;
        let Some(want) = self.expected.get(i) else {
            self.mismatches += 1;
            defmt::error!(
                "event #{=usize}: not expected (exact model has {=usize} events)",
                i,
                self.expected.len()
            );
            return;
        };
        let dt = got.t.abs_diff(want.t);
        self.max_dt_us = self.max_dt_us.max(dt);
        if got.from != want.from || got.to != want.to || dt > TOLERANCE_US {
            self.mismatches += 1;
            defmt::error!(
                "event #{=usize}: table {} -> {} at {=u32} us, exact {} -> {} at {=u32} us",
                i,
                got.from,
                got.to,
                got.t,
                want.from,
                want.to,
                want.t
            );
        }
    }

    /// Largest |t_table − t_exact| seen so far (µs).
    pub fn max_dt_us(&self) -> u32 {
        self.max_dt_us
    }

    /// Events checked, and mismatches (counting expected events that never came).
    pub fn finish(self) -> (usize, u32) {
        let missing = self.expected.len().saturating_sub(self.next);
        if missing > 0 {
            defmt::error!("{=usize} expected events missing", missing);
        }
        (self.next, self.mismatches + missing as u32)
    }
}
