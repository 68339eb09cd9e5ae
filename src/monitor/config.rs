//! What the monitor is told once, at construction: the sole, the friction coefficient, the sensor
//! mounting (Eqs. 1–2), the contact / tip / slip thresholds with their hysteresis, the debounce
//! and hold durations (µs) and the sensor's limits; and the checks that reject an unusable
//! configuration.

use crate::model::sole::{Sole, SoleError};
use crate::model::wrench::{Mounting, MountingError};
use crate::tables::LimitTableError;

use super::forecast::ForecastSettings;

/// Everything [`super::Monitor::new`] needs; `limit` answers the slip question for this `sole`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Config<L> {
    /// The friction limit surface of `sole` at `μ = 1` (tables on the MCU, the exact model on host).
    pub limit: L,
    /// The sole shape (m); must be the sole `limit` was built for.
    pub sole: Sole<f32>,
    /// Friction coefficient `μ` between sole and floor.
    pub mu: f32,
    /// How the F/T sensor sits on the foot (Eqs. 1–2).
    pub mounting: Mounting<f32>,
    /// When the foot counts as on the ground.
    pub contact: ContactThresholds,
    /// When the ZMP counts as close to / beyond the sole edge.
    pub tip: TipThresholds,
    /// When the friction utilization counts as high / beyond the limit.
    pub slip: SlipThresholds,
    /// How long (µs) a change of tip or slip level must be seen before it is confirmed, and how
    /// long the evidence is held across samples that cannot be judged.
    pub debounce: Debounce,
    /// What the sensor can measure, and how often it must report.
    pub sensor: SensorRange,
    /// The time-to-slip forecast: filter time constant, horizon (s).
    pub forecast: ForecastSettings,
}

/// Normal-force thresholds on the ground-reaction `Fz` (N), with hysteresis.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ContactThresholds {
    /// Contact starts when `Fz > fz_enter` (N).
    pub fz_enter: f32,
    /// Contact ends when `Fz < fz_leave` (N); `MIN_FZ_LEAVE ≤ fz_leave ≤ fz_enter`.
    pub fz_leave: f32,
    /// `Fz < -fz_pull` (the ground would have to pull the foot) is [`super::Fault::Pulling`] (N, > 0);
    /// a smaller negative `Fz` is sensor noise around an unloaded foot: no contact.
    pub fz_pull: f32,
}

/// Thresholds on the normalised tip margin (1 at the sole centre, 0 on the edge, Eq. 5).
///
/// `Tipping` is entered when the ZMP leaves the sole (margin `< 0`) and left once the margin is
/// back to `≥ tipping_leave`; `TipRisk` is entered below `risk_enter` and left at `≥ risk_leave`.
/// Order: `0 ≤ tipping_leave ≤ risk_leave`, `0 ≤ risk_enter ≤ risk_leave ≤ 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct TipThresholds {
    /// `TipRisk` starts when the normalised margin drops below this.
    pub risk_enter: f32,
    /// `TipRisk` ends when the normalised margin is back at or above this.
    pub risk_leave: f32,
    /// `Tipping` ends when the normalised margin is back at or above this.
    pub tipping_leave: f32,
}

/// Thresholds on the coupled friction utilization `u` (Sect. 2.4; `u ≥ 1` slips), with hysteresis.
///
/// Order: `0 < risk_leave ≤ risk_enter ≤ slipping_enter`, `risk_leave ≤ slipping_leave ≤ slipping_enter`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SlipThresholds {
    /// `SlipRisk` starts at `u ≥ risk_enter` (e.g. 0.8).
    pub risk_enter: f32,
    /// `SlipRisk` ends at `u < risk_leave`.
    pub risk_leave: f32,
    /// `Slipping` starts at `u ≥ slipping_enter` (1.0: the friction limit).
    pub slipping_enter: f32,
    /// `Slipping` ends at `u < slipping_leave`.
    pub slipping_leave: f32,
}

/// Debounce and hold durations (µs), measured on the sample timestamps so that verdicts do not
/// depend on the sample rate.
///
/// Each judged sample counts for the time since the previous sample (of any kind), but for at
/// most half the duration it is counted towards (so no single sample confirms a change on its
/// own, even after a long gap). A tip or slip level is raised once the judged samples beyond its
/// enter threshold cover `enter_us`, and lowered once those beyond its leave threshold cover
/// `leave_us`; a judged sample that does neither restarts both. Samples that cannot be judged (a
/// fault, a repeated timestamp, no contact) count neither for nor against: the evidence is held
/// across them until they cover more than `hold_us` (each its time since the sample before),
/// then dropped; a gap without samples is bounded by `max_gap_us` (stale) instead. The same
/// durations debounce contact chatter ([`super::Fault::Chatter`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Debounce {
    /// Time beyond an enter threshold that confirms a rise (µs, `1..=MAX_DEBOUNCE_US`).
    pub enter_us: u32,
    /// Time beyond a leave threshold that confirms a fall (µs, `1..=MAX_DEBOUNCE_US`).
    pub leave_us: u32,
    /// Longest time covered by consecutive samples that cannot be judged (faults, no contact)
    /// over which the evidence is kept (µs, `1..=MAX_DEBOUNCE_US`); a few sample periods or more.
    pub hold_us: u32,
}

/// The sensor's measuring range and reporting period.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SensorRange {
    /// Per-channel full scale of the force `|F'x|, |F'y|, |F'z|` in sensor axes (N); a reading
    /// at or beyond it is [`super::Fault::Saturated`].
    pub force_max: [f32; 3],
    /// Per-channel full scale of the moment `|M'x|, |M'y|, |M'z|` in sensor axes (N·m).
    pub moment_max: [f32; 3],
    /// Largest time between two samples (µs) that keeps the debounce history; a longer gap is
    /// [`super::Fault::Stale`] for the sample after it.
    pub max_gap_us: u32,
}

/// Smallest allowed `fz_leave` (N): keeps `1/Fz` and the ZMP finite for every accepted sample.
pub const MIN_FZ_LEAVE: f32 = 1.0e-2;
/// Smallest allowed sole half-size or radius (m).
pub const MIN_SOLE_SIZE: f32 = 1.0e-3;
/// Largest allowed sole half-size or radius (m).
pub const MAX_SOLE_SIZE: f32 = 10.0;
/// Smallest allowed friction coefficient.
pub const MIN_MU: f32 = 1.0e-3;
/// Largest allowed friction coefficient (no sole/floor pairing comes near it).
pub const MAX_MU: f32 = 10.0;
/// Largest allowed debounce or hold duration (µs): 1 s.
pub const MAX_DEBOUNCE_US: u32 = 1_000_000;
/// Largest allowed sensor full scale, force (N) or moment (N·m).
pub const MAX_FULL_SCALE: f32 = 1.0e7;
/// Largest allowed mounting offset or mass-centre coordinate (m).
pub const MAX_MOUNTING_OFFSET: f32 = 10.0;
/// Largest allowed mass below the sensor (kg).
pub const MAX_MASS_BELOW: f32 = 1.0e4;
/// Largest allowed utilization threshold.
pub const MAX_UTILIZATION_THRESHOLD: f32 = 100.0;

/// Why a [`Config`] was rejected. The ranges (the `MIN_*`/`MAX_*` constants of this module) are
/// wide for any robot and guarantee that no `f32` overflow can occur while monitoring.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum ConfigError {
    /// The sole is not a valid sole.
    Sole(SoleError),
    /// The sole is smaller than [`MIN_SOLE_SIZE`] or larger than [`MAX_SOLE_SIZE`] (a
    /// polygon: its inradius and its largest vertex distance, see [`Sole::extent`]).
    SoleSize,
    /// The sole is a polygon with more vertices than the monitor's capacity `V` (the const
    /// parameter of [`super::Monitor`]).
    PolygonCapacity {
        /// The polygon's vertices.
        vertices: usize,
        /// The monitor's capacity.
        capacity: usize,
    },
    /// The mounting is not valid.
    Mounting(MountingError),
    /// The mounting offsets exceed [`MAX_MOUNTING_OFFSET`] or the mass exceeds [`MAX_MASS_BELOW`].
    MountingRange,
    /// `μ` is not finite or outside [`MIN_MU`]`..=`[`MAX_MU`].
    Mu,
    /// Contact thresholds non-finite, out of order or `fz_leave < MIN_FZ_LEAVE`, `fz_pull ≤ 0`.
    Contact,
    /// Tip thresholds non-finite or out of order.
    Tip,
    /// Slip thresholds non-finite, out of order or above [`MAX_UTILIZATION_THRESHOLD`].
    Slip,
    /// A debounce or hold duration is zero or above [`MAX_DEBOUNCE_US`].
    Debounce,
    /// A sensor full scale is non-finite, `≤ 0` or above [`MAX_FULL_SCALE`], or `max_gap_us` is
    /// zero or `≥ 2³¹` µs.
    Sensor,
    /// The forecast's time constant, horizon or minimum utilization is out of range
    /// ([`ForecastSettings`]).
    Forecast,
    /// The friction-limit table does not fit the sole (from [`LimitTable::for_sole`]).
    ///
    /// [`LimitTable::for_sole`]: crate::tables::LimitTable::for_sole
    Table(LimitTableError),
}

impl From<SoleError> for ConfigError {
    fn from(e: SoleError) -> Self {
        ConfigError::Sole(e)
    }
}

impl From<MountingError> for ConfigError {
    fn from(e: MountingError) -> Self {
        ConfigError::Mounting(e)
    }
}

impl From<LimitTableError> for ConfigError {
    fn from(e: LimitTableError) -> Self {
        ConfigError::Table(e)
    }
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Sole(e) => write!(f, "sole: {e}"),
            Self::SoleSize => write!(
                f,
                "sole: every size (half-length, half-width, radius; a polygon's inradius and \
                 largest vertex distance) must be {MIN_SOLE_SIZE} m to {MAX_SOLE_SIZE} m"
            ),
            Self::PolygonCapacity { vertices, capacity } => write!(
                f,
                "sole: the polygon has {vertices} vertices but this Monitor's tip test holds at \
                 most {capacity} (use Monitor<L, Q, V> with V >= {vertices}, e.g. PolygonMonitor)"
            ),
            Self::Mounting(MountingError::NonFinite) => {
                write!(f, "mounting: a component is NaN or infinite")
            }
            Self::Mounting(MountingError::NegativeMass) => {
                write!(f, "mounting: mass_below is negative")
            }
            Self::Mounting(MountingError::NotARotation) => write!(
                f,
                "mounting: rotation is not orthonormal with determinant +1 \
                 (a mirrored axis is a sign convention error)"
            ),
            Self::MountingRange => write!(
                f,
                "mounting: offset and mass_centre must be within {MAX_MOUNTING_OFFSET} m, \
                 mass_below at most {MAX_MASS_BELOW} kg"
            ),
            Self::Mu => write!(
                f,
                "mu must be a friction coefficient from {MIN_MU} to {MAX_MU}"
            ),
            Self::Contact => write!(
                f,
                "contact: need finite {MIN_FZ_LEAVE} N <= fz_leave <= fz_enter and fz_pull > 0 \
                 (fz is the ground reaction, positive when the foot is pressed down)"
            ),
            Self::Tip => write!(
                f,
                "tip: need finite 0 <= tipping_leave <= risk_leave, \
                 0 <= risk_enter <= risk_leave <= 1"
            ),
            Self::Slip => write!(
                f,
                "slip: need finite 0 < risk_leave <= risk_enter <= slipping_enter <= \
                 {MAX_UTILIZATION_THRESHOLD}, risk_leave <= slipping_leave <= slipping_enter"
            ),
            Self::Debounce => write!(
                f,
                "debounce: enter_us, leave_us and hold_us must each be 1 to {MAX_DEBOUNCE_US} µs"
            ),
            Self::Sensor => write!(
                f,
                "sensor: force_max and moment_max must be finite, > 0 and at most \
                 {MAX_FULL_SCALE}; max_gap_us must be 1 to 2^31 - 1 µs"
            ),
            Self::Forecast => write!(
                f,
                "forecast: time_constant_s must be {} to {} s, horizon_s > 0 and at most {} s, \
                 min_utilization 0 to 1",
                super::forecast::MIN_TIME_CONSTANT_S,
                super::forecast::MAX_TIME_CONSTANT_S,
                super::forecast::MAX_HORIZON_S
            ),
            Self::Table(e) => write!(f, "{e}"),
        }
    }
}

impl core::error::Error for ConfigError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Sole(e) => Some(e),
            Self::Mounting(e) => Some(e),
            Self::Table(e) => Some(e),
            _ => None,
        }
    }
}

impl Default for ContactThresholds {
    /// 20 N to enter, 10 N to leave (an 18 kg robot's foot carries ~176 N), 50 N of pull is a fault.
    fn default() -> Self {
        Self {
            fz_enter: 20.0,
            fz_leave: 10.0,
            fz_pull: 50.0,
        }
    }
}

impl Default for TipThresholds {
    /// TipRisk below 20 % of the way from the edge to the centre (left at 25 %), Tipping left at 5 %.
    fn default() -> Self {
        Self {
            risk_enter: 0.20,
            risk_leave: 0.25,
            tipping_leave: 0.05,
        }
    }
}

impl Default for SlipThresholds {
    /// SlipRisk from `u = 0.8` (left below 0.7), Slipping from `u = 1.0` (left below 0.9).
    fn default() -> Self {
        Self {
            risk_enter: 0.8,
            risk_leave: 0.7,
            slipping_enter: 1.0,
            slipping_leave: 0.9,
        }
    }
}

impl Default for Debounce {
    /// 3 ms to enter a level, 5 ms to leave it (3 / 5 samples at 1 kHz), evidence held 20 ms.
    fn default() -> Self {
        Self {
            enter_us: 3_000,
            leave_us: 5_000,
            hold_us: 20_000,
        }
    }
}

impl Default for SensorRange {
    /// The paper's ATI Mini45 (SI-580-20): 580 N in x/y, 1160 N in z, 20 N·m; 100 ms max gap.
    fn default() -> Self {
        Self {
            force_max: [580.0, 580.0, 1160.0],
            moment_max: [20.0, 20.0, 20.0],
            max_gap_us: 100_000,
        }
    }
}

impl<L> Config<L> {
    /// A configuration with the default thresholds, debounce and sensor limits of this module.
    pub fn new(limit: L, sole: Sole<f32>, mu: f32, mounting: Mounting<f32>) -> Self {
        Self {
            limit,
            sole,
            mu,
            mounting,
            contact: ContactThresholds::default(),
            tip: TipThresholds::default(),
            slip: SlipThresholds::default(),
            debounce: Debounce::default(),
            sensor: SensorRange::default(),
            forecast: ForecastSettings::default(),
        }
    }

    /// Checks every field; `Ok` guarantees finite results from every `update`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate_sole(&self.sole)?;
        validate_mounting(&self.mounting)?;
        // `contains` is false for NaN.
        if !(MIN_MU..=MAX_MU).contains(&self.mu) {
            return Err(ConfigError::Mu);
        }
        self.contact.validate()?;
        self.tip.validate()?;
        self.slip.validate()?;
        self.debounce.validate()?;
        self.sensor.validate()?;
        self.forecast.validate()
    }
}

fn validate_sole(sole: &Sole<f32>) -> Result<(), ConfigError> {
    // The enum can be written directly: check it as the constructors do.
    sole.validate()?;
    let (small, large) = sole.extent();
    let range = MIN_SOLE_SIZE..=MAX_SOLE_SIZE;
    if range.contains(&small) && range.contains(&large) {
        Ok(())
    } else {
        Err(ConfigError::SoleSize)
    }
}

fn validate_mounting(m: &Mounting<f32>) -> Result<(), ConfigError> {
    m.validate().map_err(ConfigError::Mounting)?;
    let offsets_ok = m
        .offset
        .iter()
        .chain(m.mass_centre.iter())
        .all(|x| x.abs() <= MAX_MOUNTING_OFFSET);
    if offsets_ok && m.mass_below <= MAX_MASS_BELOW {
        Ok(())
    } else {
        Err(ConfigError::MountingRange)
    }
}

fn all_finite(xs: &[f32]) -> bool {
    xs.iter().all(|x| x.is_finite())
}

impl ContactThresholds {
    fn validate(&self) -> Result<(), ConfigError> {
        let ok = all_finite(&[self.fz_enter, self.fz_leave, self.fz_pull])
            && self.fz_leave >= MIN_FZ_LEAVE
            && self.fz_leave <= self.fz_enter
            && self.fz_pull > 0.0;
        if ok {
            Ok(())
        } else {
            Err(ConfigError::Contact)
        }
    }
}

impl TipThresholds {
    fn validate(&self) -> Result<(), ConfigError> {
        let ok = all_finite(&[self.risk_enter, self.risk_leave, self.tipping_leave])
            && 0.0 <= self.risk_enter
            && self.risk_enter <= self.risk_leave
            && self.risk_leave <= 1.0
            && 0.0 <= self.tipping_leave
            && self.tipping_leave <= self.risk_leave;
        if ok { Ok(()) } else { Err(ConfigError::Tip) }
    }
}

impl SlipThresholds {
    fn validate(&self) -> Result<(), ConfigError> {
        let ok = all_finite(&[
            self.risk_enter,
            self.risk_leave,
            self.slipping_enter,
            self.slipping_leave,
        ]) && 0.0 < self.risk_leave
            && self.risk_leave <= self.risk_enter
            && self.risk_enter <= self.slipping_enter
            && self.risk_leave <= self.slipping_leave
            && self.slipping_leave <= self.slipping_enter
            && self.slipping_enter <= MAX_UTILIZATION_THRESHOLD;
        if ok { Ok(()) } else { Err(ConfigError::Slip) }
    }
}

impl Debounce {
    fn validate(&self) -> Result<(), ConfigError> {
        let ok = [self.enter_us, self.leave_us, self.hold_us]
            .iter()
            .all(|d| (1..=MAX_DEBOUNCE_US).contains(d));
        if ok {
            Ok(())
        } else {
            Err(ConfigError::Debounce)
        }
    }
}

impl SensorRange {
    fn validate(&self) -> Result<(), ConfigError> {
        let scales_ok = self
            .force_max
            .iter()
            .chain(self.moment_max.iter())
            .all(|&x| x.is_finite() && x > 0.0 && x <= MAX_FULL_SCALE);
        let gap_ok = self.max_gap_us > 0 && self.max_gap_us < (1 << 31);
        if scales_ok && gap_ok {
            Ok(())
        } else {
            Err(ConfigError::Sensor)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn good() -> Config<()> {
        Config::new(
            (),
            Sole::rectangle(0.104, 0.0708).unwrap(),
            0.6,
            Mounting::aligned(0.05),
        )
    }

    #[test]
    fn defaults_are_valid() {
        assert_eq!(good().validate(), Ok(()));
        let mut c = good();
        c.sole = Sole::circle(0.12).unwrap();
        assert_eq!(c.validate(), Ok(()));
    }

    #[test]
    fn bad_sole_mu_and_mounting() {
        let mut c = good();
        c.sole = Sole::Circle { r: -0.1 };
        assert_eq!(c.validate(), Err(ConfigError::Sole(SoleError::NonPositive)));
        c.sole = Sole::Rectangle {
            l: 0.1,
            w: f32::NAN,
        };
        assert_eq!(c.validate(), Err(ConfigError::Sole(SoleError::NonFinite)));
        c.sole = Sole::Circle { r: 1.0e-4 };
        assert_eq!(c.validate(), Err(ConfigError::SoleSize));
        let mut c = good();
        for mu in [
            0.0,
            -0.5,
            f32::NAN,
            f32::INFINITY,
            1.0e-4,
            10.5,
            1.0e30,
            f32::MAX,
        ] {
            c.mu = mu;
            assert_eq!(c.validate(), Err(ConfigError::Mu), "mu = {mu}");
        }
        let mut c = good();
        c.mounting.rotation[0][1] = 0.5;
        assert_eq!(
            c.validate(),
            Err(ConfigError::Mounting(MountingError::NotARotation))
        );
        let mut c = good();
        c.mounting.offset[2] = 1.0e3;
        assert_eq!(c.validate(), Err(ConfigError::MountingRange));
        c.mounting.offset[2] = f32::INFINITY;
        assert_eq!(
            c.validate(),
            Err(ConfigError::Mounting(MountingError::NonFinite))
        );
    }

    #[test]
    fn thresholds_out_of_order_or_non_finite() {
        let mut c = good();
        c.contact.fz_leave = 30.0; // above fz_enter
        assert_eq!(c.validate(), Err(ConfigError::Contact));
        c.contact.fz_leave = 0.0;
        assert_eq!(c.validate(), Err(ConfigError::Contact));
        c.contact = ContactThresholds::default();
        c.contact.fz_pull = -1.0;
        assert_eq!(c.validate(), Err(ConfigError::Contact));

        let mut c = good();
        c.tip.risk_leave = 0.1; // below risk_enter
        assert_eq!(c.validate(), Err(ConfigError::Tip));
        c.tip = TipThresholds::default();
        c.tip.tipping_leave = -0.1;
        assert_eq!(c.validate(), Err(ConfigError::Tip));
        c.tip.tipping_leave = f32::NAN;
        assert_eq!(c.validate(), Err(ConfigError::Tip));

        let mut c = good();
        c.slip.risk_enter = 1.2; // above slipping_enter
        assert_eq!(c.validate(), Err(ConfigError::Slip));
        c.slip = SlipThresholds::default();
        c.slip.slipping_leave = 1.1;
        assert_eq!(c.validate(), Err(ConfigError::Slip));
        c.slip = SlipThresholds::default();
        c.slip.risk_leave = 0.0;
        assert_eq!(c.validate(), Err(ConfigError::Slip));
        c.slip.risk_leave = f32::INFINITY;
        assert_eq!(c.validate(), Err(ConfigError::Slip));
    }

    #[test]
    fn debounce_and_sensor_limits() {
        for set in [
            |d: &mut Debounce, v| d.enter_us = v,
            |d: &mut Debounce, v| d.leave_us = v,
            |d: &mut Debounce, v| d.hold_us = v,
        ] {
            let mut c = good();
            set(&mut c.debounce, 1);
            assert_eq!(c.validate(), Ok(()));
            set(&mut c.debounce, MAX_DEBOUNCE_US);
            assert_eq!(c.validate(), Ok(()));
            for bad in [0, MAX_DEBOUNCE_US + 1, u32::MAX] {
                set(&mut c.debounce, bad);
                assert_eq!(c.validate(), Err(ConfigError::Debounce), "{bad}");
            }
        }
        let mut c = good();
        c.sensor.force_max[1] = 0.0;
        assert_eq!(c.validate(), Err(ConfigError::Sensor));
        c.sensor.force_max[1] = f32::INFINITY;
        assert_eq!(c.validate(), Err(ConfigError::Sensor));
        let mut c = good();
        c.sensor.max_gap_us = 0;
        assert_eq!(c.validate(), Err(ConfigError::Sensor));
        c.sensor.max_gap_us = 1 << 31;
        assert_eq!(c.validate(), Err(ConfigError::Sensor));
    }
}
