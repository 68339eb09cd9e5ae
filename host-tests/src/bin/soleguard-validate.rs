//! Validates the shipped tables between their check points: random loads over the whole sole
//! (rim band included) through the firmware's lookup against the exact model (see
//! `soleguard_host_tests::validate`). Prints one Markdown row per table and load kind; exits 1
//! if any load is below exact.
//!
//! Usage: `soleguard-validate [--surface N] [--direction N] [--seed S] [--threads T] [--only NAME]`.

use soleguard::{LimitTable, Sole, tables};
use soleguard_host_tests::figures::{chamfered_rectangle, shoe_hexagon};
use soleguard_host_tests::validate::{LoadKind, SLACK, validate};
use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let mut surface = 10_000_000u64;
    let mut direction = 100_000u64;
    let mut seed = 1u64;
    let mut threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut only: Option<String> = None;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < args.len() {
        if args[i] == "--only" {
            let Some(name) = args.get(i + 1) else {
                eprintln!("soleguard-validate: `--only` needs a table name after it");
                return ExitCode::from(2);
            };
            only = Some(name.clone());
            i += 2;
            continue;
        }
        let value = args.get(i + 1).and_then(|v| v.parse::<u64>().ok());
        let Some(v) = value else {
            eprintln!(
                "soleguard-validate: `{}` needs a whole number after it",
                args[i]
            );
            return ExitCode::from(2);
        };
        match args[i].as_str() {
            "--surface" => surface = v,
            "--direction" => direction = v,
            "--seed" => seed = v,
            "--threads" => threads = v.clamp(1, 256) as usize,
            other => {
                eprintln!(
                    "soleguard-validate: unknown option `{other}` (--surface, --direction, --seed, --threads, --only)"
                );
                return ExitCode::from(2);
            }
        }
        i += 2;
    }
    let all = [
        ("CIRCLE", Sole::circle(0.12).unwrap()),
        ("RECT_PAPER", Sole::rectangle(0.104, 0.0708).unwrap()),
        ("CHAMFERED_RECT", chamfered_rectangle()),
        ("SHOE_HEXAGON", shoe_hexagon()),
    ];
    let soles: Vec<_> = all
        .into_iter()
        .filter(|(name, _)| only.as_deref().is_none_or(|o| o == *name))
        .collect();
    if soles.is_empty() {
        eprintln!(
            "soleguard-validate: no shipped table named `{}` (CIRCLE, RECT_PAPER, CHAMFERED_RECT, SHOE_HEXAGON)",
            only.unwrap_or_default()
        );
        return ExitCode::from(2);
    }
    println!(
        "| table | loads | kind | rim-band loads | below exact (slack {SLACK:.0e}) | table unanswered | model unanswered | min rel. error | max rel. error ≤95 % | 95–99.5 % | 99.5–99.95 % | loads >99.95 % (rim bound) | seconds |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let mut bad = false;
    for (name, sole) in soles {
        let table = LimitTable::for_sole(
            tables::shipped_for(sole).expect("shipped table").table(),
            sole,
        )
        .expect("table fits");
        for (kind, n) in [
            (LoadKind::Surface, surface),
            (LoadKind::Direction, direction),
        ] {
            if n == 0 {
                continue;
            }
            let t0 = Instant::now();
            let v = validate(&table, sole, kind, n, threads, seed);
            bad |= v.below_exact > 0 || v.unanswered > 0;
            println!(
                "| `{name}` | {} | {kind:?} | {} | {} | {} | {} | {:+.2e} | {:+.4} | {:+.4} | {:+.4} | {} | {:.0} |",
                v.loads,
                v.rim_loads,
                v.below_exact,
                v.unanswered,
                v.model_unanswered,
                v.min.relative,
                v.max_inner,
                v.max_band,
                v.max_sliver,
                v.rim_bound_loads,
                t0.elapsed().as_secs_f64()
            );
            if v.below_exact > 0 {
                eprintln!("{name}: worst load {:?}", v.min);
            }
        }
    }
    if bad {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
