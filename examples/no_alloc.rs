//! The firmware integration, minimal: the monitor is built once at start-up, updated from the
//! sensor interrupt, and drained from the main loop — with no heap.
//!
//! ```sh
//! cargo run --release --example no_alloc
//! ```
//!
//! soleguard is `no_std` and never allocates; this host program proves it for the code it runs:
//! a counting global allocator must see no allocation between start-up and the end of the
//! replay. On a microcontroller the same code needs nothing but `core` (see
//! `boards/qemu-f405/src/main.rs` for a complete firmware, and `boards/panic-check` for the
//! link-time proof that `Monitor::update` has no panic path).

use soleguard::{Config, ConfigError, LimitTable, Monitor, Mounting, Sample, Sole, State, Wrench};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

/// Counts every allocation of the process.
struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

/// What a board keeps: the monitor (432 bytes on a Cortex-M4 with a table limit), by value.
type Foot = Monitor<LimitTable<'static>>;

/// Start-up: the paper's rectangular foot with its shipped table. Every error converts into
/// `ConfigError`, whose `Display` names the field.
fn init() -> Result<Foot, ConfigError> {
    let sole = Sole::rectangle(0.104, 0.0708)?; // half-length (x), half-width (y), m
    let limit = LimitTable::for_sole(&soleguard::tables::RECT_PAPER, sole)?;
    // Sensor 8 cm above the sole centre, its z axis pointing down (a common mounting):
    // rotation row i is sole axis i in sensor axes.
    let mounting = Mounting {
        rotation: [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
        offset: [0.0, 0.0, 0.08],
        mass_below: 0.4,
        mass_centre: [0.0, 0.0, 0.03],
    };
    Monitor::new(Config::new(limit, sole, 0.6, mounting))
}

/// The sensor interrupt: one sample in, the state out (e.g. to stop the gait at `Slipping`).
fn on_sample(foot: &mut Foot, t_us: u32, force: [f32; 3], moment: [f32; 3]) -> State {
    let status = foot.update(Sample {
        t: t_us,
        wrench: Wrench::new(force, moment),
        saturated: false,
    });
    status.state
}

fn main() {
    let before = ALLOCATIONS.load(Relaxed);
    let mut foot = match init() {
        Ok(foot) => foot,
        Err(e) => {
            eprintln!("configuration refused: {e}");
            std::process::exit(1);
        }
    };
    // 1 kHz: standing, then a sideways shove of 120 N (μ·Fz = 105.8 N), then standing again.
    // Sensor z points down, so the 176 N the leg presses down with reads +z in sensor axes.
    let mut transitions = [(0u32, State::NoContact, State::NoContact); 8];
    let mut n = 0;
    for ms in 0..60u32 {
        let shove = if (20..35).contains(&ms) { 120.0 } else { 0.0 };
        let _ = on_sample(&mut foot, ms * 1000, [0.0, shove, 176.4], [0.0; 3]);
        // The main loop: drain the timestamped transitions.
        while let Some(e) = foot.pop_event() {
            if n < transitions.len() {
                transitions[n] = (e.t, e.from, e.to);
                n += 1;
            }
        }
    }
    let allocations = ALLOCATIONS.load(Relaxed) - before;
    for (t, from, to) in &transitions[..n] {
        println!("{:6.3} s  {from:?} -> {to:?}", *t as f64 * 1e-6);
    }
    println!("allocations during start-up and 60 updates: {allocations}");
    assert_eq!(allocations, 0, "soleguard must not allocate");
}
