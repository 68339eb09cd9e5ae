//! The live loop: reads the source, decodes, tracks the sequence and the link, and logs every
//! message on the Foxglove channels (the WebSocket server and the MCAP recording are both sinks
//! of one SDK context, so they carry the same channels and messages).
//!
//! One thread does the reading and the logging; the SDK's WebSocket tasks deliver each message
//! from a per-client queue ([`Options::ws_backlog`] messages; when a client cannot keep up its
//! oldest messages are dropped, never the stream's reading). Memory is flat: the decoder holds at
//! most one partial frame, everything else is fixed-size or per client.

use std::io::Write as _;
use std::net::TcpListener;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use foxglove::messages::{
    Color, LinePrimitive, Point3, Pose, Quaternion, SceneEntity, SceneUpdate, SpherePrimitive,
    Vector3, line_primitive,
};
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Channel, Context, PartialMetadata, RawChannel, Schema};
use soleguard::Sole;
use soleguard::status_frame::{StatusFrame, state_code};

use crate::decoder::Decoder;
use crate::messages::{
    EventKind, LINK_EVENTS_TOPIC, LINK_TOPIC, LinkEventMsg, LinkHealth, SCENE_TOPIC, STATUS_TOPIC,
    StatusMsg, TRANSITIONS_TOPIC, TransitionMsg, link_schema, log_schema, state_name,
    status_schema, transition_schema,
};
use crate::sequence::{Order, Sequence};
use crate::source::{Link, ReadOutcome, SourceSpec};

/// What `soleguard-live` does.
#[derive(Clone, Debug)]
pub struct Options {
    /// Where the frames come from.
    pub source: SourceSpec,
    /// `HOST:PORT` of the Foxglove WebSocket server (port 0: any free one); `None`: no server.
    pub ws: Option<String>,
    /// MCAP file recording the same channels.
    pub out_mcap: Option<PathBuf>,
    /// The board's sample rate (Hz); `None`: learnt from the frames.
    pub rate_hz: Option<f64>,
    /// No frame for this long while connected is a stall.
    pub stall: Duration,
    /// Period of the link-health messages.
    pub health_period: Duration,
    /// Wait between attempts to (re)open the source.
    pub retry: Duration,
    /// Stop after this many good frames.
    pub max_frames: Option<u64>,
    /// Stop after this long.
    pub duration: Option<Duration>,
    /// Stop when the link ends instead of reconnecting.
    pub exit_on_eof: bool,
    /// The sole, for the 3D scene (outline and ZMP); `None`: no scene channel.
    pub sole: Option<Sole>,
    /// Messages queued per WebSocket client before its oldest are dropped.
    pub ws_backlog: usize,
    /// Period of the scene messages.
    pub scene_period: Duration,
}

impl Options {
    /// Defaults for `source`: WebSocket on `127.0.0.1:8765` (where the Foxglove app looks),
    /// stall after 500 ms, health at 4 Hz, retry every 500 ms, backlog 16 384 (2 s at 8 kHz),
    /// scene at 30 Hz.
    pub fn new(source: SourceSpec) -> Self {
        Self {
            source,
            ws: Some("127.0.0.1:8765".into()),
            out_mcap: None,
            rate_hz: None,
            stall: Duration::from_millis(500),
            health_period: Duration::from_millis(250),
            retry: Duration::from_millis(500),
            max_frames: None,
            duration: None,
            exit_on_eof: false,
            sole: None,
            ws_backlog: 16_384,
            scene_period: Duration::from_millis(33),
        }
    }
}

/// Why `soleguard-live` could not run.
#[derive(Debug)]
pub enum LiveError {
    /// `--ws` is not `HOST:PORT`.
    WsAddress(String),
    /// The WebSocket server did not start (port taken, …).
    WsStart(String, String),
    /// The MCAP file could not be created.
    Mcap(PathBuf, String),
    /// An SDK channel could not be made.
    Channel(String, String),
    /// Closing the MCAP file failed.
    McapClose(PathBuf, String),
}

impl std::fmt::Display for LiveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LiveError::WsAddress(a) => {
                write!(f, "--ws {a}: expected HOST:PORT, e.g. 127.0.0.1:8765")
            }
            LiveError::WsStart(a, e) => write!(f, "WebSocket server on {a}: {e}"),
            LiveError::Mcap(p, e) => write!(f, "--out-mcap {}: {e}", p.display()),
            LiveError::Channel(t, e) => write!(f, "channel {t}: {e}"),
            LiveError::McapClose(p, e) => write!(f, "closing {}: {e}", p.display()),
        }
    }
}

impl std::error::Error for LiveError {}

/// Nanoseconds since the Unix epoch now.
pub fn unix_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

/// A link event on its way to the live loop (from the SDK's tasks or its log).
pub type EventSender = Sender<(EventKind, String)>;

/// The SDK's client callbacks, as link events.
struct Listener {
    tx: Mutex<EventSender>,
}

impl Listener {
    fn send(&self, kind: EventKind, message: String) {
        if let Ok(tx) = self.tx.lock() {
            let _ = tx.send((kind, message));
        }
    }
}

impl ServerListener for Listener {
    fn on_client_connect(&self) {
        self.send(
            EventKind::ClientConnected,
            "a Foxglove client connected".into(),
        );
    }
    fn on_client_disconnect(&self) {
        self.send(
            EventKind::ClientDisconnected,
            "a Foxglove client disconnected".into(),
        );
    }
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        tracing::debug!("client {:?} subscribed to {}", client.id(), channel.topic());
    }
}

/// `HOST:PORT` split (the port may be 0).
fn host_port(a: &str) -> Result<(String, u16), LiveError> {
    let (h, p) = a
        .rsplit_once(':')
        .ok_or_else(|| LiveError::WsAddress(a.into()))?;
    let port = p.parse().map_err(|_| LiveError::WsAddress(a.into()))?;
    let host = h.trim_start_matches('[').trim_end_matches(']');
    if host.is_empty() {
        return Err(LiveError::WsAddress(a.into()));
    }
    Ok((host.into(), port))
}

fn json_channel(
    ctx: &Arc<Context>,
    topic: &str,
    schema_name: &str,
    schema: serde_json::Value,
) -> Result<Arc<RawChannel>, LiveError> {
    ctx.channel_builder(topic)
        .message_encoding("json")
        .schema(Schema::new(
            schema_name,
            "jsonschema",
            serde_json::to_vec(&schema).unwrap_or_default(),
        ))
        .build_raw()
        .map_err(|e| LiveError::Channel(topic.into(), e.to_string()))
}

/// The sole's outline (m), closed by the line loop.
fn outline(sole: &Sole) -> Vec<[f64; 2]> {
    match sole {
        Sole::Circle { r } => (0..64)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 64.0;
                [r * a.cos(), r * a.sin()]
            })
            .collect(),
        Sole::Rectangle { l, w } => vec![[-l, -w], [*l, -w], [*l, *w], [-l, *w]],
        Sole::Polygon(_) => sole.vertices().map(<[_]>::to_vec).unwrap_or_default(),
    }
}

/// Colour of a state in the scene.
fn state_color(code: u8) -> Color {
    let (r, g, b) = match code {
        state_code::STABLE => (0.1, 0.8, 0.2),
        state_code::TIP_RISK | state_code::SLIP_RISK => (1.0, 0.75, 0.0),
        state_code::TIPPING
        | state_code::SLIPPING_TRANSLATIONAL
        | state_code::SLIPPING_ROTATIONAL
        | state_code::SLIPPING_COUPLED => (0.9, 0.1, 0.1),
        state_code::NO_CONTACT => (0.6, 0.6, 0.6),
        _ => (0.6, 0.1, 0.8),
    };
    Color { r, g, b, a: 1.0 }
}

fn pose(x: f64, y: f64) -> Option<Pose> {
    Some(Pose {
        position: Some(Vector3 { x, y, z: 0.0 }),
        orientation: Some(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }),
    })
}

/// The scene: the sole outline and the ZMP of `f`, coloured by its state.
fn scene(outline: &[[f64; 2]], f: &StatusFrame) -> SceneUpdate {
    let points = outline
        .iter()
        .map(|[x, y]| Point3 {
            x: *x,
            y: *y,
            z: 0.0,
        })
        .collect();
    let sole = LinePrimitive {
        r#type: line_primitive::Type::LineLoop as i32,
        pose: pose(0.0, 0.0),
        thickness: 0.003,
        scale_invariant: false,
        points,
        color: Some(Color {
            r: 0.8,
            g: 0.8,
            b: 0.8,
            a: 1.0,
        }),
        colors: Vec::new(),
        indices: Vec::new(),
    };
    let mut entity = SceneEntity {
        frame_id: "sole".into(),
        id: "foot".into(),
        frame_locked: true,
        lines: vec![sole],
        ..Default::default()
    };
    if f.flags & soleguard::status_frame::Flags::CONTACT != 0 {
        entity.spheres.push(SpherePrimitive {
            pose: pose(f64::from(f.zmp[0]), f64::from(f.zmp[1])),
            size: Some(Vector3 {
                x: 0.012,
                y: 0.012,
                z: 0.012,
            }),
            color: Some(state_color(f.state)),
        });
    }
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![entity],
    }
}

/// The channels.
struct Channels {
    status: Arc<RawChannel>,
    transitions: Arc<RawChannel>,
    link: Arc<RawChannel>,
    events: Arc<RawChannel>,
    scene: Option<Channel<SceneUpdate>>,
}

/// The loop's state.
struct Live<'a> {
    opts: &'a Options,
    ch: Channels,
    start: Instant,
    decoder: Decoder,
    sequence: Sequence,
    health: LinkHealth,
    connected_at: Instant,
    last_frame_at: Option<Instant>,
    stalled_since: Option<Instant>,
    prev_state: Option<u8>,
    status_seq: u64,
    window_start: Instant,
    window_frames: u64,
    json: Vec<u8>,
    outline: Option<Vec<[f64; 2]>>,
    last_scene: Instant,
    server: Option<foxglove::WebSocketServerHandle>,
}

impl Live<'_> {
    fn log_json(&mut self, which: fn(&Channels) -> &Arc<RawChannel>, v: &impl serde::Serialize) {
        self.log_json_at(which, v, unix_ns());
    }

    fn log_json_at(
        &mut self,
        which: fn(&Channels) -> &Arc<RawChannel>,
        v: &impl serde::Serialize,
        log_time: u64,
    ) {
        self.json.clear();
        if serde_json::to_writer(&mut self.json, v).is_ok() {
            which(&self.ch).log_with_meta(
                &self.json,
                PartialMetadata {
                    log_time: Some(log_time),
                },
            );
        }
    }

    /// The health now (counters from the decoder and the sequence).
    fn snapshot(&mut self) -> LinkHealth {
        let d = self.decoder.counts();
        let s = self.sequence.counts();
        let h = &mut self.health;
        h.uptime_s = self.start.elapsed().as_secs_f64();
        h.frames = d.frames;
        h.bytes = d.bytes;
        h.crc_errors = d.crc_errors;
        h.truncated = d.truncated;
        h.skipped_bytes = d.skipped_bytes;
        h.dropped = s.dropped;
        h.out_of_order = s.out_of_order;
        h.resets = s.resets;
        h.period_us = self.sequence.period_us().unwrap_or(0);
        h.ws_clients = self.server.as_ref().map_or(0, |s| s.client_count() as u64);
        h.clone()
    }

    fn publish_health(&mut self) {
        let now = Instant::now();
        let dt = now.duration_since(self.window_start).as_secs_f64();
        if dt > 0.0 {
            self.health.frame_rate_hz = self.window_frames as f64 / dt;
        }
        self.window_start = now;
        self.window_frames = 0;
        let h = self.snapshot();
        self.log_json(|c| &c.link, &h);
    }

    fn event(&mut self, kind: EventKind, message: String) {
        self.health.events += 1;
        match kind {
            EventKind::ClientSlow => self.health.ws_slow += 1,
            EventKind::Stalled => self.health.stalls += 1,
            _ => {}
        }
        // Not eprintln!: a closed stderr must not end the stream.
        let _ = writeln!(
            std::io::stderr(),
            "soleguard-live: {}: {message}",
            kind.name()
        );
        let msg = LinkEventMsg::new(kind, message, unix_ns());
        self.log_json(|c| &c.events, &msg);
        self.publish_health();
    }

    fn frame(&mut self, f: StatusFrame, arrival_ns: u64, now: Instant) {
        let order = self.sequence.push(f.time_us);
        if let Some(since) = self.stalled_since.take() {
            let ms = now.duration_since(since).as_millis();
            self.event(
                EventKind::Resumed,
                format!("frames again after {ms} ms without"),
            );
        }
        self.last_frame_at = Some(now);
        self.window_frames += 1;
        let missing = match order {
            Order::Next { missing } => missing,
            Order::Late => 0,
            Order::Reset { from } => {
                self.event(
                    EventKind::Reset,
                    format!(
                        "sample time went back from {from} us to {} us: the board restarted",
                        f.time_us
                    ),
                );
                0
            }
        };
        let msg = StatusMsg::new(self.status_seq, &f);
        self.log_json_at(|c| &c.status, &msg, arrival_ns);
        if order != Order::Late {
            if let Some(prev) = self.prev_state
                && prev != f.state
            {
                let t = TransitionMsg {
                    seq: self.status_seq,
                    time_us: f.time_us,
                    from: prev,
                    to: f.state,
                    from_name: state_name(prev).into(),
                    to_name: state_name(f.state).into(),
                    missing_before: missing,
                    zmp_x: f.zmp[0],
                    zmp_y: f.zmp[1],
                    u: f.utilization,
                    mu_required: f.mu_required,
                    tip_margin: f.tip_margin,
                };
                self.log_json_at(|c| &c.transitions, &t, arrival_ns);
            }
            self.prev_state = Some(f.state);
        }
        self.status_seq += 1;
        if let (Some(outline), Some(ch)) = (&self.outline, &self.ch.scene)
            && now.duration_since(self.last_scene) >= self.opts.scene_period
        {
            ch.log_with_meta(
                &scene(outline, &f),
                PartialMetadata {
                    log_time: Some(arrival_ns),
                },
            );
            self.last_scene = now;
        }
    }
}

/// Runs until `stop` is set or a stop condition of `opts` is met; returns the final health.
/// `on_ready` gets the WebSocket server's port once it listens (`None` without a server).
pub fn run(
    opts: &Options,
    stop: &AtomicBool,
    events: (EventSender, Receiver<(EventKind, String)>),
    on_ready: impl FnOnce(Option<u16>),
) -> Result<LinkHealth, LiveError> {
    let (tx, rx) = events;
    let ctx = Context::new();
    let ch = Channels {
        status: json_channel(&ctx, STATUS_TOPIC, "soleguard.Status", status_schema())?,
        transitions: json_channel(
            &ctx,
            TRANSITIONS_TOPIC,
            "soleguard.Transition",
            transition_schema(),
        )?,
        link: json_channel(&ctx, LINK_TOPIC, "soleguard.LinkHealth", link_schema())?,
        events: json_channel(&ctx, LINK_EVENTS_TOPIC, "foxglove.Log", log_schema())?,
        scene: opts
            .sole
            .as_ref()
            .map(|_| ctx.channel_builder(SCENE_TOPIC).build::<SceneUpdate>()),
    };
    let mcap = match &opts.out_mcap {
        Some(p) => Some(
            ctx.mcap_writer()
                .create_new_buffered_file(p)
                .map_err(|e| LiveError::Mcap(p.clone(), e.to_string()))?,
        ),
        None => None,
    };
    let server = match &opts.ws {
        Some(a) => {
            let (host, port) = host_port(a)?;
            // The SDK binds with SO_REUSEADDR semantics of its own; try the port first so a
            // taken port is a clear error here.
            if port != 0 {
                TcpListener::bind((host.as_str(), port))
                    .map_err(|e| LiveError::WsStart(a.clone(), e.to_string()))?;
            }
            let listener = Arc::new(Listener {
                tx: Mutex::new(tx.clone()),
            });
            Some(
                ctx.websocket_server()
                    .bind(host, port)
                    .name("soleguard-live")
                    .message_backlog_size(opts.ws_backlog)
                    .listener(listener)
                    .start_blocking()
                    .map_err(|e| LiveError::WsStart(a.clone(), e.to_string()))?,
            )
        }
        None => None,
    };
    if let Some(s) = &server {
        // Before any client can connect (`on_ready` announces the port): every connection the
        // SDK accepts inherits the listener's TCP_NODELAY (`nodelay.rs`; the SDK has no option).
        if let Err(e) = crate::nodelay::set_on_listener(s.port()) {
            let _ = writeln!(
                std::io::stderr(),
                "soleguard-live: warning: TCP_NODELAY not set on the WebSocket listener ({e}): \
                 messages to clients may wait for Nagle's algorithm"
            );
        }
    }
    on_ready(server.as_ref().map(|s| s.port()));

    let start = Instant::now();
    let mut live = Live {
        opts,
        ch,
        start,
        decoder: Decoder::new(),
        sequence: Sequence::new(
            opts.rate_hz
                .filter(|r| *r > 0.0)
                .map(|r| (1e6 / r).round() as u32),
        ),
        health: LinkHealth {
            source: opts.source.to_string(),
            ..LinkHealth::default()
        },
        connected_at: start,
        last_frame_at: None,
        stalled_since: None,
        prev_state: None,
        status_seq: 0,
        window_start: start,
        window_frames: 0,
        json: Vec::with_capacity(1024),
        outline: opts.sole.as_ref().map(outline),
        last_scene: start,
        server,
    };
    let mut link: Option<Link> = None;
    let mut next_open = start;
    let mut unreachable_reported = false;
    let mut silent_reported = false;
    let mut next_health = start;
    let mut buf = vec![0u8; 64 * 1024];
    let mut frames: Vec<StatusFrame> = Vec::with_capacity(buf.len() / 34 + 1);
    loop {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let now = Instant::now();
        if opts
            .duration
            .is_some_and(|d| now.duration_since(start) >= d)
        {
            break;
        }
        if opts
            .max_frames
            .is_some_and(|m| live.decoder.counts().frames >= m)
        {
            break;
        }
        while let Ok((kind, message)) = rx.try_recv() {
            live.event(kind, message);
        }
        match &mut link {
            None if now >= next_open => match opts.source.open() {
                Ok(l) => {
                    link = Some(l);
                    unreachable_reported = false;
                    live.health.connections += 1;
                    live.health.connected = true;
                    live.connected_at = Instant::now();
                    live.last_frame_at = None;
                    live.stalled_since = None;
                    silent_reported = false;
                    let m = format!("connected to {}", opts.source);
                    live.event(EventKind::Connected, m);
                }
                Err(e) => {
                    if !unreachable_reported {
                        let m = format!(
                            "cannot open {}: {e}; retrying every {} ms",
                            opts.source,
                            opts.retry.as_millis()
                        );
                        live.event(EventKind::Unreachable, m);
                        unreachable_reported = true;
                    }
                    next_open = Instant::now() + opts.retry;
                }
            },
            None => std::thread::sleep((next_open - now).min(Duration::from_millis(10))),
            Some(l) => match l.read(&mut buf) {
                ReadOutcome::Bytes(n) => {
                    let arrival_ns = unix_ns();
                    let at = Instant::now();
                    frames.clear();
                    live.decoder.push(&buf[..n], |f| frames.push(f));
                    for f in frames.drain(..) {
                        live.frame(f, arrival_ns, at);
                    }
                }
                ReadOutcome::Idle => {}
                ReadOutcome::Ended(reason) => {
                    link = None;
                    live.decoder.end_of_link();
                    live.health.connected = false;
                    live.stalled_since = None;
                    next_open = Instant::now() + opts.retry;
                    let m = format!("{}: {reason}", opts.source);
                    live.event(EventKind::Disconnected, m);
                    if opts.exit_on_eof {
                        break;
                    }
                }
            },
        }
        let now = Instant::now();
        if link.is_some() && live.stalled_since.is_none() {
            match live.last_frame_at {
                Some(since) if now.duration_since(since) >= opts.stall => {
                    live.stalled_since = Some(since);
                    let m = format!(
                        "no valid frame for {} ms (connected; the board stopped, the cable \
                         is loose, or only noise arrives)",
                        opts.stall.as_millis()
                    );
                    live.event(EventKind::Stalled, m);
                }
                None if !silent_reported && now.duration_since(live.connected_at) >= opts.stall => {
                    silent_reported = true;
                    let d = live.decoder.counts();
                    let m = format!(
                        "connected {} ms ago and no valid frame yet ({} bytes received; wrong \
                         port or baud rate, or the board is not streaming?)",
                        opts.stall.as_millis(),
                        d.bytes
                    );
                    live.event(EventKind::Silent, m);
                }
                _ => {}
            }
        }
        if now >= next_health {
            live.publish_health();
            next_health = (next_health + opts.health_period).max(now);
        }
    }
    while let Ok((kind, message)) = rx.try_recv() {
        live.event(kind, message);
    }
    live.publish_health();
    let summary = live.snapshot();
    if let (Some(m), Some(p)) = (mcap, &opts.out_mcap) {
        m.close()
            .map_err(|e| LiveError::McapClose(p.clone(), e.to_string()))?;
    }
    if let Some(s) = live.server.take() {
        // Stopping closes each connection without sending what is still queued for it: give
        // connected clients a moment to receive the last messages first.
        if s.client_count() > 0 {
            std::thread::sleep(Duration::from_millis(300));
        }
        s.stop().wait_blocking();
    }
    Ok(summary)
}
