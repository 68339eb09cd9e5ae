//! Shared by the end-to-end tests: the test kit (`soleguard-live-testkit`, also the benchmark's)
//! with this package's binary, and what needs `soleguard-live`'s own message types.
#![allow(dead_code)]

use std::net::TcpListener;
use std::time::Duration;

use soleguard::status_frame::StatusFrame;
use soleguard_live::messages::{
    LINK_EVENTS_TOPIC, LINK_TOPIC, LinkEventMsg, LinkHealth, STATUS_TOPIC, StatusMsg,
    TRANSITIONS_TOPIC, TransitionMsg,
};
pub use soleguard_live_testkit::*;

/// The binary under test.
pub const LIVE: &str = env!("CARGO_BIN_EXE_soleguard-live");

/// A board (a TCP listener on a free port) and `soleguard-live` reading it at `rate` Hz
/// (`--tcp`, `--ws 127.0.0.1:0`, `--rate`), with `extra` options.
pub fn start_on_board(rate: &str, extra: &[&str]) -> (TcpListener, LiveProcess) {
    soleguard_live_testkit::start_on_board(LIVE, rate, extra)
}

/// The topics `soleguard-live` always serves.
pub const ALL: [&str; 4] = [
    STATUS_TOPIC,
    TRANSITIONS_TOPIC,
    LINK_TOPIC,
    LINK_EVENTS_TOPIC,
];

/// Status message `seq` equals the message of frame `want`, floats bit for bit.
pub fn assert_status_matches(got: &StatusMsg, want: &StatusFrame, seq: u64) {
    assert_eq!(got.seq, seq);
    let w = StatusMsg::new(seq, want);
    // Floats cross as JSON numbers (shortest round-trip text): compared bit for bit.
    assert_eq!(got, &w, "status message {seq}");
    for (a, b) in [
        (got.zmp_x, want.zmp[0]),
        (got.zmp_y, want.zmp[1]),
        (got.u, want.utilization),
        (got.mu_required, want.mu_required),
        (got.tip_margin, want.tip_margin),
        (got.time_to_slip, want.time_to_slip),
    ] {
        assert_eq!(a.to_bits(), b.to_bits(), "message {seq}");
    }
}

/// Status, transitions, link health and link events as received.
#[derive(Default)]
pub struct Got {
    pub status: Vec<StatusMsg>,
    pub transitions: Vec<TransitionMsg>,
    pub link: Vec<LinkHealth>,
    pub events: Vec<LinkEventMsg>,
    /// `(topic, payload)` of every message, in order.
    pub all: Vec<(String, Vec<u8>)>,
}

impl Got {
    pub fn take(&mut self, r: Received) -> bool {
        match r {
            Received::Data { topic, payload, .. } => {
                match topic.as_str() {
                    STATUS_TOPIC => self.status.push(serde_json::from_slice(&payload).unwrap()),
                    TRANSITIONS_TOPIC => self
                        .transitions
                        .push(serde_json::from_slice(&payload).unwrap()),
                    LINK_TOPIC => self.link.push(serde_json::from_slice(&payload).unwrap()),
                    LINK_EVENTS_TOPIC => {
                        self.events.push(serde_json::from_slice(&payload).unwrap())
                    }
                    t => panic!("unexpected topic {t}"),
                }
                self.all.push((topic, payload));
                true
            }
            Received::Text(_) => true,
            Received::Closed => false,
        }
    }
    pub fn event_names(&self) -> Vec<&str> {
        self.events.iter().map(|e| e.name.as_str()).collect()
    }
}

/// A client connected to `live`, subscribed to [`ALL`], with the subscriptions in effect.
pub fn connect_client(live: &LiveProcess) -> FoxgloveClient {
    let mut c = FoxgloveClient::connect(live.ws_port);
    c.wait_advertised(&ALL);
    let info = c.server_info.as_ref().expect("serverInfo before advertise");
    assert_eq!(info["name"], "soleguard-live");
    for t in ALL {
        let ch = &c.channels[t];
        assert_eq!(ch.encoding, "json", "{t}");
        assert_eq!(ch.schema_encoding, "jsonschema", "{t}");
        let schema: serde_json::Value = serde_json::from_str(&ch.schema).expect("schema JSON");
        assert_eq!(schema["type"], "object", "{t}");
        assert_eq!(schema["title"], ch.schema_name.as_str(), "{t}");
    }
    c.subscribe(&ALL);
    // The link health is published four times a second: once one arrives, all four
    // subscriptions (made in one message) are in effect.
    c.wait_for(LINK_TOPIC, Duration::from_secs(10));
    c
}
