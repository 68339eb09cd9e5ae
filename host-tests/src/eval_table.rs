//! `soleguard-eval` with `"model": "table"`: `limits` and `utilization` answered through the
//! firmware's table lookup. Circles use the shipped `CIRCLE` table, rectangles of the paper's
//! aspect ratio `RECT_PAPER`, the shipped polygons `CHAMFERED_RECT` and `SHOE_HEXAGON`; any
//! other rectangle or polygon gets a table built and certified at run time (on the shipped
//! rectangle's grid, or the hexagon's gauge axes with uniform chain cells), cached per aspect
//! ratio or outline for the life of the process. A build that failed is remembered the same
//! way (its error), so the same sole is not rebuilt on every request.
//!
//! The table works in `f32`: a number of the request (or the load normalised by `fz`) that does
//! not fit `f32` is refused, naming the field, rather than answered from an overflowed value.
//! Every search below has a fixed iteration bound.

use crate::eval_request::Query;
use crate::table_build::{OwnedTable, TableError, build_for, shape_of};
use serde_json::{Value, json};
use soleguard::limit_table::{Table, TableShape};
use soleguard::{LimitTable, Sole};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Run-time tables by shape (a rectangle's aspect-ratio bits, a polygon's cache name), or the
/// error of their failed build.
type Built = Result<Arc<OwnedTable>, String>;

fn cache() -> &'static Mutex<HashMap<String, Built>> {
    static CACHE: OnceLock<Mutex<HashMap<String, Built>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Calls `f` with the table lookup bound to `sole`.
fn with_table<R>(sole: Sole, f: impl FnOnce(&LimitTable) -> R) -> Result<R, String> {
    if let Some(t) = soleguard::tables::shipped_for(sole) {
        return Ok(f(&t));
    }
    let owned = run_time_table(sole, || build_for(sole, &crate::replay::runtime_budget()))?;
    let view: Table = owned.table();
    let lt = LimitTable::for_sole(&view, sole).map_err(|e| format!("{e:?}"))?;
    Ok(f(&lt))
}

/// The run-time table of `sole` from this process's memory, or built by `build` (once: a
/// failed build is remembered as its error, with the time it ran).
fn run_time_table(
    sole: Sole,
    build: impl FnOnce() -> Result<OwnedTable, TableError>,
) -> Result<Arc<OwnedTable>, String> {
    // Run-time tables by their shape: a rectangle's aspect ratio, or a polygon's outline.
    let key = match shape_of(sole) {
        Some(TableShape::Rectangle { aspect }) => format!("rect {:08x}", aspect.to_bits()),
        Some(TableShape::Polygon { .. }) => {
            crate::table_cache::cache_file_name(sole, &crate::replay::runtime_budget())
        }
        _ => return Err("no table for this sole (a polygon without a table outline)".into()),
    };
    let mut c = cache().lock().map_err(|_| "table cache poisoned")?;
    match c.get(&key) {
        Some(Ok(t)) => Ok(t.clone()),
        Some(Err(e)) => Err(format!(
            "{e} (remembered from an earlier request: not rebuilt)"
        )),
        None => {
            let t0 = std::time::Instant::now();
            let built = build().map(Arc::new).map_err(|e| {
                format!(
                    "no certified table for {sole:?} (the build ran {:.1} s): {e}",
                    t0.elapsed().as_secs_f64()
                )
            });
            c.insert(key, built.clone());
            built
        }
    }
}

const RIM: &str = "the table resists no yaw moment here: the ZMP is within f32 rounding of the sole's edge (the table's conservative rim bound); use \"model\": \"exact\"";

const RANGE: &str = "the table gives no answer here: the ZMP is on or outside the sole's edge, or the load overflows f32";

/// Doublings of the moment step in the `limits` search: from `0.01 μ Fz L` the bracket reaches
/// `2^200` times that, far beyond the `~μ Fz L` where the utilization exceeds 1.
const MAX_DOUBLINGS: usize = 200;

/// `Err` naming `name` if `x` does not fit `f32` (`|x| > f32::MAX` becomes infinity there).
fn fits_f32(name: &str, x: f64) -> Result<(), String> {
    if (x as f32).is_finite() {
        Ok(())
    } else {
        Err(format!(
            "{name} = {x:e} does not fit f32: the table works in f32 (|x| <= {:e})",
            f32::MAX
        ))
    }
}

/// Answers `limits` or `utilization` for `sole` (μ `mu`, normal force `fz` N, ZMP `zmp` m) from
/// the tables; other queries are errors.
pub fn answer(sole: Sole, mu: f64, fz: f64, zmp: [f64; 2], query: &Query) -> Result<Value, String> {
    fits_f32("fz", fz)?;
    fits_f32("zmp[0]", zmp[0])?;
    fits_f32("zmp[1]", zmp[1])?;
    // The lookup divides by fz and the lever arm in f32.
    let inv_scale = 1.0 / (fz * sole.lever_arm());
    match *query {
        Query::Utilization(q) => {
            fits_f32("query.utilization.f[0]", q.f[0])?;
            fits_f32("query.utilization.f[1]", q.f[1])?;
            fits_f32("query.utilization.mz", q.mz)?;
            fits_f32("query.utilization.f[0] / fz", q.f[0] / fz)?;
            fits_f32("query.utilization.f[1] / fz", q.f[1] / fz)?;
            fits_f32("query.utilization.mz / (fz L)", q.mz * inv_scale)?;
        }
        Query::Limits(q) => {
            fits_f32("query.limits.f[0]", q.f[0])?;
            fits_f32("query.limits.f[1]", q.f[1])?;
        }
        _ => {}
    }
    let z = [zmp[0] as f32, zmp[1] as f32];
    match *query {
        Query::Utilization(q) => with_table(sole, |t| {
            let f = [q.f[0] as f32, q.f[1] as f32];
            let mu_required = t.utilization(z, f, q.mz as f32, fz as f32).ok_or(RANGE)? as f64;
            Ok(json!({ "utilization": mu_required / mu, "mu_required": mu_required }))
        })?,
        Query::Limits(q) => with_table(sole, |t| {
            if q.f[0].hypot(q.f[1]) >= mu * fz {
                return Err("|f| >= mu fz: no moment can be resisted".to_string());
            }
            let f = [q.f[0] as f32, q.f[1] as f32];
            // u(mz) / μ is convex in mz; the pure-translation moment px Fy − py Fx lies inside
            // the resisted interval unless the table says the force alone slips.
            let u = |mz: f64| -> Option<f64> {
                t.utilization(z, f, mz as f32, fz as f32)
                    .map(|x| x as f64 / mu)
            };
            let mid = zmp[0] * q.f[1] - zmp[1] * q.f[0];
            let u_mid = u(mid).ok_or(RANGE)?;
            // Within f32 rounding of the edge the rim bound counts any moment about the ZMP
            // (even the rounding of this one) as the largest finite demand, whatever the force.
            if u_mid * mu >= f32::MAX as f64 {
                return Err(RIM.into());
            }
            if u_mid > 1.0 {
                return Err("the table says this force alone slips (|f| near mu fz)".into());
            }
            let size = sole.lever_arm();
            let edge = |dir: f64| -> Result<f64, String> {
                let (mut inside, mut step) = (mid, 0.01 * mu * fz * size);
                let mut outside = mid + dir * step;
                let mut doublings = 0;
                while u(outside).ok_or(RANGE)? <= 1.0 {
                    doublings += 1;
                    if doublings > MAX_DOUBLINGS || step.is_nan() || step <= 0.0 {
                        return Err(format!(
                            "internal: the table's utilization stays <= 1 up to mz = {outside:e} N·m"
                        ));
                    }
                    inside = outside;
                    step *= 2.0;
                    outside = mid + dir * step;
                }
                for _ in 0..60 {
                    let m = 0.5 * (inside + outside);
                    if u(m).ok_or(RANGE)? <= 1.0 {
                        inside = m;
                    } else {
                        outside = m;
                    }
                }
                Ok(0.5 * (inside + outside))
            };
            Ok(json!({ "mz_min": edge(-1.0)?, "mz_max": edge(1.0)? }))
        })?,
        _ => Err(
            "model \"table\" answers only \"limits\" and \"utilization\" (use \"exact\")".into(),
        ),
    }
}

#[cfg(test)]
mod tests {
    /// A failed build is remembered: the same sole is not built again, and the error says so.
    #[test]
    fn a_failed_build_is_remembered() {
        use soleguard_gen::builder::BuildError;
        use soleguard_gen::validate::Refusal;
        let sole = soleguard::Sole::rectangle(0.1, 0.0321).unwrap();
        let mut builds = 0;
        let mut fail = || {
            builds += 1;
            Err(Box::new(Refusal::Build {
                attempt: 0,
                error: BuildError::Buffer,
            }))
        };
        let first = super::run_time_table(sole, &mut fail).unwrap_err();
        let second = super::run_time_table(sole, &mut fail).unwrap_err();
        assert_eq!(builds, 1);
        assert!(first.contains("the build ran"), "{first}");
        assert!(second.contains("remembered"), "{second}");
    }
}
