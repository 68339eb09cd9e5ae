//! ROS 2 bags through the replay: the same samples as a CSV and as bags (MCAP uncompressed, zstd
//! and lz4 chunks, both CDR byte orders, sqlite3, a bag folder) give the same JSON; bad bags get
//! an error naming the file and the record.
//!
//! The bags are written here with the `mcap` crate and `rusqlite`, the CDR bytes by hand.

use mcap::records::MessageHeader;
use serde_json::Value;
use soleguard_host_tests::trace::{TraceSample, read_trace};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const STAMPED: &str = "geometry_msgs/msg/WrenchStamped";

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("soleguard-bags-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn replay(path: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .arg(path)
        .args(args)
        .output()
        .unwrap()
}

fn json(path: &Path, args: &[&str]) -> Value {
    let out = replay(path, &[args, &["--json"]].concat());
    assert!(
        out.status.success(),
        "{}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn fails(path: &Path, args: &[&str]) -> String {
    let out = replay(path, args);
    assert!(!out.status.success(), "must fail: {}", path.display());
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The walk trace 1000 s later (a zero stamp would mean "no stamp"), its times those of the
/// stamps `1000 s + k ms` as a ROS time `sec + nanosec · 1e-9`.
fn samples() -> Vec<TraceSample> {
    let text = std::fs::read_to_string(repo().join("traces/walk-rect.csv")).unwrap();
    let mut s = read_trace(text.as_bytes()).unwrap();
    for (k, x) in s.iter_mut().enumerate() {
        let stamp = stamp_ns(k);
        x.t = (stamp / 1_000_000_000) as f64 + (stamp % 1_000_000_000) as f64 * 1e-9;
    }
    s
}

/// The stamp of sample `k` (ns).
fn stamp_ns(k: usize) -> u64 {
    1_000_000_000_000 + k as u64 * 1_000_000
}

/// One message in CDR: encapsulation header, then (for a stamped wrench) stamp and frame id,
/// then the six doubles, each aligned to its size from the end of the header.
fn cdr(s: &TraceSample, stamped: bool, little: bool, stamp: u64) -> Vec<u8> {
    let mut b = vec![0u8, u8::from(little), 0, 0];
    let put = |b: &mut Vec<u8>, bytes: &[u8], align: usize| {
        while !(b.len() - 4).is_multiple_of(align) {
            b.push(0);
        }
        b.extend_from_slice(bytes);
    };
    let u32b = |x: u32| {
        if little {
            x.to_le_bytes()
        } else {
            x.to_be_bytes()
        }
    };
    if stamped {
        let t = stamp;
        put(&mut b, &u32b((t / 1_000_000_000) as u32), 4);
        put(&mut b, &u32b((t % 1_000_000_000) as u32), 4);
        let frame = b"ankle_ft\0";
        put(&mut b, &u32b(frame.len() as u32), 4);
        put(&mut b, frame, 1);
    }
    let w = s.wrench;
    for x in [
        w.force[0],
        w.force[1],
        w.force[2],
        w.moment[0],
        w.moment[1],
        w.moment[2],
    ] {
        put(
            &mut b,
            &if little {
                x.to_le_bytes()
            } else {
                x.to_be_bytes()
            },
            8,
        );
    }
    b
}

/// Writes an MCAP with the wrench topic `/ankle/ft` (and an IMU topic beside it).
fn write_mcap(path: &Path, compression: Option<mcap::Compression>, little: bool, type_name: &str) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::WriteOptions::new()
        .compression(compression)
        .chunk_size(Some(16 * 1024))
        .create(file)
        .unwrap();
    let schema = w
        .add_schema(
            type_name,
            "ros2msg",
            b"std_msgs/Header header\nWrench wrench",
        )
        .unwrap();
    let imu = w.add_schema("sensor_msgs/msg/Imu", "ros2msg", b"").unwrap();
    let ch = w
        .add_channel(schema, "/ankle/ft", "cdr", &BTreeMap::new())
        .unwrap();
    let other = w.add_channel(imu, "/imu", "cdr", &BTreeMap::new()).unwrap();
    for (k, s) in samples().iter().enumerate() {
        // Received 0.3 ms after the stamp.
        let log_time = stamp_ns(k) + 300_000;
        let header = |channel_id| MessageHeader {
            channel_id,
            sequence: k as u32,
            log_time,
            publish_time: log_time,
        };
        let data = cdr(s, type_name == STAMPED, little, stamp_ns(k));
        w.write_to_known_channel(&header(ch), &data).unwrap();
        if k % 10 == 0 {
            w.write_to_known_channel(&header(other), &[0, 1, 0, 0])
                .unwrap();
        }
    }
    w.finish().unwrap();
}

/// Writes a sqlite3 bag (rosbag2's tables) with the wrench topic.
fn write_db3(path: &Path) {
    let _ = std::fs::remove_file(path);
    let db = rusqlite::Connection::open(path).unwrap();
    db.execute_batch(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, \
         serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
         CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, \
         timestamp INTEGER NOT NULL, data BLOB NOT NULL);
         INSERT INTO topics VALUES (1, '/ankle/ft', 'geometry_msgs/msg/WrenchStamped', 'cdr', '');
         INSERT INTO topics VALUES (2, '/imu', 'sensor_msgs/msg/Imu', 'cdr', '');",
    )
    .unwrap();
    let tx = db.unchecked_transaction().unwrap();
    for (k, s) in samples().iter().enumerate() {
        let log = (stamp_ns(k) + 300_000) as i64;
        tx.execute(
            "INSERT INTO messages(topic_id, timestamp, data) VALUES (1, ?1, ?2)",
            rusqlite::params![log, cdr(s, true, true, stamp_ns(k))],
        )
        .unwrap();
    }
    tx.commit().unwrap();
}

/// The same samples as a CSV, with the trace's mounting beside every file.
fn write_csv(path: &Path) {
    let mut text = String::from("t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n");
    for s in samples() {
        let (f, m) = (s.wrench.force, s.wrench.moment);
        text.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            s.t, f[0], f[1], f[2], m[0], m[1], m[2]
        ));
    }
    std::fs::write(path, text).unwrap();
}

fn args(mounting: &Path) -> Vec<String> {
    [
        "--sole",
        "rect:0.104x0.0708",
        "--mu",
        "0.6",
        "--topic",
        "/ankle/ft",
        "--mounting",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([mounting.to_str().unwrap().to_string()])
    .collect()
}

#[test]
fn bags_and_csv_give_the_same_numbers() {
    let d = dir();
    let mounting = repo().join("traces/walk-rect.mounting.toml");
    let csv = d.join("walk.csv");
    write_csv(&csv);
    let a = args(&mounting);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let want = json(
        &csv,
        &a[..4].iter().chain(&a[6..]).copied().collect::<Vec<_>>(),
    );
    assert_eq!(want["samples"], 5000);
    let mut bags = Vec::new();
    for (name, c, little) in [
        ("plain.mcap", None, true),
        ("zstd.mcap", Some(mcap::Compression::Zstd), true),
        ("lz4-be.mcap", Some(mcap::Compression::Lz4), false),
    ] {
        let p = d.join(name);
        write_mcap(&p, c, little, STAMPED);
        bags.push(p);
    }
    let db3 = d.join("walk.db3");
    write_db3(&db3);
    bags.push(db3);
    // A bag folder: metadata.yaml naming its storage file.
    let folder = d.join("walk_bag");
    std::fs::create_dir_all(&folder).unwrap();
    write_mcap(
        &folder.join("walk_bag_0.mcap"),
        Some(mcap::Compression::Zstd),
        true,
        STAMPED,
    );
    std::fs::write(
        folder.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: mcap\n  \
         relative_file_paths:\n    - walk_bag_0.mcap\n  message_count: 5500\n",
    )
    .unwrap();
    bags.push(folder);
    // The same numbers; times from the first sample in both, its Unix time given once.
    assert_eq!(want["start_time_s"], 1000.0);
    assert!(want["start_time_epoch_ns"].is_null());
    assert_eq!(want["stances"][0]["start_s"].as_f64(), Some(0.207));
    for bag in &bags {
        let mut got = json(bag, &a);
        assert_eq!(
            got["start_time_epoch_ns"].as_i64(),
            Some(1_000_000_000_000),
            "{}",
            bag.display()
        );
        got["start_time_epoch_ns"] = Value::Null;
        assert_eq!(got, want, "{}", bag.display());
    }
    // Receive time is used without a header: the same samples 0.3 ms later.
    let plain = d.join("plain-wrench.mcap");
    write_mcap(&plain, None, true, "geometry_msgs/msg/Wrench");
    let got = json(&plain, &a);
    for k in [
        "exact_max_utilization",
        "max_utilization",
        "samples",
        "table_exact_disagreements",
    ] {
        assert_eq!(got[k], want[k], "{k}");
    }
    // Reported times are from the first sample: the same; the first sample 0.3 ms later.
    assert_eq!(got["stances"][0]["start_s"], want["stances"][0]["start_s"]);
    let (s0, s1) = (
        got["start_time_s"].as_f64().unwrap(),
        want["start_time_s"].as_f64().unwrap(),
    );
    assert!((s0 - s1 - 3e-4).abs() < 1e-6, "{s0} {s1}");
    assert_eq!(got["start_time_epoch_ns"].as_i64(), Some(1_000_000_300_000));
}

/// Writes an MCAP with one stamped wrench topic `/ft`: message `k` has header stamp
/// `stamp(k)` and receive time `log(k)` (ns), the walk trace's samples.
fn write_stamped(path: &Path, n: usize, stamp: impl Fn(usize) -> u64, log: impl Fn(usize) -> u64) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let schema = w.add_schema(STAMPED, "ros2msg", b"").unwrap();
    let ch = w
        .add_channel(schema, "/ft", "cdr", &BTreeMap::new())
        .unwrap();
    for (k, s) in samples().iter().take(n).enumerate() {
        let header = MessageHeader {
            channel_id: ch,
            sequence: k as u32,
            log_time: log(k),
            publish_time: log(k),
        };
        w.write_to_known_channel(&header, &cdr(s, true, true, stamp(k)))
            .unwrap();
    }
    w.finish().unwrap();
}

fn warnings(v: &Value) -> Vec<String> {
    v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|w| w.as_str().map(String::from))
        .collect()
}

/// The `t_s` column of a `--samples` file.
fn sample_times(path: &Path) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

/// A zero stamp, a backward one, one 10 s in the future (the first message's too): each is
/// replaced alone, by the previous time plus the stamp step, although every message is
/// received 5 ms (five sample periods) after its stamp; the rest keep their stamps. The bag is
/// long enough for the stance scan and the run to read it at the same time: the counts are one
/// pass's.
#[test]
fn only_the_offending_stamp_is_replaced() {
    let d = dir();
    let p = d.join("stamps.mcap");
    #[derive(Clone, Copy, PartialEq)]
    enum Bad {
        Ahead,
        Zero,
        Back,
        Good,
    }
    let bad = |k: usize| match k {
        0 | 120 => Bad::Ahead,
        _ if k % 50 == 7 => Bad::Zero,
        _ if k % 70 == 9 => Bad::Back,
        _ => Bad::Good,
    };
    let stamp = |k: usize| match bad(k) {
        Bad::Ahead => stamp_ns(k) + 10_000_000_000,
        Bad::Zero => 0,
        Bad::Back => stamp_ns(k) - 1_000_000_000,
        Bad::Good => stamp_ns(k),
    };
    let n = samples().len();
    write_stamped(&p, n, stamp, |k| stamp_ns(k) + 5_000_000);
    let samples = d.join("stamps.csv");
    let args = [
        "--frame",
        "ground",
        "--sole",
        "circle:0.12",
        "--mu",
        "0.6",
        "--samples",
        samples.to_str().unwrap(),
    ];
    let count = |b: Bad| (0..n).filter(|&k| bad(k) == b).count();
    let (zero, back, ahead) = (count(Bad::Zero), count(Bad::Back), count(Bad::Ahead));
    for run in [&args[..], &args[..6]] {
        let v = json(&p, run);
        assert_eq!(v["samples"], n);
        let w = warnings(&v);
        let want = format!(
            "{} of {n} messages on /ft had a header stamp that was zero ({zero}), not after the \
             previous sample's time ({back}) or more than 1 s ahead of its receive time \
             ({ahead}), the first message 1",
            zero + back + ahead
        );
        assert!(w.iter().any(|w| w.starts_with(&want)), "{want}: {w:?}");
        assert_eq!(v["start_time_epoch_ns"].as_i64(), Some(stamp_ns(0) as i64));
    }
    let t = sample_times(&samples);
    assert_eq!(t.len(), n);
    for (k, t) in t.iter().enumerate() {
        assert!((t - k as f64 * 1e-3).abs() < 1e-9, "sample {k}: {t}");
    }
}

/// A message on a channel id no channel record declares, a `.db3` row whose topic id names no
/// topic or whose cell is NULL, a `Wrench` topic carrying `WrenchStamped` bytes: each an error
/// naming the file and the record or row, none silently dropped.
#[test]
fn foreign_records_and_rows_are_errors() {
    let d = dir();
    let a = ["--frame", "ground", "--sole", "circle:0.12", "--mu", "0.6"];
    // MCAP, unchunked: the channel id of message 100 patched to 99 (its log time is unique).
    let p = d.join("unknown-channel.mcap");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
        let mut w = mcap::WriteOptions::new()
            .use_chunks(false)
            .create(file)
            .unwrap();
        let schema = w.add_schema(STAMPED, "ros2msg", b"").unwrap();
        let ch = w
            .add_channel(schema, "/ft", "cdr", &BTreeMap::new())
            .unwrap();
        for (k, s) in samples().iter().take(200).enumerate() {
            let header = MessageHeader {
                channel_id: ch,
                sequence: k as u32,
                log_time: stamp_ns(k) + 123,
                publish_time: 0,
            };
            w.write_to_known_channel(&header, &cdr(s, true, true, stamp_ns(k)))
                .unwrap();
        }
        w.finish().unwrap();
    }
    let mut bytes = std::fs::read(&p).unwrap();
    let key = (stamp_ns(100) + 123).to_le_bytes();
    let at = bytes.windows(8).position(|w| w == key).unwrap();
    bytes[at - 6..at - 4].copy_from_slice(&99u16.to_le_bytes());
    std::fs::write(&p, &bytes).unwrap();
    let e = fails(&p, &a);
    assert!(
        e.contains("unknown-channel.mcap") && e.contains("channel id 99") && e.contains("record"),
        "{e}"
    );
    // sqlite3: a row on topic id 9 (no such topic), then a NULL timestamp.
    for (name, row, want) in [
        ("orphan.db3", "(9, 5, x'00010000')", "names no topic"),
        ("null.db3", "(1, NULL, x'00010000')", "row id 6"),
    ] {
        let db3 = d.join(name);
        let _ = std::fs::remove_file(&db3);
        let db = rusqlite::Connection::open(&db3).unwrap();
        db.execute_batch(
            "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, \
             serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
             CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER, timestamp INTEGER, \
             data BLOB);
             INSERT INTO topics VALUES (1, '/ft', 'geometry_msgs/msg/WrenchStamped', 'cdr', '');",
        )
        .unwrap();
        for (k, s) in samples().iter().take(5).enumerate() {
            db.execute(
                "INSERT INTO messages(topic_id, timestamp, data) VALUES (1, ?1, ?2)",
                rusqlite::params![stamp_ns(k) as i64, cdr(s, true, true, stamp_ns(k))],
            )
            .unwrap();
        }
        db.execute_batch(&format!(
            "INSERT INTO messages(topic_id, timestamp, data) VALUES {row};"
        ))
        .unwrap();
        drop(db);
        let e = fails(&db3, &a);
        assert!(e.contains(name) && e.contains(want), "{e}");
    }
    // A Wrench topic whose messages are WrenchStamped bytes: too long for a Wrench.
    let p = d.join("mistyped.mcap");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
        let mut w = mcap::Writer::new(file).unwrap();
        let schema = w
            .add_schema("geometry_msgs/msg/Wrench", "ros2msg", b"")
            .unwrap();
        let ch = w
            .add_channel(schema, "/ft", "cdr", &BTreeMap::new())
            .unwrap();
        for (k, s) in samples().iter().take(20).enumerate() {
            let header = MessageHeader {
                channel_id: ch,
                sequence: k as u32,
                log_time: stamp_ns(k),
                publish_time: stamp_ns(k),
            };
            w.write_to_known_channel(&header, &cdr(s, true, true, stamp_ns(k)))
                .unwrap();
        }
        w.finish().unwrap();
    }
    let e = fails(&p, &a);
    assert!(
        e.contains("mistyped.mcap") && e.contains("message 1") && e.contains("longer than"),
        "{e}"
    );
}

/// `metadata.yaml` naming a file outside the bag folder (`..`, an absolute path, a symlink out),
/// something that is not a regular file, or a scalar instead of a list: refused, named.
#[test]
fn metadata_paths_stay_inside_the_bag_folder() {
    let d = dir();
    let a = ["--frame", "ground", "--sole", "circle:0.12", "--mu", "0.6"];
    let outside = d.join("outside.mcap");
    write_stamped(&outside, 50, stamp_ns, stamp_ns);
    let folder = d.join("escape_bag");
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    std::os::unix::fs::symlink(&outside, folder.join("link.mcap")).unwrap();
    let abs = outside.to_str().unwrap().to_string();
    for (entry, want) in [
        (
            "- ../outside.mcap".to_string(),
            "not a path inside the bag folder",
        ),
        (format!("- {abs}"), "not a path inside the bag folder"),
        (
            "- /dev/zero".to_string(),
            "not a path inside the bag folder",
        ),
        ("- link.mcap".to_string(), "symlink leading out"),
    ] {
        std::fs::write(
            folder.join("metadata.yaml"),
            format!(
                "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  \
                 relative_file_paths:\n    {entry}\n"
            ),
        )
        .unwrap();
        let e = fails(&folder, &a);
        assert!(
            e.contains("metadata.yaml") && e.contains(want),
            "{entry}: {e}"
        );
    }
    std::fs::create_dir_all(folder.join("sub.mcap")).unwrap();
    std::fs::write(
        folder.join("metadata.yaml"),
        "relative_file_paths:\n  - sub.mcap\n",
    )
    .unwrap();
    let e = fails(&folder, &a);
    assert!(e.contains("not a regular file"), "{e}");
    std::fs::write(
        folder.join("metadata.yaml"),
        "relative_file_paths: garbage\n",
    )
    .unwrap();
    let e = fails(&folder, &a);
    assert!(e.contains("`garbage`, not a list"), "{e}");
}

/// A 1 MB topic name or type is quoted by at most 40 characters in the error.
#[test]
fn huge_topic_names_are_quoted_short() {
    let d = dir();
    let p = d.join("long-name.mcap");
    let long = format!("/{}", "n".repeat(1 << 20));
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
        let mut w = mcap::Writer::new(file).unwrap();
        let schema = w.add_schema(&long, "ros2msg", b"").unwrap();
        for topic in [long.as_str(), "/other"] {
            let ch = w
                .add_channel(schema, topic, "cdr", &BTreeMap::new())
                .unwrap();
            let header = MessageHeader {
                channel_id: ch,
                sequence: 0,
                log_time: 1,
                publish_time: 1,
            };
            w.write_to_known_channel(&header, &[0, 1, 0, 0]).unwrap();
        }
        w.finish().unwrap();
    }
    // (A command line holds at most 128 kB: a 100 kB name that is not in the bag.)
    let asked = "x".repeat(100_000);
    for args in [
        vec![],
        vec!["--topic", asked.as_str()],
        vec!["--topic", "/other"],
    ] {
        let e = fails(
            &p,
            &[
                &args[..],
                &["--frame", "ground", "--sole", "circle:0.12", "--mu", "0.6"],
            ]
            .concat(),
        );
        assert!(e.len() < 1000, "{} bytes: {}", e.len(), &e[..200]);
        assert!(e.contains(&format!("({} bytes)", long.len())), "{e}");
    }
}

#[test]
fn bad_bags_name_the_file_and_the_record() {
    let d = dir();
    let mounting = repo().join("traces/walk-rect.mounting.toml");
    let a = args(&mounting);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let good = d.join("good.mcap");
    write_mcap(&good, Some(mcap::Compression::Zstd), true, STAMPED);
    // No --topic with two topics, and a wrong one: the topics with types and counts.
    let no_topic: Vec<&str> = a[..4].iter().chain(&a[6..]).copied().collect();
    for (e, what) in [
        (fails(&good, &no_topic), "--topic"),
        (
            fails(&good, &[&a[..5], &["/nope"], &a[6..]].concat()),
            "no topic `/nope`",
        ),
    ] {
        assert!(e.contains(what), "{e}");
        assert!(
            e.contains("/ankle/ft (geometry_msgs/msg/WrenchStamped, 5000 messages)"),
            "{e}"
        );
        assert!(
            e.contains("/imu (sensor_msgs/msg/Imu, 500 messages)"),
            "{e}"
        );
    }
    // A topic of another type.
    let e = fails(&good, &[&a[..5], &["/imu"], &a[6..]].concat());
    assert!(e.contains("topic /imu has type sensor_msgs/msg/Imu"), "{e}");
    // Truncated: named with the record reached.
    let bytes = std::fs::read(&good).unwrap();
    let cut = d.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let e = fails(&cut, &a);
    assert!(
        e.contains("cut.mcap") && e.contains("truncated") && e.contains("records"),
        "{e}"
    );
    // Corrupt bytes in the middle.
    let mut bad = bytes.clone();
    let mid = bad.len() / 3;
    for b in &mut bad[mid..mid + 64] {
        *b = 0xff;
    }
    let corrupt = d.join("corrupt.mcap");
    std::fs::write(&corrupt, bad).unwrap();
    let e = fails(&corrupt, &a);
    assert!(
        e.contains("corrupt.mcap") && e.contains("corrupt or truncated MCAP after"),
        "{e}"
    );
    // Corrupt lz4 chunks: the cause is named, not "I/O error from writing, or reading a
    // compression stream".
    let lz4 = d.join("lz4.mcap");
    write_mcap(&lz4, Some(mcap::Compression::Lz4), true, STAMPED);
    let mut bad = std::fs::read(&lz4).unwrap();
    let mid = bad.len() / 3;
    for b in &mut bad[mid..mid + 64] {
        *b = 0xff;
    }
    std::fs::write(&lz4, bad).unwrap();
    let e = fails(&lz4, &a);
    assert!(
        e.contains("lz4.mcap") && !e.contains("I/O error from writing"),
        "{e}"
    );
    // An unknown schema on the chosen topic.
    let odd = d.join("odd.mcap");
    write_mcap(&odd, None, true, "my_msgs/msg/Force");
    let e = fails(&odd, &a);
    assert!(e.contains("has type my_msgs/msg/Force"), "{e}");
    // An empty bag.
    let empty = d.join("empty.mcap");
    let mut w = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(&empty).unwrap(),
    ))
    .unwrap();
    let s = w.add_schema(STAMPED, "ros2msg", b"").unwrap();
    w.add_channel(s, "/ankle/ft", "cdr", &BTreeMap::new())
        .unwrap();
    w.finish().unwrap();
    drop(w);
    let e = fails(&empty, &a);
    assert!(e.contains("no messages"), "{e}");
    // A folder whose metadata names a missing file.
    let folder = d.join("lost_bag");
    std::fs::create_dir_all(&folder).unwrap();
    std::fs::write(
        folder.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  relative_file_paths:\n    - lost_bag_0.db3\n",
    )
    .unwrap();
    let e = fails(&folder, &a);
    assert!(e.contains("lost_bag_0.db3") && e.contains("not in"), "{e}");
    // A .db3 that is not a database.
    let junk = d.join("junk.db3");
    std::fs::write(&junk, "not sqlite").unwrap();
    let e = fails(&junk, &a);
    assert!(e.contains("junk.db3") && e.contains("sqlite3"), "{e}");
}

/// `--out-mcap` read back with the `mcap` crate: one message per sample on the input, monitor,
/// exact-limit monitor and exact topics, equal to the `--samples` rows, and one event per state
/// change of the `--events` file.
#[test]
fn out_mcap_holds_the_run() {
    let d = dir();
    let trace = repo().join("traces/turn-fast-mu025.csv");
    let (out, samples, events) = (d.join("run.mcap"), d.join("run.csv"), d.join("events.csv"));
    let args = [
        "--sole",
        "circle:0.12",
        "--mu",
        "0.25",
        "--out-mcap",
        out.to_str().unwrap(),
        "--samples",
        samples.to_str().unwrap(),
        "--events",
        events.to_str().unwrap(),
    ];
    let run = replay(&trace, &args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let bytes = std::fs::read(&out).unwrap();
    let mut by_topic: BTreeMap<String, Vec<(u64, Value)>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.channel.message_encoding, "json");
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        by_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push((m.log_time, v));
    }
    let rows: Vec<Vec<String>> = std::fs::read_to_string(&samples)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 6000);
    for topic in [
        "/soleguard/input",
        "/soleguard/monitor",
        "/soleguard/exact_limit_monitor",
        "/soleguard/exact",
    ] {
        assert_eq!(by_topic[topic].len(), rows.len(), "{topic}");
    }
    // Columns: t_s,stance,fz_n,state,exact_state,zmp_x_m,zmp_y_m,tip_margin_m,u_t,u_monitor,u_exact,…
    for (k, r) in rows.iter().enumerate() {
        let t: f64 = r[0].parse().unwrap();
        let (log, monitor) = &by_topic["/soleguard/monitor"][k];
        assert_eq!(*log, (t * 1e9).round() as u64);
        assert_eq!(monitor["state"], r[3]);
        // serde_json reads a float back to within an ulp.
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs();
        let u: f64 = r[9].parse().unwrap();
        assert!(close(monitor["utilization"].as_f64().unwrap(), u), "{k}");
        let exact = &by_topic["/soleguard/exact"][k].1;
        assert_eq!(exact["state"], r[4]);
        if !r[10].is_empty() {
            let (a, b) = (
                exact["utilization"].as_f64().unwrap(),
                r[10].parse::<f64>().unwrap(),
            );
            assert!(close(a, b), "{k}: {a} {b}");
        }
        // The forecast, columns 13 (time_to_slip_s, empty when none) and 14 (slip_imminent).
        match monitor["time_to_slip_s"].as_f64() {
            Some(ts) => assert!(close(ts, r[13].parse::<f64>().unwrap()), "{k}"),
            None => assert!(
                r[13].is_empty() && monitor["time_to_slip_s"].is_null(),
                "{k}"
            ),
        }
        assert_eq!(
            monitor["slip_imminent"].as_bool().unwrap(),
            r[14] == "1",
            "{k}"
        );
    }
    let input = &by_topic["/soleguard/input"];
    let csv = read_trace(std::fs::read_to_string(&trace).unwrap().as_bytes()).unwrap();
    for (s, (_, v)) in csv.iter().zip(input) {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * b.abs();
        assert!(close(
            v["force_n"]["z"].as_f64().unwrap(),
            s.wrench.force[2]
        ));
        assert!(close(
            v["moment_nm"]["x"].as_f64().unwrap(),
            s.wrench.moment[0]
        ));
    }
    let changes = std::fs::read_to_string(&events).unwrap().lines().count() - 1;
    assert_eq!(by_topic["/soleguard/events"].len(), changes);
    assert!(changes >= 4, "the fast turn slips twice: {changes}");
    // With the exact limit there is no exact-limit monitor: its channel is not declared.
    let exact_out = d.join("run-exact.mcap");
    let run = replay(
        &trace,
        &[
            "--sole",
            "circle:0.12",
            "--mu",
            "0.25",
            "--limit",
            "exact",
            "--out-mcap",
        ]
        .iter()
        .copied()
        .chain([exact_out.to_str().unwrap()])
        .collect::<Vec<_>>(),
    );
    assert!(run.status.success());
    let bytes = std::fs::read(&exact_out).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut declared: Vec<String> = summary.channels.values().map(|c| c.topic.clone()).collect();
    declared.sort();
    let mut written: Vec<String> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap().channel.topic.clone())
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    written.sort();
    assert_eq!(declared, written);
    assert!(
        !declared
            .iter()
            .any(|t| t == "/soleguard/exact_limit_monitor"),
        "{declared:?}"
    );
}
