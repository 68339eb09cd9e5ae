//! Slip evidence survives isolated faults, and the debounce is in time.
//!
//! The monitor with its default thresholds and debounce (3 ms in, 5 ms out, 20 ms hold), on the
//! shipped CIRCLE table and on the exact model, for a circular sole R = 0.12 m, μ = 0.6, sensor
//! aligned at the sole centre. The expected verdicts follow from the loads alone: `|F| = 1.3 μFz`
//! slips, `|F| = 0.5 μFz` does not, a ZMP 0.13 m from the centre is off the sole.

use soleguard::monitor::Config;
use soleguard::{
    ExactLimit, Fault, Monitor, Mounting, Sample, SlipKind, Sole, State, Wrench, tables,
};

const R: f32 = 0.12;
const MU: f32 = 0.6;
const FZ: f32 = 300.0;

fn config<L>(limit: L) -> Config<L> {
    let mut c = Config::new(limit, Sole::circle(R).unwrap(), MU, Mounting::aligned(0.0));
    // Room for the ZMP beyond the edge (My = 0.15 m · 300 N) without saturating.
    c.sensor.moment_max = [200.0; 3];
    c
}

/// Runs `f` on a monitor with the shipped table and one with the exact model.
fn with_both_limits(mut f: impl FnMut(&str, &mut dyn FnMut(Sample) -> State)) {
    let sole = Sole::circle(R).unwrap();
    let table = tables::shipped_for(sole).expect("a shipped CIRCLE table");
    let mut m: Monitor<_> = Monitor::new(config(table)).unwrap();
    f("table", &mut |s| m.update(s).state);
    let mut m: Monitor<_> = Monitor::new(config(ExactLimit::new(sole.cast::<f64>()))).unwrap();
    f("exact", &mut |s| m.update(s).state);
}

/// The sensor reading (aligned sensor at the sole centre) of a ground reaction `fz` with the ZMP
/// at `(x, 0)` and tangential force `share · μ fz` along x; no moment about the ZMP.
fn reading(t: u32, fz: f32, x: f32, share: f32) -> Sample {
    let ground = Wrench::new([share * MU * fz, 0.0, fz], [0.0, -x * fz, 0.0]);
    Sample {
        t,
        wrench: Mounting::<f32>::aligned(0.0).sensor_reading(&ground),
        saturated: false,
    }
}

/// Four fault-and-slip sample patterns at 1 kHz for 200 ms; `i` is the sample index.
#[derive(Clone, Copy, Debug)]
enum Pattern {
    Clean,
    NanEveryThird,
    RepeatedTimeEverySecond,
    ContactChatter,
}

impl Pattern {
    fn sample(self, i: u32, x: f32, share: f32) -> Sample {
        let t = 1000 * i;
        match self {
            Pattern::Clean => reading(t, FZ, x, share),
            Pattern::NanEveryThird => {
                let mut s = reading(t, FZ, x, share);
                if i % 3 == 2 {
                    s.wrench.force[0] = f32::NAN;
                }
                s
            }
            // The odd samples carry the timestamp of the one before them.
            Pattern::RepeatedTimeEverySecond => reading(t - 1000 * (i % 2), FZ, x, share),
            Pattern::ContactChatter => {
                reading(t, if i.is_multiple_of(2) { FZ } else { 5.0 }, x, share)
            }
        }
    }
}

const PATTERNS: [Pattern; 4] = [
    Pattern::Clean,
    Pattern::NanEveryThird,
    Pattern::RepeatedTimeEverySecond,
    Pattern::ContactChatter,
];

#[test]
fn a_slip_is_reported_within_50_ms_despite_isolated_faults_and_chatter() {
    for pattern in PATTERNS {
        with_both_limits(|limit, update| {
            let states: Vec<State> = (0..200)
                .map(|i| update(pattern.sample(i, 0.0, 1.3)))
                .collect();
            let alarm = |s: &State| match pattern {
                Pattern::ContactChatter => {
                    matches!(s, State::Slipping(_) | State::Fault(Fault::Chatter))
                }
                _ => matches!(s, State::Slipping(_)),
            };
            let first = states.iter().position(alarm);
            println!(
                "{pattern:?} / {limit}: first alarm at {first:?} ms, {} of 200 Slipping, {} faults",
                states
                    .iter()
                    .filter(|s| matches!(s, State::Slipping(_)))
                    .count(),
                states
                    .iter()
                    .filter(|s| matches!(s, State::Fault(_)))
                    .count()
            );
            let first = first.unwrap_or_else(|| panic!("{pattern:?} / {limit}: never {states:?}"));
            assert!(
                first < 50,
                "{pattern:?} / {limit}: first alarm at {first} ms"
            );
            // From then on, no sample reads as safe: only the alarm, or a sample's own fault.
            for (i, s) in states.iter().enumerate().skip(first) {
                assert!(
                    alarm(s) || matches!(s, State::Fault(_)),
                    "{pattern:?} / {limit}: sample {i} is {s:?}"
                );
                if let State::Slipping(kind) = s {
                    assert_eq!(*kind, SlipKind::Translational);
                }
            }
            match pattern {
                // The clean load is slipping at the third sample (3 ms of evidence).
                Pattern::Clean => assert_eq!(first, 3, "{limit}"),
                // Chatter is persistent: every sample after its onset says so.
                Pattern::ContactChatter => assert!(
                    states[first..]
                        .iter()
                        .all(|s| *s == State::Fault(Fault::Chatter)),
                    "{limit}: {states:?}"
                ),
                // Every judged sample after confirmation is Slipping.
                _ => assert!(
                    states[first..]
                        .iter()
                        .all(|s| matches!(s, State::Slipping(_) | State::Fault(_)))
                ),
            }
        });
    }
}

#[test]
fn a_stable_load_with_isolated_faults_stays_stable() {
    // |F| = 0.5 μFz: no slip risk at all (risk from u = 0.8).
    for pattern in [Pattern::NanEveryThird, Pattern::RepeatedTimeEverySecond] {
        with_both_limits(|limit, update| {
            for i in 0..200 {
                let s = update(pattern.sample(i, 0.02, 0.5));
                assert!(
                    matches!(s, State::Stable | State::Fault(_)),
                    "{pattern:?} / {limit}: sample {i} is {s:?}"
                );
            }
        });
    }
    // A single no-contact sample every 25 ms: NoContact for that sample, Stable otherwise; never
    // a slip and never chatter.
    with_both_limits(|limit, update| {
        for i in 0..200 {
            let fz = if i % 25 == 24 { 5.0 } else { FZ };
            let s = update(reading(1000 * i, fz, 0.02, 0.5));
            let want = if fz < 10.0 {
                State::NoContact
            } else {
                State::Stable
            };
            assert_eq!(s, want, "{limit}: sample {i}");
        }
    });
    // Chatter under a stable load is the chatter fault, never a flicker of Stable, after onset.
    with_both_limits(|limit, update| {
        let states: Vec<State> = (0..200)
            .map(|i| update(Pattern::ContactChatter.sample(i, 0.02, 0.5)))
            .collect();
        let onset = states
            .iter()
            .position(|s| *s == State::Fault(Fault::Chatter))
            .expect("chatter");
        assert!(onset < 10, "{limit}: {onset}");
        assert!(
            states[onset..]
                .iter()
                .all(|s| *s == State::Fault(Fault::Chatter)),
            "{limit}"
        );
        assert!(!states.iter().any(|s| matches!(s, State::Slipping(_))));
    });
}

#[test]
fn tipping_is_still_found_and_left_with_isolated_faults() {
    with_both_limits(|limit, update| {
        // 0–50 ms ZMP at 0.13 m (off the sole), then back at the centre; NaN on every 3rd sample.
        let states: Vec<State> = (0..120)
            .map(|i| {
                let x = if i < 50 { 0.13 } else { 0.0 };
                Pattern::NanEveryThird.sample(i, x, 0.0)
            })
            .map(&mut *update)
            .collect();
        let tipping = states.iter().position(|s| *s == State::Tipping);
        assert!(tipping.is_some_and(|i| i <= 5), "{limit}: {states:?}");
        for (i, s) in states.iter().enumerate() {
            let judged = !matches!(s, State::Fault(_));
            if judged && (tipping.unwrap()..50).contains(&i) {
                assert_eq!(*s, State::Tipping, "{limit}: {i}");
            }
            // Left 5 ms (judged) after the ZMP is back: by 60 ms at the latest; then Stable.
            if judged && i >= 60 {
                assert_eq!(*s, State::Stable, "{limit}: {i}");
            }
        }
        assert!(
            states[50..].contains(&State::Tipping),
            "{limit}: left too early"
        );
    });
}

/// One continuous load: `u = |F|/(μFz)` ramps 0 → 1.4 over 0–70 ms, holds to 100 ms, ramps back
/// to 0 by 170 ms; then (F = 0) the ZMP moves from the centre to 0.15 m over 180–240 ms and back
/// by 300 ms. Fz = 300 N throughout, no moment about the ZMP, so `u` is the translational share.
fn continuous(t_us: f64) -> (f32, f32) {
    let t = t_us / 1000.0; // ms
    let u = if t < 70.0 {
        1.4 * t / 70.0
    } else if t < 100.0 {
        1.4
    } else if t < 170.0 {
        1.4 * (1.0 - (t - 100.0) / 70.0)
    } else {
        0.0
    };
    let x = if (180.0..240.0).contains(&t) {
        0.0025 * (t - 180.0)
    } else if (240.0..300.0).contains(&t) {
        0.15 - 0.0025 * (t - 240.0)
    } else {
        0.0
    };
    (x as f32, u as f32)
}

#[test]
fn verdicts_do_not_depend_on_the_sample_rate() {
    // The continuous-time answer with the default thresholds and durations (enter 3 ms, leave
    // 5 ms), from the threshold crossings of `continuous`:
    // u ≥ 0.8 at 40 ms, u ≥ 1.0 at 50 ms, u < 0.9 at 125 ms, u < 0.7 at 135 ms;
    // margin 1 − x/R < 0.2 (x > 0.096) at 218.4 ms, < 0 (x > 0.12) at 228 ms,
    // ≥ 0.05 (x ≤ 0.114) at 254.4 ms, ≥ 0.25 (x ≤ 0.09) at 264 ms.
    let slipping = State::Slipping(SlipKind::Translational);
    let expected = [
        (0.0, State::NoContact, State::Stable),
        (43.0, State::Stable, State::SlipRisk),
        (53.0, State::SlipRisk, slipping),
        (130.0, slipping, State::SlipRisk),
        (140.0, State::SlipRisk, State::Stable),
        (221.4, State::Stable, State::TipRisk),
        (231.0, State::TipRisk, State::Tipping),
        (259.4, State::Tipping, State::TipRisk),
        (269.0, State::TipRisk, State::Stable),
    ];
    for rate in [600.0, 1000.0, 2000.0] {
        let period_us = 1e6 / rate;
        with_both_limits(|limit, update| {
            let mut events = Vec::new();
            let mut previous = State::NoContact;
            for i in 0..(0.32 * rate) as u32 {
                let t_us = (f64::from(i) * period_us).round();
                let (x, u) = continuous(t_us);
                let state = update(reading(t_us as u32, FZ, x, u));
                if state != previous {
                    events.push((t_us / 1000.0, previous, state));
                    previous = state;
                }
            }
            let times: Vec<String> = events.iter().map(|e| format!("{:.2}", e.0)).collect();
            println!(
                "{rate} Hz / {limit}: transitions at {} ms",
                times.join(", ")
            );
            assert_eq!(
                events.iter().map(|e| (e.1, e.2)).collect::<Vec<_>>(),
                expected.iter().map(|e| (e.1, e.2)).collect::<Vec<_>>(),
                "{rate} Hz / {limit}"
            );
            for (got, want) in events.iter().zip(&expected) {
                let off_us = (got.0 - want.0) * 1000.0;
                assert!(
                    off_us.abs() <= period_us + 1.0,
                    "{rate} Hz / {limit}: {:?} → {:?} at {} ms, continuous time {} ms",
                    want.1,
                    want.2,
                    got.0,
                    want.0
                );
            }
        });
    }
}
