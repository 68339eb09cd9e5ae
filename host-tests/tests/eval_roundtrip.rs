//! `soleguard-eval` end to end: the built binary answers a batch of request lines, every error
//! case of its request format included, with exactly one JSON object per line, in order, and its numbers
//! are the ones the library gives for the same request.

use serde_json::Value;
use soleguard::{Contact, PressureLaw, Sole, Spin};
use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};

const RECT: &str = r#""sole": {"rect": {"l": 0.104, "w": 0.0708}}"#;
const CIRCLE: &str = r#""sole": {"circle": {"r": 0.12}}"#;

fn eval_batch(input: &str) -> Vec<Value> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_soleguard-eval"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn soleguard-eval");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "soleguard-eval exited with {}",
        out.status
    );
    let text = String::from_utf8(out.stdout).unwrap();
    text.lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap_or_else(|e| panic!("{l}: {e}")))
        .collect()
}

fn num(v: &Value, key: &str) -> f64 {
    v.get(key)
        .and_then(Value::as_f64)
        .unwrap_or_else(|| panic!("no number {key} in {v}"))
}

fn pair(v: &Value, key: &str) -> [f64; 2] {
    let a = v
        .get(key)
        .and_then(Value::as_array)
        .unwrap_or_else(|| panic!("no array {key} in {v}"));
    assert_eq!(a.len(), 2, "{v}");
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap()]
}

fn same(got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 1e-15 * want.abs().max(1e-300),
        "{got} vs {want}"
    );
}

/// An expected answer: numbers from the library, or an error containing some text.
enum Want {
    Values(Box<dyn Fn(&Value)>),
    Error(&'static str),
}

#[test]
fn every_line_gets_its_answer_in_order() {
    let (mu, fz) = (0.6, 176.4);
    let rect = Sole::rectangle(0.104, 0.0708).unwrap();
    let circle = Sole::circle(0.12).unwrap();
    let lin_rect = Contact::new(rect, mu, fz, [0.01, -0.005], PressureLaw::Linear).unwrap();
    let clip_rect = Contact::new(rect, mu, fz, [0.08, 0.05], PressureLaw::Clipped).unwrap();
    let clip_circle = Contact::new(circle, 0.25, fz, [0.05, -0.09], PressureLaw::Clipped).unwrap();

    let mut cases: Vec<(String, Want)> = vec![];
    let mut add = |line: String, want: Want| cases.push((line, want));

    // Answers.
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 176.4, "zmp": [0.01, -0.005], "query": {{"cor": {{"c": [0.03, 0.2], "s": 1}}}}}}"#
        ),
        Want::Values(Box::new(move |v| {
            let f = lin_rect.friction_at_cor([0.03, 0.2], Spin::Ccw);
            same(num(v, "fx"), f.fx);
            same(num(v, "fy"), f.fy);
            same(num(v, "mz"), f.mz);
            same(num(v, "m_cor"), f.m_cor);
            assert_eq!(v.as_object().unwrap().len(), 4, "{v}");
        })),
    );
    add(
        format!(
            r#"{{{CIRCLE}, "mu": 0.25, "fz": 176.4, "zmp": [0.05, -0.09], "pressure": "clipped", "model": "exact", "query": {{"cor": {{"c": [-0.5, 0.0], "s": -1}}}}}}"#
        ),
        Want::Values(Box::new(move |v| {
            let f = clip_circle.friction_at_cor([-0.5, 0.0], Spin::Cw);
            same(num(v, "fx"), f.fx);
            same(num(v, "fy"), f.fy);
            same(num(v, "mz"), f.mz);
            same(num(v, "m_cor"), f.m_cor);
        })),
    );
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 176.4, "zmp": [0.08, 0.05], "pressure": "clipped", "query": {{"translation": {{"v": [1, -2]}}}}}}"#
        ),
        Want::Values(Box::new(move |v| {
            let f = clip_rect.translation([1.0, -2.0]).unwrap();
            same(num(v, "fx"), f.fx);
            same(num(v, "fy"), f.fy);
            same(num(v, "mz"), f.mz);
            assert_eq!(v.as_object().unwrap().len(), 3, "{v}");
        })),
    );
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 176.4, "zmp": [0.01, -0.005], "pressure": "linear", "query": {{"limits": {{"f": [20, -35.5]}}}}}}"#
        ),
        Want::Values(Box::new(move |v| {
            let l = lin_rect.limits([20.0, -35.5]).unwrap();
            same(num(v, "mz_min"), l.mz_min);
            same(num(v, "mz_max"), l.mz_max);
            let (a, b) = (pair(v, "cor_min"), pair(v, "cor_max"));
            for k in 0..2 {
                same(a[k], l.cor_min[k]);
                same(b[k], l.cor_max[k]);
            }
        })),
    );
    add(
        format!(
            r#"{{{CIRCLE}, "mu": 0.25, "fz": 176.4, "zmp": [0.05, -0.09], "pressure": "clipped", "query": {{"utilization": {{"f": [10, 5], "mz": -1.5}}}}}}"#
        ),
        Want::Values(Box::new(move |v| {
            let u = clip_circle.utilization([10.0, 5.0], -1.5).unwrap();
            same(num(v, "utilization"), u);
            same(num(v, "mu_required"), u * 0.25);
        })),
    );

    // Errors, each followed implicitly by the next line: the tool goes on.
    let q = r#""query": {"limits": {"f": [0, 0]}}"#;
    add(String::new(), Want::Error("empty line"));
    add("   ".into(), Want::Error("empty line"));
    add("{\"sole\": ".into(), Want::Error("bad request"));
    add("this is not json".into(), Want::Error("bad request"));
    add("[1, 2, 3]".into(), Want::Error("bad request"));
    add(
        format!(r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, 0], {q}, "colour": "red"}}"#),
        Want::Error("unknown field `colour`"),
    );
    add(
        format!(
            r#"{{"sole": {{"rect": {{"l": 0.1, "w": 0.05, "h": 1}}}}, "mu": 0.6, "fz": 100, "zmp": [0, 0], {q}}}"#
        ),
        Want::Error("unknown field `h`"),
    );
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {{"cor": {{"c": [0, 0], "s": 1, "t": 0}}}}}}"#
        ),
        Want::Error("unknown field `t`"),
    );
    add(
        format!(r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {{"wobble": {{}}}}}}"#),
        Want::Error("unknown variant `wobble`"),
    );
    add(
        format!(r#"{{{RECT}, "mu": 0.6, "zmp": [0, 0], {q}}}"#),
        Want::Error("missing field `fz`"),
    );
    add(
        format!(r#"{{{RECT}, "mu": 0.6, "fz": 1e400, "zmp": [0, 0], {q}}}"#),
        Want::Error("out of range"),
    );
    add(
        format!(r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, -1e999], {q}}}"#),
        Want::Error("out of range"),
    );
    add(
        format!(r#"{{{RECT}, "mu": 0.6, "fz": 0, "zmp": [0, 0], {q}}}"#),
        Want::Error("fz must be > 0"),
    );
    add(
        format!(r#"{{{RECT}, "mu": 0.6, "fz": -20, "zmp": [0, 0], {q}}}"#),
        Want::Error("fz must be > 0"),
    );
    add(
        format!(r#"{{{RECT}, "mu": 0, "fz": 100, "zmp": [0, 0], {q}}}"#),
        Want::Error("mu must be > 0"),
    );
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0.11, 0], "pressure": "clipped", {q}}}"#
        ),
        Want::Error("outside the sole"),
    );
    add(
        format!(r#"{{{CIRCLE}, "mu": 0.6, "fz": 100, "zmp": [0.09, 0.09], {q}}}"#),
        Want::Error("outside the sole"),
    );
    add(
        format!(r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0.05, 0], {q}}}"#),
        Want::Error("outside the kern"),
    );
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {{"limits": {{"f": [36, 48]}}}}}}"#
        ),
        Want::Error("|f| >= mu fz"),
    );
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {{"limits": {{"f": [0, -75]}}}}}}"#
        ),
        Want::Error("|f| >= mu fz"),
    );
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {{"cor": {{"c": [0, 0], "s": 2}}}}}}"#
        ),
        Want::Error("must be 1 or -1"),
    );
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {{"translation": {{"v": [0, 0]}}}}}}"#
        ),
        Want::Error("must not be zero"),
    );
    add(
        format!(
            r#"{{"sole": {{"circle": {{"r": 0}}}}, "mu": 0.6, "fz": 100, "zmp": [0, 0], {q}}}"#
        ),
        Want::Error("sole size must be > 0"),
    );
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "model": "table", "query": {{"cor": {{"c": [0.1, 0], "s": 1}}}}}}"#
        ),
        Want::Error("answers only"),
    );
    add(
        format!(r#"{{{RECT}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "pressure": "quadratic", {q}}}"#),
        Want::Error("unknown variant `quadratic`"),
    );
    // And a good line after all that.
    add(
        format!(
            r#"{{{RECT}, "mu": 0.6, "fz": 176.4, "zmp": [0.01, -0.005], "query": {{"cor": {{"c": [0.03, 0.2], "s": 1}}}}}}"#
        ),
        Want::Values(Box::new(move |v| {
            let f = lin_rect.friction_at_cor([0.03, 0.2], Spin::Ccw);
            same(num(v, "mz"), f.mz);
        })),
    );

    let input: String = cases.iter().map(|(l, _)| format!("{l}\n")).collect();
    let answers = eval_batch(&input);
    assert_eq!(answers.len(), cases.len(), "one answer per line");
    for ((line, want), got) in cases.iter().zip(&answers) {
        assert!(got.is_object(), "{line} → {got}");
        match want {
            Want::Values(check) => {
                assert!(got.get("error").is_none(), "{line} → {got}");
                check(got);
            }
            Want::Error(text) => {
                let e = got
                    .get("error")
                    .and_then(Value::as_str)
                    .unwrap_or_else(|| panic!("{line:?} → {got}: expected an error"));
                assert!(
                    e.contains(text),
                    "{line:?} → {e:?}: expected it to say {text:?}"
                );
                assert_eq!(got.as_object().unwrap().len(), 1, "{got}");
            }
        }
    }
}

#[test]
fn answers_stream_line_by_line_and_a_last_line_needs_no_newline() {
    // Each answer is flushed before the next request is written.
    let mut child = Command::new(env!("CARGO_BIN_EXE_soleguard-eval"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn soleguard-eval");
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let line = format!(
        r#"{{{CIRCLE}, "mu": 0.6, "fz": 100, "zmp": [0, 0], "query": {{"limits": {{"f": [0, 0]}}}}}}"#
    );
    for _ in 0..3 {
        writeln!(stdin, "{line}").unwrap();
        stdin.flush().unwrap();
        let mut answer = String::new();
        stdout.read_line(&mut answer).unwrap();
        let v: Value = serde_json::from_str(&answer).unwrap();
        let want = (2.0 / 3.0) * 0.6 * 100.0 * 0.12;
        assert!((num(&v, "mz_max") - want).abs() < 1e-9 * want, "{v}");
    }
    write!(stdin, "{{oops").unwrap();
    drop(stdin);
    let mut rest = String::new();
    stdout.read_line(&mut rest).unwrap();
    assert!(rest.contains("error"), "{rest}");
    assert!(child.wait().unwrap().success());
}
