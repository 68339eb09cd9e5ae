//! soleguard tells, for every ankle force/torque sample of a biped robot, whether the supporting
//! foot is about to **tip** (the ZMP leaves the sole) or **slip** — translationally, rotationally
//! about the vertical, and with the force–moment coupling of distributed friction.
//!
//! # What it guarantees
//! - [`Monitor::update`] runs in bounded time, in `f32`, without allocation and without a panic
//!   path (the firmware check in `boards/panic-check` fails to link if one survives), for any
//!   input: NaN, ±∞, saturated channels, repeated or backward timestamps and gaps give a defined
//!   [`State::Fault`], never a NaN in the [`Status`].
//! - The friction test is the exact limit surface of a rigid sole under linearly distributed
//!   normal pressure (clipped to the contact patch when the ZMP leaves the kern), not a
//!   simplified cone or ellipsoid. On the microcontroller it comes from a precomputed
//!   [`LimitTable`] that `build.rs` certifies against the exact [`model`]: at every check point
//!   (a grid four times finer than the table's) the table's utilization is **never below** the
//!   exact one, so the tables may raise a false alarm but do not miss a slip there.
//! - Bad configuration is refused at construction with an error whose `Display` names the field
//!   ([`ConfigError`], [`SoleError`], [`MountingError`], [`LimitTableError`]); all of them
//!   convert into [`ConfigError`], so setup code can use `?`.
//!
//! The repository's `docs/model.md` states the model, its conventions and closed forms;
//! `docs/guarantees.md` the guarantees in full with how each is checked.
//!
//! # Use it
//! Sole → table → configuration → monitor → one [`Monitor::update`] per sample:
//!
//! ```
//! use soleguard::{Config, ConfigError, LimitTable, Monitor, Mounting, Sample, Sole, State, Wrench};
//! use soleguard::{SlipKind, tables};
//!
//! fn main() -> Result<(), ConfigError> {
//!     let sole = Sole::circle(0.12)?; // radius (m); a rectangle is `Sole::rectangle(l, w)?`
//!     let limit = LimitTable::for_sole(&tables::CIRCLE, sole)?; // or `tables::shipped_for(sole)`
//!     // Sensor axes = sole axes, sensor origin 5 cm above the sole centre, nothing below it.
//!     let mut foot: Monitor<_> = Monitor::new(Config::new(limit, sole, 0.6, Mounting::aligned(0.05)))?;
//!
//!     // 1 kHz samples of the wrench the leg exerts on the foot, in sensor axes (N, N·m):
//!     // standing (176.4 N down), then twisting with a 15 N·m yaw moment — above the pure-spin
//!     // limit (2/3)·μ·Fz·R = 8.47 N·m of this sole.
//!     let sample = |ms: u32, yaw: f32| Sample {
//!         t: ms * 1000,
//!         wrench: Wrench::new([0.0, 0.0, -176.4], [0.0, 0.0, -yaw]),
//!         saturated: false,
//!     };
//!     let mut state = State::NoContact;
//!     for ms in 0..20 {
//!         state = foot.update(sample(ms, 0.0)).state;
//!     }
//!     assert_eq!(state, State::Stable);
//!     for ms in 20..40 {
//!         let status = foot.update(sample(ms, 15.0));
//!         match status.state {
//!             State::Slipping(kind) => state = State::Slipping(kind), // stop the step, log, …
//!             State::Tipping | State::TipRisk | State::SlipRisk | State::Stable => {}
//!             State::NoContact | State::Fault(_) => {}
//!         }
//!     }
//!     assert_eq!(state, State::Slipping(SlipKind::Rotational));
//!     // Every state change is also queued as a timestamped event for a slower loop.
//!     for event in foot.drain_events() {
//!         let _ = (event.t, event.from, event.to, event.utilization);
//!     }
//!     Ok(())
//! }
//! ```
//!
//! # Where things are
//! - [`monitor`]: the per-sample [`Monitor`], its [`Config`], [`Status`], [`State`] and
//!   [`Event`]s; [`monitor::yaw`] for swing-foot yaw compensation.
//! - [`tables`]: the shipped certified tables ([`tables::CIRCLE`], [`tables::RECT_PAPER`]) and
//!   [`LimitTable`], which binds one to a sole; [`limit_table`] the table format and lookup
//!   (the generator that builds and certifies tables is the host-side crate `soleguard-gen`);
//!   [`outlines`] the vertices of the shipped polygon tables.
//! - [`model`]: the exact `f64` contact model ([`Contact`]): friction for a centre of rotation,
//!   moment limits, utilization. [`ExactLimit`] answers the same [`SlipLimit`] question as a
//!   table, for host-side checks.
//! - [`calibration`]: raw bridge voltages → sensor wrench, and tare.
//! - [`status_frame`]: the 34-byte frame a board streams per sample.
//! - [`fastmath`]: the `rsqrt`/`sqrt` the table lookup and the monitor use.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod calibration;
pub mod exact_limit;
pub mod monitor;
pub mod outlines;
pub mod slip_limit;
pub mod status_frame;
pub mod tables;

#[doc(inline)]
pub use soleguard_core::{fastmath, limit_table, model};

pub use calibration::{Calibration, CalibrationError, Tare};
pub use exact_limit::ExactLimit;
pub use model::contact::{
    Contact, ContactError, CorFriction, FrictionWrench, PressureLaw, Spin, YawLimits,
};
pub use model::real::Real;
pub use model::sole::{Polygon, Sole, SoleError};
pub use model::wrench::{Mounting, MountingError, Wrench};
pub use monitor::{
    Config, ConfigError, Event, Fault, Monitor, PolygonMonitor, Sample, SlipKind, State, Status,
};
pub use slip_limit::{SlipLimit, SlipQuery};
pub use status_frame::{FrameError, StatusFrame};
pub use tables::{LimitTable, LimitTableError};

/// The README's Rust snippets, compiled and run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
