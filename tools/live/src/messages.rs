//! The channels `soleguard-live` serves and records, their messages and JSON schemas.
//!
//! | topic | schema | encoding | one message per |
//! | --- | --- | --- | --- |
//! | [`STATUS_TOPIC`] | `soleguard.Status` | JSON | good frame |
//! | [`TRANSITIONS_TOPIC`] | `soleguard.Transition` | JSON | change of state between consecutive frames |
//! | [`LINK_TOPIC`] | `soleguard.LinkHealth` | JSON | health period (4 Hz by default) and link event |
//! | [`LINK_EVENTS_TOPIC`] | `foxglove.Log` | JSON | link event (Foxglove's Log panel shows them) |
//! | [`SCENE_TOPIC`] | `foxglove.SceneUpdate` | protobuf | scene period, with `--sole`: the sole outline and the ZMP |

use serde::{Deserialize, Serialize};
use serde_json::json;
use soleguard::status_frame::{Flags, StatusFrame, state_code};

/// Topic of the decoded frames.
pub const STATUS_TOPIC: &str = "/soleguard/status";
/// Topic of the state transitions.
pub const TRANSITIONS_TOPIC: &str = "/soleguard/transitions";
/// Topic of the link's health.
pub const LINK_TOPIC: &str = "/soleguard/link";
/// Topic of the link events.
pub const LINK_EVENTS_TOPIC: &str = "/soleguard/link_events";
/// Topic of the 3D scene (sole outline, ZMP).
pub const SCENE_TOPIC: &str = "/soleguard/scene";

/// The name of a state code (`unknown` for a code the frame format does not define).
pub fn state_name(code: u8) -> &'static str {
    match code {
        state_code::NO_CONTACT => "no_contact",
        state_code::STABLE => "stable",
        state_code::TIP_RISK => "tip_risk",
        state_code::TIPPING => "tipping",
        state_code::SLIP_RISK => "slip_risk",
        state_code::SLIPPING_TRANSLATIONAL => "slipping_translational",
        state_code::SLIPPING_ROTATIONAL => "slipping_rotational",
        state_code::SLIPPING_COUPLED => "slipping_coupled",
        state_code::FAULT_NON_FINITE => "fault_non_finite",
        state_code::FAULT_SATURATED => "fault_saturated",
        state_code::FAULT_TIMESTAMP => "fault_timestamp",
        state_code::FAULT_STALE => "fault_stale",
        state_code::FAULT_PULLING => "fault_pulling",
        state_code::FAULT_CHATTER => "fault_chatter",
        state_code::FAULT_SENSOR => "fault_sensor",
        _ => "unknown",
    }
}

/// One decoded status frame ([`STATUS_TOPIC`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StatusMsg {
    /// Messages on this topic before this one (gaps: the server dropped messages for a slow
    /// client).
    pub seq: u64,
    /// Sample time on the board (µs, wrapping).
    pub time_us: u32,
    /// State code (`docs/status-frame.md`).
    pub state: u8,
    /// Its name, e.g. `slipping_rotational`.
    pub state_name: String,
    /// The flags byte.
    pub flags: u8,
    /// Flag bit 0: in contact.
    pub contact: bool,
    /// Flag bit 1: `u` from the coupled limit surface.
    pub coupled: bool,
    /// Flag bit 2: tared.
    pub tared: bool,
    /// Flag bit 3: the sensor could not be read.
    pub sensor_fault: bool,
    /// Flag bit 4: a channel saturated.
    pub saturated: bool,
    /// Flag bit 5: slip imminent.
    pub slip_imminent: bool,
    /// ZMP x in the sole frame (m).
    pub zmp_x: f32,
    /// ZMP y in the sole frame (m).
    pub zmp_y: f32,
    /// Utilization (`≥ 1` slips).
    pub u: f32,
    /// Friction coefficient the sample requires.
    pub mu_required: f32,
    /// Signed ZMP-to-edge distance (m, positive inside).
    pub tip_margin: f32,
    /// Forecast time to slip (s); −1 without a forecast.
    pub time_to_slip: f32,
}

impl StatusMsg {
    /// The message of `frame`, the `seq`-th on its topic.
    pub fn new(seq: u64, f: &StatusFrame) -> Self {
        let bit = |b: u8| f.flags & b != 0;
        Self {
            seq,
            time_us: f.time_us,
            state: f.state,
            state_name: state_name(f.state).to_owned(),
            flags: f.flags,
            contact: bit(Flags::CONTACT),
            coupled: bit(Flags::COUPLED),
            tared: bit(Flags::TARED),
            sensor_fault: bit(Flags::SENSOR_FAULT),
            saturated: bit(Flags::SATURATED),
            slip_imminent: bit(Flags::SLIP_IMMINENT),
            zmp_x: f.zmp[0],
            zmp_y: f.zmp[1],
            u: f.utilization,
            mu_required: f.mu_required,
            tip_margin: f.tip_margin,
            time_to_slip: f.time_to_slip,
        }
    }
}

/// A change of state between two consecutive frames ([`TRANSITIONS_TOPIC`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransitionMsg {
    /// `seq` of the status message with the new state.
    pub seq: u64,
    /// Sample time of the frame with the new state (µs).
    pub time_us: u32,
    /// State code before.
    pub from: u8,
    /// State code after.
    pub to: u8,
    /// Name of the state before.
    pub from_name: String,
    /// Name of the state after.
    pub to_name: String,
    /// Frames missing between the two (0: the transition is exact to the sample).
    pub missing_before: u64,
    /// ZMP x (m) at the new state.
    pub zmp_x: f32,
    /// ZMP y (m).
    pub zmp_y: f32,
    /// Utilization.
    pub u: f32,
    /// Required friction coefficient.
    pub mu_required: f32,
    /// Tip margin (m).
    pub tip_margin: f32,
}

/// The link's health ([`LINK_TOPIC`]); also the summary `soleguard-live` prints when it ends.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LinkHealth {
    /// Seconds since `soleguard-live` started.
    pub uptime_s: f64,
    /// The source, e.g. `tcp 127.0.0.1:4000` or `serial /dev/ttyACM0 @ 921600`.
    pub source: String,
    /// Connected to the source now.
    pub connected: bool,
    /// Connections made to the source (a reconnection after a reset or unplug adds one).
    pub connections: u64,
    /// Good frames since start.
    pub frames: u64,
    /// Good frames per second over the last health period.
    pub frame_rate_hz: f64,
    /// Bytes received since start.
    pub bytes: u64,
    /// Frames whose 34 bytes failed the CRC.
    pub crc_errors: u64,
    /// Frames cut short (by the next frame or the end of the link).
    pub truncated: u64,
    /// Bytes not part of a good frame.
    pub skipped_bytes: u64,
    /// Frames missing from the sample-time sequence.
    pub dropped: u64,
    /// Frames at or before the newest sample time seen.
    pub out_of_order: u64,
    /// Sample time went back: the board restarted.
    pub resets: u64,
    /// Times the link went quiet for longer than the stall limit while connected, after frames
    /// had come on that connection.
    pub stalls: u64,
    /// Sample period (µs), given or learnt; 0 while unknown.
    pub period_us: u32,
    /// Foxglove clients connected now.
    pub ws_clients: u64,
    /// Times the SDK reported a client too slow for the stream (its oldest queued messages
    /// dropped; reported at most every 30 s).
    pub ws_slow: u64,
    /// Link events so far.
    pub events: u64,
}

/// What a link event is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// Connected to the source.
    Connected,
    /// The source could not be reached (logged once per outage).
    Unreachable,
    /// The connection ended (closed by the board, port gone).
    Disconnected,
    /// Connected for the stall limit and no valid frame yet (wrong port or baud rate, the
    /// board not streaming); once per connection, not counted as a stall.
    Silent,
    /// No frame for the stall limit while connected, after frames had come.
    Stalled,
    /// Frames again after a stall.
    Resumed,
    /// The sample time went back: the board restarted.
    Reset,
    /// A Foxglove client connected.
    ClientConnected,
    /// A Foxglove client disconnected (closed, or vanished and timed out by the OS).
    ClientDisconnected,
    /// The SDK dropped queued messages of a slow client.
    ClientSlow,
}

impl EventKind {
    /// Short name, the Log message's `name` after `soleguard-live/`.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Connected => "connected",
            EventKind::Unreachable => "unreachable",
            EventKind::Disconnected => "disconnected",
            EventKind::Silent => "silent",
            EventKind::Stalled => "stalled",
            EventKind::Resumed => "resumed",
            EventKind::Reset => "reset",
            EventKind::ClientConnected => "client_connected",
            EventKind::ClientDisconnected => "client_disconnected",
            EventKind::ClientSlow => "client_slow",
        }
    }

    /// `foxglove.Log` level: 2 info, 3 warning.
    pub fn level(self) -> u8 {
        match self {
            EventKind::Connected
            | EventKind::Resumed
            | EventKind::ClientConnected
            | EventKind::ClientDisconnected => 2,
            EventKind::Unreachable
            | EventKind::Disconnected
            | EventKind::Silent
            | EventKind::Stalled
            | EventKind::Reset
            | EventKind::ClientSlow => 3,
        }
    }
}

/// `foxglove.Log`'s timestamp.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LogTime {
    /// Seconds since the epoch.
    pub sec: u32,
    /// Nanoseconds.
    pub nsec: u32,
}

/// A link event as a `foxglove.Log` message ([`LINK_EVENTS_TOPIC`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinkEventMsg {
    /// When it happened.
    pub timestamp: LogTime,
    /// 2 info, 3 warning.
    pub level: u8,
    /// What happened.
    pub message: String,
    /// `soleguard-live/<kind>` ([`EventKind::name`]).
    pub name: String,
    /// Unused (`foxglove.Log` field).
    pub file: String,
    /// Unused (`foxglove.Log` field).
    pub line: u32,
}

impl LinkEventMsg {
    /// The message of an event at `unix_ns`.
    pub fn new(kind: EventKind, message: String, unix_ns: u64) -> Self {
        Self {
            timestamp: LogTime {
                sec: (unix_ns / 1_000_000_000) as u32,
                nsec: (unix_ns % 1_000_000_000) as u32,
            },
            level: kind.level(),
            message,
            name: format!("soleguard-live/{}", kind.name()),
            file: String::new(),
            line: 0,
        }
    }
}

fn number() -> serde_json::Value {
    json!({"type": "number"})
}
fn integer() -> serde_json::Value {
    json!({"type": "integer"})
}
fn boolean() -> serde_json::Value {
    json!({"type": "boolean"})
}
fn string() -> serde_json::Value {
    json!({"type": "string"})
}

/// JSON schema of [`StatusMsg`].
pub fn status_schema() -> serde_json::Value {
    json!({
        "title": "soleguard.Status",
        "description": "One status frame of the ankle board (docs/status-frame.md)",
        "type": "object",
        "properties": {
            "seq": integer(), "time_us": integer(), "state": integer(),
            "state_name": string(), "flags": integer(),
            "contact": boolean(), "coupled": boolean(), "tared": boolean(),
            "sensor_fault": boolean(), "saturated": boolean(), "slip_imminent": boolean(),
            "zmp_x": number(), "zmp_y": number(), "u": number(), "mu_required": number(),
            "tip_margin": number(), "time_to_slip": number()
        }
    })
}

/// JSON schema of [`TransitionMsg`].
pub fn transition_schema() -> serde_json::Value {
    json!({
        "title": "soleguard.Transition",
        "description": "A change of the monitor's state between two consecutive frames",
        "type": "object",
        "properties": {
            "seq": integer(), "time_us": integer(), "from": integer(), "to": integer(),
            "from_name": string(), "to_name": string(), "missing_before": integer(),
            "zmp_x": number(), "zmp_y": number(), "u": number(), "mu_required": number(),
            "tip_margin": number()
        }
    })
}

/// JSON schema of [`LinkHealth`].
pub fn link_schema() -> serde_json::Value {
    json!({
        "title": "soleguard.LinkHealth",
        "description": "Health of the status-frame link: rates, errors, losses",
        "type": "object",
        "properties": {
            "uptime_s": number(), "source": string(), "connected": boolean(),
            "connections": integer(), "frames": integer(), "frame_rate_hz": number(),
            "bytes": integer(), "crc_errors": integer(), "truncated": integer(),
            "skipped_bytes": integer(), "dropped": integer(), "out_of_order": integer(),
            "resets": integer(), "stalls": integer(), "period_us": integer(),
            "ws_clients": integer(), "ws_slow": integer(), "events": integer()
        }
    })
}

/// JSON schema of `foxglove.Log` ([`LinkEventMsg`]).
pub fn log_schema() -> serde_json::Value {
    json!({
        "title": "foxglove.Log",
        "description": "A log message",
        "type": "object",
        "properties": {
            "timestamp": {
                "type": "object",
                "properties": {"sec": integer(), "nsec": integer()}
            },
            "level": {"type": "integer", "minimum": 0, "maximum": 5},
            "message": string(), "name": string(), "file": string(),
            "line": {"type": "integer", "minimum": 0}
        }
    })
}
