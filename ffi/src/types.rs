//! The `#[repr(C)]` mirrors of the monitor's configuration, sample, status and event, and the
//! conversions to and from the library's types.
//!
//! Inputs from C (`SoleguardConfig`, `SoleguardSample`) hold only integers and floats, so any bit
//! pattern C passes is a valid value; enumerations arrive as `u32` and are decoded with a check.
//! Outputs use `#[repr(u32)]` enums, which the header declares as `uint32_t` typedefs.

use soleguard::monitor::{
    ContactThresholds, Debounce, ForecastSettings, SensorRange, SlipThresholds, TipThresholds,
};
use soleguard::{
    ConfigError, Event, Fault, Mounting, MountingError, Sample, SlipKind, Sole, SoleError, State,
    Status, Wrench,
};

/// Sole shapes, for `SoleguardConfig::sole_shape`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoleguardSoleShape {
    /// Not set: `soleguard_config_default` leaves the shape to the caller.
    None = 0,
    /// Disc; `sole_size[0]` is the radius `R` (m), `sole_size[1]` is unused.
    Circle = 1,
    /// Rectangle `x ∈ [-l, l]`, `y ∈ [-w, w]`; `sole_size = {l, w}`, half-length and half-width (m).
    Rectangle = 2,
    /// Convex polygon: the first `sole_vertex_count` of `sole_vertices` (m, sole frame), 3 to
    /// `SOLEGUARD_MAX_VERTICES`, counter-clockwise seen from above, strictly convex, the sole
    /// frame's origin strictly inside; `sole_size` is unused. No friction-limit table ships for
    /// polygons yet: a valid polygon is refused with `NO_TABLE`.
    Polygon = 3,
}

/// Most vertices of a polygon sole (`SoleguardConfig::sole_vertices`).
pub const SOLEGUARD_MAX_VERTICES: usize = 16;

const _: () = assert!(SOLEGUARD_MAX_VERTICES == soleguard::model::sole::MAX_VERTICES);

/// How the F/T sensor sits on the foot (paper Eqs. 1–2).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleguardMounting {
    /// Rotation `Q` from sensor axes to sole axes (row-major, orthonormal, det +1).
    pub rotation: [[f32; 3]; 3],
    /// Sensor origin `r1` in the sole frame (m).
    pub offset: [f32; 3],
    /// Mass `m0` of everything below the sensor (kg).
    pub mass_below: f32,
    /// Centre of mass `r_cm` of that mass in the sole frame (m).
    pub mass_centre: [f32; 3],
}

/// Normal-force thresholds on the ground-reaction `Fz` (N), with hysteresis.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleguardContactThresholds {
    /// Contact starts when `Fz > fz_enter` (N).
    pub fz_enter: f32,
    /// Contact ends when `Fz < fz_leave` (N); `0.01 ≤ fz_leave ≤ fz_enter`.
    pub fz_leave: f32,
    /// `Fz < -fz_pull` is the fault `PULLING` (N, > 0).
    pub fz_pull: f32,
}

/// Thresholds on the normalised tip margin (1 at the sole centre, 0 on the edge, Eq. 5).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleguardTipThresholds {
    /// `TIP_RISK` starts when the normalised margin drops below this.
    pub risk_enter: f32,
    /// `TIP_RISK` ends when the normalised margin is back at or above this.
    pub risk_leave: f32,
    /// `TIPPING` ends when the normalised margin is back at or above this.
    pub tipping_leave: f32,
}

/// Thresholds on the coupled friction utilization `u` (Sect. 2.4; `u ≥ 1` slips).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleguardSlipThresholds {
    /// `SLIP_RISK` starts at `u ≥ risk_enter`.
    pub risk_enter: f32,
    /// `SLIP_RISK` ends at `u < risk_leave`.
    pub risk_leave: f32,
    /// `SLIPPING` starts at `u ≥ slipping_enter`.
    pub slipping_enter: f32,
    /// `SLIPPING` ends at `u < slipping_leave`.
    pub slipping_leave: f32,
}

/// Debounce and hold durations (µs of sample time, each 1 to 1 000 000): a tip or slip level is
/// raised once the samples beyond its enter threshold cover `enter_us`, and lowered once those
/// beyond its leave threshold cover `leave_us`. Each sample covers the time since the previous
/// one, at most half the duration. Fault and no-contact samples count neither way; the evidence
/// is held until they cover more than `hold_us`. The same durations debounce contact chatter.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SoleguardDebounce {
    /// Time beyond the enter threshold that confirms a rise (µs).
    pub enter_us: u32,
    /// Time beyond the leave threshold that confirms a fall (µs).
    pub leave_us: u32,
    /// Longest time covered by consecutive fault or no-contact samples over which the evidence
    /// is kept (µs).
    pub hold_us: u32,
}

/// The sensor's measuring range and reporting period.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleguardSensorRange {
    /// Full scale of `|F'x|, |F'y|, |F'z|` in sensor axes (N); at or beyond is `SATURATED`.
    pub force_max: [f32; 3],
    /// Full scale of `|M'x|, |M'y|, |M'z|` in sensor axes (N·m).
    pub moment_max: [f32; 3],
    /// Largest gap between two samples (µs) that keeps the history; longer is `STALE`.
    pub max_gap_us: u32,
}

/// The time-to-slip forecast: a level-and-trend filter on `u` with time constant
/// `time_constant_s`, and the horizon within which it raises `slip_imminent`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleguardForecast {
    /// Filter time constant (s, 0.0001 to 1).
    pub time_constant_s: f32,
    /// `slip_imminent` while the forecast time to slip is at most this (s, > 0, at most 10).
    pub horizon_s: f32,
    /// The forecast raises `slip_imminent` only from this filtered `u` on (0 to 1).
    pub min_utilization: f32,
}

/// Everything `soleguard_monitor_init` needs. Start from `soleguard_config_default`, then set
/// the sole, `mu` and the mounting.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleguardConfig {
    /// A `SoleguardSoleShape` value.
    pub sole_shape: u32,
    /// Circle: `{R, unused}`; rectangle: `{l, w}` (m).
    pub sole_size: [f32; 2],
    /// Polygon: how many of `sole_vertices` are used.
    pub sole_vertex_count: u32,
    /// Polygon: the vertices `{x, y}` (m), counter-clockwise, about the sole frame's origin.
    pub sole_vertices: [[f32; 2]; SOLEGUARD_MAX_VERTICES],
    /// Friction coefficient `μ` between sole and floor.
    pub mu: f32,
    /// How the F/T sensor sits on the foot.
    pub mounting: SoleguardMounting,
    /// When the foot counts as on the ground.
    pub contact: SoleguardContactThresholds,
    /// When the ZMP counts as close to / beyond the sole edge.
    pub tip: SoleguardTipThresholds,
    /// When the friction utilization counts as high / beyond the limit.
    pub slip: SoleguardSlipThresholds,
    /// Durations (µs) that confirm a change of tip or slip level, and the evidence hold time.
    pub debounce: SoleguardDebounce,
    /// What the sensor can measure, and how often it must report.
    pub sensor: SoleguardSensorRange,
    /// The time-to-slip forecast.
    pub forecast: SoleguardForecast,
}

/// Why a configuration was rejected (`SOLEGUARD_RESULT_INVALID_CONFIG`).
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoleguardConfigError {
    /// The configuration is valid.
    None = 0,
    /// `sole_shape` is not a `SoleguardSoleShape` other than `NONE`.
    SoleShape = 1,
    /// A sole size is NaN or infinite.
    SoleNonFinite = 2,
    /// A sole size is zero or negative.
    SoleNonPositive = 3,
    /// A sole size is below 1 mm or above 10 m.
    SoleSize = 4,
    /// No friction-limit table ships for this sole (rectangles: only the paper's aspect ratio).
    NoTable = 5,
    /// A mounting component is NaN or infinite.
    MountingNonFinite = 6,
    /// The mass below the sensor is negative.
    MountingNegativeMass = 7,
    /// The mounting rotation is not a proper rotation.
    MountingNotARotation = 8,
    /// A mounting offset above 10 m or a mass above 10⁴ kg.
    MountingRange = 9,
    /// `mu` is not a plausible friction coefficient: NaN, or outside 0.001 to 10.
    Mu = 10,
    /// Contact thresholds non-finite or out of order.
    Contact = 11,
    /// Tip thresholds non-finite or out of order.
    Tip = 12,
    /// Slip thresholds non-finite or out of order.
    Slip = 13,
    /// A debounce or hold duration is 0 or above 1 000 000 µs.
    Debounce = 14,
    /// A sensor full scale or the maximum gap is out of range.
    Sensor = 15,
    /// `sole_vertex_count` is not 3 to `SOLEGUARD_MAX_VERTICES`.
    PolygonVertexCount = 16,
    /// The polygon's vertices are clockwise.
    PolygonClockwise = 17,
    /// The polygon is not strictly convex: a repeated vertex, three collinear ones, a reflex
    /// vertex or crossing edges.
    PolygonNotConvex = 18,
    /// The sole frame's origin is not strictly inside the polygon.
    PolygonOriginOutside = 19,
    /// The forecast's time constant, horizon or minimum utilization is out of range.
    Forecast = 20,
}

impl core::fmt::Display for SoleguardConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::None => "the configuration is valid",
            Self::SoleShape => "sole_shape: not CIRCLE, RECTANGLE or POLYGON",
            Self::SoleNonFinite => {
                "sole_size / sole_vertices: a size or coordinate is NaN or infinite"
            }
            Self::SoleNonPositive => {
                "sole_size: a size is zero or negative (radius, or half-length and half-width)"
            }
            Self::SoleSize => {
                "sole_size: every size must be 1 mm to 10 m (a polygon: its inradius and its \
                 largest vertex distance)"
            }
            Self::NoTable => {
                "sole_size / sole_vertices: no friction-limit table ships for this sole \
                 (rectangles: only the paper's aspect ratio w/l, l along x, w along y; \
                 polygons: only the shipped chamfered rectangle and shoe hexagon, scaled about \
                 the origin, vertices counter-clockwise from any one)"
            }
            Self::MountingNonFinite => "mounting: a component is NaN or infinite",
            Self::MountingNegativeMass => "mounting.mass_below: negative",
            Self::MountingNotARotation => {
                "mounting.rotation: not orthonormal with determinant +1 (a mirrored axis is a \
                 sensor sign convention)"
            }
            Self::MountingRange => "mounting: an offset above 10 m or a mass above 10^4 kg",
            Self::Mu => "mu: must be a friction coefficient from 0.001 to 10",
            Self::Contact => {
                "contact: need fz_leave <= fz_enter and fz_pull > 0 (fz positive when the foot \
                 is pressed down)"
            }
            Self::Tip => "tip: thresholds non-finite or out of order",
            Self::Slip => "slip: thresholds non-finite or out of order",
            Self::Debounce => "debounce: enter_us, leave_us and hold_us must each be 1 to 1000000",
            Self::Sensor => "sensor: a full scale or max_gap_us is out of range",
            Self::PolygonVertexCount => "sole_vertex_count: must be 3 to 16",
            Self::PolygonClockwise => {
                "sole_vertices: clockwise; list them counter-clockwise seen from above"
            }
            Self::PolygonNotConvex => {
                "sole_vertices: not strictly convex (a repeated vertex, three collinear ones, a \
                 reflex vertex or crossing edges)"
            }
            Self::PolygonOriginOutside => {
                "sole_vertices: the sole frame's origin is not strictly inside the polygon"
            }
            Self::Forecast => {
                "forecast: time_constant_s must be 0.0001 to 1 s, horizon_s > 0 and at most \
                 10 s, min_utilization 0 to 1"
            }
        })
    }
}

impl core::error::Error for SoleguardConfigError {}

impl From<ConfigError> for SoleguardConfigError {
    fn from(e: ConfigError) -> Self {
        match e {
            ConfigError::SoleSize => Self::SoleSize,
            ConfigError::Sole(e) => e.into(),
            // The C monitor holds SOLEGUARD_MAX_VERTICES vertices: not reached.
            ConfigError::PolygonCapacity { .. } => Self::PolygonVertexCount,
            ConfigError::Mounting(MountingError::NonFinite) => Self::MountingNonFinite,
            ConfigError::Mounting(MountingError::NegativeMass) => Self::MountingNegativeMass,
            ConfigError::Mounting(MountingError::NotARotation) => Self::MountingNotARotation,
            ConfigError::MountingRange => Self::MountingRange,
            ConfigError::Mu => Self::Mu,
            ConfigError::Contact => Self::Contact,
            ConfigError::Tip => Self::Tip,
            ConfigError::Slip => Self::Slip,
            ConfigError::Debounce => Self::Debounce,
            ConfigError::Sensor => Self::Sensor,
            ConfigError::Forecast => Self::Forecast,
            ConfigError::Table(_) => Self::NoTable,
        }
    }
}

impl From<SoleError> for SoleguardConfigError {
    fn from(e: SoleError) -> Self {
        match e {
            SoleError::NonFinite => Self::SoleNonFinite,
            SoleError::NonPositive => Self::SoleNonPositive,
            SoleError::VertexCount { .. } => Self::PolygonVertexCount,
            SoleError::Clockwise => Self::PolygonClockwise,
            SoleError::RepeatedVertex { .. }
            | SoleError::Collinear { .. }
            | SoleError::NonConvex { .. } => Self::PolygonNotConvex,
            SoleError::OriginOutside => Self::PolygonOriginOutside,
        }
    }
}

impl SoleguardConfig {
    /// The library's default thresholds, debounce and sensor limits; sole unset, `mu` NaN
    /// (both must be set), sensor axes = sole axes at the sole centre, no mass below.
    pub(crate) fn library_default() -> Self {
        let contact = ContactThresholds::default();
        let tip = TipThresholds::default();
        let slip = SlipThresholds::default();
        let debounce = Debounce::default();
        let sensor = SensorRange::default();
        let forecast = ForecastSettings::default();
        Self {
            sole_shape: SoleguardSoleShape::None as u32,
            sole_size: [0.0; 2],
            sole_vertex_count: 0,
            sole_vertices: [[0.0; 2]; SOLEGUARD_MAX_VERTICES],
            mu: f32::NAN,
            mounting: SoleguardMounting::from(Mounting::aligned(0.0)),
            contact: SoleguardContactThresholds {
                fz_enter: contact.fz_enter,
                fz_leave: contact.fz_leave,
                fz_pull: contact.fz_pull,
            },
            tip: SoleguardTipThresholds {
                risk_enter: tip.risk_enter,
                risk_leave: tip.risk_leave,
                tipping_leave: tip.tipping_leave,
            },
            slip: SoleguardSlipThresholds {
                risk_enter: slip.risk_enter,
                risk_leave: slip.risk_leave,
                slipping_enter: slip.slipping_enter,
                slipping_leave: slip.slipping_leave,
            },
            debounce: SoleguardDebounce {
                enter_us: debounce.enter_us,
                leave_us: debounce.leave_us,
                hold_us: debounce.hold_us,
            },
            sensor: SoleguardSensorRange {
                force_max: sensor.force_max,
                moment_max: sensor.moment_max,
                max_gap_us: sensor.max_gap_us,
            },
            forecast: SoleguardForecast {
                time_constant_s: forecast.time_constant_s,
                horizon_s: forecast.horizon_s,
                min_utilization: forecast.min_utilization,
            },
        }
    }

    /// The sole this configuration names, or why it names none.
    pub(crate) fn sole(&self) -> Result<Sole<f32>, SoleguardConfigError> {
        let [a, b] = self.sole_size;
        match self.sole_shape {
            x if x == SoleguardSoleShape::Circle as u32 => Ok(Sole::Circle { r: a }),
            x if x == SoleguardSoleShape::Rectangle as u32 => Ok(Sole::Rectangle { l: a, w: b }),
            x if x == SoleguardSoleShape::Polygon as u32 => {
                let n = self.sole_vertex_count as usize;
                let v = self
                    .sole_vertices
                    .get(..n)
                    .ok_or(SoleguardConfigError::PolygonVertexCount)?;
                Sole::polygon(v).map_err(SoleguardConfigError::from)
            }
            _ => Err(SoleguardConfigError::SoleShape),
        }
    }

    /// The library configuration with `limit` as the slip limit.
    pub(crate) fn config_with<L>(&self, limit: L, sole: Sole<f32>) -> soleguard::Config<L> {
        let m = &self.mounting;
        soleguard::Config {
            limit,
            sole,
            mu: self.mu,
            mounting: Mounting {
                rotation: m.rotation,
                offset: m.offset,
                mass_below: m.mass_below,
                mass_centre: m.mass_centre,
            },
            contact: ContactThresholds {
                fz_enter: self.contact.fz_enter,
                fz_leave: self.contact.fz_leave,
                fz_pull: self.contact.fz_pull,
            },
            tip: TipThresholds {
                risk_enter: self.tip.risk_enter,
                risk_leave: self.tip.risk_leave,
                tipping_leave: self.tip.tipping_leave,
            },
            slip: SlipThresholds {
                risk_enter: self.slip.risk_enter,
                risk_leave: self.slip.risk_leave,
                slipping_enter: self.slip.slipping_enter,
                slipping_leave: self.slip.slipping_leave,
            },
            debounce: Debounce {
                enter_us: self.debounce.enter_us,
                leave_us: self.debounce.leave_us,
                hold_us: self.debounce.hold_us,
            },
            sensor: SensorRange {
                force_max: self.sensor.force_max,
                moment_max: self.sensor.moment_max,
                max_gap_us: self.sensor.max_gap_us,
            },
            forecast: ForecastSettings {
                time_constant_s: self.forecast.time_constant_s,
                horizon_s: self.forecast.horizon_s,
                min_utilization: self.forecast.min_utilization,
            },
        }
    }
}

impl From<Mounting<f32>> for SoleguardMounting {
    fn from(m: Mounting<f32>) -> Self {
        Self {
            rotation: m.rotation,
            offset: m.offset,
            mass_below: m.mass_below,
            mass_centre: m.mass_centre,
        }
    }
}

/// One F/T sensor reading.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SoleguardSample {
    /// Sample time (µs) of a free-running, wrapping counter.
    pub t_us: u32,
    /// Force the leg exerts on the foot, sensor axes (N).
    pub force: [f32; 3],
    /// Moment the leg exerts on the foot, sensor axes, about the sensor origin (N·m).
    pub moment: [f32; 3],
    /// Nonzero when the sensor or its driver flags this reading as saturated / invalid.
    pub saturated: u8,
}

impl From<&SoleguardSample> for Sample {
    fn from(s: &SoleguardSample) -> Self {
        Sample {
            t: s.t_us,
            wrench: Wrench::new(s.force, s.moment),
            saturated: s.saturated != 0,
        }
    }
}

/// The judged state of the supporting foot, without its details.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoleguardStateKind {
    /// `Fz` below the contact threshold: no ZMP, no friction check.
    NoContact = 0,
    /// On the ground, ZMP well inside, friction well within the limit.
    Stable = 1,
    /// The ZMP is close to the sole edge.
    TipRisk = 2,
    /// The ZMP is outside the sole (Eq. 5 violated).
    Tipping = 3,
    /// The friction utilization is high but below 1.
    SlipRisk = 4,
    /// The friction utilization has reached the limit surface; see `slip`.
    Slipping = 5,
    /// The sample could not be judged; see `fault`.
    Fault = 6,
}

/// How a sliding foot moves (`kind == SLIPPING`), else `NONE`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoleguardSlipKind {
    /// Not slipping.
    None = 0,
    /// The foot slides as a whole (the force dominates).
    Translational = 1,
    /// The yaw moment about the ZMP dominates: the foot spins.
    Rotational = 2,
    /// Force and moment together exceed the limit surface.
    Coupled = 3,
}

/// Why a sample could not be judged (`kind == FAULT`), else `NONE`.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SoleguardFault {
    /// No fault.
    None = 0,
    /// A wrench component is NaN or ±inf.
    NonFinite = 1,
    /// The saturated flag is set or a channel is at or beyond its full scale.
    Saturated = 2,
    /// The sample time repeats or goes backwards.
    Timestamp = 3,
    /// More than `max_gap_us` since the previous sample.
    Stale = 4,
    /// `Fz < -fz_pull`: the ground would have to pull the foot.
    Pulling = 5,
    /// The contact keeps switching on and off; reported for every sample until contact has been
    /// steady for `leave_us` (loaded samples keep their numbers).
    Chatter = 6,
}

/// A state with its details.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SoleguardState {
    /// Which state.
    pub kind: SoleguardStateKind,
    /// The kind of slip when `kind == SLIPPING`, else `NONE`.
    pub slip: SoleguardSlipKind,
    /// The fault when `kind == FAULT`, else `NONE`.
    pub fault: SoleguardFault,
}

impl From<State> for SoleguardState {
    fn from(s: State) -> Self {
        let (kind, slip, fault) = match s {
            State::NoContact => (SoleguardStateKind::NoContact, SlipNone, FaultNone),
            State::Stable => (SoleguardStateKind::Stable, SlipNone, FaultNone),
            State::TipRisk => (SoleguardStateKind::TipRisk, SlipNone, FaultNone),
            State::Tipping => (SoleguardStateKind::Tipping, SlipNone, FaultNone),
            State::SlipRisk => (SoleguardStateKind::SlipRisk, SlipNone, FaultNone),
            State::Slipping(k) => (SoleguardStateKind::Slipping, k.into(), FaultNone),
            State::Fault(f) => (SoleguardStateKind::Fault, SlipNone, f.into()),
        };
        Self { kind, slip, fault }
    }
}

use SoleguardFault::None as FaultNone;
use SoleguardSlipKind::None as SlipNone;

impl From<SlipKind> for SoleguardSlipKind {
    fn from(k: SlipKind) -> Self {
        match k {
            SlipKind::Translational => Self::Translational,
            SlipKind::Rotational => Self::Rotational,
            SlipKind::Coupled => Self::Coupled,
        }
    }
}

impl From<Fault> for SoleguardFault {
    fn from(f: Fault) -> Self {
        match f {
            Fault::NonFinite => Self::NonFinite,
            Fault::Saturated => Self::Saturated,
            Fault::Timestamp => Self::Timestamp,
            Fault::Stale => Self::Stale,
            Fault::Pulling => Self::Pulling,
            Fault::Chatter => Self::Chatter,
        }
    }
}

/// The monitor's answer for one sample; never NaN (undefined quantities are 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleguardStatus {
    /// The sample time (µs).
    pub t_us: u32,
    /// The debounced state.
    pub state: SoleguardState,
    /// Ground-reaction force on the foot, sole axes (N; Eqs. 1–2).
    pub force: [f32; 3],
    /// Ground-reaction moment about the sole centre `o`, sole axes (N·m; Eqs. 1–2).
    pub moment: [f32; 3],
    /// Zero-moment point in the sole frame (m; Eq. 4).
    pub zmp: [f32; 2],
    /// Signed distance from the ZMP to the sole edge (m; positive inside, Eq. 5).
    pub tip_margin: f32,
    /// Tip margin normalised to 1 at the centre and 0 on the edge (negative outside).
    pub tip_margin_normalized: f32,
    /// Translational utilization `|F|/(μFz)`.
    pub translational_utilization: f32,
    /// Coupled utilization `u` of `(Fx, Fy, Mz)` against the limit surface; `u ≥ 1` slips.
    pub utilization: f32,
    /// Friction coefficient this sample requires, `u μ`.
    pub mu_required: f32,
    /// 1 when `utilization` came from the friction-limit table; 0 when it is the translational
    /// utilization (ZMP on or beyond the edge, or outside the table's range).
    pub coupled: u8,
    /// 1 when the forecast time to slip is within the horizon (within twice it while the flag is
    /// up) or the slip level is raised (`SLIP_RISK`, `SLIPPING`); 0 otherwise and for a sample
    /// that was not judged.
    pub slip_imminent: u8,
    /// Time until `u` reaches 1 at its current trend (s, 0 once there);
    /// `SOLEGUARD_NO_FORECAST` (-1) when `u` is not rising or the sample was not judged.
    pub time_to_slip_s: f32,
}

/// `SoleguardStatus::time_to_slip_s` when there is no forecast.
pub const SOLEGUARD_NO_FORECAST: f32 = -1.0;

impl From<&Status> for SoleguardStatus {
    fn from(s: &Status) -> Self {
        Self {
            t_us: s.t,
            state: s.state.into(),
            force: s.wrench.force,
            moment: s.wrench.moment,
            zmp: s.zmp,
            tip_margin: s.tip_margin,
            tip_margin_normalized: s.tip_margin_normalized,
            translational_utilization: s.translational_utilization,
            utilization: s.utilization,
            mu_required: s.mu_required,
            coupled: u8::from(s.coupled),
            slip_imminent: u8::from(s.slip_imminent),
            time_to_slip_s: s.time_to_slip.unwrap_or(SOLEGUARD_NO_FORECAST),
        }
    }
}

/// One change of the debounced state (`from != to`), or a slip warning (`from == to`): the
/// sample at `t_us` raised `slip_imminent`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleguardEvent {
    /// Time of the sample that caused the transition (µs).
    pub t_us: u32,
    /// State before.
    pub from: SoleguardState,
    /// State after.
    pub to: SoleguardState,
    /// ZMP of that sample (m; 0 without contact).
    pub zmp: [f32; 2],
    /// Coupled utilization of that sample.
    pub utilization: f32,
    /// Friction coefficient required by that sample.
    pub mu_required: f32,
}

impl From<&Event> for SoleguardEvent {
    fn from(e: &Event) -> Self {
        Self {
            t_us: e.t,
            from: e.from.into(),
            to: e.to.into(),
            zmp: e.zmp,
            utilization: e.utilization,
            mu_required: e.mu_required,
        }
    }
}
