//! Link-time proof that the monitor's per-sample path cannot panic.
//!
//! The panic handler calls a function that exists nowhere. After optimisation and LTO the linker
//! drops every unreachable function; if any panic site (index out of bounds, `unwrap`, overflow,
//! `assert!`, division by zero on integers, ...) survives in `Monitor::new`, `Monitor::update`
//! with the shipped friction-limit tables (`LimitTable`, both the circle and the rectangle
//! table), `tables::shipped_for` or the event queue, the handler is still referenced and
//! `cargo build --release` fails with an undefined symbol naming the problem. Inputs go through
//! `black_box`, so nothing is folded away.
//! Build: `cargo build --release` in this folder (called by `scripts/test.sh`).
#![no_std]
#![no_main]

use core::hint::black_box;
use core::panic::PanicInfo;

use soleguard::model::sole::Sole;
use soleguard::model::wrench::{Mounting, Wrench};
use soleguard::monitor::{Config, Monitor, Sample};
use soleguard::{LimitTable, tables};

/// The monitor as the firmware holds it.
type FirmwareMonitor = Monitor<LimitTable<'static>, 8>;

// The monitor's 512 B RAM budget, on the MCU itself (the host test prints the host sizes).
const _: () = assert!(core::mem::size_of::<FirmwareMonitor>() <= 512);

/// A monitor on the shipped table for `sole`, or a halt (not a panic) if there is none.
fn monitor_for(sole: Sole<f32>) -> FirmwareMonitor {
    let built = tables::shipped_for(sole)
        .map(|limit| Config::new(limit, sole, 0.6, Mounting::aligned(0.05)))
        .and_then(|config| Monitor::new(black_box(config)).ok());
    match built {
        Some(monitor) => monitor,
        None => loop {
            core::hint::spin_loop();
        },
    }
}

#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    let mut monitors = [
        monitor_for(black_box(Sole::Circle { r: 0.12 })),
        monitor_for(black_box(Sole::Rectangle {
            l: 0.104,
            w: 0.0708,
        })),
    ];
    let mut t = 0u32;
    loop {
        t = t.wrapping_add(1000);
        for monitor in &mut monitors {
            let sample = black_box(Sample {
                t,
                wrench: Wrench::new([1.0, 2.0, -150.0], [0.1, 0.2, 0.3]),
                saturated: false,
            });
            black_box(monitor.update(sample));
            while let Some(e) = monitor.pop_event() {
                black_box(e);
            }
            black_box(monitor.drain_events().count());
            black_box(monitor.dropped_events());
            black_box(monitor.state());
        }
        #[cfg(feature = "self-test")]
        {
            let table = [1u8, 2, 3];
            black_box(table[black_box(t as usize)]);
        }
    }
}

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    unsafe extern "C" {
        /// Defined nowhere: referencing it is the error message.
        fn soleguard_panic_path_survived_in_the_monitor_update_path() -> !;
    }
    unsafe { soleguard_panic_path_survived_in_the_monitor_update_path() }
}
