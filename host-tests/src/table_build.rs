//! Friction-limit tables built at run time for any sole, with the library's own generator and
//! certifier (the code `build.rs` runs), spread over the machine's cores.

use soleguard::limit_table::outline::{Reference, reference};
use soleguard::limit_table::{Axis, MAX_BINS, Outline, Segment, Table, TableShape};
use soleguard::{Sole, tables};
use soleguard_gen::builder::{Budget, BuildError, Certificate, RimCheck, check_rim_bound};
use soleguard_gen::surface::ExactSurface;
use soleguard_gen::{Threads, build_owned};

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
}

impl OwnedTable {
    /// The table, usable with [`soleguard::LimitTable::for_sole`].
    pub fn table(&self) -> Table<'_> {
        self.table
    }
}

/// The budget of a run-time table's rim parts: the main budget's settings, accurate to 99.5 %
/// of the way to the edge within 15 % of `u` (the shipped rim parts reach 10 % for their aspect
/// ratio; other aspect ratios on the same grid were measured at up to 13 % in the corner), 20 %
/// beyond.
pub fn rim_budget(budget: &Budget) -> Budget {
    Budget {
        max_error: budget.max_error.max(0.15 * budget.u_max),
        accurate_to: 0.995,
        beyond_max_error: 0.2 * budget.u_max,
        guard_fraction: budget.guard_fraction.max(0.3),
        guard_relative: budget.guard_relative.max(1e-3),
        ..*budget
    }
}

/// Builds and certifies one table on the axes of `template` (its rim ignored).
fn build_part(
    template: &Table,
    shape: TableShape,
    budget: &Budget,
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
    let built = build_owned(&geometry, budget, Threads::all_cores())?;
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
pub fn build_like(
    template: &Table,
    shape: TableShape,
    budget: &Budget,
) -> Result<OwnedTable, BuildError> {
    build_like_with(template, shape, budget, &rim_budget(budget))
}

/// [`build_like`] with the rim parts' budget `rb`.
fn build_like_with(
    template: &Table,
    shape: TableShape,
    budget: &Budget,
    rb: &Budget,
) -> Result<OwnedTable, BuildError> {
    let (main, certificate) = build_part(template, shape, budget)?;
    let mut rim = Vec::new();
    let mut rim_certificates = Vec::new();
    for part in template.rim {
        let (t, c) = build_part(part, shape, rb)?;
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

/// The budget of a run-time polygon table: `budget`, with the error allowed to be that of a
/// grid not tuned to the polygon (the shipped specs certify 0.11–0.12 at `u = 2` to 95 %; an
/// asymmetric triangle on [`chain_axis`] more, its acute vertices a sharper wedge) and the
/// polygons' continuum guard.
pub fn polygon_budget(budget: &Budget) -> Budget {
    Budget {
        max_error: budget.max_error.max(0.25 * budget.u_max),
        guard_fraction: budget.guard_fraction.max(0.3),
        guard_relative: budget.guard_relative.max(3e-3),
        ..*budget
    }
}

/// The budget of a run-time polygon table's rim part: accurate to 99.5 % within 40 % of `u`,
/// 60 % beyond (the shipped hexagon's vertex-refined rim: 23 % and 30 %).
pub fn polygon_rim_budget(budget: &Budget) -> Budget {
    Budget {
        max_error: 0.4 * budget.u_max,
        beyond_max_error: 0.6 * budget.u_max,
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
/// [`polygon_budget`]); `BuildError::Buffer` for a polygon without a table outline.
pub fn build_for(sole: Sole, budget: &Budget) -> Result<OwnedTable, BuildError> {
    let template = match sole {
        Sole::Circle { .. } => &tables::CIRCLE,
        Sole::Rectangle { .. } => &tables::RECT_PAPER,
        Sole::Polygon(ref p) => {
            let r = reference(p.vertices()).map_err(|_| BuildError::Buffer)?;
            let template = polygon_template(&r);
            return build_like_with(
                template,
                template.shape,
                &polygon_budget(budget),
                &polygon_rim_budget(budget),
            );
        }
    };
    build_like(template, shape_of(sole).ok_or(BuildError::Buffer)?, budget)
}
