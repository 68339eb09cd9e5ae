//! Hysteresis and debounce of a three-level alarm (0 = ok, 1 = risk, 2 = failure): a level is
//! raised after `enter` consecutive samples whose *enter* level is higher, and lowered after
//! `leave` consecutive samples whose *leave* level (computed with the lower leave thresholds)
//! is lower. A sample that does neither restarts both counts.

use super::config::Debounce;

/// An alarm level: ok, risk, failure.
pub type Level = u8;

/// Debounced level with its two run counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Debounced {
    level: Level,
    rising: u16,
    falling: u16,
}

impl Debounced {
    /// The confirmed level.
    pub fn level(&self) -> Level {
        self.level
    }

    /// Back to level 0 with no history (after a fault, a gap or lift-off).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Feeds one sample's `enter` level (with the enter thresholds) and `stay` level (with the
    /// leave thresholds, so `stay ≥ enter`); returns `true` when the confirmed level changed.
    pub fn update(&mut self, enter: Level, stay: Level, counts: &Debounce) -> bool {
        if enter > self.level {
            self.falling = 0;
            self.rising = self.rising.saturating_add(1);
            if self.rising >= counts.enter {
                self.level = enter;
                self.rising = 0;
                return true;
            }
        } else if stay < self.level {
            self.rising = 0;
            self.falling = self.falling.saturating_add(1);
            if self.falling >= counts.leave {
                self.level = stay;
                self.falling = 0;
                return true;
            }
        } else {
            self.rising = 0;
            self.falling = 0;
        }
        false
    }
}

/// A non-negative threshold as an ordered integer key, so that a level test is one integer
/// compare instead of an FPU compare plus a status transfer: the IEEE bit patterns of
/// non-negative floats are ordered like their values, negative floats have negative `i32`
/// patterns (below every non-negative key), and adding `0.0` first turns `-0.0` into `+0.0`.
/// For every non-NaN `x`: `key(x) < t.key()` exactly when `x < t`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Threshold(i32);

impl Threshold {
    /// The key of a threshold `t ≥ 0` (the config validates this).
    pub fn new(t: f32) -> Self {
        Threshold(key(t))
    }

    /// The integer key.
    pub fn key(self) -> i32 {
        self.0
    }
}

/// The ordered integer key of a non-NaN `x` (see [`Threshold`]).
#[inline]
pub fn key(x: f32) -> i32 {
    (x + 0.0).to_bits() as i32
}

/// Level of `x` (not NaN) against rising thresholds: 2 if `x ≥ fail`, 1 if `x ≥ risk`, else 0.
#[inline]
pub fn level_at_or_above(x: f32, risk: Threshold, fail: Threshold) -> Level {
    let k = key(x);
    (k >= risk.0) as Level + (k >= fail.0) as Level
}

/// Level of `x` (not NaN) against falling thresholds: 2 if `x < fail`, 1 if `x < risk`, else 0.
#[inline]
pub fn level_below(x: f32, risk: Threshold, fail: Threshold) -> Level {
    let k = key(x);
    (k < risk.0) as Level + (k < fail.0) as Level
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: Debounce = Debounce { enter: 3, leave: 2 };

    #[test]
    fn rises_after_n_and_falls_after_m() {
        let mut d = Debounced::default();
        assert!(!d.update(1, 1, &C));
        assert!(!d.update(1, 1, &C));
        assert!(d.update(1, 1, &C));
        assert_eq!(d.level(), 1);
        // Between the thresholds (enter 0, stay 1): nothing happens however long.
        for _ in 0..10 {
            assert!(!d.update(0, 1, &C));
        }
        assert!(!d.update(0, 0, &C));
        assert!(d.update(0, 0, &C));
        assert_eq!(d.level(), 0);
    }

    #[test]
    fn an_interrupted_run_restarts() {
        let mut d = Debounced::default();
        d.update(2, 2, &C);
        d.update(2, 2, &C);
        d.update(0, 0, &C); // breaks the run
        d.update(2, 2, &C);
        d.update(2, 2, &C);
        assert_eq!(d.level(), 0);
        // The level reached is that of the confirming sample.
        assert!(d.update(1, 2, &C));
        assert_eq!(d.level(), 1);
        d.reset();
        assert_eq!(d, Debounced::default());
    }

    #[test]
    fn jumps_two_levels_when_the_confirming_sample_does() {
        let mut d = Debounced::default();
        for _ in 0..3 {
            d.update(2, 2, &C);
        }
        assert_eq!(d.level(), 2);
        d.update(0, 0, &C);
        d.update(0, 0, &C);
        assert_eq!(d.level(), 0);
    }

    #[test]
    fn threshold_levels() {
        let t = Threshold::new;
        assert_eq!(level_at_or_above(0.5, t(0.8), t(1.0)), 0);
        assert_eq!(level_at_or_above(0.8, t(0.8), t(1.0)), 1);
        assert_eq!(level_at_or_above(1.0, t(0.8), t(1.0)), 2);
        assert_eq!(level_below(0.5, t(0.2), t(0.0)), 0);
        assert_eq!(level_below(0.1, t(0.2), t(0.0)), 1);
        assert_eq!(level_below(-0.1, t(0.2), t(0.0)), 2);
        assert_eq!(level_below(0.0, t(0.2), t(0.0)), 1);
        assert_eq!(level_below(-0.0, t(0.2), t(0.0)), 1);
        assert_eq!(level_below(0.0, t(0.2), t(-0.0)), 1);
        assert_eq!(level_below(-f32::INFINITY, t(0.2), t(0.0)), 2);
        assert_eq!(level_at_or_above(f32::INFINITY, t(0.8), t(1.0)), 2);
    }

    #[test]
    fn integer_keys_order_like_the_floats() {
        let xs = [
            -f32::MAX,
            -3.0,
            -1e-30,
            -f32::MIN_POSITIVE / 4.0,
            -0.0,
            0.0,
            1e-42,
            f32::MIN_POSITIVE,
            1e-7,
            0.2,
            0.8,
            1.0,
            1.0 + f32::EPSILON,
            7.5,
            f32::MAX,
        ];
        for &t in xs.iter().filter(|t| **t >= 0.0) {
            for &x in &xs {
                assert_eq!(key(x) < Threshold::new(t).key(), x < t, "{x} < {t}");
                assert_eq!(key(x) >= Threshold::new(t).key(), x >= t, "{x} >= {t}");
            }
        }
    }
}
