//! Hysteresis and debounce in time of a three-level alarm (0 = ok, 1 = risk, 2 = failure).
//! Each level `k` has its own evidence: the time covered by consecutive samples whose *enter*
//! level is at least `k` (raises to `k` once it reaches `enter_us`), and the time covered by
//! consecutive samples whose *leave* level (computed with the lower leave thresholds) is below
//! `k` (lowers from `k` once it reaches `leave_us`). Each sample covers the time since the
//! previous one, capped at half the duration it counts towards. Samples that cannot be judged are
//! simply not fed: they neither add nor restart (the monitor drops the history after `hold_us`).
//!
//! Per-level evidence makes the filter **monotone**: a sample sequence whose levels are never
//! lower than another's is never at a lower confirmed level, at any time. So a slip limit that
//! never under-reports `u` (the tables against the exact model) never confirms a slip later, or
//! leaves it earlier, than the exact model would. (One shared counter, restarted when the risk
//! level is confirmed, broke this: a table whose higher `u` confirmed `SlipRisk` first then
//! reached `Slipping` 2.5 ms after the exact model on real toe-off data.)

use super::config::Debounce;

/// An alarm level: ok, risk, failure.
pub type Level = u8;

/// Debounced level with the time (µs) the evidence of levels 1 and 2 covers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Debounced {
    level: Level,
    /// `[level 1, level 2]`: `+` the time of consecutive samples with enter level `≥ k`, or `−`
    /// the time of consecutive samples with leave level `< k`. One signed counter per level
    /// holds both, because the two never run at once (leave level `≥` enter level).
    evidence_us: [i32; 2],
}

/// [`Debounce`] prepared for the hot path: each duration with the most one sample counts
/// towards it, `⌈d/2⌉` (µs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Timing {
    /// `Debounce::enter_us`.
    pub enter_us: u32,
    /// `⌈enter_us / 2⌉`.
    pub enter_cap: u32,
    /// `Debounce::leave_us`.
    pub leave_us: u32,
    /// `⌈leave_us / 2⌉`.
    pub leave_cap: u32,
    /// `Debounce::hold_us`.
    pub hold_us: u32,
}

impl Timing {
    /// The caps of `d` (durations assumed validated, ≥ 1).
    pub const fn new(d: &Debounce) -> Self {
        Self {
            enter_us: d.enter_us,
            enter_cap: half_up(d.enter_us),
            leave_us: d.leave_us,
            leave_cap: half_up(d.leave_us),
            hold_us: d.hold_us,
        }
    }
}

/// `⌈d/2⌉` without overflow.
const fn half_up(d: u32) -> u32 {
    d / 2 + (d & 1)
}

/// What one sample of `dt_us` counts towards a duration whose cap is `cap`: `min(dt, cap)`.
#[inline]
fn credit(dt_us: u32, cap: u32) -> u32 {
    if dt_us < cap { dt_us } else { cap }
}

impl Debounced {
    /// The confirmed level.
    pub fn level(&self) -> Level {
        self.level
    }

    /// Back to level 0 with no evidence (after a stale gap, or when the hold time ran out).
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Feeds one judged sample taken `dt_us` after the previous sample (0 for the first of a
    /// history): its `enter` level (with the enter thresholds) and `stay` level (with the leave
    /// thresholds; taken as at least `enter`). Returns `true` when the confirmed level changed.
    pub fn update(&mut self, enter: Level, stay: Level, dt_us: u32, d: &Timing) -> bool {
        // The common case on the ground: level 0 and nothing to rise to. Falling evidence only
        // matters for a level above 0 and rising evidence restarts: the same as the steps below.
        if (self.level | enter) == 0 {
            self.evidence_us = [0; 2];
            return false;
        }
        let stay = if stay < enter { enter } else { stay };
        // Durations are at most 1 s (validated), so the credits and sums fit `i32`.
        let (c_in, c_out) = (
            credit(dt_us, d.enter_cap) as i32,
            credit(dt_us, d.leave_cap) as i32,
        );
        // Level k's evidence: grows while the enter level reaches k, shrinks while the stay
        // level is below k, restarts in between.
        let step = |e: i32, k: Level| {
            if enter >= k {
                (if e > 0 { e } else { 0 }).saturating_add(c_in)
            } else if stay < k {
                (if e < 0 { e } else { 0 }).saturating_sub(c_out)
            } else {
                0
            }
        };
        let [e1, e2] = [step(self.evidence_us[0], 1), step(self.evidence_us[1], 2)];
        self.evidence_us = [e1, e2];
        // Level 1's evidence is never below level 2's: both start at 0, a sample that raises
        // level 2's raises level 1's (its enter level reaches 1 too) from a value at least as
        // high, and one that lowers level 1's lowers level 2's (its stay level is below 2 too)
        // from a value at most as high. So the levels whose rising evidence covers `enter_us`
        // are `1..=up`, and those whose falling evidence does not yet cover `leave_us` are
        // `1..=down` (`e > −leave_us`: no negation, so no overflow at `i32::MIN`).
        debug_assert!(e1 >= e2, "{e1} < {e2}");
        let (enter_us, leave_floor) = (d.enter_us as i32, -(d.leave_us as i32));
        let up = (e1 >= enter_us) as Level + (e2 >= enter_us) as Level;
        let down = (e1 > leave_floor) as Level + (e2 > leave_floor) as Level;
        // Raised to `up`, or kept at the current level as far as `down` allows.
        let keep = if down < self.level { down } else { self.level };
        let level = if up > keep { up } else { keep };
        let changed = level != self.level;
        self.level = level;
        changed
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

    /// 3 ms in, 2 ms out (hold unused here).
    const C: Timing = Timing::new(&Debounce {
        enter_us: 3000,
        leave_us: 2000,
        hold_us: 10_000,
    });
    const MS: u32 = 1000;

    #[test]
    fn rises_after_enter_us_and_falls_after_leave_us() {
        let mut d = Debounced::default();
        // The first sample of a history covers no time.
        assert!(!d.update(1, 1, 0, &C));
        assert!(!d.update(1, 1, MS, &C));
        assert!(!d.update(1, 1, MS, &C));
        assert!(d.update(1, 1, MS, &C));
        assert_eq!(d.level(), 1);
        // Between the thresholds (enter 0, stay 1): nothing happens however long.
        for _ in 0..10 {
            assert!(!d.update(0, 1, MS, &C));
        }
        assert!(!d.update(0, 0, MS, &C));
        assert!(d.update(0, 0, MS, &C));
        assert_eq!(d.level(), 0);
    }

    #[test]
    fn the_same_time_at_another_rate_gives_the_same_level() {
        for (dt, samples) in [(500, 6), (1000, 3), (1500, 2), (250, 12)] {
            let mut d = Debounced::default();
            for i in 1..samples {
                assert!(!d.update(2, 2, dt, &C), "dt {dt} sample {i}");
            }
            assert!(d.update(2, 2, dt, &C), "dt {dt}");
        }
    }

    #[test]
    fn no_single_sample_confirms_even_after_a_long_gap() {
        let mut d = Debounced::default();
        assert!(!d.update(2, 2, 50 * MS, &C));
        assert!(d.update(2, 2, 50 * MS, &C));
        // A 1 µs duration is memoryless: every sample after the first confirms.
        let one = Timing::new(&Debounce {
            enter_us: 1,
            leave_us: 1,
            hold_us: 1,
        });
        let mut d = Debounced::default();
        assert!(d.update(2, 2, 1, &one));
        assert!(d.update(0, 0, 1, &one));
        assert!(!d.update(0, 0, 1, &one));
        assert_eq!([half_up(1), half_up(5), half_up(6)], [1, 3, 3]);
        assert_eq!(half_up(u32::MAX), u32::MAX / 2 + 1);
        assert_eq!(credit(7, half_up(5)), 3);
        assert_eq!(credit(2, half_up(5)), 2);
    }

    #[test]
    fn an_interrupted_run_restarts() {
        let mut d = Debounced::default();
        d.update(2, 2, MS, &C);
        d.update(2, 2, MS, &C);
        d.update(0, 0, MS, &C); // breaks the run
        d.update(2, 2, MS, &C);
        d.update(2, 2, MS, &C);
        assert_eq!(d.level(), 0);
        // The level reached is that of the confirming sample.
        assert!(d.update(1, 2, MS, &C));
        assert_eq!(d.level(), 1);
        d.reset();
        assert_eq!(d, Debounced::default());
    }

    #[test]
    fn jumps_two_levels_when_the_confirming_sample_does() {
        let mut d = Debounced::default();
        for _ in 0..3 {
            d.update(2, 2, MS, &C);
        }
        assert_eq!(d.level(), 2);
        d.update(0, 0, MS, &C);
        d.update(0, 0, MS, &C);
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

    /// Monotone in the evidence: a sequence whose enter and stay levels are never lower than
    /// another's is never at a lower confirmed level (the property that makes "the tables never
    /// under-report `u`" mean "the table monitor never confirms a slip later").
    #[test]
    fn higher_levels_never_confirm_later_or_leave_earlier() {
        let mut seed = 0x1234_5678_9abc_def0u64;
        let mut next = |n: u64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed % n
        };
        for _ in 0..2000 {
            let (mut lo, mut hi) = (Debounced::default(), Debounced::default());
            for _ in 0..200 {
                let dt = [0, 500, 1000, 1700, 3000][next(5) as usize];
                let enter_lo = next(3) as Level;
                let stay_lo = enter_lo + next(3 - enter_lo as u64) as Level;
                let enter_hi = enter_lo + next(3 - enter_lo as u64) as Level;
                let stay_hi =
                    stay_lo.max(enter_hi) + next(3 - stay_lo.max(enter_hi) as u64) as Level;
                lo.update(enter_lo, stay_lo, dt, &C);
                hi.update(enter_hi, stay_hi, dt, &C);
                assert!(hi.level() >= lo.level(), "{hi:?} {lo:?}");
            }
        }
    }
}
