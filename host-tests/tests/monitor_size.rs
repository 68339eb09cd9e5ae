//! The monitor's RAM budget (`Monitor` state ≤ 512 B): prints and checks the sizes.
//! Host sizes are an upper bound of the Cortex-M4F ones (`usize` is 8 bytes here, 4 there);
//! `boards/panic-check` asserts the same budget at compile time for the MCU.

use core::mem::size_of;

use soleguard::LimitTable;
use soleguard::monitor::{Event, Monitor, Sample, Status};

#[test]
fn monitor_and_status_fit_the_budget() {
    // The monitor's own state, without the slip limit it holds.
    let own = size_of::<Monitor<()>>();
    // As the firmware holds it: with the shipped friction-limit table.
    let firmware = size_of::<Monitor<LimitTable<'static>>>();
    println!(
        "size_of: Monitor<()> = {own} B, Monitor<LimitTable> = {firmware} B, Status = {} B, \
         Event = {} B, Sample = {} B",
        size_of::<Status>(),
        size_of::<Event>(),
        size_of::<Sample>()
    );
    assert!(firmware <= 512, "Monitor is {firmware} B");
    // A polygon sole needs room for its vertices in the tip test: 12 B each, outside the budget
    // (the default monitor takes no polygon; `PolygonMonitor` does, with the polygon tables).
    let polygon = size_of::<soleguard::PolygonMonitor<LimitTable<'static>>>();
    println!("size_of: PolygonMonitor<LimitTable> = {polygon} B (16 vertices)");
    assert!(polygon <= firmware + 12 * soleguard::model::sole::MAX_VERTICES);
    // 59 B of measurements and state, the forecast's `Option<f32>` (8 B) and flag: 68 B.
    assert!(
        size_of::<Status>() <= 68,
        "Status is {} B",
        size_of::<Status>()
    );
}
