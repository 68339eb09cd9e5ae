//! A serial port without hardware: a pseudo-terminal behind a symlink (as a udev name would
//! be), plugged in after `soleguard-live` started, unplugged (the pty closed, the name gone)
//! and plugged in again (a new pty behind the same name). Its own test binary: a pty created
//! while another test spawns a process would leak its master into that process and never hang
//! up.

mod common;

use std::io::Write;
use std::time::Duration;

use common::{
    FoxgloveClient, Got, LiveProcess, Rng, assert_status_matches, bytes, connect_client, make_frame,
};
use soleguard::status_frame::StatusFrame;
use soleguard_live::messages::LinkHealth;

/// The disconnection and the reconnection are reported and no frame written to an open port is
/// lost.
#[cfg(unix)]
#[test]
fn serial_port_unplug_and_replug() {
    use serialport::TTYPort;

    let dir = std::env::temp_dir().join(format!("soleguard-live-tty-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let link = dir.join("ttyFOOT");
    let plug = |link: &std::path::Path| {
        let (master, slave) = TTYPort::pair().expect("pty pair");
        let name = serialport::SerialPort::name(&slave).expect("pty name");
        let _ = std::fs::remove_file(link);
        std::os::unix::fs::symlink(&name, link).unwrap();
        (master, slave)
    };
    let (n1, n2) = (1500u32, 1500u32);
    let mut rng = Rng(0x7777);
    let frames: Vec<StatusFrame> = (0..n1 + n2)
        .map(|i| make_frame(&mut rng, i * 1000, 1 + (i / 100 % 2) as u8))
        .collect();

    let total = (n1 + n2).to_string();
    let live = LiveProcess::start(
        common::LIVE,
        &[
            link.to_str().unwrap(),
            "--baud",
            "115200",
            "--ws",
            "127.0.0.1:0",
            "--rate",
            "1000",
            "--retry-ms",
            "50",
            "--max-frames",
            &total,
        ],
    );
    let mut client = connect_client(&live);
    let mut got = Got::default();
    // Plugged in after the start (the name did not exist: unreachable, retried every 50 ms).
    let (mut master, slave) = plug(&link);
    let wait_event = |client: &mut FoxgloveClient, got: &mut Got, name: &str, nth: usize| {
        let deadline = std::time::Instant::now() + Duration::from_secs(10);
        while got.event_names().iter().filter(|n| **n == name).count() < nth {
            assert!(
                std::time::Instant::now() < deadline,
                "no {name}: {:?}",
                got.event_names()
            );
            if let Some(r) = client.recv(Duration::from_millis(100)) {
                got.take(r);
            }
        }
    };
    wait_event(&mut client, &mut got, "soleguard-live/connected", 1);
    for f in &frames[..n1 as usize] {
        master.write_all(&bytes(f)).unwrap();
    }
    while got.status.len() < n1 as usize {
        let r = client
            .recv(Duration::from_secs(10))
            .expect("frames before the unplug");
        got.take(r);
    }
    // Unplug: the pty and its name go.
    drop(slave);
    drop(master);
    std::fs::remove_file(&link).unwrap();
    wait_event(&mut client, &mut got, "soleguard-live/disconnected", 1);
    // Replug, under the same name.
    let (mut master, _slave) = plug(&link);
    wait_event(&mut client, &mut got, "soleguard-live/connected", 2);
    for f in &frames[n1 as usize..] {
        master.write_all(&bytes(f)).unwrap();
    }
    while let Some(r) = client.recv(Duration::from_secs(20)) {
        if !got.take(r) {
            break;
        }
    }
    let summary: LinkHealth = serde_json::from_value(live.finish(Duration::from_secs(20))).unwrap();
    assert_eq!(got.status.len(), frames.len());
    for (i, (g, w)) in got.status.iter().zip(&frames).enumerate() {
        assert_status_matches(g, w, i as u64);
    }
    assert_eq!(summary.connections, 2);
    assert_eq!(
        (summary.dropped, summary.crc_errors, summary.truncated),
        (0, 0, 0)
    );
    assert!(summary.source.starts_with("serial "), "{}", summary.source);
    let _ = std::fs::remove_dir_all(&dir);
}
