//! Precomputes the friction-limit tables with the exact model — the same `src/model` source the
//! crate exports, and the same `src/limit_table` generator, certifier and lookup, included here
//! by path — from the specs in `tables/*.toml` (plus `$SOLEGUARD_TABLES_DIR/*.toml` if set).
//!
//! Output: `$OUT_DIR/tables.rs` (included by `src/tables.rs`), one `$OUT_DIR/table_<name>.rs`
//! per spec, and `REPORT.md` beside the specs (written only when its content changes).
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
use limit_table::surface::ExactSurface;
use limit_table::{Axis, Segment, Table, TableShape};
use serde::Deserialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant, SystemTime};

/// One `tables/*.toml` file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Spec {
    /// One line for the generated static's doc comment.
    description: String,
    /// `"circle"` or `"rectangle"`.
    shape: String,
    /// Rectangle half-length (m); with `w` gives the aspect ratio `w / l` the table serves.
    l: Option<f64>,
    /// Rectangle half-width (m).
    w: Option<f64>,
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

fn job(path: &Path) -> Job {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("table spec {}: {e}", path.display()));
    let spec: Spec =
        toml::from_str(&text).unwrap_or_else(|e| panic!("table spec {}: {e}", path.display()));
    let stem = path.file_stem().unwrap().to_string_lossy();
    let name = stem.to_uppercase().replace('-', "_");
    assert!(
        name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && name.starts_with(|c: char| c.is_ascii_alphabetic()),
        "table spec {}: the file name must make a Rust identifier",
        path.display()
    );
    let shape = match (spec.shape.as_str(), spec.l, spec.w) {
        ("circle", None, None) => TableShape::Circle,
        ("rectangle", Some(l), Some(w)) if l > 0.0 && w > 0.0 => TableShape::Rectangle {
            aspect: (w / l) as f32,
        },
        _ => panic!(
            "table spec {}: shape must be \"circle\" (no l, w) or \"rectangle\" with l, w > 0",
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
        parts,
    }
}

fn geometry<'a>(j: &Job, p: &'a Part) -> Table<'a> {
    Table {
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

fn run(j: &Job, p: &Part) -> Built {
    let t0 = Instant::now();
    let g = geometry(j, p);
    if let Err(e) = g.validate_geometry() {
        panic!("table spec {}, {}: bad grid ({e:?})", j.spec_path, p.name);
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
        TableShape::Rectangle { .. } => assert!(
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
    let model = ExactSurface::new(j.shape).expect("reference sole");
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
        Err(e) => panic!("table spec {}, {}: {e:?}", j.spec_path, p.name),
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

fn grid_text(p: &Part) -> String {
    let axis = |segs: &[Segment]| {
        segs.iter()
            .map(|s| format!("[{}, {}]/{}", s.start, s.end, s.cells))
            .collect::<Vec<_>>()
            .join(" + ")
    };
    let zmp = if p.segs[1].is_empty() {
        format!("r/R {}", axis(&p.segs[0]))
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
    };
    let n = &p.name;
    format!(
        "Table {{\n    shape: {shape},\n    zmp: [{}, {}],\n    direction: {},\n    \
         rotation_sub: {},\n    rotation: &{n}_ROTATION,\n    value_scale: {},\n    \
         values: &{n}_VALUES,\n    rim: {rim},\n}}",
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

fn code(j: &Job, built: &[Built]) -> String {
    let n = &j.name;
    let (main, b) = (&j.parts[0], &built[0]);
    let c = &b.cert;
    let mut s = format!(
        "// @generated by soleguard's build.rs from {} — do not edit; change the spec.\n",
        j.spec_path
    );
    let bytes: usize = built.iter().map(|b| b.bytes).sum();
    writeln!(
        s,
        "/// {} Grid: {}. {} bytes with {} rim part(s); certified on {} points: \
         `u_table − u_exact ∈ [{:.5}, {:.5}]` at `u = {}` (p99 {:.5}); rim parts in `tables/REPORT.md`.",
        j.description,
        grid_text(main),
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
    s
}

fn report(jobs: &[(Job, Vec<Built>, RimCheck)]) -> String {
    let mut s = String::from(
        "<!-- Generated by build.rs from the table specs in this folder: do not edit. -->\n\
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
    for (j, built, _) in jobs {
        for (p, b) in j.parts.iter().zip(built) {
            let c = &b.cert;
            let (to, beyond) = match p.budget.accurate_to {
                Some(a) if c.beyond_max_error.is_finite() => {
                    (format!("{a}"), format!("{:.5}", c.beyond_max_error))
                }
                _ => ("all".to_string(), "–".to_string()),
            };
            writeln!(
                s,
                "| `{}` | `{}` | {} | {} | {} | {:.5} | {:.5} | {:.5} | {} | {} | {:.5} |",
                p.name,
                Path::new(&j.spec_path)
                    .file_name()
                    .unwrap()
                    .to_string_lossy(),
                grid_text(p),
                b.bytes,
                c.points,
                c.max_error,
                c.p99_error,
                c.min_error,
                to,
                beyond,
                c.raw_band
            )
            .unwrap();
        }
    }
    s.push_str(
        "\nWorst points (folded ZMP in table coordinates, unit direction of `(fx, fy, τ/σ)`):\n\n",
    );
    for (j, built, _) in jobs {
        for (p, b) in j.parts.iter().zip(built) {
            let w = &b.cert.worst;
            writeln!(
                s,
                "- `{}`: largest error {:.5} at `u = {}`, ZMP ({:.4}, {:.4}), direction ({:.4}, {:.4}, {:.4}); budget {} at `u = {}`.",
                p.name,
                w.error * p.budget.u_max,
                p.budget.u_max,
                w.zmp[0],
                w.zmp[1],
                w.direction[0],
                w.direction[1],
                w.direction[2],
                p.budget.max_error,
                p.budget.u_max
            )
            .unwrap();
        }
    }
    s.push_str(
        "\nRim bound beyond the last nodes (`u ≤ |F| + |τ|/σ_lb`, see `Table::rim_bound`): \
         `σ_exact / σ_lb` over ZMPs from the tables' edge to within `1 − z` of the rim:\n\n",
    );
    for (j, _, rc) in jobs {
        writeln!(
            s,
            "- `{}`: {} ZMPs, closest `1 − z` = {:.1e}, smallest ratio {:.4} at ({:.6}, {:.6}) (≥ 1: conservative).",
            j.name, rc.points, rc.closest, rc.min_ratio, rc.at[0], rc.at[1]
        )
        .unwrap();
    }
    s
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
    let model = ExactSurface::new(j.shape).expect("reference sole");
    let rc = check_rim(&table, &model, 12);
    assert!(
        rc.failed == 0 && rc.min_ratio >= 1.0,
        "table spec {}: the rim bound is not conservative: {rc:?}",
        j.spec_path
    );
    rc
}

/// Writes `text` to `path` only if it differs, and then back-dates the file so that cargo's
/// `rerun-if-changed` on the spec folder does not see it as a new change.
fn write_if_changed(path: &Path, text: &str, started: SystemTime) {
    if std::fs::read_to_string(path).ok().as_deref() == Some(text) {
        return;
    }
    // A read-only source tree (a registry checkout) just keeps its report.
    if std::fs::write(path, text).is_ok()
        && let Ok(f) = std::fs::File::options().write(true).open(path)
    {
        let _ = f.set_modified(started - Duration::from_secs(10));
    }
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

fn main() {
    let started = SystemTime::now();
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=src/model");
    println!("cargo:rerun-if-changed=src/limit_table");
    println!("cargo:rerun-if-changed=tables");
    println!("cargo:rerun-if-env-changed=SOLEGUARD_TABLES_DIR");
    // The model derives `defmt::Format` under this cfg rather than `feature = "defmt"`, because
    // this build script compiles the model too and has no defmt.
    if std::env::var_os("CARGO_FEATURE_DEFMT").is_some() {
        println!("cargo::rustc-cfg=soleguard_defmt");
    }

    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let mut folders = vec![manifest.join("tables")];
    if let Some(extra) = std::env::var_os("SOLEGUARD_TABLES_DIR") {
        let extra = PathBuf::from(extra);
        println!("cargo:rerun-if-changed={}", extra.display());
        folders.push(extra);
    }

    let mut index = String::from(
        "// @generated by soleguard's build.rs from the table specs tables/*.toml \
         (and $SOLEGUARD_TABLES_DIR/*.toml) — do not edit.\n",
    );
    let mut all = Vec::new();
    let mut names = std::collections::BTreeSet::new();
    for folder in &folders {
        let mut built = Vec::new();
        for path in spec_files(folder) {
            let rel = path.strip_prefix(&manifest).unwrap_or(&path).to_path_buf();
            let mut j = job(&path);
            j.spec_path = rel.display().to_string();
            assert!(
                names.insert(j.name.clone()),
                "table spec {}: a table named {} already exists",
                j.spec_path,
                j.name
            );
            let b: Vec<Built> = j.parts.iter().map(|p| run(&j, p)).collect();
            for (p, b) in j.parts.iter().zip(&b) {
                eprintln!("table {}: {:.1} s, {:?}", p.name, b.seconds, b.cert);
            }
            let rc = check_rim_bound(&j, &b);
            eprintln!("table {}: rim bound {rc:?}", j.name);
            println!("cargo:rerun-if-changed={}", path.display());
            let file = format!("table_{}.rs", j.name.to_lowercase());
            std::fs::write(out.join(&file), code(&j, &b)).unwrap();
            writeln!(index, "include!(concat!(env!(\"OUT_DIR\"), \"/{file}\"));").unwrap();
            all.push(j.name.clone());
            built.push((j, b, rc));
        }
        if !built.is_empty() {
            write_if_changed(&folder.join("REPORT.md"), &report(&built), started);
        }
    }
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
