//! The per-sample tip and slip monitor: one [`Monitor::update`] per F/T sample, constant time,
//! no allocation, no panic, `f32` only.
//!
//! Per sample: range check of the raw channels (NaN, ±inf, saturation) → timestamp check →
//! sensor → sole transform (Eqs. 1–2) → contact test on `Fz` (with hysteresis) → ZMP (Eq. 4) →
//! tip margin (Eq. 5) → translational utilization `|F|/(μFz)` → coupled utilization from the
//! [`SlipLimit`] (Sect. 2.4) → debounced tip and slip levels → [`State`], plus an [`Event`] in
//! the queue when the state changed.
//!
//! The debounce is in time ([`Debounce`], µs of sample timestamps), so verdicts do not depend on
//! the sample rate. Evidence survives isolated bad samples: a fault sample (NaN, saturation,
//! repeated time, pull) or a no-contact sample reports its own state but counts neither for nor
//! against a tip or slip level; the evidence is dropped only once such samples cover more than
//! `hold_us`, or at a stale gap (`max_gap_us`). Contact that keeps switching is
//! [`Fault::Chatter`] until it is steady again.

mod chatter;
pub mod config;
mod debounce;
mod events;
pub mod forecast;
mod frame;
mod status;
mod tip;
pub mod yaw;

pub use config::{
    Config, ConfigError, ContactThresholds, Debounce, SensorRange, SlipThresholds, TipThresholds,
};
pub use events::{Event, EventQueue};
pub use forecast::ForecastSettings;
pub use status::{Fault, Sample, SlipKind, State, Status};
pub use yaw::{YawCompensation, YawError, YawModel};

use crate::fastmath;
use crate::model::sole::{MAX_VERTICES, Sole};
use crate::model::wrench::Wrench;
use crate::slip_limit::{SlipLimit, SlipQuery};
use chatter::ChatterWatch;
use debounce::{Debounced, Threshold, Timing, level_at_or_above, level_below};
use forecast::Forecast;
use frame::SensorToSole;
use tip::SoleGeometry;

/// Default capacity of the event queue.
pub const DEFAULT_EVENT_CAPACITY: usize = 8;

/// `s = u_t/u` at or above which a slip is [`SlipKind::Translational`] (`cos 30°`).
pub const TRANSLATIONAL_SHARE: f32 = 0.866_025_4;
/// `s = u_t/u` at or below which a slip is [`SlipKind::Rotational`] (`cos 60°`).
pub const ROTATIONAL_SHARE: f32 = 0.5;
/// A `μ_required` above this from the slip limit is reported as this (keeps `u` finite).
const MAX_MU_REQUIRED: f32 = 1.0e30;

/// The tip and slip monitor of one foot, with the slip limit `L`, an event queue of `Q` entries
/// and room for a polygon sole of up to `V` vertices (12 bytes of RAM each; the default 0 takes
/// rectangles and circles only, see [`PolygonMonitor`]).
#[derive(Clone, Debug)]
pub struct Monitor<L, const Q: usize = DEFAULT_EVENT_CAPACITY, const V: usize = 0> {
    limit: L,
    frame: SensorToSole,
    /// The sole, prepared for the tip test (it also gives [`Monitor::sole`] back).
    geometry: SoleGeometry<V>,
    mu: f32,
    inv_mu: f32,
    /// `-fz_pull` (N).
    fz_pull_limit: f32,
    /// The smallest `Fz` key that is contact, by the previous sample's contact: out of contact
    /// `key(fz_enter) + 1` (contact once above `fz_enter`), in contact `key(fz_leave)` (kept at
    /// or above `fz_leave`).
    contact_keys: [i32; 2],
    /// Tip thresholds as keys: risk enter, risk leave, tipping leave.
    tip_keys: [Threshold; 3],
    /// Slip thresholds as keys: risk enter, slipping enter, risk leave, slipping leave.
    slip_keys: [Threshold; 4],
    debounce: Timing,
    max_gap_us: u32,
    /// Bit patterns of the positive full scales `force_max`, `moment_max`.
    full_scale_bits: [u32; 6],
    last_t: Option<u32>,
    /// Time covered by the samples since the last one that fed the tip/slip evidence (µs,
    /// saturating): faults and no-contact samples, each with its time since the one before.
    unjudged_us: u32,
    in_contact: bool,
    chatter: ChatterWatch,
    tip: Debounced,
    slip: Debounced,
    slip_kind: SlipKind,
    /// Time-to-slip filter on the judged samples' `u`, with their last `slip_imminent`.
    forecast: Forecast,
    state: State,
    events: EventQueue<Q>,
}

/// A monitor that takes every sole, polygons of up to [`MAX_VERTICES`] vertices included
/// (192 bytes more RAM than the default [`Monitor`]).
pub type PolygonMonitor<L, const Q: usize = DEFAULT_EVENT_CAPACITY> = Monitor<L, Q, MAX_VERTICES>;

impl<L: SlipLimit, const Q: usize, const V: usize> Monitor<L, Q, V> {
    /// Validates `config` and builds the monitor, in state [`State::NoContact`] with no history.
    /// A polygon sole of more than `V` vertices is [`ConfigError::PolygonCapacity`].
    pub fn new(config: Config<L>) -> Result<Self, ConfigError> {
        config.validate()?;
        let geometry = SoleGeometry::new(&config.sole).ok_or(ConfigError::PolygonCapacity {
            vertices: config.sole.vertices().map_or(0, <[_]>::len),
            capacity: V,
        })?;
        Ok(Self {
            frame: SensorToSole::new(&config.mounting),
            geometry,
            mu: config.mu,
            inv_mu: 1.0 / config.mu,
            fz_pull_limit: -config.contact.fz_pull,
            contact_keys: [
                Threshold::new(config.contact.fz_enter)
                    .key()
                    .saturating_add(1),
                Threshold::new(config.contact.fz_leave).key(),
            ],
            tip_keys: {
                let t = &config.tip;
                [t.risk_enter, t.risk_leave, t.tipping_leave].map(Threshold::new)
            },
            slip_keys: {
                let s = &config.slip;
                [
                    s.risk_enter,
                    s.slipping_enter,
                    s.risk_leave,
                    s.slipping_leave,
                ]
                .map(Threshold::new)
            },
            debounce: Timing::new(&config.debounce),
            max_gap_us: config.sensor.max_gap_us,
            full_scale_bits: {
                let (f, m) = (config.sensor.force_max, config.sensor.moment_max);
                [f[0], f[1], f[2], m[0], m[1], m[2]].map(f32::to_bits)
            },
            last_t: None,
            unjudged_us: 0,
            in_contact: false,
            chatter: ChatterWatch::default(),
            tip: Debounced::default(),
            slip: Debounced::default(),
            slip_kind: SlipKind::Coupled,
            forecast: Forecast::new(&config.forecast),
            state: State::NoContact,
            events: EventQueue::new(),
            limit: config.limit,
        })
    }

    /// Judges one sample: returns its status and queues an [`Event`] if the state changed.
    ///
    /// `sample.wrench` is what the leg exerts on the foot in sensor axes (the configured
    /// [`Mounting`](crate::Mounting) turns it into the ground reaction in sole axes); `sample.t` is
    /// a wrapping µs timestamp. A level (tip or slip) is raised only once the samples beyond its
    /// threshold cover the debounce time, 3 ms by default:
    ///
    /// ```
    /// use soleguard::{Config, Monitor, Mounting, Sample, Sole, State, Wrench, tables};
    ///
    /// let sole = Sole::rectangle(0.104, 0.0708).unwrap(); // half-length along x, half-width (m)
    /// let limit = tables::shipped_for(sole).unwrap(); // the paper's aspect ratio ships
    /// let mut foot: Monitor<_> =
    ///     Monitor::new(Config::new(limit, sole, 0.6, Mounting::aligned(0.0))).unwrap();
    /// // 176.4 N on the foot, pushed 130 N forward: above μ·Fz = 105.8 N.
    /// let push = |ms: u32, fx: f32| Sample {
    ///     t: ms * 1000,
    ///     wrench: Wrench::new([-fx, 0.0, -176.4], [0.0; 3]),
    ///     saturated: false,
    /// };
    /// assert_eq!(foot.update(push(0, 0.0)).state, State::Stable);
    /// let first = foot.update(push(1, 130.0));
    /// assert!(first.utilization > 1.0);
    /// assert_eq!(first.state, State::Stable); // one sample does not confirm a slip
    /// let states: Vec<State> = (2..8).map(|ms| foot.update(push(ms, 130.0)).state).collect();
    /// assert!(matches!(states.last(), Some(State::Slipping(_))));
    /// // NaN is a fault for that sample, not a panic or a NaN status.
    /// let bad = foot.update(push(8, f32::NAN));
    /// assert!(matches!(bad.state, State::Fault(_)) && bad.utilization == 0.0);
    /// ```
    pub fn update(&mut self, sample: Sample) -> Status {
        let t = sample.t;
        let (time_fault, dt_us) = self.check_time(t);

        // One comparison per channel catches NaN, ±inf and saturation alike.
        if sample.saturated || !self.in_range(&sample.wrench) {
            let reason = if sample.wrench.is_finite() {
                Fault::Saturated
            } else {
                Fault::NonFinite
            };
            return self.fault(Status::empty(t, State::Fault(reason)), dt_us);
        }
        if time_fault == Some(Fault::Timestamp) {
            return self.fault(Status::empty(t, State::Fault(Fault::Timestamp)), dt_us);
        }
        let stale = time_fault == Some(Fault::Stale);
        if stale {
            self.forget_history();
        }

        let wrench = self.frame.ground_reaction(&sample.wrench);
        let fz = wrench.force[2];
        if fz < self.fz_pull_limit {
            let mut status = Status::empty(t, State::Fault(Fault::Pulling));
            status.wrench = wrench;
            return self.fault(status, dt_us);
        }
        // Hysteresis on integer keys (`fz` is finite here, the thresholds positive): one
        // compare with the threshold of the previous contact state.
        let was_in_contact = self.in_contact;
        self.in_contact = debounce::key(fz) >= self.contact_keys[usize::from(was_in_contact)];
        let changed = self.in_contact != was_in_contact;
        // A stale gap or chatter overrides the judged state (the numbers stay valid).
        if !self.in_contact {
            // The tip/slip evidence is held (see `Debounce::hold_us`).
            self.hold_evidence(dt_us);
            let state = if self.chatter.update(t, changed, &self.debounce) {
                State::Fault(Fault::Chatter)
            } else {
                State::NoContact
            };
            let mut status = Status::empty(t, state);
            status.wrench = wrench;
            if stale {
                status.state = State::Fault(Fault::Stale);
            }
            self.transition(&status, false);
            return status;
        }

        let mut status = self.measure(t, wrench);
        self.judge(&mut status, dt_us);
        // The forecast steps over the unjudged samples since the last judged one (no
        // overflow: `unjudged_us ≤ hold_us ≤ 1 s` here, `dt_us ≤ max_gap_us < 2³¹`).
        let outlook = self
            .forecast
            .update(status.utilization, self.unjudged_us.wrapping_add(dt_us));
        status.time_to_slip = outlook.time_to_slip;
        // A raised slip level (`SlipRisk`, `Slipping`) is imminent too: never later than it.
        status.slip_imminent = outlook.slip_imminent | (self.slip.level() != 0);
        let warned = self.forecast.record(status.slip_imminent);
        self.unjudged_us = 0;
        if self.chatter.update(t, changed, &self.debounce) {
            status.state = State::Fault(Fault::Chatter);
        }
        if stale {
            status.state = State::Fault(Fault::Stale);
        }
        self.transition(&status, warned);
        status
    }

    /// The last judged state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Removes and returns the oldest queued event.
    pub fn pop_event(&mut self) -> Option<Event> {
        self.events.pop()
    }

    /// Removes and yields the queued events, oldest first.
    pub fn drain_events(&mut self) -> impl Iterator<Item = Event> + '_ {
        core::iter::from_fn(move || self.events.pop())
    }

    /// Number of queued events.
    pub fn pending_events(&self) -> usize {
        self.events.len()
    }

    /// Events lost because the queue was full when they happened (saturating).
    pub fn dropped_events(&self) -> u32 {
        self.events.dropped()
    }

    /// Forgets the sample history (last time, contact, chatter, debounce evidence), keeping the
    /// queued events; the next sample is judged as the first one.
    pub fn reset(&mut self) {
        self.forget_history();
        self.last_t = None;
    }

    /// The slip limit in use.
    pub fn limit(&self) -> &L {
        &self.limit
    }

    /// The sole (m).
    pub fn sole(&self) -> Sole<f32> {
        self.geometry.sole()
    }

    /// The friction coefficient `μ`.
    pub fn mu(&self) -> f32 {
        self.mu
    }

    /// `Stale` for a gap beyond the limit, `Timestamp` for a repeat or a step back, with the time
    /// since the previous sample (µs; 0 for the first sample and for a fault); remembers `t`.
    fn check_time(&mut self, t: u32) -> (Option<Fault>, u32) {
        let checked = match self.last_t {
            None => (None, 0),
            Some(last) => {
                let dt = t.wrapping_sub(last);
                if dt == 0 || dt >= 1 << 31 {
                    (Some(Fault::Timestamp), 0)
                } else if dt > self.max_gap_us {
                    (Some(Fault::Stale), 0)
                } else {
                    (None, dt)
                }
            }
        };
        self.last_t = Some(t);
        checked
    }

    /// `true` iff every channel is strictly within its full scale (false for NaN and ±inf).
    ///
    /// Compares IEEE bit patterns as integers: for non-negative floats their order is the
    /// numeric order, and `|NaN|`, `inf` have larger patterns than any finite full scale. Both
    /// patterns are below `2³¹`, so `|x| − limit` is negative exactly when the channel is in
    /// range, and the AND of the six differences is negative exactly when all are: no branch
    /// per channel and no FPU compare + status transfer.
    fn in_range(&self, w: &Wrench<f32>) -> bool {
        const ABS: u32 = 0x7fff_ffff;
        let l = &self.full_scale_bits;
        let d = |x: f32, limit: u32| ((x.to_bits() & ABS) as i32).wrapping_sub(limit as i32);
        (d(w.force[0], l[0])
            & d(w.force[1], l[1])
            & d(w.force[2], l[2])
            & d(w.moment[0], l[3])
            & d(w.moment[1], l[4])
            & d(w.moment[2], l[5]))
            < 0
    }

    /// Contact, chatter and the tip/slip evidence start afresh (a stale gap, a reset).
    #[cold]
    fn forget_history(&mut self) {
        self.in_contact = false;
        self.chatter.reset();
        self.drop_evidence();
    }

    /// The tip/slip levels and their evidence start afresh.
    #[cold]
    #[inline(never)]
    fn drop_evidence(&mut self) {
        self.tip.reset();
        self.slip.reset();
        self.forecast.reset();
        self.unjudged_us = 0;
    }

    /// Holds the evidence across a sample `dt_us` after the previous one that cannot be judged,
    /// and drops it once such samples cover more than `hold_us` (dropping twice is harmless).
    #[inline]
    fn hold_evidence(&mut self, dt_us: u32) {
        self.unjudged_us = self.unjudged_us.saturating_add(dt_us);
        if self.unjudged_us > self.debounce.hold_us {
            self.drop_evidence();
        }
    }

    /// A sample that cannot be judged (`dt_us` after the previous one): reported as such, the
    /// history is held (for `hold_us`).
    fn fault(&mut self, status: Status, dt_us: u32) -> Status {
        self.hold_evidence(dt_us);
        self.transition(&status, false);
        status
    }

    /// ZMP, tip margin and utilizations of a contact sample (`Fz ≥ fz_leave > 0`).
    fn measure(&self, t: u32, wrench: Wrench<f32>) -> Status {
        let [fx, fy, fz] = wrench.force;
        let inv_fz = 1.0 / fz;
        let zmp = [-wrench.moment[1] * inv_fz, wrench.moment[0] * inv_fz];
        let (tip_margin, tip_margin_normalized) = self.geometry.tip_margin(zmp);
        let traction = fastmath::sqrt(fx * fx + fy * fy) * inv_fz; // |F|/Fz
        let translational_utilization = traction * self.inv_mu;

        let mut coupled = None;
        // Asked for every ZMP on the sole, its edge included (a table answers conservatively up
        // to the rim); beyond it the state is `Tipping`, judged on the ZMP alone.
        if tip_margin_normalized >= 0.0 {
            let query = SlipQuery {
                zmp,
                force: [fx, fy],
                mz: wrench.moment[2],
                fz,
            };
            // A demand beyond the cap (a yaw moment at a ZMP a hair from the rim, where the
            // limit surface has almost no yaw capacity) saturates at the cap: it is a slip,
            // never a reason to fall back to the translational check.
            if let Some(mu_req) = self.limit.mu_required(&query)
                && mu_req >= 0.0
            {
                coupled = Some(if covered(mu_req) {
                    mu_req
                } else {
                    MAX_MU_REQUIRED
                });
            }
        }
        let (mu_required, is_coupled) = match coupled {
            Some(mu_req) => (mu_req, true),
            None => (traction, false),
        };
        Status {
            t,
            state: self.state,
            wrench,
            zmp,
            tip_margin,
            tip_margin_normalized,
            translational_utilization,
            utilization: mu_required * self.inv_mu,
            mu_required,
            coupled: is_coupled,
            time_to_slip: None,
            slip_imminent: false,
        }
    }

    /// Feeds the debounce filters with a sample `dt_us` after the previous one and sets
    /// `status.state`.
    fn judge(&mut self, status: &mut Status, dt_us: u32) {
        let (
            [tip_enter, tip_leave, tipping_leave],
            [slip_enter, slipping_enter, slip_leave, slipping_leave],
        ) = (self.tip_keys, self.slip_keys);
        let m = status.tip_margin_normalized;
        let u = status.utilization;
        // The leave ("stay") level only matters above level 0 (nothing is below 0), the common
        // case on the ground: skip its compares there.
        let tip_stay = if self.tip.level() > 0 {
            level_below(m, tip_leave, tipping_leave)
        } else {
            0
        };
        self.tip.update(
            level_below(m, tip_enter, Threshold::new(0.0)),
            tip_stay,
            dt_us,
            &self.debounce,
        );
        let slip_stay = if self.slip.level() > 0 {
            level_at_or_above(u, slip_leave, slipping_leave)
        } else {
            0
        };
        let slip_changed = self.slip.update(
            level_at_or_above(u, slip_enter, slipping_enter),
            slip_stay,
            dt_us,
            &self.debounce,
        );
        if slip_changed && self.slip.level() == 2 {
            self.slip_kind = classify_slip(status.translational_utilization, u);
        }
        status.state = match (self.tip.level(), self.slip.level()) {
            (2, _) => State::Tipping,
            (_, 2) => State::Slipping(self.slip_kind),
            (1, _) => State::TipRisk,
            (_, 1) => State::SlipRisk,
            _ => State::Stable,
        };
    }

    /// Queues an event when the state changed, and a slip warning (`from == to`) when `warned`
    /// (a judged sample raised `slip_imminent`).
    fn transition(&mut self, status: &Status, warned: bool) {
        if status.state != self.state {
            self.push_event(status);
            self.state = status.state;
        }
        if warned {
            self.push_event(status);
        }
    }

    /// Queues the event of `status` from the current state.
    fn push_event(&mut self, status: &Status) {
        self.events.push(Event {
            t: status.t,
            from: self.state,
            to: status.state,
            zmp: status.zmp,
            utilization: status.utilization,
            mu_required: status.mu_required,
        });
    }
}

/// `true` iff `0 ≤ μ_required ≤ MAX_MU_REQUIRED` (false for NaN): one unsigned compare of the
/// ordered key (`debounce::key`), since negative floats (sign bit set) and NaN have larger
/// patterns than any non-negative float up to the limit.
#[inline]
fn covered(mu_required: f32) -> bool {
    debounce::key(mu_required) as u32 <= MAX_MU_REQUIRED.to_bits()
}

/// The kind of a slip from the translational `u_t` and coupled `u` utilization (see [`SlipKind`]).
pub fn classify_slip(translational_utilization: f32, utilization: f32) -> SlipKind {
    let (ut, u) = (translational_utilization, utilization);
    if ut >= 1.0 || ut >= TRANSLATIONAL_SHARE * u {
        SlipKind::Translational
    } else if ut <= ROTATIONAL_SHARE * u {
        SlipKind::Rotational
    } else {
        SlipKind::Coupled
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod covered_tests {
    use super::*;

    #[test]
    fn covered_is_the_closed_range_check() {
        for x in [
            -f32::INFINITY,
            -1.0,
            -1e-40,
            -0.0,
            0.0,
            1e-40,
            0.3,
            1.0,
            7.0,
            1.0e30,
            1.1e30,
            f32::MAX,
            f32::INFINITY,
            f32::NAN,
            -f32::NAN,
        ] {
            assert_eq!(covered(x), (0.0..=MAX_MU_REQUIRED).contains(&x), "{x}");
        }
    }
}
