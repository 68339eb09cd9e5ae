//! Fuzzes `Monitor::update` with 5·10⁶ (ellipsoid and misbehaving limits) + 2·10⁶ (the
//! shipped tables) seeded random samples — NaN, ±inf, huge, zero, negative,
//! full-scale values, saturated flags, repeated / backward / wrapping / far timestamps — over
//! several random configurations, asserting no panic, no NaN or inf in any `Status`, and the
//! documented invariants of the states and the event queue.

use soleguard::model::sole::Sole;
use soleguard::model::wrench::{Mounting, Wrench};
use soleguard::monitor::{Config, Debounce, Monitor, Sample, State, Status};
use soleguard::{LimitTable, SlipLimit, SlipQuery, tables};
use soleguard_host_tests::baselines::EllipsoidLimit;

/// SplitMix64: a tiny seeded generator, so the run is the same every time.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f32 {
        (a + (b - a) * self.unit()) as f32
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// A channel value: mostly realistic, often pathological (never when `clean`).
fn channel(rng: &mut Rng, clean: bool, scale: f64, full_scale: f32) -> f32 {
    if clean {
        return rng.range(-scale, scale);
    }
    match rng.next() % 100 {
        0..=3 => f32::NAN,
        4..=5 => f32::INFINITY,
        6..=7 => f32::NEG_INFINITY,
        8..=10 => {
            let huge = [1.0e30f32, f32::MAX, 3.0e38, 1.0e10];
            huge[(rng.next() % 4) as usize] * if rng.chance(0.5) { 1.0 } else { -1.0 }
        }
        11..=15 => 0.0,
        16 => -0.0,
        17..=19 => full_scale * rng.range(0.99, 1.01) * if rng.chance(0.5) { 1.0 } else { -1.0 },
        20 => f32::MIN_POSITIVE * rng.range(-1.0, 1.0),
        _ => rng.range(-scale, scale),
    }
}

/// A slip limit that is sometimes wrong in every way an implementation could be.
#[derive(Clone, Copy)]
struct Unreliable {
    inner: EllipsoidLimit,
    seed: u64,
}

impl SlipLimit for Unreliable {
    fn mu_required(&self, q: &SlipQuery) -> Option<f32> {
        let h = (q.fz.to_bits() as u64 ^ self.seed).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 60;
        match h {
            0 => None,
            1 => Some(f32::NAN),
            2 => Some(f32::INFINITY),
            3 => Some(-1.0),
            4 => Some(f32::MAX),
            _ => self.inner.mu_required(q),
        }
    }
}

fn random_rotation(rng: &mut Rng) -> [[f32; 3]; 3] {
    // A random unit quaternion.
    let q: [f64; 4] = core::array::from_fn(|_| rng.unit() * 2.0 - 1.0);
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-3);
    let [w, x, y, z] = q.map(|c| c / n);
    let m = [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ];
    m.map(|row| row.map(|v| v as f32))
}

fn random_config(rng: &mut Rng, k: usize) -> Config<Unreliable> {
    let sole64 = if k.is_multiple_of(2) {
        Sole::rectangle(rng.unit() * 0.15 + 0.02, rng.unit() * 0.1 + 0.02).unwrap()
    } else {
        Sole::circle(rng.unit() * 0.15 + 0.02).unwrap()
    };
    let mounting = Mounting {
        rotation: if k == 0 {
            Mounting::<f32>::aligned(0.0).rotation
        } else {
            random_rotation(rng)
        },
        offset: [
            rng.range(-0.05, 0.05),
            rng.range(-0.05, 0.05),
            rng.range(0.0, 0.12),
        ],
        mass_below: rng.range(0.0, 2.0),
        mass_centre: [
            rng.range(-0.05, 0.05),
            rng.range(-0.05, 0.05),
            rng.range(0.0, 0.05),
        ],
    };
    let limit = Unreliable {
        inner: EllipsoidLimit::new(sole64),
        seed: rng.next(),
    };
    let mut c = Config::new(limit, sole64.cast(), rng.range(0.1, 1.2), mounting);
    c.debounce = Debounce {
        enter_us: 1 + (rng.next() % 4000) as u32,
        leave_us: 1 + (rng.next() % 6000) as u32,
        hold_us: 1 + (rng.next() % 30_000) as u32,
    };
    c.forecast.time_constant_s = rng.range(2.0e-4, 0.05);
    c.forecast.horizon_s = rng.range(1.0e-3, 0.2);
    c.forecast.min_utilization = rng.range(0.0, 1.0);
    // Extreme-but-valid corners of the config ranges in one of the monitors.
    if k == 3 {
        c.contact.fz_leave = soleguard::monitor::config::MIN_FZ_LEAVE;
        c.contact.fz_enter = soleguard::monitor::config::MIN_FZ_LEAVE;
        c.mu = soleguard::monitor::config::MIN_MU;
        c.sensor.force_max = [soleguard::monitor::config::MAX_FULL_SCALE; 3];
        c.sensor.moment_max = [soleguard::monitor::config::MAX_FULL_SCALE; 3];
    }
    c
}

fn check(status: &Status, sample: &Sample) {
    assert!(
        status.is_finite(),
        "non-finite status {status:?} for {sample:?}"
    );
    assert_eq!(status.t, sample.t);
    match status.state {
        // A stale or chatter sample keeps its (valid) numbers; see `Fault::Stale`, `Fault::Chatter`.
        State::Fault(soleguard::Fault::Stale | soleguard::Fault::Chatter) => {}
        State::Fault(_) | State::NoContact => {
            assert_eq!(
                (status.zmp, status.utilization, status.mu_required),
                ([0.0; 2], 0.0, 0.0),
                "{status:?}"
            );
        }
        _ => {
            assert!(status.wrench.force[2] > 0.0, "{status:?}");
            assert!(status.utilization >= 0.0 && status.translational_utilization >= 0.0);
        }
    }
    if status.tip_margin_normalized <= 0.0 {
        // The slip limit is only asked for a ZMP strictly inside the sole.
        assert!(!status.coupled, "{status:?}");
    }
    if !sample.wrench.is_finite() {
        assert_eq!(status.state, State::Fault(soleguard::Fault::NonFinite));
    }
}

#[test]
fn a_million_random_samples_never_panic_nor_produce_nan() {
    let mut rng = Rng(0x50_1e_60_a2_d0_00_00_04);
    let monitors: Vec<(Monitor<Unreliable, 4>, Config<Unreliable>)> = (0..6)
        .map(|k| {
            let c = random_config(&mut rng, k);
            (Monitor::new(c).expect("valid random config"), c)
        })
        .collect();
    fuzz(
        "ellipsoid / misbehaving limit",
        monitors,
        5_000_000,
        &mut rng,
    );
}

#[test]
fn the_shipped_tables_on_the_monitor_path_never_panic_nor_produce_nan() {
    let mut rng = Rng(0x7ab1_e500_0000_0004);
    let monitors: Vec<(Monitor<LimitTable<'static>, 4>, Config<LimitTable<'static>>)> = [
        Sole::circle(0.12f32).unwrap(),
        Sole::rectangle(0.104f32, 0.0708).unwrap(),
        Sole::circle(0.05f32).unwrap(),
        Sole::rectangle(0.208f32, 0.1416).unwrap(),
    ]
    .into_iter()
    .enumerate()
    .map(|(k, sole)| {
        let limit = tables::shipped_for(sole).expect("a shipped table for this sole");
        // The random mounting, μ and debounce of `random_config`, on this sole and table.
        let r = random_config(&mut rng, k);
        let c = Config {
            limit,
            sole,
            mu: r.mu,
            mounting: r.mounting,
            contact: r.contact,
            tip: r.tip,
            slip: r.slip,
            debounce: r.debounce,
            sensor: r.sensor,
            forecast: r.forecast,
        };
        (Monitor::new(c).expect("valid config"), c)
    })
    .collect();
    fuzz("shipped LimitTable", monitors, 2_000_000, &mut rng);
}

/// Feeds `samples` random samples round-robin to `monitors` and checks every status.
fn fuzz<L: SlipLimit + Copy>(
    name: &str,
    mut monitors: Vec<(Monitor<L, 4>, Config<L>)>,
    samples: usize,
    rng: &mut Rng,
) {
    let mut times = vec![0u32; monitors.len()];
    let (mut faults, mut contact, mut transitions, mut popped) = (0usize, 0usize, 0u64, 0u64);
    let mut warnings = 0u64;
    let mut histogram = [0usize; 7];
    let mut previous: Vec<State> = vec![State::NoContact; monitors.len()];

    for i in 0..samples {
        let k = i % monitors.len();
        let (monitor, config) = &mut monitors[k];
        let fs = config.sensor.force_max;
        let ms = config.sensor.moment_max;
        times[k] = match rng.next() % 100 {
            0..=1 => times[k],                                        // repeated
            2..=3 => times[k].wrapping_sub(rng.next() as u32 % 5000), // backwards
            4 => times[k].wrapping_add(200_000),                      // a gap
            5 => rng.next() as u32,                                   // anywhere
            _ => times[k].wrapping_add(1000),                         // 1 kHz
        };
        // Half the samples are clean, so the judged-contact paths are well covered.
        let clean = rng.chance(0.5);
        // Realistic loads are mostly compressive in sensor z (the leg pushes down).
        let fz = if rng.chance(0.8) {
            rng.range(-fs[2] as f64 * 0.9, 20.0)
        } else {
            channel(rng, clean, 400.0, fs[2])
        };
        let sample = Sample {
            t: times[k],
            wrench: Wrench::new(
                [
                    channel(rng, clean, 300.0, fs[0]),
                    channel(rng, clean, 300.0, fs[1]),
                    fz,
                ],
                [
                    channel(rng, clean, 15.0, ms[0]),
                    channel(rng, clean, 15.0, ms[1]),
                    channel(rng, clean, 15.0, ms[2]),
                ],
            ),
            saturated: !clean && rng.chance(0.02),
        };
        let status = monitor.update(sample);
        check(&status, &sample);
        if status.state != previous[k] {
            transitions += 1;
            previous[k] = status.state;
        }
        faults += matches!(status.state, State::Fault(_)) as usize;
        histogram[match status.state {
            State::NoContact => 0,
            State::Stable => 1,
            State::TipRisk => 2,
            State::Tipping => 3,
            State::SlipRisk => 4,
            State::Slipping(_) => 5,
            State::Fault(_) => 6,
        }] += 1;
        contact += status.state.in_contact() as usize;
        if rng.chance(0.3) {
            // State transitions (slip warnings, `from == to`, are counted apart).
            for e in monitor.drain_events() {
                if e.from == e.to {
                    warnings += 1;
                } else {
                    popped += 1;
                }
            }
        }
    }
    let mut dropped = 0u64;
    for (monitor, _) in &mut monitors {
        for e in monitor.drain_events() {
            if e.from == e.to {
                warnings += 1;
            } else {
                popped += 1;
            }
        }
        dropped += monitor.dropped_events() as u64;
    }
    // Every transition became an event that was either drained or counted as dropped (dropped
    // events may be slip warnings too, hence the bounds).
    assert!(popped <= transitions && transitions <= popped + dropped);
    println!(
        "monitor fuzz ({name}): {samples} samples, {faults} faults, {contact} judged in contact, \
         {transitions} transitions, {warnings} slip warnings drained ({dropped} events dropped)"
    );
    println!(
        "states: NoContact {} Stable {} TipRisk {} Tipping {} SlipRisk {} Slipping {} Fault {}",
        histogram[0],
        histogram[1],
        histogram[2],
        histogram[3],
        histogram[4],
        histogram[5],
        histogram[6]
    );
    // The generator reaches every part of the state machine.
    assert!(histogram.iter().all(|&n| n > 100), "{histogram:?}");
    assert!(
        faults > samples / 10 && contact > samples / 20,
        "{faults} {contact}"
    );
}
