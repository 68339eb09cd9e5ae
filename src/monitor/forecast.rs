//! Time-to-slip forecast: a critically damped level-and-trend (alpha-beta) filter on the coupled
//! utilization `u` (Sect. 2.4) of the judged contact samples, and the time until its trend line
//! reaches `u = 1`.
//!
//! The filter is the Euler step of the continuous tracker `L̇ = b + (2/τ)(u − L)`,
//! `ḃ = (u − L)/τ²` (both poles at `−1/τ`): per judged sample, `Δt` after the previous judged one,
//!
//! ```text
//! x = min(Δt/τ, 1/2),   p = L + c x,   e = u − p,   L ← p + 2x e,   c ← c + x e
//! ```
//!
//! with the trend kept per time constant, `c = τ b`. The gains come from the timestamps, so the
//! estimate does not depend on the sample rate (to first order in `Δt/τ`); capping the step at
//! `τ/2` keeps the discrete filter stable (its eigenvalues are 0 and 3/4 there) after a gap. A ramp is tracked without
//! lag in level or trend once the transient (a few `τ`) has passed. The forecast is
//! `(1 − L)/b` when `b > 0` (0 once `L ≥ 1`), none when `u` is not rising: a straight line
//! through the recent trend, not a model of what the leg will do next.
//!
//! Samples that cannot be judged (faults, no contact) are neutral: they do not feed the filter,
//! their time is added to the next judged sample's step, and the monitor restarts the filter
//! whenever it drops the debounce evidence (a stale gap, `hold_us` without a judged sample, a
//! reset). The first judged sample of a history sets `L = u`, `b = 0`.

use super::config::ConfigError;

/// Smallest allowed filter time constant (s).
pub const MIN_TIME_CONSTANT_S: f32 = 1.0e-4;
/// Largest allowed filter time constant (s).
pub const MAX_TIME_CONSTANT_S: f32 = 1.0;
/// Largest allowed forecast horizon (s).
pub const MAX_HORIZON_S: f32 = 10.0;
/// Largest forecast reported (s): a trend too flat to reach `u = 1` sooner reads as this.
pub const MAX_TIME_TO_SLIP_S: f32 = 1.0e6;

/// How the time-to-slip forecast filters `u` and when it raises `slip_imminent`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ForecastSettings {
    /// Time constant `τ` of the level-and-trend filter (s, [`MIN_TIME_CONSTANT_S`] to
    /// [`MAX_TIME_CONSTANT_S`]): longer is smoother and slower to see a new trend.
    pub time_constant_s: f32,
    /// `slip_imminent` is raised once the forecast time to slip is at most this, and stays up
    /// while it is at most twice this (s, > 0 and at most [`MAX_HORIZON_S`]).
    pub horizon_s: f32,
    /// The forecast raises `slip_imminent` only once the filtered `u` is at least this (0 to 1):
    /// a fast rise that starts far from the limit is not yet a warning.
    pub min_utilization: f32,
}

impl Default for ForecastSettings {
    /// The defaults chosen from the forecast study (`docs/monitor.md`, "Time-to-slip
    /// forecast"): `τ` = 10 ms, horizon 40 ms, from `u` = 0.5.
    fn default() -> Self {
        Self {
            time_constant_s: 0.010,
            horizon_s: 0.040,
            min_utilization: 0.5,
        }
    }
}

impl ForecastSettings {
    /// Checks the ranges (false for NaN).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let ok = (MIN_TIME_CONSTANT_S..=MAX_TIME_CONSTANT_S).contains(&self.time_constant_s)
            && self.horizon_s > 0.0
            && self.horizon_s <= MAX_HORIZON_S
            && (0.0..=1.0).contains(&self.min_utilization);
        if ok {
            Ok(())
        } else {
            Err(ConfigError::Forecast)
        }
    }
}

/// The filter state and its constants, prepared for the hot path: the step `x` and the trend
/// `c = τ b` are in units of `τ`, so the update needs one multiply for `x` and no division.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Forecast {
    /// Filtered utilization `L`.
    level: f32,
    /// Trend per time constant, `c = τ b`.
    trend: f32,
    /// `1/τ` (1/µs).
    inv_tau_us: f32,
    /// Horizon over time constant, `H/τ`.
    horizon: f32,
    /// `min_utilization` as an ordered integer key (`debounce::key`).
    min_level: i32,
    /// [`PRIMED`]: a judged sample started the history; [`RAISED`]: the monitor's
    /// `slip_imminent` of the last judged sample.
    flags: u8,
}

/// [`Forecast::flags`]: the history has started.
const PRIMED: u8 = 1;
/// [`Forecast::flags`]: `slip_imminent` was raised on the last judged sample.
const RAISED: u8 = 2;

/// What the forecast says about one judged sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outlook {
    /// Time until `u` reaches 1 at its current trend (s), `None` when it is not rising.
    pub time_to_slip: Option<f32>,
    /// The forecast is inside the horizon, or inside twice the horizon while the monitor's flag
    /// is up (and the filtered `u` at least `min_utilization`).
    pub slip_imminent: bool,
}

impl Forecast {
    /// A filter with no history for validated `settings`.
    pub fn new(settings: &ForecastSettings) -> Self {
        Self {
            level: 0.0,
            trend: 0.0,
            inv_tau_us: 1.0e-6 / settings.time_constant_s,
            horizon: settings.horizon_s / settings.time_constant_s,
            min_level: super::debounce::key(settings.min_utilization),
            flags: 0,
        }
    }

    /// Forgets the history: the next judged sample starts it afresh (the last flag is kept, so
    /// a flag that rises again is a new warning only if it fell in between).
    pub fn reset(&mut self) {
        self.flags &= !PRIMED;
    }

    /// Records the monitor's `slip_imminent` of a judged sample; `true` when it rose.
    #[inline]
    pub fn record(&mut self, slip_imminent: bool) -> bool {
        let was = self.flags & RAISED != 0;
        self.flags = (self.flags & !RAISED) | if slip_imminent { RAISED } else { 0 };
        slip_imminent & !was
    }

    /// Feeds the judged utilization `u` (finite, ≥ 0) of a sample `dt_us` after the previous
    /// judged one (any value: the step is capped at `τ/2`) and returns the forecast.
    #[inline]
    pub fn update(&mut self, u: f32, dt_us: u32) -> Outlook {
        if self.flags & PRIMED == 0 {
            self.flags |= PRIMED;
            self.level = u;
            self.trend = 0.0;
            return Outlook::default();
        }
        let x = dt_us as f32 * self.inv_tau_us;
        let x = if x < 0.5 { x } else { 0.5 };
        let predicted = self.level + self.trend * x;
        let residual = u - predicted;
        let level = predicted + (x + x) * residual;
        let trend = self.trend + x * residual;
        self.level = level;
        self.trend = trend;
        // For finite input the state stays finite (the filter is stable); NaN is excluded all
        // the same (one unordered compare after optimisation).
        if trend.is_nan() || trend <= 0.0 {
            return Outlook::default();
        }
        let to_go = 1.0 - level;
        // Hysteresis: a raised flag stays up while the forecast is within twice the horizon,
        // so noise on a trend near the horizon does not make one warning several.
        let horizon = if self.flags & RAISED != 0 {
            self.horizon + self.horizon
        } else {
            self.horizon
        };
        // Both tests evaluated (no branch between them); `L ≥ min_utilization` as one integer
        // compare (`L` is finite here).
        let slip_imminent =
            (to_go <= horizon * trend) & (super::debounce::key(level) >= self.min_level);
        // `(1 − L)/b` in µs, `trend · (1/τ)` the trend per µs: finite and positive, or +inf
        // when the trend is tiny, which the clamp keeps finite.
        let time_to_slip = if to_go > 0.0 {
            let us = to_go / (trend * self.inv_tau_us);
            if us < MAX_TIME_TO_SLIP_S * 1.0e6 {
                us * 1.0e-6
            } else {
                MAX_TIME_TO_SLIP_S
            }
        } else {
            0.0
        };
        Outlook {
            time_to_slip: Some(time_to_slip),
            slip_imminent,
        }
    }

    /// The filtered utilization `L`.
    pub fn level(&self) -> f32 {
        self.level
    }

    /// The filtered trend of `u` (1/s).
    pub fn trend_per_s(&self) -> f32 {
        self.trend * self.inv_tau_us * 1.0e6
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn forecast(tau_s: f32, horizon_s: f32) -> Forecast {
        let s = ForecastSettings {
            time_constant_s: tau_s,
            horizon_s,
            min_utilization: 0.0,
        };
        assert_eq!(s.validate(), Ok(()));
        Forecast::new(&s)
    }

    /// Feeds `u(t)` at the sample times `ts` (µs) and returns the last outlook.
    fn run(f: &mut Forecast, ts: impl Iterator<Item = u32>, u: impl Fn(f64) -> f64) -> Outlook {
        let mut last = None;
        let mut out = Outlook::default();
        for t in ts {
            let dt = last.map_or(0, |l: u32| t - l);
            last = Some(t);
            out = f.update(u(t as f64 * 1e-6) as f32, dt);
        }
        out
    }

    #[test]
    fn a_ramp_is_forecast_at_its_true_time_to_slip() {
        // u = 0.2 + 4 t: reaches 1 at t = 0.2 s. After 10 τ the filter has no lag.
        for dt in [250u32, 500, 1000, 2000] {
            let mut f = forecast(0.01, 0.05);
            let end = 120_000;
            let o = run(&mut f, (0..=end).step_by(dt as usize), |t| 0.2 + 4.0 * t);
            let want = 0.2 - end as f32 * 1e-6;
            let got = o.time_to_slip.unwrap();
            assert!((got - want).abs() < 2e-4, "dt {dt}: {got} vs {want}");
            assert!(!o.slip_imminent, "80 ms to go, horizon 50 ms");
            assert!((f.trend_per_s() - 4.0).abs() < 1e-2, "{}", f.trend_per_s());
            // 40 ms later: 40 ms to go, inside the horizon.
            // From `end` again: that sample repeats the last one (a step of 0 changes nothing).
            let o = run(&mut f, (end..=end + 40_000).step_by(dt as usize), |t| {
                0.2 + 4.0 * t
            });
            assert!(o.slip_imminent);
            assert!((o.time_to_slip.unwrap() - 0.04).abs() < 2e-4);
        }
    }

    #[test]
    fn a_raised_flag_stays_up_within_twice_the_horizon() {
        // u = 0.2 + 4 t reaches 1 at 0.2 s; horizon 40 ms. At 140 ms the forecast is 60 ms:
        // beyond the horizon, within twice it.
        let ramp = |t: f64| 0.2 + 4.0 * t;
        let (mut up, mut down) = (forecast(0.01, 0.04), forecast(0.01, 0.04));
        for f in [&mut up, &mut down] {
            run(f, (0..140_000).step_by(1000), ramp);
        }
        assert!(up.record(true));
        assert!(!down.record(false));
        let (a, b) = (
            up.update(ramp(0.14) as f32, 1000),
            down.update(ramp(0.14) as f32, 1000),
        );
        assert_eq!(a.time_to_slip, b.time_to_slip);
        assert!((a.time_to_slip.unwrap() - 0.06).abs() < 2e-4, "{a:?}");
        assert!(a.slip_imminent && !b.slip_imminent, "{a:?} {b:?}");
        // At 100 ms (beyond twice the horizon) a raised flag falls too.
        let mut f = forecast(0.01, 0.04);
        run(&mut f, (0..100_000).step_by(1000), ramp);
        f.record(true);
        assert!(!f.update(ramp(0.1) as f32, 1000).slip_imminent);
    }

    #[test]
    fn the_estimate_does_not_depend_on_the_sample_rate() {
        // A smooth rise, forecast about 120 ms ahead: at 0.5, 1 and 4 kHz (`Δt/τ` from 0.025
        // to 0.2) the forecasts agree within 1 % and 2.5 % (the Euler step's first-order error).
        let u = |t: f64| 0.3 + 0.3 * (1.0 - libm::cos(20.0 * t));
        let at = |dt: u32| {
            let mut f = forecast(0.01, 0.05);
            run(&mut f, (0..=60_000).step_by(dt as usize), u)
                .time_to_slip
                .unwrap()
        };
        let (a, b, c) = (at(250), at(1000), at(2000));
        assert!(
            (a - b).abs() < 0.01 * a && (a - c).abs() < 0.025 * a,
            "{a} {b} {c}"
        );
    }

    #[test]
    fn not_rising_is_none_and_at_the_limit_is_zero() {
        let mut f = forecast(0.01, 0.05);
        let o = run(&mut f, (0..100_000).step_by(1000), |_| 0.9);
        assert_eq!(o, Outlook::default());
        let o = run(&mut f, (100_000..200_000).step_by(1000), |t| {
            0.9 - (t - 0.1)
        });
        assert_eq!(o, Outlook::default());
        let mut f = forecast(0.01, 0.05);
        let o = run(&mut f, (0..100_000).step_by(1000), |t| 0.95 + t);
        assert_eq!(o.time_to_slip, Some(0.0));
        assert!(o.slip_imminent);
        // The first sample of a history only primes the filter.
        let mut f = forecast(0.01, 0.05);
        assert_eq!(f.update(5.0, 1000), Outlook::default());
        f.reset();
        assert_eq!(f.update(0.5, 0), Outlook::default());
        assert_eq!(f.level(), 0.5);
    }

    #[test]
    fn min_utilization_gates_the_flag_not_the_forecast() {
        let s = ForecastSettings {
            time_constant_s: 0.002,
            horizon_s: 0.05,
            min_utilization: 0.5,
        };
        let mut f = Forecast::new(&s);
        // u = 0.1 + 20 t (τ = 2 ms: the trend is settled after 15 ms): at 15 ms u = 0.4 and
        // 30 ms to go, inside the horizon but below 0.5; at 25 ms u = 0.6, 20 ms to go.
        let o = run(&mut f, (0..=15_000).step_by(500), |t| 0.1 + 20.0 * t);
        assert!((o.time_to_slip.unwrap() - 0.030).abs() < 5e-4, "{o:?}");
        assert!(!o.slip_imminent);
        let o = run(&mut f, (15_000..=25_000).step_by(500), |t| 0.1 + 20.0 * t);
        assert!((o.time_to_slip.unwrap() - 0.020).abs() < 5e-4, "{o:?}");
        assert!(o.slip_imminent);
    }

    #[test]
    fn a_gap_is_capped_and_the_filter_stays_stable() {
        // One step beyond τ/2 or of 71 minutes moves the filter the same (by τ/2).
        let mut a = forecast(0.01, 0.05);
        let mut b = a;
        for f in [&mut a, &mut b] {
            f.update(0.2, 0);
            f.update(0.3, 1000);
        }
        let oa = a.update(0.6, 6000);
        let ob = b.update(0.6, u32::MAX);
        assert_eq!((oa, a), (ob, b));
        // Alternating extremes at the largest step: bounded, finite.
        let mut f = forecast(1e-4, 10.0);
        f.update(0.0, 0);
        for i in 0..10_000u32 {
            let u = if i % 2 == 0 { 1.0e33 } else { 0.0 };
            let o = f.update(u, u32::MAX);
            assert!(f.level().is_finite() && f.trend.is_finite());
            assert!(f.level().abs() < 1.0e35, "{}", f.level());
            if let Some(t) = o.time_to_slip {
                assert!((0.0..=MAX_TIME_TO_SLIP_S).contains(&t), "{t}");
            }
        }
    }

    /// Property-like sweep: random utilizations (huge and denormal included) and random steps
    /// (0, 1 µs, wrapped, 2³¹ and beyond) never give NaN, inf or a negative forecast.
    #[test]
    fn random_input_never_gives_nan_or_a_bad_forecast() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let us = [
            0.0, 1e-42, 1e-30, 0.3, 0.999_999, 1.0, 1.000_001, 7.0, 1.0e12, 1.0e33,
        ];
        let dts = [0u32, 1, 2, 999, 1000, 50_000, 1 << 31, u32::MAX];
        for tau in [1e-4f32, 3e-3, 0.01, 0.1, 1.0] {
            for horizon in [1e-6f32, 0.05, 10.0] {
                let mut f = forecast(tau, horizon);
                for _ in 0..20_000 {
                    let r = next();
                    let u = if r & 1 == 0 {
                        us[(r >> 8) as usize % us.len()]
                    } else {
                        ((r >> 16) % 2_000_000) as f32 * 1e-6
                    };
                    let dt = if r & 2 == 0 {
                        dts[(r >> 40) as usize % dts.len()]
                    } else {
                        (r >> 33) as u32
                    };
                    let o = f.update(u, dt);
                    assert!(f.level.is_finite() && f.trend.is_finite(), "{f:?}");
                    if let Some(t) = o.time_to_slip {
                        assert!(t.is_finite() && (0.0..=MAX_TIME_TO_SLIP_S).contains(&t));
                        // The flag is the horizon test of the same quotient (rounding aside).
                        if o.slip_imminent {
                            assert!(t <= horizon * 1.001, "{t} > {horizon}");
                        } else {
                            assert!(t >= horizon * 0.999, "{t} < {horizon}");
                        }
                    } else {
                        assert!(!o.slip_imminent);
                    }
                }
            }
        }
    }

    #[test]
    fn settings_are_checked() {
        assert_eq!(ForecastSettings::default().validate(), Ok(()));
        let good = ForecastSettings::default();
        for bad in [
            ForecastSettings {
                time_constant_s: 0.0,
                ..good
            },
            ForecastSettings {
                time_constant_s: f32::NAN,
                ..good
            },
            ForecastSettings {
                time_constant_s: 2.0,
                ..good
            },
            ForecastSettings {
                horizon_s: 0.0,
                ..good
            },
            ForecastSettings {
                horizon_s: f32::INFINITY,
                ..good
            },
            ForecastSettings {
                min_utilization: -0.1,
                ..good
            },
            ForecastSettings {
                min_utilization: f32::NAN,
                ..good
            },
        ] {
            assert_eq!(bad.validate(), Err(ConfigError::Forecast), "{bad:?}");
        }
    }
}
