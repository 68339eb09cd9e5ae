//! A sole as text, as `soleguard-replay --sole` takes it and a mounting file's `[generator]`
//! table stores it: `circle:R` (radius), `rect:LxW` (half-length × half-width) or
//! `polygon:x1,y1;x2,y2;...` (convex, counter-clockwise vertices about the origin), metres.

use crate::excerpt::excerpt;
use soleguard::Sole;

/// A vertex coordinate beyond this (m) is named as the cause when a polygon is refused: no foot
/// is a kilometre long, and far beyond it the polygon's own checks overflow (a vertex of `1e300`
/// made "vertex 1 is collinear").
pub const MAX_VERTEX_M: f64 = 1.0e3;

/// The polygon `v` as a sole; when it is refused and a vertex lies beyond ±[`MAX_VERTEX_M`], the
/// error names that vertex (metres?) instead of what the overflow made of it.
pub fn polygon(v: &[[f64; 2]]) -> Result<Sole, String> {
    Sole::polygon(v).map_err(|e| vertex_beyond(v).unwrap_or_else(|| e.to_string()))
}

/// The first vertex beyond ±[`MAX_VERTEX_M`], as the sentence a refused polygon's error gives.
pub fn vertex_beyond(v: &[[f64; 2]]) -> Option<String> {
    let i = v
        .iter()
        .position(|p| p.iter().any(|x| x.is_nan() || x.abs() > MAX_VERTEX_M))?;
    Some(format!(
        "vertex {} ({:e}, {:e}) is beyond ±{MAX_VERTEX_M} m: not a sole (metres?)",
        i + 1,
        v[i][0],
        v[i][1]
    ))
}

/// Parses sole text: `circle:R`, `rect:LxW` (half-length × half-width) or
/// `polygon:x1,y1;x2,y2;...` (3 to 16 counter-clockwise vertices), metres. The error
/// quotes the text as `--sole TEXT`, the command-line option it usually comes from.
pub fn parse_sole(s: &str) -> Result<Sole, String> {
    let full = s;
    let s = &excerpt(s);
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("`{}` in `--sole {s}` is not a number", excerpt(t)))
    };
    let sole = if let Some(r) = full.strip_prefix("circle:") {
        Sole::circle(num(r)?)
    } else if let Some(lw) = full.strip_prefix("rect:") {
        let (l, w) = lw
            .split_once('x')
            .ok_or_else(|| format!("`--sole {s}`: expected rect:LxW, e.g. rect:0.104x0.0708"))?;
        Sole::rectangle(num(l)?, num(w)?)
    } else if let Some(vs) = full.strip_prefix("polygon:") {
        let mut v = Vec::new();
        // One trailing `;` is allowed; an empty vertex between others is a typo, not skipped.
        let cells: Vec<&str> = vs.strip_suffix(';').unwrap_or(vs).split(';').collect();
        let all_empty = cells.iter().all(|t| t.trim().is_empty());
        for (i, xy) in cells.iter().enumerate() {
            if xy.trim().is_empty() {
                if all_empty {
                    continue;
                }
                return Err(format!(
                    "`--sole {s}`: vertex {} is empty (expected polygon:x1,y1;x2,y2;...)",
                    i + 1
                ));
            }
            let (x, y) = xy.split_once(',').ok_or_else(|| {
                format!(
                    "`--sole {s}`: expected polygon:x1,y1;x2,y2;... (vertex `{}` has no comma)",
                    excerpt(xy)
                )
            })?;
            v.push([num(x)?, num(y)?]);
        }
        return polygon(&v).map_err(|e| format!("`--sole {s}`: {e}"));
    } else {
        return Err(format!(
            "`--sole {s}`: expected circle:R, rect:LxW or polygon:x1,y1;x2,y2;... (metres; L, W \
             half-length and half-width; polygon vertices counter-clockwise about the origin)"
        ));
    };
    sole.map_err(|e| format!("`--sole {s}`: {e}"))
}

/// Vertex lines read from a sole file before it is refused (a polygon has at most 16).
const MAX_FILE_VERTICES: usize = 64;

/// The most bytes of a sole file read: a polygon of 16 vertices with comments fits many times.
pub const MAX_SOLE_FILE_BYTES: u64 = 64 << 10;

/// Parses a sole file (`soleguard-replay --sole-file`; `name` names it in errors): blank lines
/// and `#` comments are skipped; what is left is either one line of sole text ([`parse_sole`]),
/// or one polygon vertex per line, `x, y` or `x y` (metres, counter-clockwise about the origin).
pub fn parse_sole_file(text: &str, name: &str) -> Result<Sole, String> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty())
        .collect();
    let Some(&(first_no, first)) = lines.first() else {
        return Err(format!(
            "{name}: no sole in the file (empty or only comments)"
        ));
    };
    if first.contains(':') {
        if let Some((no, _)) = lines.get(1) {
            return Err(format!(
                "{name}:{no}: a sole text (`{}`, line {first_no}) must be the file's only line",
                excerpt(first)
            ));
        }
        return parse_sole(first).map_err(|e| format!("{name}:{first_no}: {e}"));
    }
    let mut v = Vec::with_capacity(lines.len());
    for (no, l) in lines {
        let cells: Vec<&str> = l
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|c| !c.is_empty())
            .collect();
        let [x, y] = cells[..] else {
            return Err(format!(
                "{name}:{no}: expected one vertex `x, y` (metres) per line, found `{}`",
                excerpt(l)
            ));
        };
        let num = |t: &str| {
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{name}:{no}: `{}` is not a finite number", excerpt(t)))
        };
        v.push([num(x)?, num(y)?]);
        if v.len() > MAX_FILE_VERTICES {
            return Err(format!(
                "{name}:{no}: more than {MAX_FILE_VERTICES} vertices: a polygon sole has at most \
                 16"
            ));
        }
    }
    polygon(&v)
        .map_err(|e| format!("{name}: the polygon is refused: {e}"))
        .map_err(|e| format!("{name}: the polygon is refused: {e}"))
}

/// The text [`parse_sole`] reads back as the same sole (shortest round-trip decimals).
pub fn format_sole(sole: &Sole) -> String {
    match *sole {
        Sole::Rectangle { l, w } => format!("rect:{l}x{w}"),
        Sole::Circle { r } => format!("circle:{r}"),
        Sole::Polygon(ref p) => {
            let v: Vec<String> = p
                .vertices()
                .iter()
                .map(|[x, y]| format!("{x},{y}"))
                .collect();
            format!("polygon:{}", v.join(";"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip() {
        for sole in [
            Sole::circle(0.12).unwrap(),
            Sole::rectangle(0.104, 0.0708).unwrap(),
            Sole::rectangle(0.1 + 0.2, 1.0 / 3.0).unwrap(),
            Sole::polygon(&[
                [-0.05, -0.03],
                [0.1 + 0.2, -0.04],
                [0.25, 0.05],
                [-0.05, 1.0 / 3.0],
            ])
            .unwrap(),
        ] {
            let text = format_sole(&sole);
            assert_eq!(parse_sole(&text).unwrap(), sole, "{text}");
        }
        assert_eq!(
            parse_sole("rect: 0.104 x 0.0708 ").unwrap(),
            Sole::Rectangle {
                l: 0.104,
                w: 0.0708
            }
        );
    }

    #[test]
    fn sole_files_read_vertices_or_one_sole_text() {
        // A unit-ish square as vertex lines, with comments, a BOM and both separators.
        let square = "\u{feff}# chamfer-free test sole\n0.1, -0.05\n0.1 0.05  # toe\n\n-0.1,0.05\n-0.1 -0.05\n";
        let s = parse_sole_file(square, "sq.txt").unwrap();
        // The polygon's tip margin at its centre is the half-width, computed independently.
        assert!((s.tip_margin([0.0, 0.0]) - 0.05).abs() < 1e-12, "{s:?}");
        assert_eq!(
            parse_sole_file("rect:0.1x0.05 # the paper's\n", "r.txt").unwrap(),
            Sole::rectangle(0.1, 0.05).unwrap()
        );
        let e = parse_sole_file("# nothing\n\n", "e.txt").unwrap_err();
        assert!(e.contains("e.txt") && e.contains("no sole"), "{e}");
        let e = parse_sole_file("0.1,0\n0,0.1,3\n-0.1,-0.1\n", "b.txt").unwrap_err();
        assert!(e.starts_with("b.txt:2:") && e.contains("one vertex"), "{e}");
        let e = parse_sole_file("0.1,0\n0,nan\n-0.1,-0.1\n", "n.txt").unwrap_err();
        assert!(e.starts_with("n.txt:2:") && e.contains("`nan`"), "{e}");
        let e = parse_sole_file("circle:0.1\n0,0\n", "c.txt").unwrap_err();
        assert!(e.starts_with("c.txt:2:") && e.contains("only line"), "{e}");
        // Clockwise: the polygon's own refusal, under the file's name.
        let e = parse_sole_file("0.1,0\n-0.1,-0.1\n0,0.1\n", "cw.txt").unwrap_err();
        assert!(e.starts_with("cw.txt: the polygon is refused"), "{e}");
    }

    #[test]
    fn errors_quote_the_text() {
        let e = parse_sole("circle:abc").unwrap_err();
        assert_eq!(e, "`abc` in `--sole circle:abc` is not a number");
        let e = parse_sole("rect:0.1").unwrap_err();
        assert!(e.contains("expected rect:LxW"), "{e}");
        let e = parse_sole("square:0.1").unwrap_err();
        assert!(e.contains("expected circle:R, rect:LxW or polygon:"), "{e}");
        let e = parse_sole("polygon:0.1,0;0,0.1;-0.1").unwrap_err();
        assert!(e.contains("vertex `-0.1` has no comma"), "{e}");
        let e = parse_sole("polygon:0.1,0;0,-0.1;-0.1,0").unwrap_err();
        assert!(e.contains("clockwise"), "{e}");
        let e = parse_sole("polygon:0.1,0;0,0.1").unwrap_err();
        assert!(e.contains("3 to 16 vertices, got 2"), "{e}");
        // An empty vertex between others is refused (it was skipped: a typo read as another
        // polygon); one trailing `;` is fine.
        let e = parse_sole("polygon:0.1,0;;0,0.1;-0.1,-0.1").unwrap_err();
        assert!(e.contains("vertex 2 is empty"), "{e}");
        let e = parse_sole("polygon:0.1,0;0,0.1;;-0.1,-0.1").unwrap_err();
        assert!(e.contains("vertex 3 is empty"), "{e}");
        let tri = parse_sole("polygon:0.1,0;0,0.1;-0.1,-0.1").unwrap();
        assert_eq!(parse_sole("polygon:0.1,0;0,0.1;-0.1,-0.1;").unwrap(), tri);
        // The model's own check (a negative radius) is named too.
        let e = parse_sole("circle:-0.1").unwrap_err();
        assert!(e.starts_with("`--sole circle:-0.1`: "), "{e}");
    }
}
