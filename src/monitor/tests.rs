//! Behaviour of the monitor on constructed samples: states, hysteresis, debounce, bad input, events.

use super::*;
use crate::model::wrench::Mounting;

/// Ellipsoid limit surface of a disc of radius `R` (Howe & Cutkosky), moment about the ZMP,
/// `Mz_max = (2/3) R Fz` at `μ = 1`: a stand-in for the tables.
#[derive(Clone, Copy, Debug)]
struct Ellipsoid {
    r: f32,
}

impl SlipLimit for Ellipsoid {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        let f = (q.force[0] * q.force[0] + q.force[1] * q.force[1]) / (q.fz * q.fz);
        let mz = q.mz - (q.zmp[0] * q.force[1] - q.zmp[1] * q.force[0]);
        let m = mz / (2.0 / 3.0 * self.r * q.fz);
        Some(libm::sqrtf(f + m * m))
    }
}

/// A misbehaving limit: returns whatever it was built with.
#[derive(Clone, Copy, Debug)]
struct Fixed(Option<f32>);

impl SlipLimit for Fixed {
    fn mu_required(&self, _: &SlipQuery) -> Option<f32> {
        self.0
    }
}

const R: f32 = 0.12;
const MU: f32 = 0.5;
/// One sample period at 1 kHz (µs).
const MS: u32 = 1000;

/// 2 ms to enter, 3 ms to leave (2 / 3 samples at 1 kHz after the first of a history), 10 ms hold.
fn config<L>(limit: L) -> Config<L> {
    let mut c = Config::new(limit, Sole::circle(R).unwrap(), MU, Mounting::aligned(0.0));
    c.debounce = Debounce {
        enter_us: 2 * MS,
        leave_us: 3 * MS,
        hold_us: 10 * MS,
    };
    c.sensor.max_gap_us = 10_000;
    c
}

fn monitor() -> Monitor<Ellipsoid> {
    Monitor::new(config(Ellipsoid { r: R })).unwrap()
}

/// A sample whose ground reaction (sole frame, about o) is `force`, `moment`; sensor at o, aligned.
fn ground(t: u32, force: [f32; 3], moment: [f32; 3]) -> Sample {
    let m = Mounting::<f32>::aligned(0.0);
    Sample {
        t,
        wrench: m.sensor_reading(&Wrench::new(force, moment)),
        saturated: false,
    }
}

/// Ground reaction `fz` at the ZMP `p`, with tangential force `f` and moment `mz` about o.
fn at_zmp(t: u32, fz: f32, p: [f32; 2], f: [f32; 2], mz: f32) -> Sample {
    ground(t, [f[0], f[1], fz], [p[1] * fz, -p[0] * fz, mz])
}

/// The queued state transitions (`slip_imminent`-only events, `from == to`, left out).
fn states(m: &mut Monitor<impl SlipLimit, 8>) -> heapless::Vec<(State, State), 8> {
    m.drain_events()
        .filter(|e| e.from != e.to)
        .map(|e| (e.from, e.to))
        .collect()
}

#[test]
fn centred_push_is_stable_with_exact_numbers() {
    let mut m = monitor();
    let s = m.update(at_zmp(1000, 200.0, [0.03, -0.04], [30.0, 40.0], 0.0));
    assert_eq!(s.state, State::Stable);
    assert!((s.zmp[0] - 0.03).abs() < 1e-6 && (s.zmp[1] + 0.04).abs() < 1e-6);
    assert!((s.tip_margin - (R - 0.05)).abs() < 1e-6);
    assert!((s.tip_margin_normalized - (1.0 - 0.05 / R)).abs() < 1e-5);
    assert!((s.translational_utilization - 50.0 / (MU * 200.0)).abs() < 1e-5);
    assert!(s.coupled);
    // Ellipsoid: Mz about the ZMP is -(px Fy - py Fx) = -(0.03·40 + 0.04·30) = -2.4 N·m.
    let mz = -2.4f32 / (2.0 / 3.0 * R * 200.0);
    let want = libm::sqrtf(0.25f32 * 0.25 + mz * mz);
    assert!((s.mu_required - want).abs() < 1e-5, "{}", s.mu_required);
    assert!((s.utilization - want / MU).abs() < 1e-5);
    assert_eq!(s.wrench.force, [30.0, 40.0, 200.0]);
    let e = m.pop_event().unwrap();
    assert_eq!((e.t, e.from, e.to), (1000, State::NoContact, State::Stable));
    assert!(m.pop_event().is_none());
}

#[test]
fn contact_threshold_with_hysteresis() {
    let mut m = monitor(); // enter above 20 N, leave below 10 N
    let c = |t, fz| at_zmp(t, fz, [0.0; 2], [0.0; 2], 0.0);
    assert_eq!(m.update(c(1, 15.0)).state, State::NoContact);
    assert_eq!(m.update(c(2, 20.0)).state, State::NoContact);
    assert_eq!(m.update(c(3, 25.0)).state, State::Stable);
    assert_eq!(m.update(c(4, 15.0)).state, State::Stable);
    assert_eq!(m.update(c(5, 10.0)).state, State::Stable);
    let s = m.update(c(6, 9.0));
    assert_eq!(s.state, State::NoContact);
    // Without contact the wrench is reported, nothing else.
    assert!((s.wrench.force[2] - 9.0).abs() < 1e-5);
    assert_eq!((s.zmp, s.utilization, s.mu_required), ([0.0; 2], 0.0, 0.0));
    assert_eq!(
        states(&mut m)[..],
        [
            (State::NoContact, State::Stable),
            (State::Stable, State::NoContact)
        ]
    );
}

#[test]
fn negative_fz_is_no_contact_until_it_is_a_pull() {
    let mut m = monitor(); // fz_pull = 50 N
    let c = |t, fz| at_zmp(t, fz, [0.0; 2], [0.0; 2], 0.0);
    assert_eq!(m.update(c(1, -3.0)).state, State::NoContact);
    assert_eq!(m.update(c(2, -50.0)).state, State::NoContact);
    let s = m.update(c(3, -60.0));
    assert_eq!(s.state, State::Fault(Fault::Pulling));
    assert!((s.wrench.force[2] + 60.0).abs() < 1e-4);
    assert_eq!(m.update(c(4, 100.0)).state, State::Stable);
}

#[test]
fn non_finite_components_fault_and_report_zeros() {
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        for i in 0..6 {
            let mut m = monitor();
            m.update(at_zmp(1, 100.0, [0.0; 2], [0.0; 2], 0.0));
            let mut s = at_zmp(2, 100.0, [0.0; 2], [0.0; 2], 0.0);
            if i < 3 {
                s.wrench.force[i] = bad;
            } else {
                s.wrench.moment[i - 3] = bad;
            }
            let st = m.update(s);
            assert_eq!(st.state, State::Fault(Fault::NonFinite), "{bad} in {i}");
            assert!(st.is_finite());
            assert_eq!(st, Status::empty(2, st.state));
            // The next good sample is judged again.
            let ok = m.update(at_zmp(3, 100.0, [0.0; 2], [0.0; 2], 0.0));
            assert_eq!(ok.state, State::Stable);
        }
    }
}

#[test]
fn saturation_by_flag_or_full_scale() {
    let mut m = monitor(); // Mini45 ranges: 580 N in x, 20 N·m
    let mut s = at_zmp(1, 100.0, [0.0; 2], [0.0; 2], 0.0);
    s.saturated = true;
    assert_eq!(m.update(s).state, State::Fault(Fault::Saturated));
    let mut s = at_zmp(2, 100.0, [0.0; 2], [0.0; 2], 0.0);
    s.wrench.force[0] = -580.0;
    assert_eq!(m.update(s).state, State::Fault(Fault::Saturated));
    s.t = 3;
    s.wrench.force[0] = -579.9;
    assert_eq!(m.update(s).state, State::Stable);
    let mut s = at_zmp(4, 100.0, [0.0; 2], [0.0; 2], 0.0);
    s.wrench.moment[2] = 20.0;
    assert_eq!(m.update(s).state, State::Fault(Fault::Saturated));
}

#[test]
fn repeated_and_backward_timestamps_fault_and_resync() {
    let mut m = monitor();
    let c = |t| at_zmp(t, 100.0, [0.0; 2], [0.0; 2], 0.0);
    assert_eq!(m.update(c(5000)).state, State::Stable);
    assert_eq!(m.update(c(5000)).state, State::Fault(Fault::Timestamp));
    assert_eq!(m.update(c(5001)).state, State::Stable);
    assert_eq!(m.update(c(4000)).state, State::Fault(Fault::Timestamp));
    // Timed from the rejected sample: a clock reset costs one sample.
    assert_eq!(m.update(c(4001)).state, State::Stable);
    // Wrapping the u32 microsecond counter is a step forward.
    let mut m = monitor();
    assert_eq!(m.update(c(u32::MAX - 100)).state, State::Stable);
    assert_eq!(m.update(c(400)).state, State::Stable);
    // A step of 2³¹ µs or more reads as backwards.
    assert_eq!(
        m.update(c(400u32.wrapping_add(1 << 31))).state,
        State::Fault(Fault::Timestamp)
    );
}

#[test]
fn a_gap_is_stale_and_restarts_the_debounce() {
    let mut m = monitor(); // max gap 10 ms, enter after 2 ms
    let slip = |t| at_zmp(t, 100.0, [0.0; 2], [60.0, 0.0], 0.0); // u = 1.2
    let slipping = State::Slipping(SlipKind::Translational);
    // The first sample of a history covers no time; two more cover 2 ms.
    assert_eq!(m.update(slip(1000)).state, State::Stable);
    assert_eq!(m.update(slip(2000)).state, State::Stable);
    assert_eq!(m.update(slip(3000)).state, slipping);
    let s = m.update(slip(14_000));
    assert_eq!(s.state, State::Fault(Fault::Stale));
    // The stale sample's numbers are valid.
    assert!((s.translational_utilization - 1.2).abs() < 1e-5 && s.coupled);
    // It counted as the first of a fresh history: 2 ms more confirm.
    assert_eq!(m.update(slip(15_000)).state, State::Stable);
    assert_eq!(m.update(slip(16_000)).state, slipping);
    // A gap of exactly max_gap is not stale and keeps the level (a gap is not a fault sample).
    assert_eq!(m.update(slip(26_000)).state, slipping);
}

#[test]
fn zmp_outside_the_sole_is_tipping_after_debounce() {
    let mut m = monitor(); // enter after 2, leave after 3; tipping left at margin ≥ 0.05
    let p = |t, x| at_zmp(t * MS, 150.0, [x, 0.0], [0.0; 2], 0.0);
    assert_eq!(m.update(p(1, 0.0)).state, State::Stable);
    let s = m.update(p(2, 0.13));
    assert_eq!(s.state, State::Stable); // one sample is not enough
    assert!(s.tip_margin < 0.0 && !s.coupled && s.is_finite());
    assert_eq!(m.update(p(3, 0.13)).state, State::Tipping);
    // Back inside but within 5 % of the edge: still tipping (hysteresis).
    for t in 4..10 {
        assert_eq!(m.update(p(t, 0.118)).state, State::Tipping);
    }
    // Well inside for 3 samples: stable again.
    assert_eq!(m.update(p(10, 0.0)).state, State::Tipping);
    assert_eq!(m.update(p(11, 0.0)).state, State::Tipping);
    assert_eq!(m.update(p(12, 0.0)).state, State::Stable);
    assert_eq!(
        states(&mut m)[..],
        [
            (State::NoContact, State::Stable),
            (State::Stable, State::Tipping),
            (State::Tipping, State::Stable)
        ]
    );
}

#[test]
fn tip_risk_with_hysteresis() {
    let mut m = monitor(); // TipRisk below 0.20, left at ≥ 0.25 (normalised)
    let p = |t, n: f32| at_zmp(t * MS, 150.0, [0.0, (1.0 - n) * R], [0.0; 2], 0.0);
    m.update(p(1, 0.5));
    m.update(p(2, 0.15));
    assert_eq!(m.update(p(3, 0.15)).state, State::TipRisk);
    for t in 4..8 {
        assert_eq!(m.update(p(t, 0.22)).state, State::TipRisk);
    }
    m.update(p(8, 0.3));
    m.update(p(9, 0.3));
    assert_eq!(m.update(p(10, 0.3)).state, State::Stable);
}

#[test]
fn slip_risk_and_slipping_with_hysteresis() {
    let mut m = monitor(); // SlipRisk ≥ 0.8 (leave < 0.7), Slipping ≥ 1.0 (leave < 0.9)
    let f = |t, u: f32| at_zmp(t * MS, 100.0, [0.0; 2], [u * MU * 100.0, 0.0], 0.0);
    assert_eq!(m.update(f(0, 0.1)).state, State::Stable); // starts the history
    m.update(f(1, 0.85));
    assert_eq!(m.update(f(2, 0.85)).state, State::SlipRisk);
    m.update(f(3, 1.05));
    let s = m.update(f(4, 1.05));
    assert_eq!(s.state, State::Slipping(SlipKind::Translational));
    // 0.95 is below the enter threshold but above the leave one: still slipping.
    for t in 5..10 {
        assert_eq!(
            m.update(f(t, 0.95)).state,
            State::Slipping(SlipKind::Translational)
        );
    }
    // Below 0.9 but above 0.7 for 3 samples: back to SlipRisk, not Stable.
    m.update(f(10, 0.75));
    m.update(f(11, 0.75));
    assert_eq!(m.update(f(12, 0.75)).state, State::SlipRisk);
    m.update(f(13, 0.1));
    m.update(f(14, 0.1));
    assert_eq!(m.update(f(15, 0.1)).state, State::Stable);
}

#[test]
fn slip_kinds() {
    // Pure yaw moment at the centre: rotational.
    let mut m = monitor();
    let mz = 1.2 * MU * 2.0 / 3.0 * R * 100.0; // u = 1.2
    for t in 0..3 {
        m.update(at_zmp(t * MS, 100.0, [0.0; 2], [0.0; 2], mz));
    }
    assert_eq!(m.state(), State::Slipping(SlipKind::Rotational));
    // Equal shares of force and moment: s = 1/√2, coupled.
    let mut m = monitor();
    let k = 1.2 / core::f32::consts::SQRT_2;
    for t in 0..3 {
        m.update(at_zmp(
            t * MS,
            100.0,
            [0.0; 2],
            [k * MU * 100.0, 0.0],
            k * MU * 2.0 / 3.0 * R * 100.0,
        ));
    }
    assert_eq!(m.state(), State::Slipping(SlipKind::Coupled));
    // The rule itself.
    assert_eq!(classify_slip(1.0, 3.0), SlipKind::Translational);
    assert_eq!(classify_slip(0.9, 1.0), SlipKind::Translational);
    assert_eq!(classify_slip(0.5, 1.0), SlipKind::Rotational);
    assert_eq!(classify_slip(0.7, 1.0), SlipKind::Coupled);
}

#[test]
fn tipping_takes_precedence_over_slipping() {
    let mut m = monitor();
    for t in 1..4 {
        m.update(at_zmp(t * MS, 80.0, [0.13, 0.0], [60.0, 0.0], 0.0));
    }
    assert_eq!(m.state(), State::Tipping);
}

#[test]
fn a_limit_that_does_not_cover_the_query_falls_back_to_the_lower_bound() {
    for answer in [None, Some(f32::NAN), Some(-1.0)] {
        let mut m: Monitor<Fixed> = Monitor::new(config(Fixed(answer))).unwrap();
        let s = m.update(at_zmp(1, 100.0, [0.0; 2], [30.0, 0.0], 0.5));
        assert!(!s.coupled && s.is_finite(), "{answer:?}");
        assert!((s.utilization - 0.6).abs() < 1e-5 && (s.mu_required - 0.3).abs() < 1e-5);
    }
    let mut m: Monitor<Fixed> = Monitor::new(config(Fixed(Some(0.45)))).unwrap();
    let s = m.update(at_zmp(1, 100.0, [0.0; 2], [30.0, 0.0], 0.5));
    assert!(s.coupled && (s.utilization - 0.9).abs() < 1e-6);
}

#[test]
fn a_demand_beyond_the_cap_saturates_instead_of_falling_back() {
    for answer in [Some(f32::INFINITY), Some(1.0e35), Some(2.0e30)] {
        let mut m: Monitor<Fixed> = Monitor::new(config(Fixed(answer))).unwrap();
        let s = m.update(at_zmp(1, 100.0, [0.0; 2], [30.0, 0.0], 0.5));
        assert!(s.coupled && s.is_finite(), "{answer:?}");
        assert_eq!(s.mu_required, MAX_MU_REQUIRED, "{answer:?}");
        assert!(s.utilization > 1.0e29, "{answer:?}");
    }
}

#[test]
fn event_overflow_is_counted() {
    let mut m: Monitor<Ellipsoid, 2> = Monitor::new(config(Ellipsoid { r: R })).unwrap();
    for t in 0..10u32 {
        let fz = if t % 2 == 0 { 100.0 } else { 0.0 };
        m.update(at_zmp(t + 1, fz, [0.0; 2], [0.0; 2], 0.0));
    }
    assert_eq!(m.pending_events(), 2);
    assert_eq!(m.dropped_events(), 8);
    // The newest two survive.
    let ts: heapless::Vec<u32, 2> = m.drain_events().map(|e| e.t).collect();
    assert_eq!(ts[..], [9, 10]);
}

#[test]
fn the_mounting_and_the_foot_mass_are_applied() {
    // Sensor 0.08 m above o, rotated 90° about z, 0.5 kg below it at (0.01, 0, 0.02).
    let mounting = Mounting {
        rotation: [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
        offset: [0.0, 0.0, 0.08],
        mass_below: 0.5,
        mass_centre: [0.01, 0.0, 0.02],
    };
    let mut c = config(Ellipsoid { r: R });
    c.mounting = mounting;
    let mut m: Monitor<Ellipsoid> = Monitor::new(c).unwrap();
    let g = Wrench::new([5.0, -3.0, 180.0], [1.8, -2.7, 0.3]);
    let sensor = mounting.sensor_reading(&g);
    let s = m.update(Sample {
        t: 1,
        wrench: sensor,
        saturated: false,
    });
    for i in 0..3 {
        assert!((s.wrench.force[i] - g.force[i]).abs() < 1e-3);
        assert!((s.wrench.moment[i] - g.moment[i]).abs() < 1e-4);
    }
    assert!((s.zmp[0] - 2.7 / 180.0).abs() < 1e-5 && (s.zmp[1] - 1.8 / 180.0).abs() < 1e-5);
}

#[test]
fn bad_configs_are_rejected_by_new() {
    let mut c = config(Ellipsoid { r: R });
    c.mu = 0.0;
    assert_eq!(Monitor::<_>::new(c).err(), Some(ConfigError::Mu));
    c.mu = 1.0e30;
    assert_eq!(Monitor::<_>::new(c).err(), Some(ConfigError::Mu));
    let mut c = config(Ellipsoid { r: R });
    c.debounce.hold_us = 0;
    assert_eq!(Monitor::<_>::new(c).err(), Some(ConfigError::Debounce));
    let mut c = config(Ellipsoid { r: R });
    c.slip.risk_enter = 2.0;
    assert_eq!(Monitor::<_>::new(c).err(), Some(ConfigError::Slip));
}

#[test]
fn reset_forgets_history_but_keeps_events() {
    let mut m = monitor();
    m.update(at_zmp(10, 100.0, [0.0; 2], [0.0; 2], 0.0));
    m.reset();
    // An earlier time is accepted after a reset.
    assert_eq!(
        m.update(at_zmp(5, 100.0, [0.0; 2], [0.0; 2], 0.0)).state,
        State::Stable
    );
    assert_eq!(m.pending_events(), 1);
}

/// `u = 1.2` at the sole centre, `fz` N.
fn slip_load(t: u32, fz: f32) -> Sample {
    at_zmp(t, fz, [0.0; 2], [1.2 * MU * fz, 0.0], 0.0)
}

const SLIPPING: State = State::Slipping(SlipKind::Translational);

#[test]
fn a_fault_sample_counts_neither_for_nor_against() {
    // Enter after 2 ms: the first sample covers nothing, each later judged sample its own 1 ms.
    let mut nan = slip_load(2 * MS, 100.0);
    nan.wrench.force[0] = f32::NAN;
    let mut m = monitor();
    assert_eq!(m.update(slip_load(0, 100.0)).state, State::Stable);
    assert_eq!(m.update(slip_load(MS, 100.0)).state, State::Stable);
    assert_eq!(m.update(nan).state, State::Fault(Fault::NonFinite));
    // 1 ms + 1 ms of judged evidence: confirmed, the fault's own interval did not count.
    assert_eq!(m.update(slip_load(3 * MS, 100.0)).state, SLIPPING);
    // Once slipping, a fault reports itself and the level is back on the next sample.
    nan.t = 4 * MS;
    assert_eq!(m.update(nan).state, State::Fault(Fault::NonFinite));
    assert_eq!(m.update(slip_load(5 * MS, 100.0)).state, SLIPPING);
    // A repeated timestamp, a saturated sample and a pull likewise.
    assert_eq!(
        m.update(slip_load(5 * MS, 100.0)).state,
        State::Fault(Fault::Timestamp)
    );
    assert_eq!(m.update(slip_load(6 * MS, 100.0)).state, SLIPPING);
    let mut sat = slip_load(7 * MS, 100.0);
    sat.saturated = true;
    assert_eq!(m.update(sat).state, State::Fault(Fault::Saturated));
    assert_eq!(m.update(slip_load(8 * MS, 100.0)).state, SLIPPING);
    assert_eq!(
        m.update(slip_load(9 * MS, -80.0)).state,
        State::Fault(Fault::Pulling)
    );
    assert_eq!(m.update(slip_load(10 * MS, 100.0)).state, SLIPPING);
    // Against: leaving needs 3 ms of judged calm samples; faults in between do not add to it.
    let calm = |t| at_zmp(t, 100.0, [0.0; 2], [0.0; 2], 0.0);
    let mut t = 11 * MS;
    let mut states = heapless::Vec::<State, 8>::new();
    for i in 0..6 {
        let s = if i % 2 == 1 {
            let mut s = calm(t);
            s.wrench.moment[0] = f32::INFINITY;
            s
        } else {
            calm(t)
        };
        states.push(m.update(s).state).unwrap();
        t += MS;
    }
    // Judged calm samples at i = 0, 2, 4 cover 1 ms each: 3 ms at i = 4.
    let f = State::Fault(Fault::NonFinite);
    assert_eq!(
        states[..],
        [SLIPPING, f, SLIPPING, f, State::Stable, f],
        "{states:?}"
    );
}

#[test]
fn evidence_is_held_for_hold_us_then_dropped() {
    // Hold 10 ms. Slipping, then 9 ms of NaN: still slipping on the next judged sample.
    let mut m = monitor();
    for i in 0..3 {
        m.update(slip_load(i * MS, 100.0));
    }
    assert_eq!(m.state(), SLIPPING);
    for i in 3..12 {
        let mut s = slip_load(i * MS, 100.0);
        s.wrench.force[2] = f32::NAN;
        assert_eq!(m.update(s).state, State::Fault(Fault::NonFinite));
    }
    assert_eq!(m.update(slip_load(12 * MS, 100.0)).state, SLIPPING);
    // 11 ms of NaN: the evidence is dropped, the load must be confirmed afresh (2 ms of judged
    // samples, each covering the 1 ms since the sample before it).
    for i in 13..24 {
        let mut s = slip_load(i * MS, 100.0);
        s.wrench.force[2] = f32::NAN;
        m.update(s);
    }
    assert_eq!(m.update(slip_load(24 * MS, 100.0)).state, State::Stable);
    assert_eq!(m.update(slip_load(25 * MS, 100.0)).state, SLIPPING);
}

#[test]
fn a_short_lift_off_keeps_the_level_a_long_one_drops_it() {
    let mut m = monitor();
    for i in 0..3 {
        m.update(slip_load(i * MS, 100.0));
    }
    assert_eq!(m.state(), SLIPPING);
    // One no-contact sample reports itself; the next loaded one is still slipping.
    assert_eq!(m.update(slip_load(3 * MS, 5.0)).state, State::NoContact);
    assert_eq!(m.update(slip_load(4 * MS, 100.0)).state, SLIPPING);
    for i in 5..16 {
        assert_eq!(m.update(slip_load(i * MS, 100.0)).state, SLIPPING);
    }
    // A swing longer than hold_us: touch-down starts a fresh history (2 ms to confirm).
    for i in 16..31 {
        assert_eq!(m.update(slip_load(i * MS, 0.0)).state, State::NoContact);
    }
    assert_eq!(m.update(slip_load(31 * MS, 100.0)).state, State::Stable);
    assert_eq!(m.update(slip_load(32 * MS, 100.0)).state, SLIPPING);
}

#[test]
fn chatter_is_a_persistent_fault_and_the_evidence_survives_it() {
    for (fx_share, after) in [(0.0, State::Stable), (1.2, SLIPPING)] {
        let load = |t, fz: f32| at_zmp(t, fz, [0.0; 2], [fx_share * MU * fz, 0.0], 0.0);
        let mut m = monitor();
        let mut first_chatter = None;
        // 40 ms of Fz alternating 100 N / 5 N every sample.
        for i in 0..40u32 {
            let s = m.update(load(i * MS, if i % 2 == 0 { 100.0 } else { 5.0 }));
            if s.state == State::Fault(Fault::Chatter) {
                first_chatter.get_or_insert(i);
                // A loaded chatter sample keeps its numbers.
                if i % 2 == 0 {
                    assert!(s.coupled && (s.wrench.force[2] - 100.0).abs() < 1e-3);
                }
            } else {
                assert!(first_chatter.is_none(), "{i}: {:?} after chatter", s.state);
            }
        }
        // Changes at 0, 1, 2, 3 ms: the 4th is 3 ms after the first (≥ enter_us = 2 ms).
        assert_eq!(first_chatter, Some(3), "{fx_share}");
        // Steady contact from the touch-down at 40 ms: chatter until 3 ms (leave_us) later.
        for i in 40..43u32 {
            assert_eq!(
                m.update(load(i * MS, 100.0)).state,
                State::Fault(Fault::Chatter),
                "{i}"
            );
        }
        // The slip evidence gathered during the chatter gives the verdict at once.
        assert_eq!(m.update(load(43 * MS, 100.0)).state, after);
        let events = states(&mut m);
        let chatter = State::Fault(Fault::Chatter);
        assert_eq!(
            events[events.len() - 2..],
            [(State::Stable, chatter), (chatter, after)],
            "{events:?}"
        );
    }
}

#[test]
fn config_errors_name_the_field() {
    extern crate std;
    use std::string::ToString;
    let cases = [
        (ConfigError::Mu, "mu"),
        (ConfigError::Debounce, "hold_us"),
        (ConfigError::Sensor, "max_gap_us"),
        (ConfigError::Contact, "fz_leave"),
        (ConfigError::Slip, "slipping_enter"),
        (ConfigError::Tip, "tipping_leave"),
        (ConfigError::SoleSize, "sole"),
        (ConfigError::MountingRange, "mass_below"),
    ];
    for (e, field) in cases {
        assert!(e.to_string().contains(field), "{e}");
    }
}

/// A push rising at 10/s from `u = 0.2` on a centred load (exact `u` of the ellipsoid: the
/// translational share): the forecast sees it coming before `SlipRisk`, its flag events are
/// queued with `from == to`, a NaN sample in the rise is neutral and a stale gap restarts it.
#[test]
fn slip_imminent_rises_before_slip_risk_and_faults_are_neutral() {
    let mut c = config(Ellipsoid { r: R });
    c.forecast.time_constant_s = 0.005;
    c.forecast.horizon_s = 0.05;
    c.forecast.min_utilization = 0.3;
    let mut m: Monitor<Ellipsoid> = Monitor::new(c).unwrap();
    let fz = 200.0;
    let push = |ms: u32| {
        let u = 0.2 + 0.01 * ms as f32;
        at_zmp(ms * MS, fz, [0.0; 2], [u * MU * fz, 0.0], 0.0)
    };
    let mut first_imminent = None;
    let mut first_risk = None;
    for ms in 0..70 {
        let s = if ms == 40 {
            let mut bad = push(ms);
            bad.wrench.force[0] = f32::NAN;
            let s = m.update(bad);
            assert_eq!((s.time_to_slip, s.slip_imminent), (None, false));
            s
        } else {
            m.update(push(ms))
        };
        if s.slip_imminent {
            first_imminent.get_or_insert(ms);
        }
        if s.state == State::SlipRisk {
            first_risk.get_or_insert(ms);
        }
        // Once the trend has settled (5 τ), the forecast is the true time to u = 1 (at 80 ms).
        if (30..70).contains(&ms) && ms != 40 {
            let want = (80 - ms) as f32 * 1e-3;
            let got = s.time_to_slip.unwrap();
            assert!((got - want).abs() < 1.5e-3, "{ms} ms: {got} vs {want}");
        }
    }
    // 50 ms ahead (u = 0.5 at 30 ms; the trend settles over a few τ), SlipRisk at u = 0.8
    // (60 ms) + 2 ms debounce.
    let (imminent, risk) = (first_imminent.unwrap(), first_risk.unwrap());
    assert!(
        (29..=33).contains(&imminent) && risk >= 62,
        "{imminent} {risk}"
    );
    let events: heapless::Vec<Event, 8> = m.drain_events().collect();
    let warnings: heapless::Vec<(u32, State), 8> = events
        .iter()
        .filter(|e| e.from == e.to)
        .map(|e| (e.t, e.to))
        .collect();
    // One warning: the NaN sample at 40 ms neither lowers the flag nor raises it again.
    assert_eq!(
        &warnings[..],
        &[(imminent * MS, State::Stable)],
        "{events:?}"
    );
    // A stale gap restarts the filter: its first sample has no forecast and no flag; the flag
    // rising again later is a new warning.
    let s = m.update(push(200));
    assert_eq!(
        (s.state, s.time_to_slip),
        (State::Fault(Fault::Stale), None)
    );
    assert!(!s.slip_imminent);
    assert_eq!(
        states(&mut m)[..],
        [(State::SlipRisk, State::Fault(Fault::Stale))]
    );
}
