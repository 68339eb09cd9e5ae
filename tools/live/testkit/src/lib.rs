//! Shared by `soleguard-live`'s end-to-end tests and its benchmark (a dev-dependency of both): a
//! `soleguard-live` process, a board that writes frames over TCP, and a WebSocket client speaking
//! Foxglove's protocol as the SDK serves it (subprotocol `foxglove.sdk.v1`: `serverInfo`,
//! `advertise`, `subscribe`, binary message data `0x01 | subscription id u32 | log time u64 |
//! payload`), written against the wire format, not the SDK's own protocol code. It knows nothing
//! of `soleguard-live`'s own types (the tests' `tests/common` adds what does), so the tool is not
//! a dependency of its own test kit.

use std::collections::HashMap;
use std::io::{BufRead, BufReader, Read};
use std::net::{TcpListener, TcpStream};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use serde_json::Value;
use soleguard::status_frame::{STATUS_FRAME_LEN, StatusFrame, encode};
use tungstenite::client::IntoClientRequest;
use tungstenite::http::HeaderValue;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

/// Nanoseconds since the Unix epoch.
pub fn unix_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

/// A small deterministic generator (xorshift64*).
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in `0..n`.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
    /// Uniform in `[lo, hi)`.
    pub fn f32_in(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next_u64() >> 40) as f32 / (1u64 << 24) as f32)
    }
}

/// A plausible frame at `time_us` in `state`.
pub fn make_frame(rng: &mut Rng, time_us: u32, state: u8) -> StatusFrame {
    StatusFrame {
        time_us,
        state,
        flags: (rng.below(64)) as u8,
        zmp: [rng.f32_in(-0.1, 0.1), rng.f32_in(-0.07, 0.07)],
        utilization: rng.f32_in(0.0, 1.5),
        mu_required: rng.f32_in(0.0, 0.9),
        tip_margin: rng.f32_in(-0.02, 0.07),
        time_to_slip: if rng.below(2) == 0 {
            -1.0
        } else {
            rng.f32_in(0.0, 0.5)
        },
    }
}

/// The bytes of `f`.
pub fn bytes(f: &StatusFrame) -> [u8; STATUS_FRAME_LEN] {
    let mut b = [0; STATUS_FRAME_LEN];
    encode(f, &mut b);
    b
}

/// A running `soleguard-live`.
pub struct LiveProcess {
    pub child: Child,
    pub ws_port: u16,
    /// Its stderr lines after the port line.
    pub stderr: Receiver<String>,
}

impl LiveProcess {
    /// Starts the `soleguard-live` binary `exe` (a test's `env!("CARGO_BIN_EXE_soleguard-live")`)
    /// with `args` (which should include `--ws 127.0.0.1:0`) and waits for its WebSocket port.
    pub fn start(exe: &str, args: &[&str]) -> Self {
        let mut child = Command::new(exe)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start soleguard-live");
        let stderr = child.stderr.take().expect("stderr");
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if std::env::var_os("SOLEGUARD_LIVE_TEST_VERBOSE").is_some() {
                    eprintln!("[live] {line}");
                }
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let deadline = Instant::now() + Duration::from_secs(30);
        let ws_port = loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let line = rx
                .recv_timeout(left)
                .expect("soleguard-live printed no WebSocket address");
            if let Some(rest) = line.split("ws://127.0.0.1:").nth(1) {
                let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
                break digits.parse().expect("port");
            }
        };
        Self {
            child,
            ws_port,
            stderr: rx,
        }
    }

    /// Waits for the process to end (at most `timeout`) and returns its summary (stdout JSON).
    pub fn finish(mut self, timeout: Duration) -> Value {
        let deadline = Instant::now() + timeout;
        loop {
            if let Some(status) = self.child.try_wait().expect("wait") {
                assert!(status.success(), "soleguard-live failed: {status}");
                break;
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("soleguard-live did not stop within {timeout:?}");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let mut out = String::new();
        self.child
            .stdout
            .take()
            .expect("stdout")
            .read_to_string(&mut out)
            .expect("read stdout");
        serde_json::from_str(out.trim()).expect("summary JSON")
    }
}

/// A board (a TCP listener on a free port) and the `soleguard-live` binary `exe` reading it at
/// `rate` Hz (`--tcp`, `--ws 127.0.0.1:0`, `--rate`), with `extra` options.
pub fn start_on_board(exe: &str, rate: &str, extra: &[&str]) -> (TcpListener, LiveProcess) {
    let board = TcpListener::bind("127.0.0.1:0").expect("board listener");
    let addr = board.local_addr().expect("address").to_string();
    let mut args = vec!["--tcp", &addr, "--ws", "127.0.0.1:0", "--rate", rate];
    args.extend_from_slice(extra);
    let live = LiveProcess::start(exe, &args);
    (board, live)
}

impl Drop for LiveProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A channel the server advertised.
#[derive(Clone, Debug)]
pub struct Advertised {
    pub id: u64,
    pub topic: String,
    pub encoding: String,
    pub schema_name: String,
    pub schema_encoding: String,
    pub schema: String,
}

/// One message received.
#[derive(Debug)]
pub enum Received {
    /// Message data on a subscribed topic.
    Data {
        topic: String,
        log_time: u64,
        recv_ns: u64,
        payload: Vec<u8>,
    },
    /// Another text message (`serverInfo`, `advertise`, `status`, …), parsed.
    Text(Value),
    /// The server closed the connection.
    Closed,
}

/// A Foxglove WebSocket client.
pub struct FoxgloveClient {
    ws: WebSocket<MaybeTlsStream<TcpStream>>,
    pub channels: HashMap<String, Advertised>,
    /// The `serverInfo` message, once received.
    pub server_info: Option<Value>,
    subscriptions: HashMap<u32, String>,
    next_sub: u32,
}

impl FoxgloveClient {
    /// Connects offering subprotocol `foxglove.sdk.v1` and checks the server accepted it.
    pub fn connect(port: u16) -> Self {
        let mut req = format!("ws://127.0.0.1:{port}")
            .into_client_request()
            .expect("request");
        req.headers_mut().insert(
            "sec-websocket-protocol",
            HeaderValue::from_static("foxglove.sdk.v1"),
        );
        let (mut ws, resp) = tungstenite::connect(req).expect("WebSocket handshake");
        assert_eq!(
            resp.headers()
                .get("sec-websocket-protocol")
                .and_then(|v| v.to_str().ok()),
            Some("foxglove.sdk.v1"),
            "the server must accept subprotocol foxglove.sdk.v1"
        );
        if let MaybeTlsStream::Plain(s) = ws.get_mut() {
            s.set_read_timeout(Some(Duration::from_millis(200)))
                .expect("timeout");
        }
        Self {
            ws,
            channels: HashMap::new(),
            server_info: None,
            subscriptions: HashMap::new(),
            next_sub: 1,
        }
    }

    /// The next message, or `None` after `timeout` without one.
    pub fn recv(&mut self, timeout: Duration) -> Option<Received> {
        let deadline = Instant::now() + timeout;
        loop {
            match self.ws.read() {
                Ok(Message::Binary(b)) => {
                    let recv_ns = unix_ns();
                    assert!(b.len() >= 13, "message data too short: {} bytes", b.len());
                    assert_eq!(b[0], 0x01, "binary opcode 1 (message data)");
                    let sub = u32::from_le_bytes(b[1..5].try_into().expect("4 bytes"));
                    let log_time = u64::from_le_bytes(b[5..13].try_into().expect("8 bytes"));
                    let topic = self
                        .subscriptions
                        .get(&sub)
                        .unwrap_or_else(|| panic!("data for unknown subscription {sub}"))
                        .clone();
                    return Some(Received::Data {
                        topic,
                        log_time,
                        recv_ns,
                        payload: b[13..].to_vec(),
                    });
                }
                Ok(Message::Text(t)) => {
                    let v: Value = serde_json::from_str(t.as_str()).expect("text is JSON");
                    if v["op"] == "serverInfo" {
                        self.server_info = Some(v.clone());
                    }
                    if v["op"] == "advertise" {
                        for c in v["channels"].as_array().expect("channels") {
                            let a = Advertised {
                                id: c["id"].as_u64().expect("id"),
                                topic: c["topic"].as_str().expect("topic").into(),
                                encoding: c["encoding"].as_str().expect("encoding").into(),
                                schema_name: c["schemaName"].as_str().unwrap_or("").into(),
                                schema_encoding: c["schemaEncoding"].as_str().unwrap_or("").into(),
                                schema: c["schema"].as_str().unwrap_or("").into(),
                            };
                            self.channels.insert(a.topic.clone(), a);
                        }
                    }
                    return Some(Received::Text(v));
                }
                Ok(Message::Close(_)) => return Some(Received::Closed),
                Ok(_) => {}
                Err(tungstenite::Error::Io(e))
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    if Instant::now() >= deadline {
                        return None;
                    }
                }
                Err(
                    tungstenite::Error::ConnectionClosed
                    | tungstenite::Error::AlreadyClosed
                    | tungstenite::Error::Protocol(_),
                ) => return Some(Received::Closed),
                Err(e) => panic!("WebSocket read: {e}"),
            }
        }
    }

    /// Reads until `topics` are all advertised.
    pub fn wait_advertised(&mut self, topics: &[&str]) {
        let deadline = Instant::now() + Duration::from_secs(10);
        while !topics.iter().all(|t| self.channels.contains_key(*t)) {
            assert!(Instant::now() < deadline, "not advertised: {topics:?}");
            self.recv(Duration::from_millis(200));
        }
    }

    /// Subscribes to `topics` (advertised) in one `subscribe` message.
    pub fn subscribe(&mut self, topics: &[&str]) {
        let mut subs = Vec::new();
        for t in topics {
            let id = self.next_sub;
            self.next_sub += 1;
            let ch = self.channels.get(*t).expect("advertised");
            subs.push(serde_json::json!({"id": id, "channelId": ch.id}));
            self.subscriptions.insert(id, (*t).to_owned());
        }
        let msg = serde_json::json!({"op": "subscribe", "subscriptions": subs});
        self.ws
            .send(Message::Text(msg.to_string().into()))
            .expect("send subscribe");
    }

    /// Reads until a message on `topic` arrives (the subscription is in effect).
    pub fn wait_for(&mut self, topic: &str, timeout: Duration) -> Value {
        let deadline = Instant::now() + timeout;
        loop {
            assert!(Instant::now() < deadline, "no message on {topic}");
            if let Some(Received::Data {
                topic: t, payload, ..
            }) = self.recv(Duration::from_millis(200))
                && t == topic
            {
                return serde_json::from_slice(&payload).expect("JSON payload");
            }
        }
    }

    /// Closes the connection.
    pub fn close(mut self) {
        let _ = self.ws.close(None);
        let _ = self.ws.flush();
    }

    /// The raw stream (to stop reading it, for the slow-client test).
    pub fn into_inner(self) -> WebSocket<MaybeTlsStream<TcpStream>> {
        self.ws
    }
}
