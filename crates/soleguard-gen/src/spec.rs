//! A table spec (`tables/*.toml`) turned into table geometries: the main grid and its rim parts.

use crate::outline::reference;
use crate::{Axis, Edge, Outline, Segment, Table, TableShape};
use serde::Deserialize;
use std::path::Path;

/// One `tables/*.toml` file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Spec {
    /// One line for the generated static's doc comment.
    pub(crate) description: String,
    /// `"circle"`, `"rectangle"` or `"polygon"`.
    pub(crate) shape: String,
    /// Rectangle half-length (m); with `w` gives the aspect ratio `w / l` the table serves.
    pub(crate) l: Option<f64>,
    /// Rectangle half-width (m).
    pub(crate) w: Option<f64>,
    /// Polygon vertices `[x, y]` (m, sole frame, counter-clockwise, origin strictly inside); the
    /// table serves every polygon similar to it about the origin.
    pub(crate) vertices: Option<Vec<[f64; 2]>>,
    pub(crate) grid: GridSpec,
    pub(crate) budget: BudgetSpec,
    /// Parts for the ZMP band between `grid` and the sole's rim, tried in order where the main
    /// grid does not reach ([`Table::rim`]).
    #[serde(default)]
    pub(crate) rim: Vec<PartSpec>,
}

/// A rim part: its own grid and budget.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PartSpec {
    pub(crate) grid: GridSpec,
    pub(crate) budget: BudgetSpec,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GridSpec {
    /// Where the first ZMP axis starts (0 for a main table).
    #[serde(default)]
    pub(crate) zmp_x_from: f32,
    /// Segments of the first ZMP axis (rectangle `px / l`, circle `|p| / R`), from `zmp_x_from`.
    pub(crate) zmp_x: Vec<SegSpec>,
    /// Where the second ZMP axis starts.
    #[serde(default)]
    pub(crate) zmp_y_from: f32,
    /// Segments of the second ZMP axis (rectangle `py / w`), from `zmp_y_from`; absent for a circle.
    #[serde(default)]
    pub(crate) zmp_y: Vec<SegSpec>,
    /// Segments of the in-face direction axis, from -1 to 1.
    pub(crate) direction: Vec<SegSpec>,
    /// Rectangles: refinement of the ZMP grid for the pure-rotation normalisation `1/σ`
    /// (circles have a cubic `σ` per ZMP cell and no such setting).
    #[serde(default)]
    pub(crate) rotation_sub: u16,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SegSpec {
    pub(crate) to: f32,
    pub(crate) cells: u16,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct BudgetSpec {
    /// Largest `u_table − u_exact` at `u_exact = u_max`.
    pub(crate) max_error: f64,
    /// Largest utilization the budget holds for.
    pub(crate) u_max: f64,
    /// Check points per table cell and axis (at least 4).
    pub(crate) check_sub: usize,
    /// Surface sweep density per check ZMP, in multiples of the fine points per face axis.
    pub(crate) sweep: usize,
    /// Check ZMPs per cell and axis of the ZMP-cell bound (default 4).
    #[serde(default)]
    pub(crate) zmp_sub: Option<usize>,
    /// Twist cells per face axis of the ZMP-cell bound before refinement (default 24).
    #[serde(default)]
    pub(crate) twist_cells: Option<usize>,
    /// Flash budget for the table data (bytes).
    pub(crate) max_bytes: usize,
    /// `max_error` holds for check ZMPs up to this folded coordinate (default: all of them).
    #[serde(default)]
    pub(crate) accurate_to: Option<f32>,
    /// Largest error beyond `accurate_to` (required with it).
    #[serde(default)]
    pub(crate) beyond_max_error: Option<f64>,
}

/// One table of a spec (the main one or a rim part) turned into a geometry.
pub(crate) struct Part {
    /// `NAME` or `NAME_RIM<k>`.
    pub(crate) name: String,
    pub(crate) grid: GridSpec,
    pub(crate) budget: BudgetSpec,
    pub(crate) segs: [Vec<Segment>; 3],
}

/// A spec turned into table geometries.
pub(crate) struct Job {
    pub(crate) name: String,
    pub(crate) spec_path: String,
    pub(crate) description: String,
    pub(crate) shape: TableShape,
    /// A polygon's reference vertices (lengths in `L`) and boundary chain; empty otherwise.
    pub(crate) vertices: Vec<[f32; 2]>,
    pub(crate) chain: Vec<Edge>,
    /// The main table first, then the rim parts.
    pub(crate) parts: Vec<Part>,
}

pub(crate) fn segments(from: f32, specs: &[SegSpec]) -> Vec<Segment> {
    let mut start = from;
    specs
        .iter()
        .map(|s| {
            let seg = Segment::new(start, s.to, s.cells);
            start = s.to;
            seg
        })
        .collect()
}

pub(crate) fn job(path: &Path, text: &str) -> Job {
    let spec: Spec =
        toml::from_str(text).unwrap_or_else(|e| panic!("table spec {}: {e}", path.display()));
    let stem = path.file_stem().unwrap().to_string_lossy();
    let name = stem.to_uppercase().replace('-', "_");
    assert!(
        name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && name.starts_with(|c: char| c.is_ascii_alphabetic()),
        "table spec {}: the file name must make a Rust identifier",
        path.display()
    );
    let (mut vertices, mut chain) = (Vec::new(), Vec::new());
    let shape = match (spec.shape.as_str(), spec.l, spec.w, &spec.vertices) {
        ("circle", None, None, None) => TableShape::Circle,
        ("rectangle", Some(l), Some(w), None) if l > 0.0 && w > 0.0 => TableShape::Rectangle {
            aspect: (w / l) as f32,
        },
        ("polygon", None, None, Some(v)) => {
            let fold;
            (vertices, chain, fold) = polygon_outline(path, v);
            TableShape::Polygon { fold }
        }
        _ => panic!(
            "table spec {}: shape must be \"circle\" (no l, w, vertices), \"rectangle\" with \
             l, w > 0 (no vertices), or \"polygon\" with vertices (no l, w)",
            path.display()
        ),
    };
    let part = |name: String, grid: GridSpec, budget: BudgetSpec| {
        let segs = [
            segments(grid.zmp_x_from, &grid.zmp_x),
            segments(grid.zmp_y_from, &grid.zmp_y),
            segments(-1.0, &grid.direction),
        ];
        Part {
            name,
            grid,
            budget,
            segs,
        }
    };
    let mut parts = vec![part(name.clone(), spec.grid, spec.budget)];
    for (k, r) in spec.rim.into_iter().enumerate() {
        parts.push(part(format!("{name}_RIM{k}"), r.grid, r.budget));
    }
    Job {
        name,
        spec_path: path.display().to_string(),
        description: spec.description,
        shape,
        vertices,
        chain,
        parts,
    }
}

/// A polygon spec's reference outline (`limit_table::outline::reference`, which the host tools
/// use too): the vertices scaled to largest distance 1 from the origin and rounded to `f32`,
/// the boundary chain of the region its mirror folds leave, and the folds.
pub(crate) fn polygon_outline(
    path: &Path,
    v: &[[f64; 2]],
) -> (Vec<[f32; 2]>, Vec<Edge>, [bool; 2]) {
    let r = reference(v).unwrap_or_else(|e| panic!("table spec {}: {e}", path.display()));
    let o = r.outline();
    (o.vertices.to_vec(), o.chain.to_vec(), r.fold)
}

/// The chain of a polygon job, as the spec's `zmp_y` must cover it (for messages).
pub(crate) fn chain_text(j: &Job) -> String {
    let l = j.chain.len();
    let pts: Vec<String> = j
        .chain
        .iter()
        .map(|e| format!("({:.4}, {:.4})", e.start[0], e.start[1]))
        .chain(
            j.chain
                .last()
                .map(|e| format!("({:.4}, {:.4})", e.end[0], e.end[1])),
        )
        .collect();
    format!("{l} segment(s) through {} (lengths in L)", pts.join(" → "))
}

pub(crate) fn geometry<'a>(j: &'a Job, p: &'a Part) -> Table<'a> {
    let outline = match j.shape {
        TableShape::Polygon { .. } => Outline {
            vertices: &j.vertices,
            chain: &j.chain,
        },
        _ => Outline::NONE,
    };
    Table {
        outline,
        shape: j.shape,
        zmp: [Axis::new(&p.segs[0]), Axis::new(&p.segs[1])],
        direction: Axis::new(&p.segs[2]),
        rotation_sub: p.grid.rotation_sub,
        rotation: &[],
        value_scale: 1.0,
        values: &[],
        rim: &[],
    }
}

/// The grid of part `p` in words (`REPORT.md`'s grid column).
pub(crate) fn grid_text(j: &Job, p: &Part) -> String {
    let axis = |segs: &[Segment]| {
        segs.iter()
            .map(|s| format!("[{}, {}]/{}", s.start, s.end, s.cells))
            .collect::<Vec<_>>()
            .join(" + ")
    };
    let zmp = if p.segs[1].is_empty() {
        format!("r/R {}", axis(&p.segs[0]))
    } else if let TableShape::Polygon { .. } = j.shape {
        format!("gauge {}, chain {}", axis(&p.segs[0]), axis(&p.segs[1]))
    } else {
        format!("px/l {}, py/w {}", axis(&p.segs[0]), axis(&p.segs[1]))
    };
    format!("{zmp}; 3 faces × ({})²", axis(&p.segs[2]))
}
