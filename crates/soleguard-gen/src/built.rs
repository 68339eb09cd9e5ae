//! A spec's part built and certified, and its assembled table checked: what `build.rs` runs
//! for each table spec before writing its code and report.

use crate::builder::{
    Budget, BuildError, Certificate, RimCheck, Sizes, check_rim_bound as check_rim,
};
use crate::spec::{Job, Part, chain_text, geometry};
use crate::surface::ExactSurface;
use crate::{Axis, Table, TableShape, Threads, build_owned};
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
