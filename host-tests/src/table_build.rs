//! Friction-limit tables built at run time for any sole, with the library's own generator and
//! certifier (the code `build.rs` runs), spread over the machine's cores, and validated by
//! random loads before they are returned, as `build.rs` validates its tables
//! (`soleguard_gen::validate`).

use soleguard::limit_table::outline::{Reference, reference};
use soleguard::limit_table::{Axis, MAX_BINS, Outline, Segment, Table, TableShape};
use soleguard::{Sole, tables};
use soleguard_gen::builder::{Budget, BuildError, Certificate, RimCheck, check_rim_bound};
use soleguard_gen::builder::{ChunkJob, Runner};
use soleguard_gen::surface::ExactSurface;
use soleguard_gen::validate::{
    BUILD_LOADS, BUILD_SEED, MAX_ATTEMPTS, Refusal, Validated, build_validated, validate,
};
use soleguard_gen::{Threads, build_owned};

/// A runner that counts its chunks on a progress bar (drawn only where stderr is a terminal).
struct Shown<'a> {
    threads: Threads,
    bar: &'a indicatif::ProgressBar,
}

impl Runner for Shown<'_> {
    fn chunks<T: Send, E: Send>(
        &self,
        out: &mut [T],
        chunk: usize,
        f: &ChunkJob<'_, T, E>,
    ) -> Result<(), E> {
        self.bar.inc_length(out.len().div_ceil(chunk.max(1)) as u64);
        self.threads.chunks(out, chunk, &|i, c: &mut [T]| {
            let r = f(i, c);
            self.bar.inc(1);
            r
        })
    }
}

/// The progress bar of a run-time build: per-ZMP jobs done of those started, elapsed time.
fn progress_bar() -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(0);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{msg}: {pos}/{len} per-ZMP jobs, {elapsed} elapsed",
    ) {
        bar.set_style(style);
    }
    bar
}

/// A table built at run time, with its certificates.
#[derive(Clone, Debug)]
pub struct OwnedTable {
    /// The main grid with its rim parts; its data is leaked: a run-time table lives as long as
    /// the tool that built it, and a `Table` borrows its parts.
    table: Table<'static>,
    /// What the certification measured (the main grid).
    pub certificate: Certificate,
    /// The certificates of the rim parts.
    pub rim_certificates: Vec<Certificate>,
    /// The rim bound checked against the exact model.
    pub rim_check: RimCheck,
    /// The random loads it passed before it was returned, and the build attempt.
    pub validation: Validated,
}

/// Why a run-time table was not built: a build attempt failed, or every attempt had random
/// loads below the exact model (the worst one named). Boxed: it carries the worst load.
pub type TableError = Box<Refusal<BuildError>>;

impl OwnedTable {
    /// The table, usable with [`soleguard::LimitTable::for_sole`].
    pub fn table(&self) -> Table<'_> {
        self.table
    }
}

/// The budget of a run-time table's rim parts: the main budget's settings (a caller's infinite
/// ceiling stays infinite), accurate to 99.5 % of the way to the edge, at least 15 % of `u` to
/// there and 20 % beyond (the shipped rectangle's rim parts measure 11–14 %).
pub fn rim_budget(budget: &Budget) -> Budget {
    Budget {
        max_error: budget.max_error.max(0.3 * budget.u_max),
        accurate_to: 0.995,
        beyond_max_error: budget.beyond_max_error.max(0.4 * budget.u_max),
        ..*budget
    }
}

/// Builds and certifies one table on the axes of `template` (its rim ignored).
// `BuildError` carries the certificate of a build that missed its budget (128 B): passed up
// once per table build, never per sample, so it is not boxed.
#[allow(clippy::result_large_err)]
fn build_part(
    template: &Table,
    shape: TableShape,
    budget: &Budget,
    bar: &indicatif::ProgressBar,
) -> Result<(Table<'static>, Certificate), BuildError> {
    let leak = |s: &[Segment]| -> &'static [Segment] { Box::leak(s.to_vec().into_boxed_slice()) };
    let geometry = Table {
        shape,
        zmp: [
            Axis::new(leak(template.zmp[0].segments)),
            Axis::new(leak(template.zmp[1].segments)),
        ],
        direction: Axis::new(leak(template.direction.segments)),
        rotation: &[],
        values: &[],
        rim: &[],
        outline: Outline {
            vertices: Box::leak(template.outline.vertices.to_vec().into_boxed_slice()),
            chain: Box::leak(template.outline.chain.to_vec().into_boxed_slice()),
        },
        ..*template
    };
    let built = build_owned(
        &geometry,
        budget,
        Shown {
            threads: Threads::all_cores(),
            bar,
        },
    )?;
    let certificate = built.certificate;
    let table = Table {
        rotation: Box::leak(built.rotation.into_boxed_slice()),
        value_scale: certificate.value_scale,
        values: Box::leak(built.values.into_boxed_slice()),
        ..geometry
    };
    Ok((table, certificate))
}

/// Builds and certifies a table for `shape` on the grid of `template` (e.g. a shipped table),
/// with rim parts on the grids of the template's rim parts ([`rim_budget`]), and checks its
/// rim bound against the exact model (`BuildError::Check` where it would under-report).
///
/// The table is validated by [`BUILD_LOADS`] random loads against the exact model before it is
/// returned, and refused with the worst load named while any is below exact (a failed premise), up
/// to [`MAX_ATTEMPTS`] builds; then refused ([`Refusal::Below`], naming the worst load).
pub fn build_like(
    template: &Table,
    shape: TableShape,
    budget: &Budget,
) -> Result<OwnedTable, TableError> {
    build_like_with(template, shape, budget, &rim_budget(budget))
}

/// [`build_like`] with the rim parts' budget `rb`.
// `BuildError` carries the certificate of a build that missed its budget (128 B): passed up
// once per table build, never per sample, so it is not boxed.
#[allow(clippy::result_large_err)]
fn build_like_with(
    template: &Table,
    shape: TableShape,
    budget: &Budget,
    rb: &Budget,
) -> Result<OwnedTable, TableError> {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let bar = progress_bar();
    let result = build_validated(
        MAX_ATTEMPTS,
        |attempt| {
            bar.set_message(format!(
                "building and certifying a table, attempt {}",
                attempt + 1
            ));
            build_once(template, shape, budget, rb, &bar)
        },
        |owned| {
            let table = owned.table;
            match ExactSurface::new(&table) {
                Some(model) => validate(&table, &model, BUILD_LOADS, BUILD_SEED, &Threads(threads)),
                None => soleguard_gen::validate::Report::EMPTY,
            }
        },
    );
    bar.finish_and_clear();
    let (mut owned, validated) = result.map_err(Box::new)?;
    owned.validation = validated;
    Ok(owned)
}

/// One build of the table of [`build_like_with`], certified and its rim bound checked, not yet
/// validated.
// `BuildError` carries the certificate of a build that missed its budget (128 B): passed up
// once per table build, never per sample, so it is not boxed.
#[allow(clippy::result_large_err)]
fn build_once(
    template: &Table,
    shape: TableShape,
    budget: &Budget,
    rb: &Budget,
    bar: &indicatif::ProgressBar,
) -> Result<OwnedTable, BuildError> {
    let (main, certificate) = build_part(template, shape, budget, bar)?;
    let mut rim = Vec::new();
    let mut rim_certificates = Vec::new();
    for part in template.rim {
        let (t, c) = build_part(part, shape, rb, bar)?;
        rim.push(t);
        rim_certificates.push(c);
    }
    let rim: &'static [Table<'static>] = Box::leak(rim.into_boxed_slice());
    let table = Table { rim, ..main };
    let model = ExactSurface::new(&table).ok_or(BuildError::Buffer)?;
    let rim_check = check_rim_bound(&table, &model, 12);
    if !rim_check.is_conservative() {
        // `error`: how far the rim bound's σ is above the exact σ (negative), or NaN where the
        // exact model gave no σ near the rim (`rim_check.failed` ZMPs), so nothing was checked.
        let error = if rim_check.failed > 0 {
            f64::NAN
        } else {
            rim_check.min_ratio - 1.0
        };
        return Err(BuildError::Check(soleguard_gen::certify::Worst {
            zmp: rim_check.at,
            direction: [0.0; 3],
            error,
        }));
    }
    Ok(OwnedTable {
        table,
        certificate,
        rim_certificates,
        rim_check,
        validation: Validated {
            report: soleguard_gen::validate::Report::EMPTY,
            attempt: 0,
        },
    })
}

/// The table family of `sole`: circles share one, a rectangle needs its aspect ratio `w / l`,
/// a polygon its outline (the shape carries its mirror folds); `None` for a polygon that has no
/// table outline ([`reference`]).
pub fn shape_of(sole: Sole) -> Option<TableShape> {
    match sole {
        Sole::Circle { .. } => Some(TableShape::Circle),
        Sole::Rectangle { l, w } => Some(TableShape::Rectangle {
            aspect: (w / l) as f32,
        }),
        Sole::Polygon(ref p) => reference(p.vertices())
            .ok()
            .map(|r| TableShape::Polygon { fold: r.fold }),
    }
}

/// Chain-position cells per chain segment of a run-time polygon table where the axis has no
/// room for short cells beside every vertex (more chain vertices than
/// [`soleguard::limit_table::MAX_SEGMENTS`] allows).
pub const POLYGON_CELLS_PER_SEGMENT: u16 = 6;

/// The chain-position axis of a run-time polygon table with `m` chain segments (`closed`: the
/// chain ends where it starts, at a vertex): a short segment of 0.1 either side of every chain
/// vertex (one cell each) and 4 cells between, as the shipped specs do; uniform
/// [`POLYGON_CELLS_PER_SEGMENT`] cells per chain segment where that needs more segments than an
/// axis has.
pub fn chain_axis(m: usize, closed: bool) -> Vec<Segment> {
    let mut ends = vec![0.0f32];
    for k in 0..m {
        let (a, b) = (k as f32, (k + 1) as f32);
        if k > 0 || closed {
            ends.push(a + 0.1);
        }
        if k + 1 < m || closed {
            ends.push(b - 0.1);
        }
        ends.push(b);
    }
    if ends.len() - 1 > soleguard::limit_table::MAX_SEGMENTS || 10 * m >= MAX_BINS {
        return vec![Segment::new(
            0.0,
            m as f32,
            m as u16 * POLYGON_CELLS_PER_SEGMENT,
        )];
    }
    ends.windows(2)
        .map(|w| {
            let width = w[1] - w[0];
            let cells = if width < 0.15 {
                1
            } else if width < 0.5 {
                2
            } else {
                4
            };
            Segment::new(w[0], w[1], cells)
        })
        .collect()
}

/// The budget of a run-time polygon table: `budget`, with at least the error of a grid not
/// tuned to the polygon allowed (the shipped specs measure 0.16–0.18 at `u = 2` to 95 %; an
/// asymmetric triangle on [`chain_axis`] more, its acute vertices a sharper wedge).
pub fn polygon_budget(budget: &Budget) -> Budget {
    Budget {
        max_error: budget.max_error.max(0.5 * budget.u_max),
        ..*budget
    }
}

/// The budget of a run-time polygon table's rim part: accurate to 99.5 %, at least 40 % of `u`
/// to there and 50 % beyond (the shipped hexagon's vertex-refined rim: 31 % and 45 %).
pub fn polygon_rim_budget(budget: &Budget) -> Budget {
    Budget {
        max_error: budget.max_error.max(0.8 * budget.u_max),
        beyond_max_error: budget.beyond_max_error.max(1.0 * budget.u_max),
        ..rim_budget(budget)
    }
}

/// The grid of a run-time table for the polygon of `r`: the shipped hexagon's gauge and
/// direction axes and `1/σ` refinement, the chain position on [`chain_axis`], one rim part
/// (leaked: it lives as long as the tool).
fn polygon_template(r: &Reference) -> &'static Table<'static> {
    let hex = &tables::SHOE_HEXAGON;
    let o = r.outline();
    let outline = Outline {
        vertices: Box::leak(o.vertices.to_vec().into_boxed_slice()),
        chain: Box::leak(o.chain.to_vec().into_boxed_slice()),
    };
    let chain: &'static [Segment] =
        Box::leak(chain_axis(r.m, r.fold == [false, false]).into_boxed_slice());
    let shape = TableShape::Polygon { fold: r.fold };
    let rim = hex.rim.first().map(|part| Table {
        shape,
        zmp: [part.zmp[0], Axis::new(chain)],
        outline,
        ..*part
    });
    let rim: &'static [Table<'static>] = Box::leak(rim.into_iter().collect::<Vec<_>>().into());
    Box::leak(Box::new(Table {
        shape,
        zmp: [hex.zmp[0], Axis::new(chain)],
        outline,
        rim,
        ..*hex
    }))
}

/// Builds a table for `sole` on the grid of the shipped table of its shape (a polygon: on the
/// shipped hexagon's gauge and direction axes with uniform chain-position cells, against
/// [`polygon_budget`]), validated as [`build_like`] says; `BuildError::Buffer` for a polygon
/// without a table outline.
pub fn build_for(sole: Sole, budget: &Budget) -> Result<OwnedTable, TableError> {
    let refuse = |error| Box::new(Refusal::Build { attempt: 0, error });
    let template = match sole {
        Sole::Circle { .. } => &tables::CIRCLE,
        Sole::Rectangle { .. } => &tables::RECT_PAPER,
        Sole::Polygon(ref p) => {
            let r = reference(p.vertices()).map_err(|_| refuse(BuildError::Buffer))?;
            let template = polygon_template(&r);
            return build_like_with(
                template,
                template.shape,
                &polygon_budget(budget),
                &polygon_rim_budget(budget),
            );
        }
    };
    let shape = shape_of(sole).ok_or(refuse(BuildError::Buffer))?;
    build_like(template, shape, budget)
}

/// The grid of a run-time polygon table ([`build_polygon_on`]): for cheaper (coarser) tables
/// than [`build_for`]'s, e.g. to test the build on many polygons.
#[derive(Clone, Debug, PartialEq)]
pub struct PolygonGrid {
    /// Gauge axis segments, from 0 to below 1.
    pub gauge: Vec<Segment>,
    /// In-face direction axis segments, from -1 to 1.
    pub direction: Vec<Segment>,
    /// Refinement of the ZMP grid for `1/σ` (not a multiple of the check `sub`).
    pub rotation_sub: u16,
    /// Chain-position cells per chain segment (uniform).
    pub chain_cells: u16,
}

/// Builds, certifies and validates (as [`build_like`] says) a table for the polygon `sole` on
/// `grid`, without rim parts (the rim bound answers beyond the gauge axis' end, checked).
pub fn build_polygon_on(
    sole: Sole,
    grid: &PolygonGrid,
    budget: &Budget,
) -> Result<OwnedTable, TableError> {
    let refuse = |error| Box::new(Refusal::Build { attempt: 0, error });
    let Sole::Polygon(ref p) = sole else {
        return Err(refuse(BuildError::Buffer));
    };
    let r = reference(p.vertices()).map_err(|_| refuse(BuildError::Buffer))?;
    let leak = |s: &[Segment]| -> &'static [Segment] { Box::leak(s.to_vec().into_boxed_slice()) };
    let o = r.outline();
    let chain = [Segment::new(0.0, r.m as f32, r.m as u16 * grid.chain_cells)];
    let template = Table {
        shape: TableShape::Polygon { fold: r.fold },
        zmp: [Axis::new(leak(&grid.gauge)), Axis::new(leak(&chain))],
        direction: Axis::new(leak(&grid.direction)),
        rotation_sub: grid.rotation_sub,
        rotation: &[],
        value_scale: 1.0,
        values: &[],
        rim: &[],
        outline: Outline {
            vertices: Box::leak(o.vertices.to_vec().into_boxed_slice()),
            chain: Box::leak(o.chain.to_vec().into_boxed_slice()),
        },
    };
    build_like_with(&template, template.shape, budget, budget)
}
