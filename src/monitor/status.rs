//! What goes into the monitor per sample (`Sample`) and what comes out (`Status`, `State`).

use crate::model::wrench::Wrench;

/// One F/T sensor reading.
///
/// `t` is the sample time in microseconds from any origin, as a free-running `u32` counter:
/// it may wrap (every 71.6 min); the monitor compares times with wrapping arithmetic, so a step
/// of `1..2³¹` µs is forward, `0` is a repeat and anything else is backwards.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Sample {
    /// Sample time (µs), wrapping.
    pub t: u32,
    /// The wrench the leg exerts on the foot, in sensor axes about the sensor origin (N, N·m).
    pub wrench: Wrench<f32>,
    /// The sensor (or its driver) flags this reading as saturated / invalid.
    pub saturated: bool,
}

/// How a sliding foot moves, decided when `Slipping` is entered from the sample that confirmed it.
///
/// With `u_t = |F|/(μFz)` the translational and `u` the coupled utilization, `s = u_t/u ∈ [0, 1]`
/// is where the load points on the limit surface: `1` on the pure-translation rim (CoR at
/// infinity), `0` at pure spin (`F = 0`, moment about the ZMP only).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum SlipKind {
    /// `u_t ≥ 1` (the force alone exceeds `μFz`) or `s ≥ √3/2`: the foot slides as a whole.
    Translational,
    /// `s ≤ 1/2`: the yaw moment about the ZMP dominates; the foot spins near the ZMP.
    Rotational,
    /// In between: force and moment together exceed the limit surface.
    Coupled,
}

/// Why a sample could not be judged (or, for `Stale` and `Chatter`, why its verdict cannot be
/// trusted). The tip/slip evidence is held across fault samples (they count neither for nor
/// against) for at most `Debounce::hold_us`; only `Stale` restarts it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Fault {
    /// A wrench component is NaN or ±inf.
    NonFinite,
    /// The sample's `saturated` flag is set or a channel is at or beyond its full scale.
    Saturated,
    /// The sample time is not after the previous sample's (repeated or backwards); the next
    /// sample is timed from this one, so a reset clock costs one sample.
    Timestamp,
    /// More than `max_gap_us` since the previous sample; this sample's numbers are valid but
    /// start a fresh history.
    Stale,
    /// `Fz < -fz_pull`: the ground would have to pull the foot (wrong mounting or sensor offset).
    Pulling,
    /// The contact keeps switching on and off (see `monitor::chatter`): reported for every
    /// sample, loaded or not, until contact has been steady for `Debounce::leave_us`. Loaded
    /// samples keep their (valid) numbers and still feed the tip/slip evidence, so the verdict
    /// is right as soon as the chatter ends.
    Chatter,
}

/// The judged state of the supporting foot.
///
/// Precedence when tip and slip levels are both raised: `Tipping`, `Slipping`, `TipRisk`,
/// `SlipRisk`, `Stable`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum State {
    /// `Fz` below the contact threshold (or slightly negative): no ZMP, no friction check.
    NoContact,
    /// On the ground, ZMP well inside, friction well within the limit.
    Stable,
    /// The ZMP is close to the sole edge (Eq. 5 margin below its threshold).
    TipRisk,
    /// The ZMP is outside the sole: the foot rotates about an edge (Eq. 5 violated).
    Tipping,
    /// The friction utilization is high but below 1.
    SlipRisk,
    /// The friction utilization has reached the limit surface (Sect. 2.4).
    Slipping(SlipKind),
    /// The sample could not be judged.
    Fault(Fault),
}

impl State {
    /// `true` for the states in which the foot is on the ground and was judged.
    pub fn in_contact(self) -> bool {
        !matches!(self, State::NoContact | State::Fault(_))
    }
}

/// The monitor's answer for one sample. Never NaN: quantities that are undefined for the sample
/// (no contact, a fault) are `0`, and `wrench` is zero when the input was not finite.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Status {
    /// The sample time (µs).
    pub t: u32,
    /// The debounced state.
    pub state: State,
    /// Ground-reaction wrench on the foot, sole axes, about the sole centre `o` (N, N·m; Eqs. 1–2).
    pub wrench: Wrench<f32>,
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
    /// `true` when `utilization` came from the slip limit; `false` when the ZMP was on or
    /// outside the sole edge or beyond the limit's range, and `utilization` is the translational
    /// utilization, a lower bound of the coupled one.
    pub coupled: bool,
    /// Time until `u` reaches 1 at its current trend (s; 0 once there), from the level-and-trend
    /// filter of `monitor::forecast`; `None` when `u` is not rising or the sample was not judged.
    pub time_to_slip: Option<f32>,
    /// `time_to_slip` is within the configured horizon, or within twice it while the flag is
    /// already up (with the filtered `u` at least `ForecastSettings::min_utilization`), or the
    /// slip level is raised (`SlipRisk`, `Slipping`); `false` for a sample that was not judged.
    pub slip_imminent: bool,
}

impl Status {
    /// The status for a sample without judged contact: all quantities zero.
    pub const fn empty(t: u32, state: State) -> Self {
        Self {
            t,
            state,
            wrench: Wrench::new([0.0; 3], [0.0; 3]),
            zmp: [0.0; 2],
            tip_margin: 0.0,
            tip_margin_normalized: 0.0,
            translational_utilization: 0.0,
            utilization: 0.0,
            mu_required: 0.0,
            coupled: false,
            time_to_slip: None,
            slip_imminent: false,
        }
    }

    /// `true` iff no float in the status is NaN or infinite.
    pub fn is_finite(&self) -> bool {
        self.wrench.is_finite()
            && [
                self.zmp[0],
                self.zmp[1],
                self.tip_margin,
                self.tip_margin_normalized,
                self.translational_utilization,
                self.utilization,
                self.mu_required,
                self.time_to_slip.unwrap_or(0.0),
            ]
            .iter()
            .all(|x| x.is_finite())
    }
}
