//! The live path under load: `soleguard-live` reading frames over TCP at a steady rate (8 kHz
//! by default) and serving them to one Foxglove WebSocket client, both in this process, for a
//! while. Reports loss (frames sent vs messages received, the tool's own counters), the latency
//! from a frame's arrival in `soleguard-live` (the message's log time, stamped when its bytes
//! were read) to its WebSocket message reaching the client, the latency from the write to the
//! client, and `soleguard-live`'s resident memory over the run.
//!
//! `cargo bench -p soleguard-live --bench live -- [--seconds S] [--rate HZ] [--json FILE]`
//! (defaults 30 s, 8000 Hz). Writes are paced one frame at a time by sleeping to each frame's
//! due time (Linux sleeps overshoot by ~50–100 µs, so frames sometimes go two or three at once,
//! as from a USB CDC link).

use std::io::Write;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use soleguard_live::messages::{LINK_TOPIC, LinkHealth, STATUS_TOPIC, StatusMsg};
use soleguard_live_testkit::{
    FoxgloveClient, Received, Rng, bytes, make_frame, start_on_board, unix_ns,
};

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Resident set size of `pid` (kB), from `/proc`.
fn rss_kb(pid: u32) -> Option<u64> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn percentile(sorted: &[u64], p: f64) -> u64 {
    if sorted.is_empty() {
        return 0;
    }
    let i = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[i]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seconds: f64 = arg(&args, "--seconds", 30.0);
    let rate: f64 = arg(&args, "--rate", 8000.0);
    let json_out: Option<String> = arg(&args, "--json", String::new()).into();
    let period_us = (1e6 / rate).round() as u32;
    let n = (seconds * rate) as usize;

    let (board, live) = start_on_board(
        env!("CARGO_BIN_EXE_soleguard-live"),
        &rate.to_string(),
        &["--max-frames", &n.to_string()],
    );
    let pid = live.child.id();
    let mut client = FoxgloveClient::connect(live.ws_port);
    client.wait_advertised(&[STATUS_TOPIC, LINK_TOPIC]);
    client.subscribe(&[STATUS_TOPIC, LINK_TOPIC]);
    client.wait_for(LINK_TOPIC, Duration::from_secs(10));
    let (mut s, _) = board.accept().unwrap();
    // Each frame leaves when written, as on a UART (no Nagle).
    s.set_nodelay(true).unwrap();

    // Memory, once a second.
    let done = Arc::new(AtomicBool::new(false));
    let done_rss = done.clone();
    let rss = std::thread::spawn(move || {
        let mut samples = Vec::new();
        let t0 = Instant::now();
        while !done_rss.load(Ordering::Relaxed) {
            if let Some(kb) = rss_kb(pid) {
                samples.push((t0.elapsed().as_secs_f64(), kb));
            }
            std::thread::sleep(Duration::from_secs(1));
        }
        samples
    });

    // The board: frame i due at t0 + i·period; its write time recorded.
    let mut rng = Rng(20261225);
    let frames: Vec<[u8; 34]> = (0..n)
        .map(|i| {
            bytes(&make_frame(
                &mut rng,
                i as u32 * period_us,
                1 + (i / 4000 % 4) as u8,
            ))
        })
        .collect();
    let writer = std::thread::spawn(move || {
        let mut sent_ns = vec![0u64; frames.len()];
        let t0 = Instant::now();
        for (i, f) in frames.iter().enumerate() {
            let due = t0 + Duration::from_micros(i as u64 * u64::from(period_us));
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
            sent_ns[i] = unix_ns();
            s.write_all(f).unwrap();
        }
        (sent_ns, t0.elapsed(), s)
    });

    let mut received = 0usize;
    let mut in_order = true;
    let mut arrival_to_ws = Vec::with_capacity(n);
    let mut recv_times = Vec::with_capacity(n);
    let mut last_link: Option<LinkHealth> = None;
    while let Some(r) = client.recv(Duration::from_secs(30)) {
        match r {
            Received::Data {
                topic,
                log_time,
                recv_ns,
                payload,
            } => {
                if topic == STATUS_TOPIC {
                    let m: StatusMsg = serde_json::from_slice(&payload).unwrap();
                    in_order &=
                        m.seq == received as u64 && m.time_us == received as u32 * period_us;
                    received += 1;
                    arrival_to_ws.push(recv_ns.saturating_sub(log_time));
                    recv_times.push((m.time_us, recv_ns));
                } else {
                    last_link = serde_json::from_slice(&payload).ok();
                }
            }
            Received::Text(_) => {}
            Received::Closed => break,
        }
    }
    let (sent_ns, write_time, _s) = writer.join().unwrap();
    let summary: LinkHealth = serde_json::from_value(live.finish(Duration::from_secs(30))).unwrap();
    done.store(true, Ordering::Relaxed);
    let rss = rss.join().unwrap();

    let mut write_to_ws: Vec<u64> = recv_times
        .iter()
        .filter_map(|(t, r)| {
            let i = (*t / period_us) as usize;
            sent_ns.get(i).map(|s| r.saturating_sub(*s))
        })
        .collect();
    arrival_to_ws.sort_unstable();
    write_to_ws.sort_unstable();
    let us = |v: u64| v as f64 / 1e3;
    let achieved = n as f64 / write_time.as_secs_f64();
    let rss_after_warmup: Vec<u64> = rss
        .iter()
        .filter(|(t, _)| *t >= 5.0)
        .map(|(_, kb)| *kb)
        .collect();
    let (rss_first, rss_last) = (
        rss_after_warmup.first().copied().unwrap_or(0),
        rss_after_warmup.last().copied().unwrap_or(0),
    );
    let rss_max = rss_after_warmup.iter().copied().max().unwrap_or(0);
    let link = last_link.unwrap_or_default();
    println!(
        "live bench: {n} frames at {rate} Hz over TCP ({:.1} s, achieved {achieved:.0} Hz), one Foxglove client",
        write_time.as_secs_f64()
    );
    println!(
        "  received {received} status messages ({} missing), in order: {in_order}",
        n - received.min(n)
    );
    println!(
        "  soleguard-live counters: frames {} crc_errors {} truncated {} dropped {} out_of_order {} skipped_bytes {}",
        summary.frames,
        summary.crc_errors,
        summary.truncated,
        summary.dropped,
        summary.out_of_order,
        summary.skipped_bytes
    );
    println!(
        "  arrival -> WebSocket message at the client: p50 {:.0} us, p99 {:.0} us, p99.9 {:.0} us, max {:.0} us",
        us(percentile(&arrival_to_ws, 0.5)),
        us(percentile(&arrival_to_ws, 0.99)),
        us(percentile(&arrival_to_ws, 0.999)),
        us(arrival_to_ws.last().copied().unwrap_or(0))
    );
    println!(
        "  board write -> WebSocket message at the client: p50 {:.0} us, p99 {:.0} us, max {:.0} us",
        us(percentile(&write_to_ws, 0.5)),
        us(percentile(&write_to_ws, 0.99)),
        us(write_to_ws.last().copied().unwrap_or(0))
    );
    println!(
        "  soleguard-live RSS after 5 s: first {rss_first} kB, last {rss_last} kB, max {rss_max} kB ({} samples); last link health frame_rate_hz {:.0}",
        rss_after_warmup.len(),
        link.frame_rate_hz
    );
    if let Some(path) = json_out.filter(|p| !p.is_empty()) {
        let report = serde_json::json!({
            "frames": n, "rate_hz": rate, "seconds": write_time.as_secs_f64(),
            "achieved_hz": achieved, "received": received, "in_order": in_order,
            "dropped": summary.dropped, "crc_errors": summary.crc_errors,
            "arrival_to_ws_us": {
                "p50": us(percentile(&arrival_to_ws, 0.5)),
                "p99": us(percentile(&arrival_to_ws, 0.99)),
                "p999": us(percentile(&arrival_to_ws, 0.999)),
                "max": us(arrival_to_ws.last().copied().unwrap_or(0)),
            },
            "write_to_ws_us": {
                "p50": us(percentile(&write_to_ws, 0.5)),
                "p99": us(percentile(&write_to_ws, 0.99)),
                "max": us(write_to_ws.last().copied().unwrap_or(0)),
            },
            "rss_kb": rss,
        });
        std::fs::write(&path, serde_json::to_string_pretty(&report).unwrap()).unwrap();
        println!("  report: {path}");
    }
    let ok = received == n && in_order && summary.dropped == 0 && summary.crc_errors == 0;
    if !ok {
        eprintln!("live bench: LOSS or disorder (see above)");
        std::process::exit(1);
    }
}
