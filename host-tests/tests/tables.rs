//! Tables against the exact model on random soles, ZMPs and wrenches (proptest): the shipped
//! tables for random sole sizes, and tables built at run time for random rectangle aspect ratios.
//! Prints the measured error distribution `u_table − u_exact` (run with `--nocapture`).
//! The guard band is certified at the check points; between them the lookup may under-report by
//! a little (measured here, bounded by `UNDER`), never by more.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use soleguard::{Contact, LimitTable, PressureLaw, Sole, tables};
use soleguard_gen::builder::Budget;
use soleguard_host_tests::table_build::build_for;
use std::cell::RefCell;

/// Largest under-report tolerated at random points between the check points (at `u ≤ 2`).
const UNDER: f64 = 2e-3;

/// A deterministic runner, so that the printed distribution is reproducible.
fn runner(cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    )
}

/// A random load: ZMP as a fraction of the covered range, wrench direction, target utilization.
fn load() -> impl Strategy<Value = ([f64; 2], [f64; 3], f64)> {
    (
        [-1.0f64..1.0, -1.0f64..1.0],
        [-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0],
        0.2f64..2.0,
    )
}

/// `u_table − u_exact` for sole `sole` (μ = 0.6, Fz = 176.4 N) at the load `(frac, dir, u)`:
/// the ZMP is `frac` times 94.9 % of the way to the edge, the wrench is `dir` scaled to
/// utilization `u` (moments in units of the sole's size).
fn error(
    sole: Sole,
    table: &LimitTable,
    frac: [f64; 2],
    dir: [f64; 3],
    u: f64,
) -> Result<f64, String> {
    let (mu, fz) = (0.6, 176.4);
    let (zmp, size) = match sole {
        Sole::Rectangle { l, w } => ([0.949 * frac[0] * l, 0.949 * frac[1] * w], l),
        Sole::Circle { r } => {
            // Uniform in the disc of radius 0.95 R.
            let (rad, th) = (
                0.95 * r * frac[0].abs().sqrt(),
                std::f64::consts::PI * frac[1],
            );
            ([rad * th.cos(), rad * th.sin()], r)
        }
        // Polygon tables: `tables_continuum.rs` and `polygon.rs`.
        Sole::Polygon(_) => return Err("not drawn here".into()),
    };
    let c = Contact::new(sole, mu, fz, zmp, PressureLaw::Clipped).map_err(|e| format!("{e:?}"))?;
    let w = [
        dir[0] * mu * fz,
        dir[1] * mu * fz,
        dir[2] * mu * fz * size * 0.5,
    ];
    let g = c
        .utilization([w[0], w[1]], w[2])
        .map_err(|e| format!("{e:?}"))?;
    let s = u / g;
    let (f, mz) = ([w[0] * s, w[1] * s], w[2] * s);
    let exact = c.utilization(f, mz).map_err(|e| format!("{e:?}"))?;
    let ut = table
        .utilization(
            [zmp[0] as f32, zmp[1] as f32],
            [f[0] as f32, f[1] as f32],
            mz as f32,
            fz as f32,
        )
        .ok_or_else(|| format!("table gives no answer at ZMP {zmp:?}"))?;
    // The table answers at μ = 1: μ_required = u μ.
    Ok(ut as f64 / mu - exact)
}

fn summary(name: &str, errs: &mut [f64]) -> (f64, f64, f64) {
    errs.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = errs.len();
    let (min, max) = (errs[0], errs[n - 1]);
    let p99 = errs[((n as f64 * 0.99) as usize).min(n - 1)];
    println!(
        "{name}: {n} random loads, u_table − u_exact (u_exact in [0.2, 2]): \
         max {max:.5}, p99 {p99:.5}, median {:.5}, min {min:.6}",
        errs[n / 2]
    );
    (min, p99, max)
}

#[test]
fn shipped_tables_match_the_exact_model_on_random_soles() {
    for (name, sizes, budget) in [
        ("CIRCLE", vec![0.05, 0.12, 0.3], tables::CIRCLE_MAX_ERROR),
        (
            "RECT_PAPER",
            vec![0.104, 0.05, 0.2],
            tables::RECT_PAPER_MAX_ERROR,
        ),
    ] {
        // The spec's budget holds at the check points; between them (random points) the
        // over-report may exceed it somewhat: allow 50 %, and print what was measured.
        let budget = 1.5 * budget as f64;
        let errs = RefCell::new(Vec::new());
        let mut outer = runner(3000);
        outer
            .run(&(0..sizes.len(), load()), |(k, (frac, dir, u))| {
                let sole = match name {
                    "CIRCLE" => Sole::circle(sizes[k]).unwrap(),
                    _ => Sole::rectangle(sizes[k], sizes[k] * 0.0708 / 0.104).unwrap(),
                };
                let table = match name {
                    "CIRCLE" => &tables::CIRCLE,
                    _ => &tables::RECT_PAPER,
                };
                let lt = LimitTable::for_sole(table, sole).unwrap();
                prop_assume!(dir.iter().any(|d| d.abs() > 1e-3));
                let e = error(sole, &lt, frac, dir, u).map_err(TestCaseError::fail)?;
                errs.borrow_mut().push(e);
                prop_assert!(e <= budget, "over-report {e} at {frac:?} {dir:?} u = {u}");
                prop_assert!(e >= -UNDER, "under-report {e} at {frac:?} {dir:?} u = {u}");
                Ok(())
            })
            .unwrap();
        let (min, _, max) = summary(name, &mut errs.borrow_mut());
        assert!(min >= -UNDER && max <= budget);
    }
}

#[test]
fn run_time_tables_for_random_rectangles() {
    // Other aspect ratios on the shipped rectangle's grid: its budget with 50 % slack.
    let budget = Budget {
        max_error: 1.5 * tables::RECT_PAPER_MAX_ERROR as f64,
        ..Budget::default()
    };
    let mut outer = runner(2);
    outer
        .run(&(0.3f64..1.0, 0.03f64..0.2), |(aspect, l)| {
            let sole = Sole::rectangle(l, aspect * l).unwrap();
            let owned = build_for(sole, &budget).expect("certified run-time table");
            let t = owned.table();
            let lt = LimitTable::for_sole(&t, sole).unwrap();
            let errs = RefCell::new(Vec::new());
            let mut inner = runner(1000);
            inner
                .run(&load(), |(frac, dir, u)| {
                    prop_assume!(dir.iter().any(|d| d.abs() > 1e-3));
                    let e = error(sole, &lt, frac, dir, u).map_err(TestCaseError::fail)?;
                    errs.borrow_mut().push(e);
                    Ok(())
                })
                .unwrap();
            let (min, _, max) = summary(
                &format!("rectangle w/l = {aspect:.3}"),
                &mut errs.borrow_mut(),
            );
            println!("  certificate: {:?}", owned.certificate);
            prop_assert!(min >= -UNDER && max <= 1.5 * budget.max_error);
            Ok(())
        })
        .unwrap();
}
