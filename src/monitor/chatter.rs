//! Contact chatter: the foot bouncing on and off the contact threshold faster than any gait does.
//!
//! A *run* is a sequence of contact changes (touch-down or lift-off), each within `hold_us` of the
//! one before. Chatter is entered at a change that makes the run [`CHATTER_CHANGES`] changes long
//! and at least `enter_us` old, and left once contact has not changed for `leave_us`; the run
//! ends once contact has not changed for more than `hold_us` and chatter is over. A single
//! dropout (two changes) is not chatter; a walking foot changes contact every few hundred ms.

use super::debounce::Timing;

/// Contact changes in one run that make it chatter (two on-off cycles).
pub const CHATTER_CHANGES: u8 = 4;

/// The run of recent contact changes and whether it is chatter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ChatterWatch {
    /// Time of the run's first change (µs).
    run_start: u32,
    /// Time of the run's latest change (µs).
    last_change: u32,
    /// Changes in the run (saturating); 0: no run, and then no chatter.
    changes: u8,
    chatter: bool,
}

impl ChatterWatch {
    /// No run, no chatter (after a stale gap or a reset).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Feeds one sample with a valid time and wrench at `t` (µs, wrapping); `changed` when its
    /// contact decision differs from the previous one. Returns [`ChatterWatch::chatter`].
    #[inline]
    pub fn update(&mut self, t: u32, changed: bool, d: &Timing) -> bool {
        // The common case on the ground or in the air: no run, no change.
        if self.changes == 0 && !changed {
            return false;
        }
        self.update_run(t, changed, d)
    }

    /// [`ChatterWatch::update`] with a run or a change (out of line: rare).
    #[cold]
    #[inline(never)]
    fn update_run(&mut self, t: u32, changed: bool, d: &Timing) -> bool {
        // Wrapping: a clock that went backwards reads as a very long quiet time.
        let quiet = t.wrapping_sub(self.last_change);
        if self.changes > 0 && quiet >= d.leave_us {
            self.chatter = false;
            if quiet > d.hold_us {
                self.changes = 0;
            }
        }
        if changed {
            if self.changes == 0 {
                self.run_start = t;
            }
            self.changes = self.changes.saturating_add(1);
            self.last_change = t;
            if self.changes >= CHATTER_CHANGES && t.wrapping_sub(self.run_start) >= d.enter_us {
                self.chatter = true;
            }
        }
        self.chatter
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::monitor::config::Debounce;

    const D: Timing = Timing::new(&Debounce {
        enter_us: 3000,
        leave_us: 5000,
        hold_us: 20_000,
    });

    #[test]
    fn alternating_contact_is_chatter_after_enter_us_until_steady_for_leave_us() {
        let mut w = ChatterWatch::default();
        // A change every ms from t = 0: the 4th change (t = 3 ms) is 3 ms after the first.
        for i in 0..3u32 {
            assert!(!w.update(i * 1000, true, &D), "{i}");
        }
        assert!(w.update(3000, true, &D));
        assert!(w.update(4000, true, &D));
        // Steady from t = 4 ms: still chatter at 8.999 ms, over at 9 ms.
        assert!(w.update(8999, false, &D));
        assert!(!w.update(9000, false, &D));
    }

    #[test]
    fn a_single_dropout_or_slow_changes_are_not_chatter() {
        let mut w = ChatterWatch::default();
        for t in [0, 1000, 2000, 50_000, 51_000, 52_000] {
            assert!(!w.update(t, t != 2000 && t != 52_000, &D), "{t}");
        }
        // Changes 25 ms apart (beyond hold_us) never form a run.
        let mut w = ChatterWatch::default();
        for i in 0..20u32 {
            assert!(!w.update(i * 25_000, true, &D));
        }
        // Four changes within 2 ms are too short a run for enter_us = 3 ms; a fifth at 3 ms is not.
        let mut w = ChatterWatch::default();
        for t in [0, 500, 1000, 2000] {
            assert!(!w.update(t, true, &D));
        }
        assert!(w.update(3000, true, &D));
        w.reset();
        assert_eq!(w, ChatterWatch::default());
    }
}
