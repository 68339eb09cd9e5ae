//! `--out-mcap`: the replay as an MCAP recording Foxglove opens, streamed row by row. JSON
//! messages on JSON-schema channels ([`TOPICS`]): the wrench as read, the monitor's status, the
//! exact-limit monitor's (with tables), the exact model's verdict, and the state changes; a
//! channel is declared with its first message, so the file lists only the channels it has
//! messages on. Log and publish times are the sample times in nanoseconds on the recording's
//! own clock ([`McapOut::starting_at`]: a bag's epoch time; times before 0 s are written as 0).

use super::ReplayOptions;
use super::run::{ExactState, Row, RowSink};
use serde_json::json;
use soleguard::Status;
use std::collections::BTreeMap;
use std::io::{BufWriter, Seek, Write};

/// The topics written and their JSON schemas' titles.
pub const TOPICS: [(&str, &str); 5] = [
    ("/soleguard/input", "soleguard.Input"),
    ("/soleguard/monitor", "soleguard.MonitorStatus"),
    ("/soleguard/exact_limit_monitor", "soleguard.MonitorStatus"),
    ("/soleguard/exact", "soleguard.ExactVerdict"),
    ("/soleguard/events", "soleguard.Event"),
];

fn vector3() -> serde_json::Value {
    json!({"type": "object", "properties": {
        "x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}})
}

fn time() -> serde_json::Value {
    json!({"type": "object", "properties": {
        "sec": {"type": "integer"}, "nsec": {"type": "integer"}}})
}

/// The JSON schema of a topic (by its index in [`TOPICS`]).
fn schema(k: usize) -> serde_json::Value {
    let point = json!({"type": "object", "properties": {
        "x": {"type": "number"}, "y": {"type": "number"}}});
    let status = json!({
        "timestamp": time(),
        "state": {"type": "string"},
        "utilization": {"type": "number"},
        "mu_required": {"type": "number"},
        "translational_utilization": {"type": "number"},
        "zmp_m": point,
        "tip_margin_m": {"type": "number"},
        "coupled": {"type": "boolean"},
        "time_to_slip_s": {"type": ["number", "null"]},
        "slip_imminent": {"type": "boolean"},
        "ground_force_n": vector3(),
        "ground_moment_nm": vector3(),
    });
    let props = match k {
        0 => json!({"timestamp": time(), "force_n": vector3(), "moment_nm": vector3()}),
        1 | 2 => status,
        3 => json!({
            "timestamp": time(),
            "state": {"type": "string"},
            "utilization": {"type": ["number", "null"]},
            "mu_required": {"type": ["number", "null"]},
            "translational_utilization": {"type": ["number", "null"]},
            "zmp_m": {"type": ["object", "null"]},
            "tip_margin_m": {"type": ["number", "null"]},
        }),
        _ => json!({
            "timestamp": time(),
            "source": {"type": "string"},
            "from": {"type": "string"},
            "to": {"type": "string"},
            "utilization": {"type": "number"},
        }),
    };
    json!({"title": TOPICS[k].1, "type": "object", "properties": props})
}

/// Writes `--out-mcap`.
pub struct McapOut<'a, W: Write + Seek> {
    writer: mcap::Writer<BufWriter<W>>,
    channels: [Option<u16>; 5],
    start_ns: u64,
    options: &'a ReplayOptions,
    sequence: u32,
    prev_monitor: Option<soleguard::State>,
    prev_exact: Option<ExactState>,
    name: String,
}

impl<'a, W: Write + Seek> McapOut<'a, W> {
    /// Starts the recording in `out` (`name` names it in errors); zstd-compressed chunks.
    pub fn new(out: W, options: &'a ReplayOptions, name: &str) -> Result<Self, String> {
        let err = |e: mcap::McapError| format!("{name}: {e}");
        let writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .profile("")
            .create(BufWriter::new(out))
            .map_err(err)?;
        Ok(McapOut {
            writer,
            channels: [None; 5],
            start_ns: 0,
            options,
            sequence: 0,
            prev_monitor: None,
            prev_exact: None,
            name: name.to_string(),
        })
    }

    /// Log times from `start_ns` (the first sample's time on the recording's clock, ns).
    pub fn starting_at(mut self, start_ns: u64) -> Self {
        self.start_ns = start_ns;
        self
    }

    /// The channel of topic `k`, declared (with its schema) on its first message.
    fn channel(&mut self, k: usize) -> Result<u16, String> {
        if let Some(id) = self.channels[k] {
            return Ok(id);
        }
        let err = |e: mcap::McapError| format!("{}: {e}", self.name);
        let (topic, title) = TOPICS[k];
        let s = serde_json::to_vec(&schema(k)).map_err(|e| e.to_string())?;
        let schema = self
            .writer
            .add_schema(title, "jsonschema", &s)
            .map_err(err)?;
        let id = self
            .writer
            .add_channel(schema, topic, "json", &BTreeMap::new())
            .map_err(err)?;
        self.channels[k] = Some(id);
        Ok(id)
    }

    fn put(&mut self, k: usize, t_ns: u64, v: &serde_json::Value) -> Result<(), String> {
        let data = serde_json::to_vec(v).map_err(|e| e.to_string())?;
        let header = mcap::records::MessageHeader {
            channel_id: self.channel(k)?,
            sequence: self.sequence,
            log_time: t_ns,
            publish_time: t_ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, &data)
            .map_err(|e| format!("{}: {e}", self.name))
    }

    /// Writes the summary and index and closes the file.
    pub fn finish(mut self) -> Result<(), String> {
        self.writer
            .finish()
            .map(drop)
            .map_err(|e| format!("{}: {e}", self.name))
    }
}

/// A monitor status as JSON; its `f32` numbers as the `f64` they widen to, so they read back as
/// the `--samples` file's.
fn status_json(stamp: &serde_json::Value, s: &Status) -> serde_json::Value {
    let v = |a: [f32; 3]| json!({"x": a[0] as f64, "y": a[1] as f64, "z": a[2] as f64});
    json!({
        "timestamp": stamp,
        "state": format!("{:?}", s.state),
        "utilization": s.utilization as f64,
        "mu_required": s.mu_required as f64,
        "translational_utilization": s.translational_utilization as f64,
        "zmp_m": {"x": s.zmp[0] as f64, "y": s.zmp[1] as f64},
        "tip_margin_m": s.tip_margin as f64,
        "coupled": s.coupled,
        "time_to_slip_s": s.time_to_slip.map(f64::from),
        "slip_imminent": s.slip_imminent,
        "ground_force_n": v(s.wrench.force),
        "ground_moment_nm": v(s.wrench.moment),
    })
}

impl<W: Write + Seek> RowSink for McapOut<'_, W> {
    fn row(&mut self, row: &Row) -> Result<(), String> {
        let r = &row.record;
        let t_ns = self
            .start_ns
            .saturating_add((r.t * 1e9).round().max(0.0) as u64);
        let stamp = json!({"sec": t_ns / 1_000_000_000, "nsec": t_ns % 1_000_000_000});
        let (f, m) = (row.input.force, row.input.moment);
        self.put(
            0,
            t_ns,
            &json!({"timestamp": stamp, "force_n": {"x": f[0], "y": f[1], "z": f[2]},
                    "moment_nm": {"x": m[0], "y": m[1], "z": m[2]}}),
        )?;
        if let Some(s) = &row.monitor {
            self.put(1, t_ns, &status_json(&stamp, s))?;
            if self.prev_monitor != Some(s.state) {
                let from = self
                    .prev_monitor
                    .map(|p| format!("{p:?}"))
                    .unwrap_or_default();
                let event = json!({"timestamp": stamp, "source": "monitor", "from": from,
                                   "to": format!("{:?}", s.state), "utilization": s.utilization as f64});
                self.put(4, t_ns, &event)?;
                self.prev_monitor = Some(s.state);
            }
        }
        if let Some(s) = &row.exact_monitor {
            self.put(2, t_ns, &status_json(&stamp, s))?;
        }
        let sole = self.options.sole;
        self.put(
            3,
            t_ns,
            &json!({
                "timestamp": stamp,
                "state": format!("{:?}", r.exact),
                "utilization": r.u,
                "mu_required": r.u.map(|u| u * self.options.mu),
                "translational_utilization": r.u_translational,
                "zmp_m": r.zmp.map(|p| json!({"x": p[0], "y": p[1]})),
                "tip_margin_m": r.zmp.map(|p| sole.tip_margin(p)),
            }),
        )?;
        if self.prev_exact != Some(r.exact) && r.exact != ExactState::NotJudged {
            let from = self
                .prev_exact
                .map(|p| format!("{p:?}"))
                .unwrap_or_default();
            let u = r.u.or(r.u_translational).unwrap_or(0.0);
            let event = json!({"timestamp": stamp, "source": "exact", "from": from,
                               "to": format!("{:?}", r.exact), "utilization": u});
            self.put(4, t_ns, &event)?;
            self.prev_exact = Some(r.exact);
        }
        Ok(())
    }
}
