//! PNG plots (plotters, bitmap backend): line charts for time series and figure curves, and the
//! ZMP trajectory inside the sole outline (like the paper's Fig. 19).

use plotters::prelude::*;
use soleguard::Sole;
use std::error::Error;
use std::path::Path;
use std::sync::OnceLock;

/// Result of drawing one plot.
pub type PlotResult = Result<(), Box<dyn Error>>;

/// One curve of a chart.
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Line colour.
    pub color: RGBColor,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
}

impl Series {
    /// A solid curve.
    pub fn new(name: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            color,
            dashed: false,
            points,
        }
    }
    /// The same curve, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// Colours used across the tools.
pub mod palette {
    use plotters::style::RGBColor;
    /// Measured / exact model.
    pub const BLUE: RGBColor = RGBColor(31, 119, 180);
    /// Limits.
    pub const RED: RGBColor = RGBColor(214, 39, 40);
    /// Tables / second model.
    pub const ORANGE: RGBColor = RGBColor(255, 127, 14);
    /// Third curve.
    pub const GREEN: RGBColor = RGBColor(44, 160, 44);
    /// Fourth curve.
    pub const PURPLE: RGBColor = RGBColor(148, 103, 189);
    /// Outlines.
    pub const GREY: RGBColor = RGBColor(90, 90, 90);
}

/// Registers a TrueType font as plotters' "sans-serif" (DejaVu Sans from Debian's
/// `fonts-dejavu-core`, or the file named by `SOLEGUARD_FONT`). Done once per process.
pub fn ensure_font() -> Result<(), String> {
    static FONT: OnceLock<Result<(), String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let candidates = [
            std::env::var("SOLEGUARD_FONT").unwrap_or_default(),
            "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf".into(),
            "/usr/share/fonts/TTF/DejaVuSans.ttf".into(),
            "/usr/share/fonts/dejavu/DejaVuSans.ttf".into(),
        ];
        let bytes = candidates
            .iter()
            .filter(|p| !p.is_empty())
            .find_map(|p| std::fs::read(p).ok())
            .ok_or_else(|| {
                "no TrueType font for plot labels: install fonts-dejavu-core or set SOLEGUARD_FONT"
                    .to_string()
            })?;
        let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
            .map_err(|_| "the font file is not a valid TrueType font".to_string())
    })
    .clone()
}

fn bounds(series: &[Series], hlines: &[(f64, RGBColor)]) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for p in series.iter().flat_map(|s| s.points.iter()) {
        if p.0.is_finite() && p.1.is_finite() {
            x = (x.0.min(p.0), x.1.max(p.0));
            y = (y.0.min(p.1), y.1.max(p.1));
        }
    }
    for (h, _) in hlines {
        y = (y.0.min(*h), y.1.max(*h));
    }
    let pad = |(a, b): (f64, f64), frac: f64| {
        if !a.is_finite() {
            (0.0, 1.0)
        } else if b - a < 1e-12 {
            (a - 0.5, b + 0.5)
        } else {
            (a - frac * (b - a), b + frac * (b - a))
        }
    };
    (pad(x, 0.0), pad(y, 0.06))
}

/// A line chart of `series` with optional horizontal reference lines, saved as PNG.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    hlines: &[(f64, RGBColor)],
) -> PlotResult {
    ensure_font()?;
    let ((x0, x1), (y0, y1)) = bounds(series, hlines);
    let root = BitMapBackend::new(path, (960, 540)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    for (h, c) in hlines {
        chart.draw_series(DashedLineSeries::new(
            [(x0, *h), (x1, *h)],
            6,
            4,
            c.stroke_width(1),
        ))?;
    }
    for s in series {
        let color = s.color;
        let style = color.stroke_width(2);
        // A non-finite point breaks the curve (e.g. no contact); the legend names the first piece.
        let segments = s
            .points
            .split(|p| !(p.0.is_finite() && p.1.is_finite()))
            .filter(|seg| !seg.is_empty());
        for (k, seg) in segments.enumerate() {
            let pts = seg.iter().copied();
            let drawn = if s.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?
            } else {
                chart.draw_series(LineSeries::new(pts, style))?
            };
            if k == 0 {
                drawn
                    .label(s.name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color));
            }
        }
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

/// The sole outline as a closed polyline (m).
pub fn sole_outline(sole: &Sole) -> Vec<(f64, f64)> {
    match *sole {
        Sole::Rectangle { l, w } => vec![(-l, -w), (l, -w), (l, w), (-l, w), (-l, -w)],
        Sole::Circle { r } => (0..=128)
            .map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / 128.0;
                (r * a.cos(), r * a.sin())
            })
            .collect(),
        Sole::Polygon(ref p) => {
            let v = p.vertices();
            v.iter().chain(&v[..1]).map(|&[x, y]| (x, y)).collect()
        }
    }
}

/// The ZMP trajectory (m, sole frame) inside the sole outline, equal axis scales (cf. Fig. 19).
pub fn zmp_chart(path: &Path, title: &str, sole: &Sole, zmp: &[(f64, f64)]) -> PlotResult {
    ensure_font()?;
    let half = 1.15 * sole.lever_arm();
    let root = BitMapBackend::new(path, (720, 720)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(-half..half, -half..half)?;
    chart
        .configure_mesh()
        .x_desc("ZMP x (m, forward)")
        .y_desc("ZMP y (m, left)")
        .label_style(("sans-serif", 15))
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    chart
        .draw_series(LineSeries::new(sole_outline(sole), BLACK.stroke_width(2)))?
        .label("sole")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], BLACK));
    let c = palette::BLUE;
    chart
        .draw_series(LineSeries::new(zmp.iter().copied(), c.stroke_width(1)))?
        .label("ZMP")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], c));
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_png_files() {
        let dir = std::env::temp_dir().join(format!("soleguard-plots-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let s = vec![Series::new(
            "sin",
            palette::BLUE,
            (0..100)
                .map(|i| (i as f64 * 0.1, (i as f64 * 0.1).sin()))
                .collect(),
        )];
        line_chart(
            &dir.join("a.png"),
            "t",
            "x",
            "y",
            &s,
            &[(0.5, palette::RED)],
        )
        .unwrap();
        let sole = Sole::Circle { r: 0.12 };
        zmp_chart(
            &dir.join("z.png"),
            "zmp",
            &sole,
            &[(0.0, 0.0), (0.01, 0.02)],
        )
        .unwrap();
        for f in ["a.png", "z.png"] {
            let bytes = std::fs::read(dir.join(f)).unwrap();
            assert_eq!(&bytes[1..4], b"PNG");
            assert!(bytes.len() > 5000);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
