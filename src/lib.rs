//! soleguard: tells, for every ankle force/torque sample of a biped robot, whether the supporting
//! foot is about to tip over (ZMP leaves the sole) or slip — translationally, rotationally about
//! the vertical, and with the force–moment coupling of distributed friction.
//!
//! The [`model`] is the exact `f64` contact model of the paper; `build.rs` compiles the same
//! source to precompute friction-limit tables that the per-sample monitor interpolates in `f32`.
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod calibration;
pub mod exact_limit;
pub mod limit_table;
pub mod model;
pub mod monitor;
pub mod slip_limit;
pub mod status_frame;
pub mod tables;

pub use calibration::{Calibration, CalibrationError, Tare};
pub use exact_limit::ExactLimit;
pub use model::contact::{
    Contact, ContactError, CorFriction, FrictionWrench, Limits, PressureLaw, Spin,
};
pub use model::real::Real;
pub use model::sole::{Sole, SoleError};
pub use model::wrench::{Mounting, MountingError, Wrench};
pub use monitor::{Config, ConfigError, Event, Fault, Monitor, Sample, SlipKind, State, Status};
pub use slip_limit::{SlipLimit, SlipQuery};
pub use status_frame::{FrameError, StatusFrame};
pub use tables::{LimitTable, LimitTableError};
