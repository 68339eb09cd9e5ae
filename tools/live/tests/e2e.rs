//! End to end, without hardware: the test is the board (a TCP server writing status frames with
//! noise, corrupted and truncated frames, deleted and swapped frames, a stall and a reset with
//! reconnection) and the Foxglove app (a WebSocket client, subprotocol `foxglove.sdk.v1`);
//! `soleguard-live` runs as its own process between them. Every decoded message is checked
//! against the frames sent, the counters against the damage done, the MCAP recording against
//! what the client received.

mod common;

use std::collections::HashMap;
use std::io::Write;
use std::net::TcpStream;
use std::time::Duration;

use common::{Got, Rng, assert_status_matches, bytes, connect_client, make_frame, start_on_board};
use soleguard::status_frame::{STATUS_FRAME_LEN, SYNC, StatusFrame};
use soleguard_live::messages::{
    LINK_EVENTS_TOPIC, LinkEventMsg, LinkHealth, SCENE_TOPIC, STATUS_TOPIC, TRANSITIONS_TOPIC,
    state_name,
};

/// What the test did to the stream, and what `soleguard-live` must therefore report.
#[derive(Default, Debug)]
struct Expect {
    /// Frames that reach the decoder intact, in stream order.
    delivered: Vec<StatusFrame>,
    crc_errors: u64,
    truncated: u64,
    skipped_bytes: u64,
    dropped: u64,
    out_of_order: u64,
    resets: u64,
}

/// Writes `bytes` in random chunks of 1–300 bytes.
fn write_chunked(s: &mut TcpStream, rng: &mut Rng, b: &[u8]) {
    let mut i = 0;
    while i < b.len() {
        let n = (1 + rng.below(300) as usize).min(b.len() - i);
        s.write_all(&b[i..i + n]).expect("write");
        i += n;
    }
}

/// Noise without a sync byte (a noise sync byte could start a candidate: tested in the decoder's
/// unit tests; here the counts must be exact).
fn noise(rng: &mut Rng, n: usize) -> Vec<u8> {
    (0..n)
        .map(|_| {
            let b = rng.below(256) as u8;
            if b == SYNC { 0x5A } else { b }
        })
        .collect()
}

/// The stream of one board run: `n` frames from `t0` every 1000 µs, states in runs, with damage
/// every few dozen frames; `expect` takes what must be seen. The frame after a damaged one is
/// always intact (a deleted, corrupted or truncated frame is counted when the next one comes).
fn board_run(rng: &mut Rng, t0: u32, n: u32, expect: &mut Expect) -> Vec<u8> {
    let states = [1u8, 1, 2, 4, 1, 5, 6, 7, 3, 0, 0x12, 1];
    let frames: Vec<StatusFrame> = (0..n)
        .map(|i| make_frame(rng, t0 + i * 1000, states[(i / 37) as usize % states.len()]))
        .collect();
    let mut out = Vec::new();
    let mut i = 0usize;
    while i < frames.len() {
        let f = &frames[i];
        let damage = if i > 0 && i + 2 < frames.len() && i.is_multiple_of(23) {
            (i / 23) % 5
        } else {
            99
        };
        match damage {
            0 => {
                // Corrupted: one flipped bit in bytes 2..34 (sync and version intact).
                let mut b = bytes(f);
                let at = 2 + rng.below((STATUS_FRAME_LEN - 2) as u64) as usize;
                b[at] ^= 1 << rng.below(8);
                out.extend_from_slice(&b);
                expect.crc_errors += 1;
                expect.dropped += 1;
                expect.skipped_bytes += STATUS_FRAME_LEN as u64;
            }
            1 => {
                // Truncated: 2..33 bytes of it, then the next frame.
                let k = 2 + rng.below((STATUS_FRAME_LEN - 3) as u64) as usize;
                out.extend_from_slice(&bytes(f)[..k]);
                expect.truncated += 1;
                expect.dropped += 1;
                expect.skipped_bytes += k as u64;
            }
            2 => {
                // Deleted.
                expect.dropped += 1;
            }
            3 => {
                // Swapped with the next one.
                let g = &frames[i + 1];
                out.extend_from_slice(&bytes(g));
                out.extend_from_slice(&bytes(f));
                expect.delivered.push(*g);
                expect.delivered.push(*f);
                expect.out_of_order += 1;
                i += 2;
                continue;
            }
            4 => {
                // Noise before it.
                let len = 1 + rng.below(40) as usize;
                let z = noise(rng, len);
                expect.skipped_bytes += z.len() as u64;
                out.extend_from_slice(&z);
                out.extend_from_slice(&bytes(f));
                expect.delivered.push(*f);
            }
            _ => {
                out.extend_from_slice(&bytes(f));
                expect.delivered.push(*f);
            }
        }
        i += 1;
    }
    out
}

/// The transitions `soleguard-live` must publish for frames delivered in this order.
fn expected_transitions(delivered: &[StatusFrame]) -> Vec<(u32, u8, u8)> {
    let mut out = Vec::new();
    let (mut newest, mut prev): (Option<u32>, Option<u8>) = (None, None);
    for f in delivered {
        let late = newest.is_some_and(|n| f.time_us <= n && n - f.time_us <= 64 * 1000);
        if late {
            continue;
        }
        newest = Some(f.time_us);
        if let Some(p) = prev
            && p != f.state
        {
            out.push((f.time_us, p, f.state));
        }
        prev = Some(f.state);
    }
    out
}

#[test]
fn damaged_stream_with_stall_and_reset_reaches_foxglove_and_mcap_exactly() {
    let dir = std::env::temp_dir().join(format!("soleguard-live-e2e-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mcap_path = dir.join("live.mcap");

    let mut rng = Rng(0x5013_6A4D_2026_0030);
    let mut expect = Expect::default();
    let run1 = board_run(&mut rng, 0, 1500, &mut expect);
    let run2 = board_run(&mut rng, 1_500_000, 1500, &mut expect);
    let cut = bytes(&make_frame(&mut rng, 9_999_000, 1));
    let n_before_reset = expect.delivered.len();
    let run3 = board_run(&mut rng, 0, 1000, &mut expect);
    // The reset: half a frame, the connection closed, a new connection, time from 0 again.
    expect.truncated += 1;
    expect.skipped_bytes += 17;
    expect.resets += 1;
    let total = expect.delivered.len() as u64;

    let total_s = total.to_string();
    let (board, live) = start_on_board(
        "1000",
        &[
            "--sole",
            "rect:0.104x0.0708",
            "--stall-ms",
            "300",
            "--retry-ms",
            "50",
            "--out-mcap",
            mcap_path.to_str().unwrap(),
            "--max-frames",
            &total_s,
        ],
    );
    let mut client = connect_client(&live);
    let mut got = Got::default();

    let (mut s, _) = board.accept().unwrap();
    write_chunked(&mut s, &mut rng, &run1);
    s.flush().unwrap();
    // A stall: nothing for 700 ms (the limit is 300 ms), the client keeps reading.
    let pause = std::time::Instant::now();
    while pause.elapsed() < Duration::from_millis(700) {
        if let Some(r) = client.recv(Duration::from_millis(50)) {
            got.take(r);
        }
    }
    write_chunked(&mut s, &mut rng, &run2);
    s.write_all(&cut[..17]).unwrap();
    s.flush().unwrap();
    // Let the bytes arrive before the connection goes.
    while got.status.len() < n_before_reset {
        let r = client
            .recv(Duration::from_secs(10))
            .expect("messages before the reset");
        got.take(r);
    }
    drop(s);
    let (mut s, _) = board.accept().unwrap();
    write_chunked(&mut s, &mut rng, &run3);
    s.flush().unwrap();

    // soleguard-live stops after the last frame (--max-frames) and closes the connection.
    while let Some(r) = client.recv(Duration::from_secs(20)) {
        if !got.take(r) {
            break;
        }
    }
    let summary: LinkHealth = serde_json::from_value(live.finish(Duration::from_secs(20))).unwrap();
    drop(s);

    // Every good frame, in stream order, nothing else, nothing missing.
    assert_eq!(got.status.len(), expect.delivered.len(), "status messages");
    for (i, (g, w)) in got.status.iter().zip(&expect.delivered).enumerate() {
        assert_status_matches(g, w, i as u64);
    }
    // Every change of state.
    let want_t = expected_transitions(&expect.delivered);
    let got_t: Vec<(u32, u8, u8)> = got
        .transitions
        .iter()
        .map(|t| (t.time_us, t.from, t.to))
        .collect();
    assert_eq!(got_t, want_t, "transitions");
    for t in &got.transitions {
        assert_eq!(t.from_name, state_name(t.from));
        assert_eq!(t.to_name, state_name(t.to));
        let s = &got.status[t.seq as usize];
        assert_eq!((s.time_us, s.state), (t.time_us, t.to));
    }
    // The counters against the damage.
    let last = got.link.last().expect("link health");
    for h in [&summary, last] {
        assert_eq!(h.frames, total, "frames");
        assert_eq!(h.crc_errors, expect.crc_errors, "CRC errors");
        assert_eq!(h.truncated, expect.truncated, "truncated");
        assert_eq!(h.skipped_bytes, expect.skipped_bytes, "skipped bytes");
        assert_eq!(h.dropped, expect.dropped, "dropped");
        assert_eq!(h.out_of_order, expect.out_of_order, "out of order");
        assert_eq!(h.resets, expect.resets, "resets");
        assert_eq!(h.connections, 2, "connections");
        assert_eq!(h.stalls, 1, "stalls");
        assert_eq!(h.period_us, 1000);
    }
    assert!(expect.crc_errors > 5 && expect.truncated > 5 && expect.out_of_order > 5);
    // The link events, in order (the first connection came before the client subscribed).
    let names = got.event_names();
    let order = [
        "soleguard-live/stalled",
        "soleguard-live/resumed",
        "soleguard-live/disconnected",
        "soleguard-live/connected",
        "soleguard-live/reset",
    ];
    let mut at = 0;
    for n in &names {
        if at < order.len() && *n == order[at] {
            at += 1;
        }
    }
    assert_eq!(
        at,
        order.len(),
        "link events in order {order:?}, got {names:?}"
    );
    for e in &got.events {
        assert!(e.level == 2 || e.level == 3, "Log level {}", e.level);
        assert!(!e.message.is_empty());
    }

    // The recording has the same channels and the same messages.
    let data = std::fs::read(&mcap_path).unwrap();
    let summary_section = mcap::Summary::read(&data).unwrap().expect("summary");
    assert!(!summary_section.chunk_indexes.is_empty());
    assert!(
        summary_section
            .chunk_indexes
            .iter()
            .all(|c| c.compression == "zstd"),
        "chunks zstd-compressed"
    );
    let mut per_topic: HashMap<String, Vec<Vec<u8>>> = HashMap::new();
    for m in mcap::MessageStream::new(&data).unwrap() {
        let m = m.unwrap();
        let ch = &m.channel;
        let schema = ch.schema.as_ref().expect("schema");
        if ch.topic == SCENE_TOPIC {
            assert_eq!(ch.message_encoding, "protobuf");
            assert_eq!(schema.name, "foxglove.SceneUpdate");
        } else {
            assert_eq!(ch.message_encoding, "json");
            assert_eq!(schema.encoding, "jsonschema");
        }
        per_topic
            .entry(ch.topic.clone())
            .or_default()
            .push(m.data.to_vec());
    }
    let ws_status: Vec<&Vec<u8>> = got
        .all
        .iter()
        .filter(|(t, _)| t == STATUS_TOPIC)
        .map(|(_, p)| p)
        .collect();
    let rec_status = &per_topic[STATUS_TOPIC];
    assert_eq!(rec_status.len(), ws_status.len());
    assert!(rec_status.iter().zip(ws_status).all(|(a, b)| a == b));
    // The 3D scene (--sole) is recorded too, throttled to one per 33 ms: far fewer than the
    // frames (the runs come in bursts of a few ms; how many bursts it sees depends on timing).
    let scenes = per_topic.get(SCENE_TOPIC).map_or(0, Vec::len);
    assert!((1..200).contains(&scenes), "{scenes} scene messages");
    let ws_transitions = got.transitions.len();
    assert_eq!(per_topic[TRANSITIONS_TOPIC].len(), ws_transitions);
    // The recording started before the client: it has the first connection too.
    let recorded: Vec<String> = per_topic[LINK_EVENTS_TOPIC]
        .iter()
        .map(|p| serde_json::from_slice::<LinkEventMsg>(p).unwrap().name)
        .collect();
    let connected = recorded
        .iter()
        .filter(|n| *n == "soleguard-live/connected")
        .count();
    assert_eq!(connected, 2, "recorded events {recorded:?}");
    assert!(
        recorded.ends_with(
            &got.events
                .iter()
                .map(|e| e.name.clone())
                .collect::<Vec<_>>()
        )
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn slow_and_vanished_clients_do_not_hold_up_the_stream() {
    let n: u32 = 80_000;
    let (board, live) = start_on_board("8000", &["--max-frames", &n.to_string()]);
    // The slow client subscribes and then never reads.
    let mut slow = Some(connect_client(&live).into_inner());
    let mut fast = connect_client(&live);
    let mut got = Got::default();

    let (mut s, _) = board.accept().unwrap();
    let mut rng = Rng(8000);
    let frames: Vec<StatusFrame> = (0..n)
        .map(|i| make_frame(&mut rng, i * 125, 1 + (i / 500 % 3) as u8))
        .collect();
    let sent = frames.clone();
    let writer = std::thread::spawn(move || {
        // 80 000 frames in about 3 s: ~26 MB of WebSocket traffic, more than the slow client's
        // socket buffers and its queue (16 384 messages) hold; the reading client may fall
        // behind by that queue (0.6 s) without a loss.
        for chunk in sent.chunks(50) {
            let mut b = Vec::with_capacity(chunk.len() * STATUS_FRAME_LEN);
            for f in chunk {
                b.extend_from_slice(&bytes(f));
            }
            s.write_all(&b).unwrap();
            std::thread::sleep(Duration::from_millis(2));
        }
        s
    });
    while let Some(r) = fast.recv(Duration::from_secs(20)) {
        if !got.take(r) {
            break;
        }
        if slow.is_some() && got.event_names().contains(&"soleguard-live/client_slow") {
            // Reported slow: now it vanishes.
            drop(slow.take());
        }
    }
    let _s = writer.join().unwrap();
    let summary: LinkHealth = serde_json::from_value(live.finish(Duration::from_secs(20))).unwrap();

    // The reading client got every frame although the other one stopped reading.
    assert_eq!(got.status.len(), frames.len());
    for (i, (g, w)) in got.status.iter().zip(&frames).enumerate() {
        assert_status_matches(g, w, i as u64);
    }
    assert_eq!(summary.frames, u64::from(n));
    assert_eq!(summary.dropped, 0);
    assert!(
        summary.ws_slow >= 1,
        "the slow client was reported: {summary:?}"
    );
    let names = got.event_names();
    let slow_at = names
        .iter()
        .position(|n| *n == "soleguard-live/client_slow")
        .expect("client_slow event");
    assert!(
        names[slow_at..].contains(&"soleguard-live/client_disconnected"),
        "the vanished client was reported: {names:?}"
    );
}
