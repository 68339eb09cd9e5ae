//! Bad trace files: the replay tool names the line and the column, and exits non-zero.

use soleguard_host_tests::trace::{TraceErrorKind, read_trace};
use std::process::Command;

const HEADER: &str = "t_s,fx_n,fy_n,fz_n,mx_nm,my_nm,mz_nm\n";

fn replay_error(csv: &str) -> String {
    let dir = std::env::temp_dir().join(format!("soleguard-csv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // One file per content: the tests run in parallel.
    let mut h = std::collections::hash_map::DefaultHasher::new();
    std::hash::Hash::hash(csv, &mut h);
    let path = dir.join(format!("t{:x}.csv", std::hash::Hasher::finish(&h)));
    std::fs::write(&path, csv).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .arg(&path)
        .args(["--sole", "circle:0.12", "--mu", "0.25", "--frame", "ground"])
        .output()
        .unwrap();
    assert!(!out.status.success(), "a bad file must fail: {csv:?}");
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn non_number_names_line_and_column() {
    let csv = format!("{HEADER}0.000,1,2,100,0,0,0\n0.001,1,2,100,0,abc,0\n");
    let e = replay_error(&csv);
    assert!(e.contains("line 3, column `my_nm`"), "{e}");
    assert!(e.contains("`abc` is not a finite number"), "{e}");
    let e = read_trace(csv.as_bytes()).unwrap_err();
    assert_eq!((e.line, e.column.as_deref()), (3, Some("my_nm")));
}

#[test]
fn missing_column_in_header() {
    let csv = "t_s,fx_n,fz_n,mx_nm,my_nm,mz_nm\n0,1,100,0,0,0\n";
    let e = replay_error(csv);
    assert!(
        e.contains(
            "line 1, column `fy_n`: missing from the header (split on comma: `t_s` `fx_n` `fz_n`"
        ),
        "{e}"
    );
}

#[test]
fn missing_value_in_a_row() {
    let csv = format!("{HEADER}0.000,1,2,100,0,0,0\n0.001,1,2,100,0,0\n");
    let e = replay_error(&csv);
    assert!(e.contains("line 3, column `mz_nm`: missing value"), "{e}");
}

#[test]
fn wrong_header() {
    let csv = "time,fx,fy,fz,mx,my,mz\n0,1,2,100,0,0,0\n";
    let e = replay_error(csv);
    assert!(
        e.contains("line 1, column `t_s`: missing from the header (split on comma: `time` `fx`"),
        "{e}"
    );
    assert!(e.contains("--columns"), "{e}");
    // A file without any header: the first data row is reported as the header.
    let e = replay_error("0,1,2,100,0,0,0\n");
    assert!(e.contains("line 1, column `t_s`"), "{e}");
}

#[test]
fn empty_file_and_header_only() {
    let e = replay_error("");
    assert!(e.contains("empty file"), "{e}");
    let e = replay_error(HEADER);
    assert!(e.contains("no samples"), "{e}");
    assert_eq!(
        read_trace(&b""[..]).unwrap_err().kind,
        TraceErrorKind::Empty
    );
}

#[test]
fn extra_value_and_comments() {
    let csv = format!("# logger v1\n{HEADER}0,1,2,100,0,0,0,9\n");
    let e = replay_error(&csv);
    assert!(e.contains("line 3"), "{e}");
    assert!(e.contains("more values"), "{e}");
}

#[test]
fn repeated_and_backward_times_name_the_line() {
    let row = |t: &str| format!("{t},0,0,150,0,0,0\n");
    let csv = format!("{HEADER}{}{}{}", row("0.000"), row("0.001"), row("0.001"));
    let e = replay_error(&csv);
    assert!(e.contains("line 4, column `t_s`"), "{e}");
    assert!(e.contains("repeats 0.001 s on line 3"), "{e}");
    let csv = format!(
        "# logger\n{HEADER}{}{}{}",
        row("0.000"),
        row("0.002"),
        row("0.001")
    );
    let e = replay_error(&csv);
    assert!(e.contains("line 5, column `t_s`"), "{e}");
    assert!(e.contains("goes back from 0.002 s on line 4"), "{e}");
    // Within one microsecond (the monitor's clock step) is a repeat too.
    let csv = format!("{HEADER}{}{}", row("0.0010000"), row("0.0010004"));
    let e = replay_error(&csv);
    assert!(
        e.contains("line 3, column `t_s`") && e.contains("1 µs"),
        "{e}"
    );
}

#[test]
fn absurd_times_name_the_line() {
    for t in ["1e308", "-1e308", "1.781e12"] {
        let csv = format!("{HEADER}0,0,0,150,0,0,0\n{t},0,0,150,0,0,0\n");
        let e = replay_error(&csv);
        assert!(e.contains("line 3, column `t_s`"), "{t}: {e}");
        assert!(e.contains("must be seconds"), "{t}: {e}");
        let e = read_trace(csv.as_bytes()).unwrap_err();
        assert_eq!(
            (e.line, e.column.as_deref()),
            (3, Some("t_s")),
            "{t}: {:?}",
            e.kind
        );
        assert!(matches!(e.kind, TraceErrorKind::TimeOutOfRange { .. }));
    }
}

#[test]
fn bad_contact_threshold_is_explained() {
    for fz_min in ["0", "-5", "NaN", "inf"] {
        let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
            .args([
                "x.csv",
                "--sole",
                "circle:0.12",
                "--mu",
                "0.3",
                "--frame",
                "ground",
            ])
            .arg(format!("--fz-min={fz_min}"))
            .output()
            .unwrap();
        assert!(!out.status.success(), "{fz_min}");
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains("--fz-min"), "{fz_min}: {e}");
    }
}

#[test]
fn bad_arguments_are_explained() {
    let out = Command::new(env!("CARGO_BIN_EXE_soleguard-replay"))
        .args([
            "x.csv", "--sole", "square:1", "--mu", "0.3", "--frame", "ground",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr)
            .contains("expected circle:R, rect:LxW or polygon:x1,y1;x2,y2;...")
    );
}
