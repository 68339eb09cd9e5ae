//! The shipped tables between their check points and out to the rim: random loads over the
//! whole sole against the exact model (`soleguard_host_tests::validate`). `soleguard-validate`
//! runs the same check with 10⁷ loads per table for the report; this test runs a sample of it.

use soleguard::{LimitTable, Sole, tables};
use soleguard_host_tests::validate::{LoadKind, validate};

fn check(sole: Sole, surface: u64, direction: u64, seed: u64) {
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
        assert!(v.model_unanswered <= n / 100_000, "{kind:?}: {v:?}");
        assert_eq!(v.below_exact, 0, "{budget:?} {kind:?}: worst {:?}", v.min);
        // Useful where it must be: within 10 % from 95 % to 99.5 % of the way to the edge.
        assert!(v.max_band <= 0.10, "{kind:?}: {v:?}");
        assert!(v.max_inner <= 0.05, "{kind:?}: {v:?}");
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
