//! The `soleguard-eval` protocol: one JSON request per input line, one JSON answer per line.
//!
//! A request names a loaded sole and one question about its friction:
//! ```text
//! {"sole": {"rect": {"l": 0.104, "w": 0.0708}} | {"circle": {"r": 0.12}}
//!        | {"polygon": {"v": [[x1, y1], [x2, y2], ...]}},  (3–16 counter-clockwise vertices
//!                                                      of a convex sole about its origin, m)
//!  "mu": 0.6, "fz": 176.4, "zmp": [px, py],
//!  "pressure": "linear" | "clipped",                  (optional, default "linear")
//!  "model": "exact" | "table",                        (optional, default "exact";
//!                                                      "table": limits and utilization only)
//!  "query": {"cor": {"c": [xc, yc], "s": 1}}          → {"fx", "fy", "mz", "m_cor"}
//!         | {"translation": {"v": [vx, vy]}}          → {"fx", "fy", "mz"}
//!         | {"limits": {"f": [fx, fy]}}               → {"mz_min", "mz_max", "cor_min", "cor_max"}
//!         | {"utilization": {"f": [fx, fy], "mz": m}} → {"utilization", "mu_required"}}
//! ```
//! SI units: m, N, N·m. `s = +1` is counter-clockwise rotation of the sole seen from above,
//! `s = -1` clockwise. Forces and moments are friction on the sole; moments are about the sole
//! centre `o`, except `m_cor` (about the CoR). `v` is the sliding-velocity direction.
//!
//! Every input line gets exactly one answer line, in order. A line that is not a valid request
//! gets `{"error": "..."}` saying what is wrong: malformed JSON, an unknown or missing field, a
//! number that is not finite (JSON has no NaN; a literal like `1e400` overflows), `s ∉ {1, -1}`,
//! `fz ≤ 0`, `mu ≤ 0`, a ZMP on or outside the sole, linear pressure with the ZMP outside the kern,
//! `|f| ≥ μ fz` for `limits`, a zero `v`, or a finite number outside the model's supported range
//! (`soleguard::model::range`: sizes 1e-6..=1e3 m with aspect ≤ 1e3, `fz` 1e-6..=1e9 N, `mu`
//! 1e-3..=10, utilization loads `|f| ≤ 1e12` N and `|mz| ≤ 1e15` N·m, CoR `|c| ≤ 1e12` m); the
//! error names the field. An empty (or all-blank) line is an error line too (`"empty line"`), so
//! that the answer count always equals the line count. No line can stop the stream: should the
//! model ever panic on one (a bug), that line answers `{"error": "internal: ..."}` and the
//! following lines are answered as usual.

use serde::Deserialize;
use serde_json::{Value, json};
use soleguard::model::range::Field;
use soleguard::{Contact, ContactError, PressureLaw, Sole, SoleError, Spin};
use std::io::{self, BufRead, Write};

/// One request line.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Request {
    /// The sole shape.
    pub sole: SoleSpec,
    /// Friction coefficient.
    pub mu: f64,
    /// Normal force (N).
    pub fz: f64,
    /// ZMP in the sole frame (m).
    pub zmp: [f64; 2],
    /// Normal-pressure law.
    #[serde(default)]
    pub pressure: PressureSpec,
    /// Which model answers.
    #[serde(default)]
    pub model: ModelSpec,
    /// The question.
    pub query: Query,
}

/// The sole shape of a request.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum SoleSpec {
    /// Rectangle with half-length `l` and half-width `w` (m).
    Rect(RectSpec),
    /// Circle of radius `r` (m).
    Circle(CircleSpec),
    /// Convex polygon (m).
    Polygon(PolygonSpec),
}

/// Polygon vertices (m, sole frame), counter-clockwise, the origin strictly inside.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PolygonSpec {
    /// Vertices `[x, y]` (m).
    pub v: Vec<[f64; 2]>,
}

/// Rectangle half-sizes (m).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RectSpec {
    /// Half-length along x (m).
    pub l: f64,
    /// Half-width along y (m).
    pub w: f64,
}

/// Circle radius (m).
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    /// Radius (m).
    pub r: f64,
}

/// The pressure law of a request.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum PressureSpec {
    /// Linear law (Eqs. 6–12); ZMP in the kern.
    #[default]
    Linear,
    /// Clipped (partial-contact) law; any ZMP strictly inside the sole.
    Clipped,
}

/// The model of a request.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ModelSpec {
    /// The exact f64 model.
    #[default]
    Exact,
    /// The friction-limit tables, through the firmware's lookup (`limits`, `utilization`).
    Table,
}

pub use crate::eval_request::{CorQuery, ForceQuery, Query, TranslationQuery, UtilizationQuery};

/// The answer line (always a JSON object) for one input line.
pub fn answer_line(line: &str) -> Value {
    match answer_str(line) {
        Ok(v) => v,
        Err(e) => json!({ "error": e }),
    }
}

fn answer_str(line: &str) -> Result<Value, String> {
    if line.trim().is_empty() {
        return Err("empty line".into());
    }
    let req: Request = serde_json::from_str(line)
        .map_err(|e| format!("bad request: {}", bounded(&e.to_string())))?;
    answer(&req)
}

/// An error text with every backtick-quoted piece of the input longer than
/// [`soleguard_logs::excerpt::MAX_CHARS`] cut to an escaped excerpt naming its size, and the
/// whole cut beyond 400 characters: a 50 MB sole string makes a short error line.
pub fn bounded(text: &str) -> String {
    let mut out = String::new();
    for (k, piece) in text.split('`').enumerate() {
        if k > 0 {
            out.push('`');
        }
        if k % 2 == 1 && piece.chars().count() > soleguard_logs::excerpt::MAX_CHARS {
            out.push_str(&soleguard_logs::excerpt::excerpt(piece));
        } else {
            out.push_str(piece);
        }
    }
    if out.chars().count() > 400 {
        let head: String = out.chars().take(400).collect();
        return format!("{head}… ({} bytes)", text.len());
    }
    out
}

/// Why a request's sole was refused: the model's reason, or a vertex far beyond any sole.
enum Refused {
    Sole(SoleError),
    Vertex(String),
}

/// The vertex named when there is one, else the model's reason.
fn refused(vertex: Option<String>, e: SoleError) -> Refused {
    vertex.map_or(Refused::Sole(e), Refused::Vertex)
}

/// Answers a parsed request, or says why it cannot be answered.
pub fn answer(req: &Request) -> Result<Value, String> {
    check_finite(req)?;
    let sole = match req.sole {
        SoleSpec::Rect(RectSpec { l, w }) => Sole::rectangle(l, w).map_err(Refused::Sole),
        SoleSpec::Circle(CircleSpec { r }) => Sole::circle(r).map_err(Refused::Sole),
        // A refused polygon with a vertex far beyond any sole: that vertex is the cause.
        SoleSpec::Polygon(ref p) => {
            Sole::polygon(&p.v).map_err(|e| refused(soleguard_logs::sole::vertex_beyond(&p.v), e))
        }
    }
    .map_err(|e| match e {
        Refused::Sole(e) => sole_error(e),
        Refused::Vertex(m) => format!("sole.polygon.v: {m}"),
    })?;
    let law = match req.pressure {
        PressureSpec::Linear => PressureLaw::Linear,
        PressureSpec::Clipped => PressureLaw::Clipped,
    };
    let contact =
        Contact::new(sole, req.mu, req.fz, req.zmp, law).map_err(|e| request_error(req, e))?;
    check_query_range(req)?;
    if req.model == ModelSpec::Table {
        return crate::eval_table::answer(sole, req.mu, req.fz, req.zmp, &req.query);
    }
    let out = match req.query {
        Query::Cor(CorQuery { c, s }) => {
            let spin = if s == 1.0 {
                Spin::Ccw
            } else if s == -1.0 {
                Spin::Cw
            } else {
                return Err(format!("query.cor.s must be 1 or -1, got {s}"));
            };
            let f = contact.friction_at_cor(c, spin);
            json!({ "fx": f.fx, "fy": f.fy, "mz": f.mz, "m_cor": f.m_cor })
        }
        Query::Translation(TranslationQuery { v }) => {
            let f = contact.translation(v).map_err(|e| request_error(req, e))?;
            json!({ "fx": f.fx, "fy": f.fy, "mz": f.mz })
        }
        Query::Limits(ForceQuery { f }) => {
            let l = contact.limits(f).map_err(|e| request_error(req, e))?;
            json!({
                "mz_min": l.mz_min,
                "mz_max": l.mz_max,
                "cor_min": l.cor_min,
                "cor_max": l.cor_max,
            })
        }
        Query::Utilization(UtilizationQuery { f, mz }) => {
            let u = contact
                .utilization(f, mz)
                .map_err(|e| request_error(req, e))?;
            json!({ "utilization": u, "mu_required": u * req.mu })
        }
    };
    // serde_json writes a non-finite f64 as null: never let that pass as an answer.
    if !all_finite(&out) {
        return Err(format!(
            "internal: the model returned a non-finite value: {out}"
        ));
    }
    Ok(out)
}

fn all_finite(v: &Value) -> bool {
    match v {
        Value::Null => false,
        Value::Number(n) => n.as_f64().is_some_and(f64::is_finite),
        Value::Array(a) => a.iter().all(all_finite),
        Value::Object(o) => o.values().all(all_finite),
        _ => true,
    }
}

/// Names the first non-finite number of the request (JSON has no NaN or infinity, but a
/// request built in code can carry them, and serde maps overflowing literals to infinity).
fn check_finite(req: &Request) -> Result<(), String> {
    let mut nums: Vec<(String, f64)> = vec![];
    match req.sole {
        SoleSpec::Rect(RectSpec { l, w }) => {
            nums.extend([("sole.rect.l".into(), l), ("sole.rect.w".into(), w)])
        }
        SoleSpec::Circle(CircleSpec { r }) => nums.push(("sole.circle.r".into(), r)),
        SoleSpec::Polygon(ref p) => {
            for (i, v) in p.v.iter().enumerate() {
                nums.push((format!("sole.polygon.v[{i}][0]"), v[0]));
                nums.push((format!("sole.polygon.v[{i}][1]"), v[1]));
            }
        }
    }
    let mut nums: Vec<(&str, f64)> = nums.iter().map(|(n, x)| (n.as_str(), *x)).collect();
    nums.extend([("mu", req.mu), ("fz", req.fz)]);
    nums.extend([("zmp[0]", req.zmp[0]), ("zmp[1]", req.zmp[1])]);
    match req.query {
        Query::Cor(q) => nums.extend([("query.cor.c[0]", q.c[0]), ("query.cor.c[1]", q.c[1])]),
        Query::Translation(q) => nums.extend([
            ("query.translation.v[0]", q.v[0]),
            ("query.translation.v[1]", q.v[1]),
        ]),
        Query::Limits(q) => {
            nums.extend([("query.limits.f[0]", q.f[0]), ("query.limits.f[1]", q.f[1])])
        }
        Query::Utilization(q) => nums.extend([
            ("query.utilization.f[0]", q.f[0]),
            ("query.utilization.f[1]", q.f[1]),
            ("query.utilization.mz", q.mz),
        ]),
    }
    match nums.iter().find(|(_, x)| !x.is_finite()) {
        Some((name, x)) => Err(format!("{name} is not finite ({x})")),
        None => Ok(()),
    }
}

/// The query's numbers that the model bounds (`soleguard::model::range`), checked for both
/// models: a CoR coordinate beyond `COR_MAX`, a utilization load beyond `FORCE_MAX`/`MOMENT_MAX`.
fn check_query_range(req: &Request) -> Result<(), String> {
    let mut nums: Vec<(String, f64, Field)> = vec![];
    match req.query {
        Query::Cor(q) => {
            for (i, c) in q.c.iter().enumerate() {
                nums.push((format!("query.cor.c[{i}]"), *c, Field::Cor));
            }
        }
        Query::Utilization(q) => {
            for (i, f) in q.f.iter().enumerate() {
                nums.push((format!("query.utilization.f[{i}]"), *f, Field::Force));
            }
            nums.push(("query.utilization.mz".into(), q.mz, Field::Mz));
        }
        Query::Translation(_) | Query::Limits(_) => {}
    }
    match nums.into_iter().find(|(_, x, field)| !field.contains(*x)) {
        Some((name, x, field)) => Err(out_of_range(&name, x, field)),
        None => Ok(()),
    }
}

/// `"<name> = <x> is outside the model's supported range ..."`.
fn out_of_range(name: &str, x: f64, field: Field) -> String {
    let (lo, hi, unit) = field.bounds();
    if lo > 0.0 {
        format!("{name} = {x:e} is outside the model's supported range {lo:e} ..= {hi:e}{unit}")
    } else {
        format!("{name} = {x:e} is outside the model's supported range |x| <= {hi:e}{unit}")
    }
}

/// [`contact_error`], with an out-of-range input named by its request field and value.
fn request_error(req: &Request, e: ContactError) -> String {
    let ContactError::OutOfRange { field } = e else {
        return contact_error(e);
    };
    let (name, x) = match (field, &req.sole) {
        (Field::SoleL, SoleSpec::Rect(s)) => ("sole.rect.l", s.l),
        (Field::SoleW, SoleSpec::Rect(s)) => ("sole.rect.w", s.w),
        (Field::SoleAspect, SoleSpec::Rect(s)) => {
            ("sole.rect (l/w or w/l)", (s.l / s.w).max(s.w / s.l))
        }
        (Field::SoleR, SoleSpec::Circle(s)) => ("sole.circle.r", s.r),
        (Field::Fz, _) => ("fz", req.fz),
        (Field::Mu, _) => ("mu", req.mu),
        (Field::PolygonSize | Field::PolygonAspect, SoleSpec::Polygon(p)) => {
            let Ok(sole) = Sole::polygon(&p.v) else {
                return contact_error(e);
            };
            let (small, large) = sole.extent();
            if field == Field::PolygonAspect {
                (
                    "sole.polygon (largest vertex distance / inradius)",
                    large / small,
                )
            } else if Field::PolygonSize.contains(small) {
                ("sole.polygon (largest vertex distance)", large)
            } else {
                ("sole.polygon (inradius)", small)
            }
        }
        _ => return contact_error(e),
    };
    out_of_range(name, x, field)
}

fn sole_error(e: SoleError) -> String {
    match e {
        SoleError::NonFinite => "sole size is not finite".into(),
        SoleError::NonPositive => "sole size must be > 0 m".into(),
        // The polygon's own refusals name the problem (count, vertex index, orientation, …).
        other => format!("sole.polygon.v: {other}"),
    }
}

/// A sentence for each way the model refuses a contact or a query.
pub fn contact_error(e: ContactError) -> String {
    match e {
        ContactError::NonFinite => "an input is not finite".into(),
        ContactError::NonPositiveFz => "fz must be > 0 N (the sole pressing on the ground; no contact otherwise): plate data often use the action-force sign (the foot's force on the plate), negate it".into(),
        ContactError::NonPositiveMu => "mu must be > 0".into(),
        ContactError::ZmpOutsideSole => "zmp is on or outside the sole boundary: the foot tips (if the load looks normal, check the zmp's frame and sign: px = -My/Fz, py = Mx/Fz about the sole centre)".into(),
        ContactError::ZmpOutsideKern => {
            "zmp is outside the kern: linear pressure would go negative (use \"pressure\": \"clipped\")"
                .into()
        }
        ContactError::ForceAtLimit => {
            "|f| >= mu fz: no centre of rotation gives this force (the foot slides)".into()
        }
        ContactError::ZeroVelocity => "query.translation.v must not be zero".into(),
        ContactError::OutOfRange { .. } => e.to_string(),
    }
}

/// [`answer_line`], except that a panic (a bug: the model and this tool are meant never to
/// panic) becomes this line's `{"error": "internal: ..."}` instead of ending the stream.
pub fn answer_line_guarded(line: &str) -> Value {
    guarded(|| answer_line(line))
}

/// The value of `f`, or an `{"error": "internal: ..."}` object if it panics.
fn guarded(f: impl FnOnce() -> Value + std::panic::UnwindSafe) -> Value {
    match std::panic::catch_unwind(f) {
        Ok(v) => v,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "no message".into());
            json!({ "error": format!("internal: the evaluation panicked (a bug, please report): {msg}") })
        }
    }
}

/// Reads request lines from `input` until end of file and writes one answer line for each to
/// `output`, flushing after every line. Fails only on an I/O error.
pub fn run<R: BufRead, W: Write>(mut input: R, mut output: W) -> io::Result<()> {
    let mut buf = Vec::new();
    loop {
        buf.clear();
        if input.read_until(b'\n', &mut buf)? == 0 {
            return Ok(());
        }
        if buf.last() == Some(&b'\n') {
            buf.pop();
            if buf.last() == Some(&b'\r') {
                buf.pop();
            }
        }
        let answer = match std::str::from_utf8(&buf) {
            Ok(line) => answer_line_guarded(line),
            Err(e) => json!({ "error": format!("line is not UTF-8: {e}") }),
        };
        writeln!(output, "{answer}")?;
        output.flush()?;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(line: &str) -> String {
        let v = answer_line(line);
        v.get("error")
            .and_then(Value::as_str)
            .unwrap_or_else(|| panic!("expected an error for {line}, got {v}"))
            .to_string()
    }

    const BASE: &str = r#""sole": {"rect": {"l": 0.104, "w": 0.0708}}, "mu": 0.6, "fz": 176.4, "zmp": [0.01, 0.0]"#;

    #[test]
    fn parses_a_full_request() {
        let r: Request = serde_json::from_str(&format!(
            r#"{{{BASE}, "pressure": "clipped", "model": "exact", "query": {{"cor": {{"c": [0.1, -0.2], "s": -1}}}}}}"#
        ))
        .unwrap();
        assert_eq!(
            r.sole,
            SoleSpec::Rect(RectSpec {
                l: 0.104,
                w: 0.0708
            })
        );
        assert_eq!(r.pressure, PressureSpec::Clipped);
        assert_eq!(
            r.query,
            Query::Cor(CorQuery {
                c: [0.1, -0.2],
                s: -1.0
            })
        );
        let r: Request = serde_json::from_str(
            r#"{"sole": {"circle": {"r": 0.12}}, "mu": 0.25, "fz": 10, "zmp": [0, 0], "query": {"utilization": {"f": [1, 2], "mz": 0.5}}}"#,
        )
        .unwrap();
        assert_eq!(r.pressure, PressureSpec::Linear);
        assert_eq!(r.model, ModelSpec::Exact);
        assert_eq!(
            r.query,
            Query::Utilization(UtilizationQuery {
                f: [1.0, 2.0],
                mz: 0.5
            })
        );
    }

    /// The paper's rectangle as a polygon request.
    const POLY: &str = r#""sole": {"polygon": {"v": [[-0.104, -0.0708], [0.104, -0.0708], [0.104, 0.0708], [-0.104, 0.0708]]}}, "mu": 0.6, "fz": 176.4, "zmp": [0.01, 0.0]"#;

    #[test]
    fn polygon_requests_answer_like_the_rectangle_and_bad_ones_are_errors() {
        for q in [
            r#""query": {"cor": {"c": [0.1, -0.2], "s": -1}}"#,
            r#""query": {"translation": {"v": [1, 2]}}"#,
            r#""query": {"limits": {"f": [30, -10]}}"#,
            r#""query": {"utilization": {"f": [30, -10], "mz": 2.5}}"#,
        ] {
            let a = answer_line(&format!("{{{BASE}, {q}}}"));
            let b = answer_line(&format!("{{{POLY}, {q}}}"));
            let (a, b) = (a.as_object().unwrap(), b.as_object().unwrap());
            assert_eq!(
                a.keys().collect::<Vec<_>>(),
                b.keys().collect::<Vec<_>>(),
                "{q}"
            );
            for (k, x) in a {
                let flat = |v: &Value| match v {
                    Value::Array(xs) => xs.iter().filter_map(Value::as_f64).collect(),
                    _ => vec![v.as_f64().unwrap()],
                };
                for (x, y) in flat(x).into_iter().zip(flat(&b[k])) {
                    assert!(
                        (x - y).abs() <= 1e-9 * (1.0 + x.abs()),
                        "{q} {k}: {x} vs {y}"
                    );
                }
            }
        }
        let q = r#""mu": 0.6, "fz": 176.4, "zmp": [0, 0], "query": {"limits": {"f": [0, 0]}}"#;
        let sole = |v: &str| format!(r#"{{"sole": {{"polygon": {{"v": {v}}}}}, {q}}}"#);
        assert!(err(&sole("[[0.1, 0], [0, -0.1], [-0.1, 0], [0, 0.1]]")).contains("clockwise"));
        assert!(err(&sole("[[0.1, 0], [0, 0.1]]")).contains("3 to 16 vertices, got 2"));
        assert!(
            err(&sole("[[0.1, 0], [0.1, 0], [0, 0.1], [-0.1, 0]]")).contains("vertex 1 repeats")
        );
        assert!(err(&sole("[[0.2, 0.1], [0.3, 0.1], [0.2, 0.2]]")).contains("origin"));
        let e = err(&sole("[[0.1, 0], [0, 1e400], [-0.1, 0]]"));
        assert!(
            e.contains("not finite") || e.contains("out of range"),
            "{e}"
        );
        // Built in code, a non-finite vertex is named by its field.
        let mut r: Request =
            serde_json::from_str(&sole("[[0.1, 0], [0, 0.1], [-0.1, 0]]")).unwrap();
        if let SoleSpec::Polygon(p) = &mut r.sole {
            p.v[1][1] = f64::NAN;
        }
        assert!(
            answer(&r)
                .unwrap_err()
                .contains("sole.polygon.v[1][1] is not finite")
        );
        assert!(err(&sole("[[0.1, 0, 3], [0, 0.1], [-0.1, 0]]")).starts_with("bad request"));
        let huge = err(&sole("[[-2e3, -2e3], [2e3, -2e3], [0, 2e3]]"));
        assert!(
            huge.starts_with("sole.polygon (inradius) = 1.236"),
            "{huge}"
        );
        let long = err(&sole("[[-0.1, -0.1], [1.2e3, 0], [-0.1, 0.1]]"));
        assert!(
            long.starts_with("sole.polygon (largest vertex distance) = 1.2"),
            "{long}"
        );
        assert!(
            long.contains("outside the model's supported range"),
            "{long}"
        );
    }

    #[test]
    fn malformed_and_unknown_input_is_an_error() {
        assert_eq!(err(""), "empty line");
        assert_eq!(err("   \t"), "empty line");
        assert!(err("{").starts_with("bad request"));
        assert!(err("[1, 2]").starts_with("bad request"));
        assert!(err("not json").starts_with("bad request"));
        let q = r#""query": {"limits": {"f": [0, 0]}}"#;
        assert!(err(&format!("{{{BASE}, {q}, \"extra\": 1}}")).contains("unknown field `extra`"));
        assert!(err(&format!("{{{BASE}, {q}}} {{}}")).contains("trailing"));
        assert!(
            err(r#"{"sole": {"rect": {"l": 0.1, "w": 0.1, "r": 1}}, "mu": 0.6, "fz": 1, "zmp": [0, 0], "query": {"limits": {"f": [0, 0]}}}"#)
                .contains("unknown field `r`")
        );
        assert!(
            err(r#"{"sole": {"square": {"l": 0.1}}, "mu": 0.6, "fz": 1, "zmp": [0, 0], "query": {"limits": {"f": [0, 0]}}}"#)
                .contains("unknown variant `square`")
        );
        assert!(
            err(&format!(
                "{{{BASE}, \"query\": {{\"limits\": {{\"f\": [0, 0], \"g\": 1}}}}}}"
            ))
            .contains("unknown field `g`")
        );
        assert!(
            err(&format!("{{{BASE}, \"query\": {{\"spin\": {{}}}}}}"))
                .contains("unknown variant `spin`")
        );
        assert!(
            err(&format!("{{{BASE}, \"pressure\": \"cubic\", {q}}}"))
                .contains("unknown variant `cubic`")
        );
        assert!(err(&format!("{{{BASE}}}")).contains("missing field `query`"));
        assert!(
            err(&format!(
                "{{{BASE}, \"query\": {{\"limits\": {{\"f\": [0]}}}}}}"
            ))
            .starts_with("bad request")
        );
    }

    #[test]
    fn non_finite_numbers_are_errors() {
        // JSON has no NaN/Infinity literals; an overflowing literal must not slip through as inf.
        assert!(
            err(&format!(
                "{{{BASE}, \"query\": {{\"limits\": {{\"f\": [NaN, 0]}}}}}}"
            ))
            .starts_with("bad request")
        );
        let e = err(&format!(
            "{{{BASE}, \"query\": {{\"limits\": {{\"f\": [1e400, 0]}}}}}}"
        ));
        assert!(
            e.contains("not finite") || e.contains("out of range"),
            "{e}"
        );
        let mut r: Request = serde_json::from_str(&format!(
            "{{{BASE}, \"query\": {{\"limits\": {{\"f\": [0, 0]}}}}}}"
        ))
        .unwrap();
        r.fz = f64::NAN;
        assert_eq!(answer(&r).unwrap_err(), "fz is not finite (NaN)");
        r.fz = 1.0;
        r.query = Query::Utilization(UtilizationQuery {
            f: [0.0, 0.0],
            mz: f64::INFINITY,
        });
        assert_eq!(
            answer(&r).unwrap_err(),
            "query.utilization.mz is not finite (inf)"
        );
    }

    #[test]
    fn bad_sole_and_table_model_are_errors_before_the_model_runs() {
        let q = r#""query": {"limits": {"f": [0, 0]}}"#;
        assert_eq!(
            err(&format!(
                r#"{{"sole": {{"circle": {{"r": -1}}}}, "mu": 0.6, "fz": 1, "zmp": [0, 0], {q}}}"#
            )),
            "sole size must be > 0 m"
        );
        let cor = r#""query": {"cor": {"c": [0.1, 0], "s": 1}}"#;
        assert!(err(&format!("{{{BASE}, \"model\": \"table\", {cor}}}")).contains("table"));
    }

    #[test]
    fn a_panic_is_this_line_s_internal_error() {
        let v = guarded(|| panic!("boom {}", 7));
        let e = v["error"].as_str().unwrap();
        assert!(e.starts_with("internal") && e.contains("boom 7"), "{e}");
        let v = guarded(|| std::panic::panic_any(3u8));
        assert!(v["error"].as_str().unwrap().contains("no message"), "{v}");
        assert_eq!(guarded(|| json!({"u": 1})), json!({"u": 1}));
    }

    #[test]
    fn out_of_range_errors_name_the_request_field() {
        let util = r#""query": {"utilization": {"f": [1, 0], "mz": 0}}"#;
        let rect = |l: f64, w: f64| {
            err(&format!(
                r#"{{"sole": {{"rect": {{"l": {l}, "w": {w}}}}}, "mu": 0.6, "fz": 100, "zmp": [0, 0], {util}}}"#
            ))
        };
        assert!(rect(2e3, 1.0).starts_with("sole.rect.l = 2e3 is outside"));
        assert!(rect(1.0, 1e-7).starts_with("sole.rect.w = 1e-7 is outside"));
        assert!(rect(1.0, 1e-4).starts_with("sole.rect (l/w or w/l) = 1e4 is outside"));
        let q = |query: &str| err(&format!("{{{BASE}, {query}}}"));
        assert!(
            q(r#""query": {"utilization": {"f": [0, -2e12], "mz": 0}}"#)
                .starts_with("query.utilization.f[1] = -2e12 is outside")
        );
        assert!(
            q(r#""query": {"utilization": {"f": [0, 0], "mz": 1e16}}"#)
                .starts_with("query.utilization.mz = 1e16 is outside")
        );
        assert!(
            q(r#""query": {"cor": {"c": [0, -1e13], "s": 1}}"#)
                .starts_with("query.cor.c[1] = -1e13 is outside")
        );
    }

    #[test]
    fn run_answers_every_line_in_order() {
        let input = b"\n{\r\n[]";
        let mut out = Vec::new();
        run(&input[..], &mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        assert_eq!(lines[0], r#"{"error":"empty line"}"#);
        assert!(lines[1].contains("bad request") && lines[2].contains("bad request"));
        let mut out = Vec::new();
        run(&b"\xff\xfe\n"[..], &mut out).unwrap();
        assert!(String::from_utf8(out).unwrap().contains("not UTF-8"));
    }
}
