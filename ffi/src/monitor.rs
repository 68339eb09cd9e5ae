//! The monitor functions: set-up in caller storage, one sample, the last status, the event
//! queue, reset and release. Each checks its pointers and the handle ([`crate::instance`])
//! before it touches memory, then calls the safe monitor.

use core::ffi::c_void;

use soleguard::Status;
use soleguard::monitor::Monitor;

use crate::config::read_config;
use crate::instance::{
    Instance, MAGIC, RELEASED, SoleguardMonitor, checked, instance, instance_mut,
};
use crate::result::{SoleguardResult, code};
use crate::storage::{aligned, optional, storage_for};
use crate::types::{
    SoleguardConfig, SoleguardConfigError, SoleguardEvent, SoleguardSample, SoleguardStatus,
};

/// Creates a monitor in `storage` (`storage_size` bytes, at least `SOLEGUARD_MONITOR_SIZE`,
/// aligned to `SOLEGUARD_MONITOR_ALIGN`; a `SoleguardMonitorStorage` is both) from `config`, and
/// writes its handle to `*monitor`. In state `NO_CONTACT`, no history, no events.
///
/// On any error the storage and `*monitor` are left untouched (so a monitor already living there
/// stays usable); `SOLEGUARD_RESULT_INVALID_CONFIG` writes why to `reason` (may be null).
///
/// # Safety
/// `storage` is null or `storage_size` writable bytes that stay valid and unused by anything
/// else while the monitor is in use; `config` is null or readable and not written during the
/// call; `monitor` is null or writable; `reason` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn soleguard_monitor_init(
    storage: *mut c_void,
    storage_size: usize,
    config: *const SoleguardConfig,
    monitor: *mut *mut SoleguardMonitor,
    reason: *mut SoleguardConfigError,
) -> SoleguardResult {
    code((|| {
        let out = aligned(monitor.cast_const())?;
        let c = aligned(config)?;
        let reason = optional(reason)?;
        let place = storage_for::<Instance>(storage, storage_size)?;
        let report = |why: SoleguardConfigError| {
            if let Some(r) = reason {
                // SAFETY: non-null, aligned, writable (contract).
                unsafe { r.as_ptr().write(why) };
            }
        };
        // SAFETY: `c` is checked non-null and aligned, readable and not written (contract).
        let built = unsafe { read_config(c) }.map(Monitor::new);
        // Matched in place: no second monitor-sized `Result` on the set-up's stack.
        let monitor_state = match built {
            Ok(Ok(m)) => m,
            Ok(Err(e)) => {
                report(e.into());
                return Err(SoleguardResult::InvalidConfig);
            }
            Err(e) => {
                report(e);
                return Err(SoleguardResult::InvalidConfig);
            }
        };
        report(SoleguardConfigError::None);
        let last = Status::empty(0, monitor_state.state());
        let p = place.as_ptr();
        // SAFETY: `place` is non-null, aligned for `Instance` and has room for it (checked);
        // writable (contract). Field by field, so no `Instance` is assembled on the stack first
        // (the set-up's stack is what a C firmware's start-up stack must hold); `write` does not
        // read or drop the old bytes, and the magic word comes last.
        unsafe {
            core::ptr::addr_of_mut!((*p).monitor).write(monitor_state);
            core::ptr::addr_of_mut!((*p).last).write(last);
            core::ptr::addr_of_mut!((*p).magic).write(MAGIC);
        }
        // SAFETY: `out` is non-null, aligned, writable (contract).
        unsafe {
            out.as_ptr()
                .write(place.as_ptr().cast::<SoleguardMonitor>())
        };
        Ok(())
    })())
}

/// Judges one sample: updates the state, queues an event if it changed, and writes the status
/// to `status` (may be null; `soleguard_monitor_status` reads it later). Constant time.
///
/// # Safety
/// `monitor` is null or a handle from `soleguard_monitor_init` whose storage is still valid;
/// `sample` is null or readable; `status` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn soleguard_monitor_update(
    monitor: *mut SoleguardMonitor,
    sample: *const SoleguardSample,
    status: *mut SoleguardStatus,
) -> SoleguardResult {
    code((|| {
        let s = aligned(sample)?;
        let out = optional(status)?;
        // SAFETY: handle contract of this function.
        let inst = unsafe { instance_mut(monitor) }?;
        // SAFETY: non-null, aligned, readable (contract); any bit pattern is a valid sample.
        let sample = unsafe { s.as_ptr().read() };
        inst.last = inst.monitor.update((&sample).into());
        if let Some(o) = out {
            // SAFETY: non-null, aligned, writable (contract).
            unsafe { o.as_ptr().write((&inst.last).into()) };
        }
        Ok(())
    })())
}

/// Writes the status of the last sample (before any: `NO_CONTACT`, all zero) to `status`.
///
/// # Safety
/// `monitor` is null or a handle from `soleguard_monitor_init` whose storage is still valid;
/// `status` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn soleguard_monitor_status(
    monitor: *const SoleguardMonitor,
    status: *mut SoleguardStatus,
) -> SoleguardResult {
    code((|| {
        let out = aligned(status.cast_const())?;
        // SAFETY: handle contract; only read through the reference.
        let inst = unsafe { instance(monitor) }?;
        // SAFETY: non-null, aligned, writable (contract).
        unsafe { out.as_ptr().write((&inst.last).into()) };
        Ok(())
    })())
}

/// Removes the oldest queued state transition and writes it to `event`; returns
/// `SOLEGUARD_RESULT_NO_EVENT` (and writes nothing) when the queue is empty. Drain it with
/// `while (soleguard_monitor_pop_event(m, &e) == SOLEGUARD_RESULT_OK) { ... }`.
///
/// # Safety
/// `monitor` is null or a handle from `soleguard_monitor_init` whose storage is still valid;
/// `event` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn soleguard_monitor_pop_event(
    monitor: *mut SoleguardMonitor,
    event: *mut SoleguardEvent,
) -> SoleguardResult {
    code((|| {
        let out = aligned(event.cast_const())?;
        // SAFETY: handle contract of this function.
        let inst = unsafe { instance_mut(monitor) }?;
        let e = inst.monitor.pop_event().ok_or(SoleguardResult::NoEvent)?;
        // SAFETY: non-null, aligned, writable (contract).
        unsafe { out.as_ptr().write((&e).into()) };
        Ok(())
    })())
}

/// Writes the number of events lost because the queue was full when they happened (saturating
/// at `UINT32_MAX`) to `dropped`.
///
/// # Safety
/// `monitor` is null or a handle from `soleguard_monitor_init` whose storage is still valid;
/// `dropped` is null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn soleguard_monitor_dropped_events(
    monitor: *const SoleguardMonitor,
    dropped: *mut u32,
) -> SoleguardResult {
    code((|| {
        let out = aligned(dropped.cast_const())?;
        // SAFETY: handle contract; only read through the reference.
        let inst = unsafe { instance(monitor) }?;
        // SAFETY: non-null, aligned, writable (contract).
        unsafe { out.as_ptr().write(inst.monitor.dropped_events()) };
        Ok(())
    })())
}

/// Forgets the sample history (last time, contact, chatter, debounce), keeping the queued
/// events: the next sample is judged as the first one (e.g. after the sensor was re-zeroed).
///
/// # Safety
/// `monitor` is null or a handle from `soleguard_monitor_init` whose storage is still valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn soleguard_monitor_reset(
    monitor: *mut SoleguardMonitor,
) -> SoleguardResult {
    code((|| {
        // SAFETY: handle contract of this function.
        let inst = unsafe { instance_mut(monitor) }?;
        inst.monitor.reset();
        Ok(())
    })())
}

/// Releases the monitor behind `monitor`: afterwards every call with this handle returns
/// `SOLEGUARD_RESULT_RELEASED` (a second deinit too), and the storage may be reused or freed
/// (`soleguard_monitor_init` can set up a new monitor in it). Queued events are discarded.
///
/// # Safety
/// `monitor` is null or a handle from `soleguard_monitor_init` whose storage is still valid and
/// writable, and no other call uses it at the same time.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn soleguard_monitor_deinit(
    monitor: *mut SoleguardMonitor,
) -> SoleguardResult {
    code((|| {
        // SAFETY: handle contract of this function.
        let p = unsafe { checked(monitor) }?;
        // SAFETY: the magic word says `soleguard_monitor_init` wrote a whole `Instance` here and
        // nothing else uses it (contract); it is not used as an `Instance` again until an init
        // writes a new one (every access checks the magic word first).
        unsafe { core::ptr::drop_in_place(p.as_ptr()) };
        // SAFETY: non-null, aligned for `Instance`, so for its `u32` at offset 0; writable.
        unsafe { p.as_ptr().cast::<u32>().write(RELEASED) };
        Ok(())
    })())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::soleguard_config_check;
    use crate::instance::{
        SOLEGUARD_EVENT_CAPACITY, SOLEGUARD_MONITOR_SIZE, SoleguardMonitorStorage,
    };
    use crate::limit::{self, Limit};
    use crate::test_support::{SHOE, blank_event, circle_config, polygon_config, samples};
    use crate::types::{SOLEGUARD_MAX_VERTICES, SoleguardSoleShape, SoleguardStateKind};
    use soleguard::{Sample, Wrench};

    #[test]
    fn the_c_api_reports_exactly_what_the_monitor_says() {
        let c = circle_config();
        let sole = c.sole().unwrap();
        let mut direct = Monitor::<Limit, SOLEGUARD_EVENT_CAPACITY>::new(
            c.config_with(limit::for_sole(&sole).unwrap(), sole),
        )
        .unwrap();
        let mut storage = SoleguardMonitorStorage {
            bytes: [0; SOLEGUARD_MONITOR_SIZE],
        };
        let mut m: *mut SoleguardMonitor = core::ptr::null_mut();
        let place = (&raw mut storage).cast::<c_void>();
        // SAFETY: all pointers are to live locals of the right types.
        let r = unsafe {
            soleguard_monitor_init(
                place,
                SOLEGUARD_MONITOR_SIZE,
                &c,
                &mut m,
                core::ptr::null_mut(),
            )
        };
        assert_eq!(r, SoleguardResult::Ok);
        let mut kinds = [0usize; 7];
        for s in samples(20_000) {
            let want = direct.update(Sample {
                t: s.t_us,
                wrench: Wrench::new(s.force, s.moment),
                saturated: s.saturated != 0,
            });
            let mut got = SoleguardStatus::from(&Status::empty(0, soleguard::State::Stable));
            // SAFETY: `m` came from init on `storage`, which is alive; the rest are locals.
            let r = unsafe { soleguard_monitor_update(m, &s, &mut got) };
            assert_eq!(r, SoleguardResult::Ok);
            assert_eq!(got, SoleguardStatus::from(&want));
            kinds[got.state.kind as usize] += 1;
            loop {
                let mut e = blank_event();
                // SAFETY: as above.
                let r = unsafe { soleguard_monitor_pop_event(m, &mut e) };
                match direct.pop_event() {
                    Some(want) => {
                        assert_eq!(r, SoleguardResult::Ok);
                        assert_eq!(e, SoleguardEvent::from(&want));
                    }
                    None => {
                        assert_eq!(r, SoleguardResult::NoEvent);
                        break;
                    }
                }
            }
        }
        // The stream reaches every state, so the comparison covered every conversion.
        let every = [
            SoleguardStateKind::NoContact,
            SoleguardStateKind::Stable,
            SoleguardStateKind::TipRisk,
            SoleguardStateKind::Tipping,
            SoleguardStateKind::SlipRisk,
            SoleguardStateKind::Slipping,
            SoleguardStateKind::Fault,
        ];
        for k in every {
            assert!(kinds[k as usize] > 0, "{k:?} never seen: {kinds:?}");
        }
    }

    #[test]
    fn deinit_releases_the_handle_and_the_storage_can_be_reused() {
        let c = circle_config();
        let mut storage = SoleguardMonitorStorage {
            bytes: [0; SOLEGUARD_MONITOR_SIZE],
        };
        let place = (&raw mut storage).cast::<c_void>();
        let mut m: *mut SoleguardMonitor = core::ptr::null_mut();
        let null = core::ptr::null_mut();
        let s = SoleguardSample::default();
        let mut st = SoleguardStatus::from(&Status::empty(0, soleguard::State::Stable));
        let mut n = 0u32;
        // SAFETY: every pointer below is to a live local; `m` comes from init on `storage`.
        unsafe {
            assert_eq!(
                soleguard_monitor_deinit(m),
                SoleguardResult::NullPointer,
                "null handle"
            );
            assert_eq!(
                soleguard_monitor_deinit(place.cast()),
                SoleguardResult::NotInitialized
            );
            let r = soleguard_monitor_init(place, SOLEGUARD_MONITOR_SIZE, &c, &mut m, null);
            assert_eq!(r, SoleguardResult::Ok);
            assert_eq!(
                soleguard_monitor_update(m, &s, &mut st),
                SoleguardResult::Ok
            );
            assert_eq!(soleguard_monitor_deinit(m), SoleguardResult::Ok);
            let released = SoleguardResult::Released;
            assert_eq!(soleguard_monitor_update(m, &s, &mut st), released);
            assert_eq!(soleguard_monitor_status(m, &mut st), released);
            assert_eq!(soleguard_monitor_dropped_events(m, &mut n), released);
            assert_eq!(soleguard_monitor_reset(m), released);
            assert_eq!(soleguard_monitor_deinit(m), released);
            let mut e = blank_event();
            assert_eq!(soleguard_monitor_pop_event(m, &mut e), released);
            // A new monitor in the same storage works.
            let r = soleguard_monitor_init(place, SOLEGUARD_MONITOR_SIZE, &c, &mut m, null);
            assert_eq!(r, SoleguardResult::Ok);
            assert_eq!(
                soleguard_monitor_update(m, &s, &mut st),
                SoleguardResult::Ok
            );
        }
        assert_eq!(
            SoleguardResult::name(SoleguardResult::Released as i32),
            c"SOLEGUARD_RESULT_RELEASED"
        );
    }

    #[test]
    fn storage_is_checked_before_the_config_is_read() {
        let c = circle_config();
        let mut buf = [0u64; SOLEGUARD_MONITOR_SIZE / 8 + 2];
        let base = buf.as_mut_ptr().cast::<u8>();
        let mut m: *mut SoleguardMonitor = core::ptr::null_mut();
        let init = |p: *mut u8, n: usize, m: &mut *mut SoleguardMonitor| {
            // SAFETY: `p` points into `buf` with at least `n` bytes after it.
            unsafe { soleguard_monitor_init(p.cast(), n, &c, m, core::ptr::null_mut()) }
        };
        let n = SOLEGUARD_MONITOR_SIZE;
        assert_eq!(
            init(base.wrapping_add(1), n, &mut m),
            SoleguardResult::Misaligned
        );
        assert_eq!(init(base, n - 1, &mut m), SoleguardResult::StorageTooSmall);
        assert!(m.is_null());
        assert_eq!(init(base, n, &mut m), SoleguardResult::Ok);
        assert_eq!(m.cast::<u8>(), base);
    }

    /// The storage's bytes, read through the raw pointer the monitor was placed with.
    fn bytes_at(place: *mut c_void) -> [u8; SOLEGUARD_MONITOR_SIZE] {
        // SAFETY: `place` points to a live `SoleguardMonitorStorage` (the callers' locals).
        unsafe { place.cast::<[u8; SOLEGUARD_MONITOR_SIZE]>().read() }
    }

    /// Runs `n` samples through the handle and `direct`, asserting the same status each time.
    fn same_as<const V: usize>(
        m: *mut SoleguardMonitor,
        direct: &mut Monitor<Limit, SOLEGUARD_EVENT_CAPACITY, V>,
        n: usize,
    ) {
        for s in samples(n) {
            let want = direct.update(Sample {
                t: s.t_us,
                wrench: Wrench::new(s.force, s.moment),
                saturated: s.saturated != 0,
            });
            let mut got = SoleguardStatus::from(&Status::empty(0, soleguard::State::Stable));
            // SAFETY: `m` came from init on storage that is alive; the rest are locals.
            let r = unsafe { soleguard_monitor_update(m, &s, &mut got) };
            assert_eq!(r, SoleguardResult::Ok);
            assert_eq!(got, SoleguardStatus::from(&want));
        }
    }

    /// Since the monitor is written into the storage field by field (65d7335): a refused init
    /// over a live monitor leaves every byte of its storage, `*monitor` and so the live monitor
    /// as they were, and names the same reason as `soleguard_config_check`; a pointer error
    /// writes nothing at all, `reason` included; an accepted re-init over a live monitor starts
    /// afresh (a shipped polygon, listed from another vertex and scaled) and then answers as a
    /// monitor built directly.
    #[test]
    fn a_refused_init_leaves_a_live_monitor_and_the_handle_untouched() {
        let good = circle_config();
        let mut storage = SoleguardMonitorStorage {
            bytes: [0xa5; SOLEGUARD_MONITOR_SIZE],
        };
        let place = (&raw mut storage).cast::<c_void>();
        let mut m: *mut SoleguardMonitor = core::ptr::null_mut();
        let null = core::ptr::null_mut();
        // SAFETY: pointers to live locals.
        let r =
            unsafe { soleguard_monitor_init(place, SOLEGUARD_MONITOR_SIZE, &good, &mut m, null) };
        assert_eq!(r, SoleguardResult::Ok);
        let sole = good.sole().unwrap();
        let mut direct = Monitor::<Limit, SOLEGUARD_EVENT_CAPACITY, SOLEGUARD_MAX_VERTICES>::new(
            good.config_with(limit::for_sole(&sole).unwrap(), sole),
        )
        .unwrap();
        same_as(m, &mut direct, 3000);

        let with = |f: &dyn Fn(&mut SoleguardConfig)| {
            let mut c = circle_config();
            f(&mut c);
            c
        };
        use SoleguardConfigError as E;
        let bad = [
            (with(&|c| c.sole_shape = 0), E::SoleShape),
            (with(&|c| c.sole_shape = u32::MAX), E::SoleShape),
            (with(&|c| c.sole_size[0] = f32::NAN), E::SoleNonFinite),
            (with(&|c| c.sole_size[0] = f32::INFINITY), E::SoleNonFinite),
            (with(&|c| c.sole_size[0] = -0.1), E::SoleNonPositive),
            (with(&|c| c.sole_size[0] = 0.0), E::SoleNonPositive),
            (with(&|c| c.sole_size[0] = 1e-45), E::SoleSize),
            (with(&|c| c.sole_size[0] = f32::MAX), E::SoleSize),
            (
                with(&|c| {
                    c.sole_shape = SoleguardSoleShape::Rectangle as u32;
                    c.sole_size = [0.1, 0.1];
                }),
                E::NoTable,
            ),
            (with(&|c| c.mu = f32::NAN), E::Mu),
            (with(&|c| c.debounce.hold_us = 0), E::Debounce),
            (
                with(&|c| c.mounting.mass_below = -1.0),
                E::MountingNegativeMass,
            ),
            (
                with(&|c| c.mounting.rotation[0][0] = f32::NAN),
                E::MountingNonFinite,
            ),
            (
                with(&|c| c.mounting.rotation[0][0] = 2.0),
                E::MountingNotARotation,
            ),
            (polygon_config(&SHOE, 17), E::PolygonVertexCount),
            (polygon_config(&SHOE, 2), E::PolygonVertexCount),
            (
                polygon_config(&SHOE.map(|p| [p[0] - 0.02, p[1]]), 6),
                E::NoTable,
            ),
            (
                polygon_config(&SHOE.map(|p| [p[0] * 1e-20, p[1] * 1e-20]), 6),
                E::SoleSize,
            ),
            (
                polygon_config(&SHOE.map(|p| [p[0] * 1e30, p[1] * 1e30]), 6),
                E::SoleSize,
            ),
            (
                polygon_config(&SHOE.map(|p| [p[0] * 1e-36, p[1] * 1e-36]), 6),
                E::SoleSize,
            ),
        ];
        let sentinel = core::ptr::dangling_mut::<SoleguardMonitor>();
        for (c, want) in &bad {
            let mut checked = E::None;
            // SAFETY: pointers to live locals.
            let r = unsafe { soleguard_config_check(c, &mut checked) };
            assert_eq!(
                (r, checked),
                (SoleguardResult::InvalidConfig, *want),
                "{want:?}"
            );
            let before = bytes_at(place);
            let (mut out, mut why) = (sentinel, E::Sensor);
            // SAFETY: pointers to live locals; `out` is only written, never read.
            let r = unsafe {
                soleguard_monitor_init(place, SOLEGUARD_MONITOR_SIZE, c, &mut out, &mut why)
            };
            assert_eq!((r, why), (SoleguardResult::InvalidConfig, *want));
            assert_eq!(out, sentinel, "{want:?}");
            assert!(bytes_at(place) == before, "{want:?}: storage written");
            // SAFETY: as above, no reason wanted.
            let r =
                unsafe { soleguard_monitor_init(place, SOLEGUARD_MONITOR_SIZE, c, &mut out, null) };
            assert_eq!(r, SoleguardResult::InvalidConfig);
            assert!(out == sentinel && bytes_at(place) == before, "{want:?}");
        }
        // Pointer errors, with a bad and a good config: nothing written, not even `reason`.
        let mut cfg_buf = [0u32; size_of::<SoleguardConfig>() / 4 + 2];
        let odd_config = cfg_buf
            .as_mut_ptr()
            .cast::<u8>()
            .wrapping_add(1)
            .cast::<SoleguardConfig>();
        let mut why_buf = [E::Sensor; 2];
        let odd_reason = why_buf
            .as_mut_ptr()
            .cast::<u8>()
            .wrapping_add(1)
            .cast::<E>();
        let mut out_buf = [sentinel; 2];
        let odd_out = out_buf
            .as_mut_ptr()
            .cast::<u8>()
            .wrapping_add(1)
            .cast::<*mut SoleguardMonitor>();
        let odd_place = place.cast::<u8>().wrapping_add(4).cast::<c_void>();
        for c in [&bad[2].0, &good] {
            let before = bytes_at(place);
            let (mut out, mut why) = (sentinel, E::Sensor);
            let n = SOLEGUARD_MONITOR_SIZE;
            // SAFETY: every non-null pointer is to a live local (read or written only when it
            // is aligned, and the odd ones never are); the storage calls are given its size.
            let codes = unsafe {
                [
                    soleguard_monitor_init(core::ptr::null_mut(), n, c, &mut out, &mut why),
                    soleguard_monitor_init(place, n, core::ptr::null(), &mut out, &mut why),
                    soleguard_monitor_init(place, n, c, core::ptr::null_mut(), &mut why),
                    soleguard_monitor_init(odd_place, n - 4, c, &mut out, &mut why),
                    soleguard_monitor_init(place, n - 1, c, &mut out, &mut why),
                    soleguard_monitor_init(place, 0, c, &mut out, &mut why),
                    soleguard_monitor_init(place, n, odd_config, &mut out, &mut why),
                    soleguard_monitor_init(place, n, c, odd_out, &mut why),
                    soleguard_monitor_init(place, n, c, &mut out, odd_reason),
                ]
            };
            use SoleguardResult::{Misaligned, NullPointer, StorageTooSmall};
            assert_eq!(
                codes,
                [
                    NullPointer,
                    NullPointer,
                    NullPointer,
                    Misaligned,
                    StorageTooSmall,
                    StorageTooSmall,
                    Misaligned,
                    Misaligned,
                    Misaligned
                ]
            );
            assert!(out == sentinel && why == E::Sensor && bytes_at(place) == before);
            assert!(why_buf == [E::Sensor; 2] && out_buf == [sentinel; 2]);
        }
        // The live monitor carries on as if nothing happened.
        same_as(m, &mut direct, 3000);

        // An accepted re-init over it: the shipped hexagon, 1.25×, listed from its fourth vertex.
        let mut v = SHOE.map(|p| [p[0] * 1.25, p[1] * 1.25]);
        v.rotate_left(3);
        let c = polygon_config(&v, 6);
        let (mut out, mut why) = (sentinel, E::Sensor);
        // SAFETY: pointers to live locals.
        let r = unsafe {
            soleguard_monitor_init(place, SOLEGUARD_MONITOR_SIZE, &c, &mut out, &mut why)
        };
        assert_eq!((r, why, out), (SoleguardResult::Ok, E::None, m));
        let mut st = SoleguardStatus::from(&Status::empty(7, soleguard::State::Stable));
        let (mut e, mut dropped) = (blank_event(), 7u32);
        // SAFETY: `m` is the handle of the live storage; locals.
        unsafe {
            assert_eq!(soleguard_monitor_status(m, &mut st), SoleguardResult::Ok);
            assert_eq!(
                soleguard_monitor_pop_event(m, &mut e),
                SoleguardResult::NoEvent
            );
            assert_eq!(
                soleguard_monitor_dropped_events(m, &mut dropped),
                SoleguardResult::Ok
            );
        }
        assert_eq!(st.state.kind, SoleguardStateKind::NoContact as _);
        assert_eq!(dropped, 0);
        let sole = c.sole().unwrap();
        let limit = limit::for_sole(&sole).unwrap();
        assert!(core::ptr::eq(
            limit.table(),
            &soleguard::tables::SHOE_HEXAGON
        ));
        let mut direct = Monitor::<Limit, SOLEGUARD_EVENT_CAPACITY, SOLEGUARD_MAX_VERTICES>::new(
            c.config_with(limit, sole),
        )
        .unwrap();
        same_as(m, &mut direct, 5000);
    }
}
