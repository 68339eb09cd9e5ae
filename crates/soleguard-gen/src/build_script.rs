//! What `soleguard`'s `build.rs` runs: every spec of `tables/` (and `$SOLEGUARD_TABLES_DIR`) to
//! its certified table, from the committed copy when its inputs are unchanged.

use crate::builder::{
    Budget, BuildError, Certificate, RimCheck, Sizes, check_rim_bound as check_rim,
};
use crate::codegen::code;
use crate::key::{cache_line, check_cached, generator_key, inputs_hash};
use crate::report::report;
use crate::spec::{Job, Part, chain_text, geometry, job};
use crate::surface::ExactSurface;
use crate::{Axis, Table, TableShape, Threads, build_owned};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A built table: data, certificate, flash bytes.
pub(crate) struct BuiltPart {
    pub(crate) rotation: Vec<f32>,
    pub(crate) values: Vec<u16>,
    pub(crate) cert: Certificate,
    pub(crate) bytes: usize,
    pub(crate) seconds: f64,
}

/// Builds and certifies part `p` of job `j`; panics (fails the build) with the setting to change.
pub(crate) fn build_part(j: &Job, p: &Part, attempt: u32) -> BuiltPart {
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
        sweep: b.sweep,
        accurate_to: b.accurate_to.unwrap_or(1.0),
        beyond_max_error: b.beyond_max_error.unwrap_or(0.0),
        bound: crate::zmp_bound::ZmpBoundGrid {
            zmp_sub: b
                .zmp_sub
                .unwrap_or(crate::zmp_bound::ZmpBoundGrid::default().zmp_sub),
            twist_cells: b
                .twist_cells
                .unwrap_or(crate::zmp_bound::ZmpBoundGrid::default().twist_cells),
            ..crate::zmp_bound::ZmpBoundGrid::default()
        },
    };
    let _ = attempt;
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
        + 3 * crate::grid::PREPARED_BYTES;
    assert!(
        bytes <= b.max_bytes,
        "table spec {}: {bytes} bytes of table data exceed max_bytes = {}",
        j.spec_path,
        b.max_bytes
    );
    let r = build_owned(&g, &budget, Threads(2));
    let built = match r {
        Ok(b) => b,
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
            "table spec {}, {}: {} (a node raised by its ZMP cells' bound does not fit: add ZMP \
             cells where the limit surface changes fastest)",
            j.spec_path,
            p.name,
            BuildError::Overflow
        ),
        Err(e) => panic!("table spec {}, {}: {e}", j.spec_path, p.name),
    };
    BuiltPart {
        rotation: built.rotation,
        values: built.values,
        cert: built.certificate,
        bytes,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// Runs `f` on the assembled table of job `j` (main part and rim parts of `built`) and the exact
/// model of its reference sole.
fn with_assembled<R>(
    j: &Job,
    built: &[BuiltPart],
    f: impl FnOnce(&Table<'_>, &ExactSurface) -> R,
) -> R {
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
    f(&table, &model)
}

/// Validates the assembled table of `built` with random loads against the exact model
/// ([`crate::validate`]).
pub(crate) fn validate_built(j: &Job, built: &[BuiltPart]) -> crate::validate::Report {
    let v = with_assembled(j, built, |table, model| {
        crate::validate::validate(
            table,
            model,
            crate::validate::BUILD_LOADS,
            crate::validate::BUILD_SEED,
            &Threads(2),
        )
    });
    eprintln!("table {}: validation {v:?}", j.name);
    let nodes = with_assembled(j, built, crate::premises::check_nodes);
    assert!(
        nodes.passed(),
        "table spec {}: a node value is below the exact face gauge (a premise of the table's \
         conservatism): {nodes:?}",
        j.spec_path
    );
    v
}

/// Checks the rim bound of the assembled table ([`Table::rim_bound`]) against the exact model;
/// panics (fails the build) where it would under-report.
pub(crate) fn check_rim_bound(j: &Job, built: &[BuiltPart]) -> RimCheck {
    let rc = with_assembled(j, built, |table, model| check_rim(table, model, 12));
    assert!(
        rc.is_conservative(),
        "table spec {}: the rim bound is not conservative: {rc:?}",
        j.spec_path
    );
    rc
}

/// Writes `text` to `path` (creating its folder) unless it already holds it; `true` if written.
/// Only on explicit request (`SOLEGUARD_BLESS_TABLES`): a normal build writes only to `OUT_DIR`.
pub(crate) fn bless_write(path: &Path, text: &str) -> bool {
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
pub(crate) fn first_difference(a: &str, b: &str) -> usize {
    let same = a.lines().zip(b.lines()).take_while(|(x, y)| x == y).count();
    same + 1
}

pub(crate) fn spec_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("table spec folder {}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// An environment switch: set and neither empty nor `0`.
pub(crate) fn env_flag(name: &str) -> bool {
    println!("cargo:rerun-if-env-changed={name}");
    std::env::var_os(name).is_some_and(|v| !v.is_empty() && v != "0")
}

/// A folder of table specs.
pub(crate) struct Folder {
    pub(crate) dir: PathBuf,
    /// How specs in it are named in the output: `tables` or `$SOLEGUARD_TABLES_DIR`.
    pub(crate) label: &'static str,
    /// How to name it to the user.
    pub(crate) shown: String,
}

/// The build script: writes `$OUT_DIR/tables.rs` and one `$OUT_DIR/table_<name>.rs` per spec of
/// `<manifest>/tables` (and `$SOLEGUARD_TABLES_DIR`), prints cargo's `rerun-if` lines, and
/// panics (fails the build) on a bad spec or a table that misses its budget. Switches:
/// `SOLEGUARD_BLESS_TABLES=1` also writes `generated/` and `REPORT.md` beside the specs;
/// `SOLEGUARD_REGENERATE_TABLES=1` builds every table afresh and fails if a committed one differs.
pub fn run() {
    println!("cargo:rerun-if-changed=tables");
    println!("cargo:rerun-if-env-changed=SOLEGUARD_TABLES_DIR");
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
    let generator = generator_key();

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
                    let (b, validated) = crate::validate::build_validated(
                        crate::validate::MAX_ATTEMPTS,
                        |attempt| {
                            let b: Vec<BuiltPart> =
                                j.parts.iter().map(|p| build_part(&j, p, attempt)).collect();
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
