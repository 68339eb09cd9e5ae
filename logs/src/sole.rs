//! A sole as text, as `soleguard-replay --sole` takes it and a mounting file's `[generator]`
//! table stores it: `circle:R` (radius), `rect:LxW` (half-length × half-width) or
//! `polygon:x1,y1;x2,y2;...` (convex, counter-clockwise vertices about the origin), metres.

use soleguard::Sole;

/// Parses sole text: `circle:R`, `rect:LxW` (half-length × half-width) or
/// `polygon:x1,y1;x2,y2;...` (3 to 16 counter-clockwise vertices), metres. The error
/// quotes the text as `--sole TEXT`, the command-line option it usually comes from.
pub fn parse_sole(s: &str) -> Result<Sole, String> {
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("`{t}` in `--sole {s}` is not a number"))
    };
    let sole = if let Some(r) = s.strip_prefix("circle:") {
        Sole::circle(num(r)?)
    } else if let Some(lw) = s.strip_prefix("rect:") {
        let (l, w) = lw
            .split_once('x')
            .ok_or_else(|| format!("`--sole {s}`: expected rect:LxW, e.g. rect:0.104x0.0708"))?;
        Sole::rectangle(num(l)?, num(w)?)
    } else if let Some(vs) = s.strip_prefix("polygon:") {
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
                    "`--sole {s}`: expected polygon:x1,y1;x2,y2;... (vertex `{xy}` has no comma)"
                )
            })?;
            v.push([num(x)?, num(y)?]);
        }
        Sole::polygon(&v)
    } else {
        return Err(format!(
            "`--sole {s}`: expected circle:R, rect:LxW or polygon:x1,y1;x2,y2;... (metres; L, W \
             half-length and half-width; polygon vertices counter-clockwise about the origin)"
        ));
    };
    sole.map_err(|e| format!("`--sole {s}`: {e}"))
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
