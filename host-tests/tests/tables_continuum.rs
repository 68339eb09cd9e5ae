//! The shipped tables between their check points and out to the rim: random loads over the
//! whole sole against the exact model (`soleguard_host_tests::validate`). `soleguard-validate`
//! runs the same check with 10⁷ loads per table for the report; this test runs a sample of it.

use soleguard::{LimitTable, Sole, tables};
use soleguard_host_tests::validate::{LoadKind, validate};

fn check(sole: Sole, surface: u64, direction: u64, seed: u64) {
    // Their measured errors at u = 2 (tables/REPORT.md) as relative bounds with room for the
    // points between check points: circle 0.96 % and 3.7 %, rectangle 3.5 % and 11–14 %.
    check_within(sole, surface, direction, seed, 0.045, 0.15);
}

/// [`check`] with the relative error bounds inside 95 % (`inner`) and from 95 % to 99.5 %
/// (`band`) of the way to the edge.
fn check_within(sole: Sole, surface: u64, direction: u64, seed: u64, inner: f64, band: f64) {
    let table = LimitTable::for_sole(tables::shipped_for(sole).unwrap().table(), sole).unwrap();
    let budget = (tables::shipped_for(sole).unwrap().table().shape, sole);
    for (kind, n) in [
        (LoadKind::Surface, surface),
        (LoadKind::Direction, direction),
    ] {
        let v = validate(&table, sole, kind, n, 2, seed);
        assert_eq!(v.loads, n);
        assert!(v.rim_loads > n / 3, "{v:?}");
        assert_eq!(v.unanswered, 0, "{budget:?} {kind:?}: {v:?}");
        // The exact model refuses a ZMP within f64 rounding of the edge: rare, not a table miss.
        // A polygon's clipped-pressure fit (a Newton solve, not a closed form) also gives up
        // within about 1e-7 of the way to a slanted edge (20 nm on this hexagon), where the
        // patch is too small against the sole's coordinates for its moments to be resolved in
        // f64: measured 56 (chamfered rectangle) and 319 (hexagon) of 100 000 surface loads,
        // every one of them that close to the edge (the sampler puts 0.7 % of its loads there).
        let allowed = if sole.vertices().is_some() {
            (n / 100).max(10)
        } else {
            n / 100_000
        };
        assert!(v.model_unanswered <= allowed, "{kind:?}: {v:?}");
        assert_eq!(v.below_exact, 0, "{budget:?} {kind:?}: worst {:?}", v.min);
        // Useful where it must be: bounded over-report to 95 % and from 95 % to 99.5 %.
        assert!(v.max_band <= band, "{kind:?}: {v:?}");
        assert!(v.max_inner <= inner, "{kind:?}: {v:?}");
    }
}

#[test]
fn circle_table_is_never_below_exact_on_the_whole_sole() {
    check(Sole::circle(0.12).unwrap(), 200_000, 4_000, 11);
}

#[test]
fn rectangle_table_is_never_below_exact_on_the_whole_sole() {
    check(Sole::rectangle(0.104, 0.0708).unwrap(), 200_000, 4_000, 12);
}

#[test]
fn a_scaled_sole_gets_the_same_guarantee() {
    // The tables are dimensionless: a 5 cm circle and a 0.2 × 0.136 m rectangle (same aspect).
    check(Sole::circle(0.05).unwrap(), 50_000, 1_000, 13);
    check(
        Sole::rectangle(0.2, 0.2 * 0.0708 / 0.104).unwrap(),
        50_000,
        1_000,
        14,
    );
}

#[test]
fn polygon_tables_are_never_below_exact_on_the_whole_sole() {
    use soleguard_host_tests::figures::{chamfered_rectangle, shoe_hexagon};
    // Their measured errors at u = 2 (tables/REPORT.md), as relative bounds: 0.181 and 0.407 for
    // the chamfered rectangle, 0.156 and 0.624 for the hexagon, plus the room between check points.
    check_within(chamfered_rectangle(), 100_000, 2_000, 15, 0.10, 0.22);
    check_within(shoe_hexagon(), 100_000, 2_000, 16, 0.09, 0.33);
    // Any size: the hexagon of a child's shoe.
    check_within(shoe_hexagon().scaled(0.7), 20_000, 500, 17, 0.09, 0.33);
}
