//! Precomputes the friction-limit tables with the exact model — the same `src/model` source the
//! crate exports, and the same `src/limit_table` generator, certifier and lookup, included here
//! by path — from the specs in `tables/*.toml` (plus `$SOLEGUARD_TABLES_DIR/*.toml` if set).
//!
//! Output: `$OUT_DIR/tables.rs` (included by `src/tables.rs`) and one `$OUT_DIR/table_<name>.rs`
//! per spec. A normal build writes nothing else.
//!
//! Cache: a spec folder's `generated/<name>.rs` is the committed, certified result, whose first
//! line holds a hash of its inputs (the spec and every generator source file, [`inputs_hash`]).
//! If it matches, the build copies it (seconds); otherwise it builds and certifies the table
//! (minutes) into `OUT_DIR` and says how to keep it. Switches (see `tables/README.md`):
//! - `SOLEGUARD_BLESS_TABLES=1`: also write `generated/` and `REPORT.md` beside the specs — the
//!   only time the build writes into the source tree.
//! - `SOLEGUARD_REGENERATE_TABLES=1`: build every table afresh and fail if a committed file
//!   (or `REPORT.md`) differs from it (`scripts/test.sh` runs this).
//!
//! A spec whose certified error exceeds its budget fails the build with the worst point.

#[allow(dead_code)]
#[path = "src/model/mod.rs"]
mod model;

#[allow(dead_code)]
#[path = "src/limit_table/mod.rs"]
mod limit_table;

use limit_table::builder::{
    Budget, Buffers, BuildError, Certificate, ChunkJob, RimCheck, Runner, Sizes, build,
    check_rim_bound as check_rim,
};
use limit_table::outline::reference;
use limit_table::surface::ExactSurface;
use limit_table::{Axis, Edge, Outline, Segment, Table, TableShape};
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// One `tables/*.toml` file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Spec {
    /// One line for the generated static's doc comment.
    description: String,
    /// `"circle"`, `"rectangle"` or `"polygon"`.
    shape: String,
    /// Rectangle half-length (m); with `w` gives the aspect ratio `w / l` the table serves.
    l: Option<f64>,
    /// Rectangle half-width (m).
    w: Option<f64>,
    /// Polygon vertices `[x, y]` (m, sole frame, counter-clockwise, origin strictly inside); the
    /// table serves every polygon similar to it about the origin.
    vertices: Option<Vec<[f64; 2]>>,
    grid: GridSpec,
    budget: BudgetSpec,
    /// Parts for the ZMP band between `grid` and the sole's rim, tried in order where the main
    /// grid does not reach ([`Table::rim`]).
    #[serde(default)]
    rim: Vec<PartSpec>,
}

/// A rim part: its own grid and budget.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PartSpec {
    grid: GridSpec,
    budget: BudgetSpec,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GridSpec {
    /// Where the first ZMP axis starts (0 for a main table).
    #[serde(default)]
    zmp_x_from: f32,
    /// Segments of the first ZMP axis (rectangle `px / l`, circle `|p| / R`), from `zmp_x_from`.
    zmp_x: Vec<SegSpec>,
    /// Where the second ZMP axis starts.
    #[serde(default)]
    zmp_y_from: f32,
    /// Segments of the second ZMP axis (rectangle `py / w`), from `zmp_y_from`; absent for a circle.
    #[serde(default)]
    zmp_y: Vec<SegSpec>,
    /// Segments of the in-face direction axis, from -1 to 1.
    direction: Vec<SegSpec>,
    /// Rectangles: refinement of the ZMP grid for the pure-rotation normalisation `1/σ`
    /// (circles have a cubic `σ` per ZMP cell and no such setting).
    #[serde(default)]
    rotation_sub: u16,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SegSpec {
    to: f32,
    cells: u16,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BudgetSpec {
    /// Largest `u_table − u_exact` at `u_exact = u_max`.
    max_error: f64,
    /// Largest utilization the budget holds for.
    u_max: f64,
    /// Check points per table cell and axis (at least 4).
    check_sub: usize,
    /// Node-centring passes before the guard band.
    refine_passes: usize,
    /// Surface sweep density per check ZMP, in multiples of the fine points per face axis.
    sweep: usize,
    /// Extra guard between check points, as a fraction of each cell's error band.
    guard_fraction: f32,
    /// Extra guard as a fraction of each node's value (default 0).
    #[serde(default)]
    guard_relative: f32,
    /// Flash budget for the table data (bytes).
    max_bytes: usize,
    /// `max_error` holds for check ZMPs up to this folded coordinate (default: all of them).
    #[serde(default)]
    accurate_to: Option<f32>,
    /// Largest error beyond `accurate_to` (required with it).
    #[serde(default)]
    beyond_max_error: Option<f64>,
}

/// One table of a spec (the main one or a rim part) turned into a geometry.
struct Part {
    /// `NAME` or `NAME_RIM<k>`.
    name: String,
    grid: GridSpec,
    budget: BudgetSpec,
    segs: [Vec<Segment>; 3],
}

/// A spec turned into table geometries.
struct Job {
    name: String,
    spec_path: String,
    description: String,
    shape: TableShape,
    /// A polygon's reference vertices (lengths in `L`) and boundary chain; empty otherwise.
    vertices: Vec<[f32; 2]>,
    chain: Vec<Edge>,
    /// The main table first, then the rim parts.
    parts: Vec<Part>,
}

/// The pipeline's per-ZMP jobs on a fixed number of threads.
struct Threads(usize);

impl Runner for Threads {
    fn chunks<T: Send, E: Send>(
        &self,
        out: &mut [T],
        chunk: usize,
        f: &ChunkJob<'_, T, E>,
    ) -> Result<(), E> {
        let queue = Mutex::new(out.chunks_mut(chunk.max(1)).enumerate());
        let first_err: Mutex<Option<E>> = Mutex::new(None);
        std::thread::scope(|s| {
            for _ in 0..self.0 {
                s.spawn(|| {
                    loop {
                        let Some((i, c)) = queue.lock().unwrap().next() else {
                            break;
                        };
                        if let Err(e) = f(i, c) {
                            first_err.lock().unwrap().get_or_insert(e);
                            break;
                        }
                    }
                });
            }
        });
        match first_err.into_inner().unwrap() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

fn segments(from: f32, specs: &[SegSpec]) -> Vec<Segment> {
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

fn job(path: &Path, text: &str) -> Job {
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
fn polygon_outline(path: &Path, v: &[[f64; 2]]) -> (Vec<[f32; 2]>, Vec<Edge>, [bool; 2]) {
    let r = reference(v).unwrap_or_else(|e| panic!("table spec {}: {e}", path.display()));
    let o = r.outline();
    (o.vertices.to_vec(), o.chain.to_vec(), r.fold)
}

/// The chain of a polygon job, as the spec's `zmp_y` must cover it (for messages).
fn chain_text(j: &Job) -> String {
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

fn geometry<'a>(j: &'a Job, p: &'a Part) -> Table<'a> {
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

/// A built table: data, certificate, flash bytes.
struct Built {
    rotation: Vec<f32>,
    values: Vec<u16>,
    cert: Certificate,
    bytes: usize,
    seconds: f64,
}

fn run(j: &Job, p: &Part, attempt: u32) -> Built {
    let t0 = Instant::now();
    let g = geometry(j, p);
    // Checked before the geometry, whose error would not say which setting is wrong.
    for (i, axis) in ["zmp_x", "zmp_y"].iter().enumerate() {
        let what = match j.shape {
            TableShape::Polygon { .. } => "the gauge t",
            _ => "the ZMP's fraction of the way to the edge",
        };
        assert!(
            !g.rim_axes()[i] || p.segs[i].last().is_none_or(|s| s.end < 1.0),
            "table spec {}, {}: {axis} is {what}, 1 on the sole's edge: it must end below 1 \
             (a rim part's grid reaches towards the edge, the rim bound covers the rest)",
            j.spec_path,
            p.name
        );
    }
    if let TableShape::Polygon { .. } = j.shape {
        // The chain position: from 0 to the chain's end, a node at every chain vertex (where
        // the map from ZMP to table coordinates has a kink).
        let a = Axis::new(&p.segs[1]);
        let m = j.chain.len();
        let nodes: Vec<f32> = (0..a.nodes()).map(|i| a.node(i)).collect();
        assert!(
            a.start() == 0.0 && a.end() == m as f32 && (1..m).all(|k| nodes.contains(&(k as f32))),
            "table spec {}, {}: zmp_y of a polygon is the chain position, from 0 to {m} with a \
             node at every integer; the chain has {}",
            j.spec_path,
            p.name,
            chain_text(j)
        );
    }
    if let Err(e) = g.validate_geometry() {
        let chain = match j.shape {
            TableShape::Polygon { .. } => format!("; the polygon's chain has {}", chain_text(j)),
            _ => String::new(),
        };
        panic!(
            "table spec {}, {}: bad grid ({e}){chain}",
            j.spec_path, p.name
        );
    }
    let b = &p.budget;
    assert!(
        b.accurate_to.is_some() == b.beyond_max_error.is_some(),
        "table spec {}, {}: accurate_to and beyond_max_error go together",
        j.spec_path,
        p.name
    );
    let budget = Budget {
        max_error: b.max_error,
        u_max: b.u_max,
        sub: b.check_sub,
        refine_passes: b.refine_passes,
        sweep: b.sweep,
        guard_fraction: b.guard_fraction,
        guard_relative: b.guard_relative,
        accurate_to: b.accurate_to.unwrap_or(1.0),
        beyond_max_error: b.beyond_max_error.unwrap_or(0.0),
    };
    let budget = limit_table::validate::escalated(&budget, attempt);
    assert!(
        budget.sub >= 4,
        "table spec {}: check_sub must be at least 4",
        j.spec_path
    );
    let rot = p.grid.rotation_sub as usize;
    match j.shape {
        TableShape::Circle => assert!(
            rot == 0,
            "table spec {}: rotation_sub is for rectangles (a circle's σ is a cubic per ZMP cell)",
            j.spec_path
        ),
        TableShape::Rectangle { .. } | TableShape::Polygon { .. } => assert!(
            rot >= 1 && !rot.is_multiple_of(budget.sub),
            "table spec {}: rotation_sub must be at least 1 and not a multiple of check_sub, or \
             every check point sits on a 1/σ node and its interpolation goes unchecked",
            j.spec_path
        ),
    }
    let sz = Sizes::of(&g, budget.sub);
    let bytes = sz.values * 2
        + sz.rotation * 4
        + 16 * p.segs.iter().map(Vec::len).sum::<usize>()
        + 3 * limit_table::grid::PREPARED_BYTES;
    assert!(
        bytes <= b.max_bytes,
        "table spec {}: {bytes} bytes of table data exceed max_bytes = {}",
        j.spec_path,
        b.max_bytes
    );
    let model = ExactSurface::new(&g).expect("reference sole");
    let mut rotation = vec![0.0f32; sz.rotation];
    let mut values = vec![0u16; sz.values];
    let mut nodes = vec![0.0f32; sz.values];
    let mut samples = vec![[0.0f32; 4]; sz.checks];
    let mut errors = vec![0.0f32; sz.checks];
    let mut ranges = vec![(0.0f32, 0.0f32); sz.cells];
    let r = build(
        &g,
        &model,
        &budget,
        Buffers {
            rotation: &mut rotation,
            values: &mut values,
            nodes: &mut nodes,
            samples: &mut samples,
            errors: &mut errors,
            ranges: &mut ranges,
        },
        &Threads(2),
    );
    let cert = match r {
        Ok(c) => c,
        Err(BuildError::Budget(c)) => panic!(
            "table spec {}, {} misses its budget: max error {:.5} at u = {} (budget {}), min {:.2e}; \
             worst at ZMP {:?} (table coordinates), direction {:?}; {:?}",
            j.spec_path,
            p.name,
            c.max_error,
            b.u_max,
            b.max_error,
            c.min_error,
            c.worst.zmp,
            c.worst.direction,
            c
        ),
        Err(BuildError::Overflow) => panic!(
            "table spec {}, {}: {} (the grid is too coarse for its guard band: add cells where \
             the limit surface changes fastest, or lower guard_fraction / guard_relative)",
            j.spec_path,
            p.name,
            BuildError::Overflow
        ),
        Err(e) => panic!("table spec {}, {}: {e}", j.spec_path, p.name),
    };
    Built {
        rotation,
        values,
        cert,
        bytes,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

fn f32_lit(x: f32) -> String {
    format!("f32::from_bits(0x{:08x})", x.to_bits())
}

fn axis_lit(segs: &[Segment]) -> String {
    if segs.is_empty() {
        return "Axis::POINT".into();
    }
    let mut s = String::from("Axis::new(&[");
    for g in segs {
        write!(
            s,
            "Segment {{ start: {}, end: {}, cells: {}, inv_h: {} }}, ",
            f32_lit(g.start),
            f32_lit(g.end),
            g.cells,
            f32_lit(g.inv_h)
        )
        .unwrap();
    }
    s.push_str("])");
    s
}

fn grid_text(j: &Job, p: &Part) -> String {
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

/// The `Table { .. }` expression of part `p` (its data in statics named after it).
fn table_lit(j: &Job, p: &Part, b: &Built, rim: &str) -> String {
    let shape = match j.shape {
        TableShape::Circle => "TableShape::Circle".to_string(),
        TableShape::Rectangle { aspect } => {
            format!("TableShape::Rectangle {{ aspect: {} }}", f32_lit(aspect))
        }
        TableShape::Polygon { fold } => format!("TableShape::Polygon {{ fold: {fold:?} }}"),
    };
    let outline = match j.shape {
        TableShape::Polygon { .. } => format!(
            "Outline {{ vertices: &{0}_VERTICES, chain: &{0}_CHAIN }}",
            j.name
        ),
        _ => "Outline::NONE".to_string(),
    };
    let n = &p.name;
    format!(
        "Table {{\n    shape: {shape},\n    zmp: [{}, {}],\n    direction: {},\n    \
         rotation_sub: {},\n    rotation: &{n}_ROTATION,\n    value_scale: {},\n    \
         values: &{n}_VALUES,\n    rim: {rim},\n    outline: {outline},\n}}",
        axis_lit(&p.segs[0]),
        axis_lit(&p.segs[1]),
        axis_lit(&p.segs[2]),
        p.grid.rotation_sub,
        f32_lit(b.cert.value_scale)
    )
}

fn data_lit(p: &Part, b: &Built) -> String {
    let n = &p.name;
    let mut s = format!("static {n}_ROTATION: [f32; {}] = [", b.rotation.len());
    for (i, x) in b.rotation.iter().enumerate() {
        if i % 4 == 0 {
            s.push_str("\n    ");
        }
        write!(s, "{}, ", f32_lit(*x)).unwrap();
    }
    write!(s, "\n];\nstatic {n}_VALUES: [u16; {}] = [", b.values.len()).unwrap();
    for (i, x) in b.values.iter().enumerate() {
        if i % 16 == 0 {
            s.push_str("\n    ");
        }
        write!(s, "{x}, ").unwrap();
    }
    s.push_str("\n];\n");
    s
}

/// The generated Rust file of job `j` (its data, the statics, and its report lines as comments);
/// the part after the cache line of a committed table.
fn code(j: &Job, built: &[Built], rc: &RimCheck) -> String {
    let n = &j.name;
    let (main, b) = (&j.parts[0], &built[0]);
    let c = &b.cert;
    let mut s = format!(
        "// @generated by soleguard's build.rs from {} — do not edit; change the spec.\n",
        j.spec_path
    );
    for line in report_lines(j, built, rc) {
        writeln!(s, "// {line}").unwrap();
    }
    let bytes: usize = built.iter().map(|b| b.bytes).sum();
    writeln!(
        s,
        "/// {} Grid: {}. {} bytes with {} rim part(s); certified on {} points: \
         `u_table − u_exact ∈ [{:.5}, {:.5}]` at `u = {}` (p99 {:.5}); rim parts in the \
         `REPORT.md` beside the spec.",
        j.description,
        grid_text(j, main),
        bytes,
        j.parts.len() - 1,
        c.points,
        c.min_error,
        c.max_error,
        main.budget.u_max,
        c.p99_error
    )
    .unwrap();
    let rim: Vec<String> = j.parts[1..]
        .iter()
        .zip(&built[1..])
        .map(|(p, b)| table_lit(j, p, b, "&[]"))
        .collect();
    let rim = format!("&[{}]", rim.join(", "));
    writeln!(
        s,
        "pub static {n}: Table<'static> = {};",
        table_lit(j, main, b, &rim)
    )
    .unwrap();
    writeln!(
        s,
        "/// Error budget of [`{n}`] from its spec: `u_table − u_exact ≤` this at `u = {n}_U_MAX`.\n\
         pub const {n}_MAX_ERROR: f32 = {:?};\n\
         /// Utilization at which [`{n}_MAX_ERROR`] is stated.\n\
         pub const {n}_U_MAX: f32 = {:?};",
        main.budget.max_error as f32,
        main.budget.u_max as f32
    )
    .unwrap();
    for (p, b) in j.parts.iter().zip(built) {
        s.push_str(&data_lit(p, b));
    }
    if let TableShape::Polygon { .. } = j.shape {
        s.push_str(&outline_lit(j));
    }
    s
}

/// The statics of a polygon job's outline: reference vertices and boundary chain.
fn outline_lit(j: &Job) -> String {
    let n = &j.name;
    let pair = |p: [f32; 2]| format!("[{}, {}]", f32_lit(p[0]), f32_lit(p[1]));
    let mut s = format!("static {n}_VERTICES: [[f32; 2]; {}] = [", j.vertices.len());
    for v in &j.vertices {
        write!(s, "\n    {},", pair(*v)).unwrap();
    }
    write!(s, "\n];\nstatic {n}_CHAIN: [Edge; {}] = [", j.chain.len()).unwrap();
    for e in &j.chain {
        write!(
            s,
            "\n    Edge {{ start: {}, end: {}, gauge: {}, along: {} }},",
            pair(e.start),
            pair(e.end),
            pair(e.gauge),
            pair(e.along)
        )
        .unwrap();
    }
    s.push_str("\n];\n");
    s
}

/// Prefixes of the report lines a generated table carries (as `// ` comments), from which
/// `REPORT.md` is assembled whether the table was just built or taken from the cache.
const REPORT_ROW: &str = "report-row: ";
const REPORT_WORST: &str = "report-worst: ";
const REPORT_RIM: &str = "report-rim: ";

/// Job `j`'s lines of `REPORT.md`: one table row and one worst point per part, its rim bound.
fn report_lines(j: &Job, built: &[Built], rc: &RimCheck) -> Vec<String> {
    let mut v = Vec::new();
    for (p, b) in j.parts.iter().zip(built) {
        let c = &b.cert;
        let (to, beyond) = match p.budget.accurate_to {
            Some(a) if c.beyond_max_error.is_finite() => {
                (format!("{a}"), format!("{:.5}", c.beyond_max_error))
            }
            _ => ("all".to_string(), "–".to_string()),
        };
        v.push(format!(
            "{REPORT_ROW}| `{}` | `{}` | {} | {} | {} | {:.5} | {:.5} | {:.5} | {} | {} | {:.5} |",
            p.name,
            Path::new(&j.spec_path)
                .file_name()
                .unwrap()
                .to_string_lossy(),
            grid_text(j, p),
            b.bytes,
            c.points,
            c.max_error,
            c.p99_error,
            c.min_error,
            to,
            beyond,
            c.raw_band
        ));
    }
    for (p, b) in j.parts.iter().zip(built) {
        let w = &b.cert.worst;
        let budget = match (p.budget.accurate_to, p.budget.beyond_max_error) {
            (Some(a), Some(beyond)) => {
                format!("{} up to {a}, {beyond} beyond", p.budget.max_error)
            }
            _ => format!("{}", p.budget.max_error),
        };
        v.push(format!(
            "{REPORT_WORST}- `{}`: largest error {:.5} at `u = {}`, ZMP ({:.4}, {:.4}), direction ({:.4}, {:.4}, {:.4}); budget {budget} at `u = {}`.",
            p.name,
            w.error * p.budget.u_max,
            p.budget.u_max,
            w.zmp[0],
            w.zmp[1],
            w.direction[0],
            w.direction[1],
            w.direction[2],
            p.budget.u_max
        ));
    }
    v.push(format!(
        "{REPORT_RIM}- `{}`: {} ZMPs, closest `1 − z` = {:.1e}, smallest ratio {:.4} at ({:.6}, {:.6}) (≥ 1: conservative).",
        j.name, rc.points, rc.closest, rc.min_ratio, rc.at[0], rc.at[1]
    ));
    v
}

/// `REPORT.md` of one spec folder from the report lines of its generated tables, in spec order.
fn report(tables: &[String]) -> String {
    let mut s = String::from(
        "<!-- Written by build.rs with SOLEGUARD_BLESS_TABLES=1 from the certified tables in \
         generated/ (see tables/README.md): do not edit. -->\n\
         # Friction-limit tables\n\n\
         Error = `u_table − u_exact` of the firmware's lookup against the exact model (clipped \
         pressure), stated at `u_exact = u_max` (it scales with `u`), over check points on a grid \
         `check_sub` times finer than the table in every dimension (nodes and off-grid points, \
         all quadrants / ZMP angles). A table's main grid reaches 95 % of the way to the sole's \
         edge; its rim parts reach 99.95 %, with the error stated up to `accurate to` (folded ZMP \
         coordinate) and, beyond it, in `beyond`. After the guard band every check point has \
         `u_table ≥ u_exact`. Bytes = node values (`u16`) + `σ` data (`f32`) + axis segments and \
         their prepared bin maps, in flash.\n\n\
         | table | spec | grid | bytes | check points | max error | p99 error | min error | accurate to | beyond | band before refinement |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let lines = |prefix: &str| {
        let mut out = String::new();
        for t in tables {
            for l in t
                .lines()
                .filter_map(|l| l.strip_prefix("// ")?.strip_prefix(prefix))
            {
                out.push_str(l);
                out.push('\n');
            }
        }
        out
    };
    s.push_str(&lines(REPORT_ROW));
    s.push_str(
        "\nWorst points (folded ZMP in table coordinates, unit direction of `(fx, fy, τ/σ)`):\n\n",
    );
    s.push_str(&lines(REPORT_WORST));
    s.push_str(
        "\nRim bound beyond the last nodes (`u ≤ |F| + |τ|/σ_lb`, see `Table::rim_bound`): \
         `σ_exact / σ_lb` over ZMPs from the tables' edge to within `1 − z` of the rim:\n\n",
    );
    s.push_str(&lines(REPORT_RIM));
    s
}

/// Validates the assembled table of `built` with random loads against the exact model
/// ([`limit_table::validate`]).
fn validate_built(j: &Job, built: &[Built]) -> limit_table::validate::Report {
    let parts: Vec<Table<'_>> = j
        .parts
        .iter()
        .zip(built)
        .map(|(p, b)| Table {
            rotation: &b.rotation,
            value_scale: b.cert.value_scale,
            values: &b.values,
            ..geometry(j, p)
        })
        .collect();
    let table = Table {
        rim: &parts[1..],
        ..parts[0]
    };
    let model = ExactSurface::new(&table).expect("reference sole");
    let v = limit_table::validate::validate(
        &table,
        &model,
        limit_table::validate::BUILD_LOADS,
        limit_table::validate::BUILD_SEED,
        &Threads(2),
    );
    eprintln!("table {}: validation {v:?}", j.name);
    v
}

/// Checks the rim bound of the assembled table ([`Table::rim_bound`]) against the exact model;
/// panics (fails the build) where it would under-report.
fn check_rim_bound(j: &Job, built: &[Built]) -> RimCheck {
    let parts: Vec<Table<'_>> = j
        .parts
        .iter()
        .zip(built)
        .map(|(p, b)| Table {
            rotation: &b.rotation,
            value_scale: b.cert.value_scale,
            values: &b.values,
            ..geometry(j, p)
        })
        .collect();
    let table = Table {
        rim: &parts[1..],
        ..parts[0]
    };
    let model = ExactSurface::new(&table).expect("reference sole");
    let rc = check_rim(&table, &model, 12);
    assert!(
        rc.is_conservative(),
        "table spec {}: the rim bound is not conservative: {rc:?}",
        j.spec_path
    );
    rc
}

/// 64-bit FNV-1a: the content hash of the table cache (a guard against stale results, not
/// against tampering; the regeneration check in `scripts/test.sh` is the full comparison).
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    /// Hashes `bytes` with `\r\n` read as `\n`, so that a checkout's line endings do not matter.
    fn text(&mut self, bytes: &[u8]) {
        for (i, &x) in bytes.iter().enumerate() {
            if x == b'\r' && bytes.get(i + 1) == Some(&b'\n') {
                continue;
            }
            self.0 = (self.0 ^ u64::from(x)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// Hashes a length-prefixed piece of text, so that no two sequences of pieces collide by
    /// moving a boundary.
    fn piece(&mut self, bytes: &[u8]) {
        let pairs = bytes.windows(2).filter(|w| w == b"\r\n").count();
        let len = (bytes.len() - pairs) as u64;
        self.text(&len.to_le_bytes());
        self.text(bytes);
    }
}

/// First line of a committed table: the cache format, the hash of its inputs and the hash of
/// the rest of the file.
const CACHE_TAG: &str = "// soleguard-table-cache v1:";

fn cache_line(inputs: u64, body: &str) -> String {
    let mut h = Fnv::new();
    h.text(body.as_bytes());
    format!(
        "{CACHE_TAG} inputs fnv1a64 {inputs:016x}, body fnv1a64 {:016x}",
        h.0
    )
}

/// Whether `committed` is the certified result of these inputs; `Err` says why not.
fn check_cached(committed: &str, inputs: u64) -> Result<(), &'static str> {
    let (first, body) = committed.split_once('\n').ok_or("it is empty")?;
    let first = first.trim_end_matches('\r');
    if !first.starts_with(CACHE_TAG) {
        return Err("it has no cache line");
    }
    if !first.contains(&format!("inputs fnv1a64 {inputs:016x},")) {
        return Err("the spec or the generator changed since it was blessed");
    }
    if first != cache_line(inputs, body) {
        return Err("its content does not match its hash (edited by hand?)");
    }
    Ok(())
}

/// The file a `#[path = "…"]` line names, if `line` is one.
fn path_attribute(line: &str) -> Option<&str> {
    line.trim()
        .strip_prefix("#[path = \"")
        .and_then(|r| r.strip_suffix("\"]"))
}

/// Hash of what a table depends on besides its spec: the cache format and every source file of
/// the generator — `build.rs` and the modules it includes by `#[path]` with their submodules
/// (`src/model/**.rs`, `src/limit_table/**.rs`), by relative path. Prints their
/// `rerun-if-changed`. The compiler, its version, the optimisation level and the host are
/// deliberately not in it: the generator is IEEE `f64`/`f32` arithmetic with `libm` (no fused or
/// reordered operations, no host maths library) and gives the same bits everywhere — the
/// regeneration check shows it.
fn generator_hash(manifest: &Path) -> Fnv {
    fn rs_files(root: &Path, dir: &str, out: &mut Vec<String>) {
        let entries = std::fs::read_dir(root.join(dir))
            .unwrap_or_else(|e| panic!("generator source folder {dir}: {e}"));
        for e in entries {
            let e = e.unwrap_or_else(|e| panic!("generator source folder {dir}: {e}"));
            let rel = format!("{dir}/{}", e.file_name().to_string_lossy());
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                rs_files(root, &rel, out);
            } else if rel.ends_with(".rs") {
                out.push(rel);
            }
        }
    }
    let this = std::fs::read_to_string(manifest.join("build.rs"))
        .unwrap_or_else(|e| panic!("build.rs: {e}"));
    let mut files = vec!["build.rs".to_string()];
    println!("cargo:rerun-if-changed=build.rs");
    for line in this.lines() {
        let Some(module) = path_attribute(line) else {
            continue;
        };
        // `x/mod.rs` has its submodules in `x/`; so has `x.rs`.
        let dir = match module.strip_suffix("/mod.rs") {
            Some(dir) => dir,
            None => {
                files.push(module.to_string());
                module.strip_suffix(".rs").unwrap_or(module)
            }
        };
        println!("cargo:rerun-if-changed={module}");
        if manifest.join(dir).is_dir() {
            println!("cargo:rerun-if-changed={dir}");
            rs_files(manifest, dir, &mut files);
        }
    }
    // Files the included modules pull in by `#[path]` themselves (e.g. `limit_table`'s
    // `#[path = "../fastmath.rs"]`), relative to the including file's folder.
    let mut i = 0;
    while i < files.len() {
        let f = files[i].clone();
        i += 1;
        if f == "build.rs" {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(manifest.join(&f)) else {
            continue;
        };
        let base = Path::new(&f).parent().unwrap_or(Path::new(""));
        for line in text.lines() {
            let Some(rel) = path_attribute(line) else {
                continue;
            };
            // Normalise `a/b/../c.rs` to `a/c.rs`.
            let joined = base.join(rel).to_string_lossy().into_owned();
            let mut parts: Vec<&str> = Vec::new();
            for c in joined.split('/') {
                match c {
                    ".." => {
                        parts.pop();
                    }
                    "." | "" => {}
                    c => parts.push(c),
                }
            }
            let path = parts.join("/");
            if !files.contains(&path) {
                println!("cargo:rerun-if-changed={path}");
                files.push(path);
            }
        }
    }
    files.sort();
    files.dedup();
    eprintln!("generator sources hashed: {files:?}");
    let mut h = Fnv::new();
    h.piece(CACHE_TAG.as_bytes());
    for f in &files {
        let text =
            std::fs::read(manifest.join(f)).unwrap_or_else(|e| panic!("generator source {f}: {e}"));
        h.piece(f.as_bytes());
        h.piece(&text);
    }
    h
}

/// Hash of a table's inputs: the generator, the spec's label (it names the table and appears
/// in the output) and the spec's text.
fn inputs_hash(generator: Fnv, label: &str, spec: &str) -> u64 {
    let mut h = generator;
    h.piece(label.as_bytes());
    h.piece(spec.as_bytes());
    h.0
}

/// Writes `text` to `path` (creating its folder) unless it already holds it; `true` if written.
/// Only on explicit request (`SOLEGUARD_BLESS_TABLES`): a normal build writes only to `OUT_DIR`.
fn bless_write(path: &Path, text: &str) -> bool {
    if std::fs::read_to_string(path).ok().as_deref() == Some(text) {
        return false;
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)
            .unwrap_or_else(|e| panic!("SOLEGUARD_BLESS_TABLES: {}: {e}", dir.display()));
    }
    std::fs::write(path, text)
        .unwrap_or_else(|e| panic!("SOLEGUARD_BLESS_TABLES: {}: {e}", path.display()));
    true
}

/// The first line (1-based) where `a` and `b` differ.
fn first_difference(a: &str, b: &str) -> usize {
    let same = a.lines().zip(b.lines()).take_while(|(x, y)| x == y).count();
    same + 1
}

fn spec_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("table spec folder {}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// An environment switch: set and neither empty nor `0`.
fn env_flag(name: &str) -> bool {
    println!("cargo:rerun-if-env-changed={name}");
    std::env::var_os(name).is_some_and(|v| !v.is_empty() && v != "0")
}

/// A folder of table specs.
struct Folder {
    dir: PathBuf,
    /// How specs in it are named in the output: `tables` or `$SOLEGUARD_TABLES_DIR`.
    label: &'static str,
    /// How to name it to the user.
    shown: String,
}

fn main() {
    println!("cargo:rerun-if-changed=tables");
    println!("cargo:rerun-if-env-changed=SOLEGUARD_TABLES_DIR");
    // The model derives `defmt::Format` under this cfg rather than `feature = "defmt"`, because
    // this build script compiles the model too and has no defmt.
    if std::env::var_os("CARGO_FEATURE_DEFMT").is_some() {
        println!("cargo::rustc-cfg=soleguard_defmt");
    }
    // Write the certified tables (and REPORT.md) beside their specs, in `generated/`.
    let bless = env_flag("SOLEGUARD_BLESS_TABLES");
    // Build every table afresh and fail if a committed one differs (the staleness check).
    let regenerate = env_flag("SOLEGUARD_REGENERATE_TABLES");

    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let mut folders = vec![Folder {
        dir: manifest.join("tables"),
        label: "tables",
        shown: "tables".into(),
    }];
    if let Some(extra) = std::env::var_os("SOLEGUARD_TABLES_DIR") {
        let extra = PathBuf::from(extra);
        println!("cargo:rerun-if-changed={}", extra.display());
        folders.push(Folder {
            shown: extra.display().to_string(),
            dir: extra,
            label: "$SOLEGUARD_TABLES_DIR",
        });
    }
    let generator = generator_hash(&manifest);

    let mut index = String::from(
        "// @generated by soleguard's build.rs from the table specs tables/*.toml \
         (and $SOLEGUARD_TABLES_DIR/*.toml) — do not edit.\n",
    );
    let mut all = Vec::new();
    let mut names = std::collections::BTreeSet::new();
    // Regeneration check: committed files that differ from a fresh build.
    let mut stale = Vec::new();
    for folder in &folders {
        let generated = folder.dir.join("generated");
        let mut tables = Vec::new();
        let mut files = std::collections::BTreeSet::new();
        for path in spec_files(&folder.dir) {
            let spec = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("table spec {}: {e}", path.display()));
            let mut j = job(&path, &spec);
            let file_name = path.file_name().unwrap().to_string_lossy();
            j.spec_path = format!("{}/{file_name}", folder.label);
            assert!(
                names.insert(j.name.clone()),
                "table spec {}: a table named {} already exists",
                j.spec_path,
                j.name
            );
            println!("cargo:rerun-if-changed={}", path.display());
            let inputs = inputs_hash(generator, &j.spec_path, &spec);
            let file = format!("{}.rs", j.name.to_lowercase());
            let committed_path = generated.join(&file);
            let shown = format!("{}/generated/{file}", folder.shown);
            let committed = std::fs::read_to_string(&committed_path).ok();
            let cached = match &committed {
                Some(c) => check_cached(c, inputs),
                None => Err("it does not exist"),
            };
            let text = match (cached, committed) {
                (Ok(()), Some(c)) if !regenerate => c,
                (cached, committed) => {
                    let t0 = Instant::now();
                    let (b, validated) = limit_table::validate::build_validated(
                        limit_table::validate::MAX_ATTEMPTS,
                        |attempt| {
                            let b: Vec<Built> =
                                j.parts.iter().map(|p| run(&j, p, attempt)).collect();
                            Ok::<_, std::convert::Infallible>(b)
                        },
                        |b| validate_built(&j, b),
                    )
                    .unwrap_or_else(|e| panic!("table spec {}: {e}", j.spec_path));
                    for (p, b) in j.parts.iter().zip(&b) {
                        eprintln!("table {}: {:.1} s, {:?}", p.name, b.seconds, b.cert);
                    }
                    eprintln!("table {}: random loads {validated:?}", j.name);
                    let rc = check_rim_bound(&j, &b);
                    eprintln!("table {}: rim bound {rc:?}", j.name);
                    let body = code(&j, &b, &rc);
                    let text = format!("{}\n{body}", cache_line(inputs, &body));
                    let secs = t0.elapsed().as_secs_f64();
                    if regenerate {
                        match committed {
                            Some(c) if c == text => {}
                            Some(c) => stale.push(format!(
                                "{shown} (first difference at line {})",
                                first_difference(&c, &text)
                            )),
                            None => stale.push(format!("{shown} (missing)")),
                        }
                    } else if !bless {
                        let why = cached.err().unwrap_or("");
                        let how = if folder.label == "tables" {
                            "`SOLEGUARD_BLESS_TABLES=1 cargo build -p soleguard --release`"
                        } else {
                            "this build again with SOLEGUARD_BLESS_TABLES=1 and the same \
                             SOLEGUARD_TABLES_DIR"
                        };
                        println!(
                            "cargo:warning=soleguard: table {} built and certified in {secs:.1} s \
                             because {shown} cannot be reused: {why}. To keep the result, run \
                             {how}: it writes {shown} and {}/REPORT.md; commit them.",
                            j.name, folder.shown
                        );
                    }
                    text
                }
            };
            std::fs::write(out.join(format!("table_{file}")), &text).unwrap();
            if bless && bless_write(&committed_path, &text) {
                println!("cargo:warning=soleguard: wrote {shown}");
            }
            writeln!(
                index,
                "include!(concat!(env!(\"OUT_DIR\"), \"/table_{file}\"));"
            )
            .unwrap();
            all.push(j.name.clone());
            files.insert(file);
            tables.push(text);
        }
        // Committed tables whose spec is gone.
        if let Ok(entries) = std::fs::read_dir(&generated) {
            for e in entries.filter_map(Result::ok) {
                let name = e.file_name().to_string_lossy().into_owned();
                if !name.ends_with(".rs") || files.contains(&name) {
                    continue;
                }
                let shown = format!("{}/generated/{name}", folder.shown);
                if bless {
                    std::fs::remove_file(e.path())
                        .unwrap_or_else(|err| panic!("SOLEGUARD_BLESS_TABLES: {shown}: {err}"));
                    println!("cargo:warning=soleguard: removed {shown} (no spec)");
                } else if regenerate {
                    stale.push(format!("{shown} (no spec)"));
                }
            }
        }
        if !tables.is_empty() {
            let report_path = folder.dir.join("REPORT.md");
            let mut text = report(&tables);
            // The hand-written record of the representations tried, kept beside the figures.
            if let Ok(trials) = std::fs::read_to_string(folder.dir.join("trials.md")) {
                text.push('\n');
                text.push_str(&trials);
            }
            if bless {
                if bless_write(&report_path, &text) {
                    println!("cargo:warning=soleguard: wrote {}/REPORT.md", folder.shown);
                }
            } else if regenerate && std::fs::read_to_string(&report_path).ok() != Some(text) {
                stale.push(format!("{}/REPORT.md", folder.shown));
            }
        }
    }
    assert!(
        stale.is_empty() || bless,
        "SOLEGUARD_REGENERATE_TABLES: the committed tables differ from a fresh build: {}. \
         Regenerate them with `SOLEGUARD_BLESS_TABLES=1 cargo build -p soleguard --release` \
         (plus SOLEGUARD_TABLES_DIR for a board's folder) and commit the result.",
        stale.join(", ")
    );
    write!(
        index,
        "/// Every table of this build, by name.\npub static ALL: &[(&str, &Table<'static>)] = &["
    )
    .unwrap();
    for n in &all {
        write!(index, "(\"{n}\", &{n}), ").unwrap();
    }
    index.push_str("];\n");
    std::fs::write(out.join("tables.rs"), index).unwrap();
}
