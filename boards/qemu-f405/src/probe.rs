//! The firmware's mode from the semihosting command line ([`mode`]: the demo, `bench`, or a
//! probe), and the probe itself.
//!
//! Probe mode for `cycles.sh`: with the semihosting command line `… probe TRACE INDEX` (QEMU
//! `-semihosting-config …,arg=soleguard,arg=probe,arg=TRACE,arg=INDEX`) the firmware replays
//! `TRACE` up to sample `INDEX` through `update_table` (`update_polygon_table` for a polygon
//! sole) and then runs that sample's update once between two calls of [`probe_marker`], and
//! exits. `cycles.sh` logs the executed instructions (QEMU `-d in_asm,exec,nochain`) and takes
//! the last update call between the markers: the instruction mix the sample actually executes,
//! in the same ELF as the measured run. With `probe TRACE INDEX given` the probed update is the
//! monitor-only one (`persample::GivenLimit`, the table's answer given), replayed beside the
//! table monitor.

use core::hint::black_box;

use cortex_m_semihosting::{nr, syscall1};

use crate::persample::{GivenMonitorOf, table_answer};
use crate::trace::{TRACES, Trace};
use crate::{TableMonitorOf, TableSlots, TableUpdate, by_sole, install_given, install_table};

/// Bytes of the command line read.
const CMDLINE_MAX: usize = 128;

/// A call `cycles.sh` finds in the execution log: before (`0`) and after (`1`) the probed update.
#[inline(never)]
pub fn probe_marker(which: u32) {
    black_box(which);
}

/// The semihosting command line (`SYS_GET_CMDLINE`) in `buf`, if the host gives one.
#[allow(unsafe_code)]
fn cmdline(buf: &mut [u8; CMDLINE_MAX]) -> Option<&str> {
    let mut block = [buf.as_mut_ptr() as usize, buf.len()];
    // SAFETY: SYS_GET_CMDLINE writes at most `block[1]` bytes to `block[0]` (our buffer) and the
    // length it wrote back into `block[1]`; the asm has no `nomem`, so the writes are seen.
    let status = unsafe { syscall1(nr::GET_CMDLINE, block.as_mut_ptr() as usize) };
    let len = block[1];
    if status != 0 || len > buf.len() {
        return None;
    }
    core::str::from_utf8(&buf[..len]).ok()
}

/// What the firmware runs.
#[derive(Clone, Copy)]
pub enum Mode {
    /// The replay with its event log and a summary line (no command line, or no known word).
    Demo,
    /// The benchmark (`bench` on the command line).
    Bench,
    /// One sample between the markers (`probe TRACE INDEX`): trace number in `TRACES`, sample.
    Probe {
        /// Index of the trace in `TRACES`.
        trace: usize,
        /// Sample index in the trace.
        index: usize,
        /// Probe the monitor on the table's answer (no lookup) instead of the table monitor.
        given: bool,
    },
    /// One trace streamed as status frames on USART1 (`stream TRACE [LOOPS]`, `crate::stream`).
    Stream(crate::stream::Args),
}

/// `(trace, index, given)` when the command line asks for a probe.
fn parse(line: &str) -> Option<(&str, usize, bool)> {
    let mut words = line.split_ascii_whitespace();
    words.find(|w| *w == "probe")?;
    let trace = words.next()?;
    let index = words.next()?.parse().ok()?;
    Some((trace, index, words.next() == Some("given")))
}

/// The mode the semihosting command line asks for; a probe of an unknown trace is logged and
/// probes trace `usize::MAX` (which [`run`] refuses). Not inlined: the command line buffer stays
/// out of `main`'s frame.
#[inline(never)]
pub fn mode() -> Mode {
    let mut buf = [0u8; CMDLINE_MAX];
    let Some(line) = cmdline(&mut buf) else {
        return Mode::Demo;
    };
    if let Some(args) = crate::stream::parse(line) {
        return Mode::Stream(args);
    }
    if let Some((name, index, given)) = parse(line) {
        let trace = TRACES
            .iter()
            .position(|t| t.name == name)
            .unwrap_or_else(|| {
                defmt::error!("probe: no trace {=str}", name);
                usize::MAX
            });
        return Mode::Probe {
            trace,
            index,
            given,
        };
    }
    if line.split_ascii_whitespace().any(|w| w == "bench") {
        Mode::Bench
    } else {
        Mode::Demo
    }
}

/// Runs the probe of sample `index` of trace number `trace` (on the monitor-only twin when
/// `given`); `true` if it ran.
#[inline(never)]
pub fn run(slots: &mut TableSlots, trace: usize, index: usize, given: bool) -> bool {
    let Some(trace) = TRACES.get(trace) else {
        return false;
    };
    let name = trace.name;
    let Some(sample) = trace.sample(index) else {
        defmt::error!("probe: {=str} has no sample {=usize}", name, index);
        return false;
    };
    let status = if given {
        if trace.is_polygon() {
            probe_given::<{ crate::POLYGON_V }>(trace, index, sample)
        } else {
            probe_given::<0>(trace, index, sample)
        }
    } else {
        by_sole!(trace, &mut *slots.table, &mut *slots.polygon, |slot| {
            probe(slot, trace, index, sample)
        })
    };
    let Some(status) = status else {
        defmt::error!(
            "probe: {=str}: no table or invalid config for this sole",
            name
        );
        return false;
    };
    defmt::info!(
        "probe: {=str} sample {=usize} t={=u32}us {}",
        name,
        index,
        status.t,
        status.state
    );
    true
}

/// Replays `trace` up to sample `index` on the monitor installed in `slot`, then runs `sample`
/// (sample `index`) once between the markers; `None` if the monitor could not be built.
fn probe<const V: usize>(
    slot: &mut Option<TableMonitorOf<V>>,
    trace: &Trace,
    index: usize,
    sample: soleguard::Sample,
) -> Option<soleguard::Status>
where
    TableMonitorOf<V>: TableUpdate,
{
    let m = install_table(slot, trace)?;
    for i in 0..index {
        let Some(s) = trace.sample(i) else { break };
        black_box(m.update_out_of_line(s));
        while m.pop_event().is_some() {}
    }
    probe_marker(0);
    // The sample copied into the call, as the timed loop of `persample` passes it.
    let status = m.update_out_of_line(*black_box(&sample));
    while m.pop_event().is_some() {}
    probe_marker(1);
    Some(status)
}

/// [`probe`] on the monitor-only twin: the table monitor and the `GivenLimit` monitor replay
/// `trace` up to sample `index` side by side (the second given the first's answers), then the
/// twin runs `sample` once between the markers.
fn probe_given<const V: usize>(
    trace: &Trace,
    index: usize,
    sample: soleguard::Sample,
) -> Option<soleguard::Status>
where
    TableMonitorOf<V>: TableUpdate,
    GivenMonitorOf<V>: TableUpdate,
{
    let (mut table, mut given) = (None, None);
    let m = install_table::<V>(&mut table, trace)?;
    let g = install_given::<V>(&mut given, trace)?;
    for i in 0..=index {
        let Some(s) = trace.sample(i) else { break };
        let status = m.update_out_of_line(s);
        while m.pop_event().is_some() {}
        g.limit().set(table_answer(&status));
        if i == index {
            break;
        }
        black_box(g.update_out_of_line(s));
        while g.pop_event().is_some() {}
    }
    probe_marker(0);
    let status = g.update_out_of_line(*black_box(&sample));
    while g.pop_event().is_some() {}
    probe_marker(1);
    Some(status)
}
