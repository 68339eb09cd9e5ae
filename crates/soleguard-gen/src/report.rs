//! `REPORT.md` of a spec folder: one row and one worst point per table part, the rim bound.

use crate::builder::RimCheck;
use crate::built::BuiltPart;
use crate::spec::{Job, grid_text};
use std::path::Path;

/// Prefixes of the report lines a generated table carries (as `// ` comments), from which
/// `REPORT.md` is assembled whether the table was just built or taken from the cache.
pub(crate) const REPORT_ROW: &str = "report-row: ";
pub(crate) const REPORT_WORST: &str = "report-worst: ";
pub(crate) const REPORT_RIM: &str = "report-rim: ";

/// Job `j`'s lines of `REPORT.md`: one table row and one worst point per part, its rim bound.
pub(crate) fn report_lines(j: &Job, built: &[BuiltPart], rc: &RimCheck) -> Vec<String> {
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
            "{REPORT_ROW}| `{}` | `{}` | {} | {} | {} | {:.5} | {:.5} | {:.5} | {} | {} | {:.5} at ({:.4}, {:.4}) | {} ZMPs × {} twist cells |",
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
            1.0 / c.zmp_ratio - 1.0,
            c.zmp_ratio_at[0],
            c.zmp_ratio_at[1],
            c.bound_checks[0],
            c.bound_checks[1],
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
pub(crate) fn report(tables: &[String]) -> String {
    let mut s = String::from(
        "<!-- Written by build.rs with SOLEGUARD_BLESS_TABLES=1 from the certified tables in \
         generated/ (see tables/README.md): do not edit. -->\n\
         # Friction-limit tables\n\n\
         Error = `u_table − u_exact` of the firmware's lookup against the exact model (clipped \
         pressure), stated at `u_exact = u_max` (it scales with `u`), over check points on a grid \
         `check_sub` times finer than the table in every dimension (nodes and off-grid points, \
         all quadrants / ZMP angles). A table's main grid reaches 95 % of the way to the sole's \
         edge; its rim parts reach 99.95 %, with the error stated up to `accurate to` (folded ZMP \
         coordinate) and, beyond it, in `beyond`. Node values are the exact face gauges rounded \
         up, raised by the largest ZMP-cell factor `1/ρ − 1` of the cells they corner (the \
         ZMP step of the conservatism argument, `docs/guarantees.md`; the largest factor, where, \
         and the bound's check size: the last two columns) and by the rounding slack; every \
         check point has `u_table ≥ u_exact`. Bytes = node values (`u16`) + `σ` data (`f32`) + \
         axis segments and their prepared bin maps, in flash.\n\n\
         | table | spec | grid | bytes | check points | max error | p99 error | min error | accurate to | beyond | largest ZMP-cell factor | ZMP-cell bound checked |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|\n",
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
