//! Link-time proof that the monitor's per-sample path cannot panic.
//!
//! The panic handler calls a function that exists nowhere. After optimisation and LTO the linker
//! drops every unreachable function; if any panic site (index out of bounds, `unwrap`, overflow,
//! `assert!`, division by zero on integers, ...) survives in `Monitor::new`, `Monitor::update`
//! or the event queue, the handler is still referenced and `cargo build --release` fails with an
//! undefined symbol naming the problem. Inputs go through `black_box`, so nothing is folded away.
//! Build: `cargo build --release` in this folder (called by `scripts/test.sh`).
#![no_std]
#![no_main]

use core::hint::black_box;
use core::panic::PanicInfo;

use soleguard::model::sole::Sole;
use soleguard::model::wrench::{Mounting, Wrench};
use soleguard::monitor::{Config, Monitor, Sample};
use soleguard::{SlipLimit, SlipQuery};

/// The slip limit on the checked path.
// TODO(issue 3): replace by the build-time `LimitTable` once it is on main.
#[derive(Clone, Copy)]
struct Ellipsoid {
    radius: f32,
}

impl SlipLimit for Ellipsoid {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        if q.fz.is_nan() || q.fz <= 0.0 {
            return None;
        }
        let f = (q.force[0] * q.force[0] + q.force[1] * q.force[1]) / (q.fz * q.fz);
        let m = q.mz / (2.0 / 3.0 * self.radius * q.fz);
        Some(soleguard::monitor::fast_sqrt::sqrt(f + m * m))
    }
}

// The RAM budget of issue 5, on the MCU itself (the host test prints the host sizes).
const _: () = assert!(core::mem::size_of::<Monitor<Ellipsoid, 8>>() <= 512);

#[unsafe(no_mangle)]
pub extern "C" fn _start() -> ! {
    let config = black_box(Config::new(
        Ellipsoid { radius: 0.12 },
        Sole::Circle { r: 0.12 },
        0.6,
        Mounting::aligned(0.05),
    ));
    let Ok(mut monitor) = Monitor::<_, 8>::new(config) else {
        loop {
            core::hint::spin_loop();
        }
    };
    let mut t = 0u32;
    loop {
        t = t.wrapping_add(1000);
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
