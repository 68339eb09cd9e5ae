//! The monitor end to end against the exact model: random ground-reaction loads are turned into
//! sensor readings (through a tilted, offset sensor with mass below it), fed to `Monitor::update`
//! with the exact model as its slip limit, and the status is compared with `Contact::utilization`
//! and the tip margin computed independently in `f64`.

use soleguard::model::sole::Sole;
use soleguard::model::wrench::{Mounting, Wrench};
use soleguard::monitor::{
    Config, Debounce, Monitor, Sample, SlipThresholds, State, TipThresholds, classify_slip,
};
use soleguard::{Contact, ExactLimit, PolygonMonitor, PressureLaw};

mod common;

struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
}

const MU: f64 = 0.6;

fn mounting() -> Mounting<f64> {
    // Sensor 0.06 m above the sole centre, 1 cm forward, rotated 30° about z; 0.35 kg below it.
    let (c, s) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    Mounting {
        rotation: [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]],
        offset: [0.01, 0.0, 0.06],
        mass_below: 0.35,
        mass_centre: [0.005, 0.0, 0.03],
    }
}

#[test]
fn monitor_status_and_state_match_the_exact_model() {
    let mut rng = Rng(0xe4ac_7000_0000_0004);
    let soles = [
        Sole::rectangle(0.104, 0.0708).unwrap(),
        Sole::circle(0.12).unwrap(),
    ];
    // Polygons: the tip margin is the distance to the nearest edge over the inradius.
    let polygons = common::test_polygons().into_iter().map(|(_, s)| s);
    for sole in soles.into_iter().chain(polygons) {
        let m64 = mounting();
        let m32 = Mounting {
            rotation: m64.rotation.map(|r| r.map(|x| x as f32)),
            offset: m64.offset.map(|x| x as f32),
            mass_below: m64.mass_below as f32,
            mass_centre: m64.mass_centre.map(|x| x as f32),
        };
        let mut config = Config::new(ExactLimit::new(sole), sole.cast(), MU as f32, m32);
        config.sensor.force_max = [2000.0; 3];
        config.sensor.moment_max = [200.0; 3];
        // Memoryless: every sample after the first covers ≥ 1 µs, so each is judged on its own
        // and the expected state is a function of it (the first one, below, covers no time).
        config.debounce = Debounce {
            enter_us: 1,
            leave_us: 1,
            ..Debounce::default()
        };
        config.tip = TipThresholds {
            risk_enter: 0.2,
            risk_leave: 0.2,
            tipping_leave: 0.0,
        };
        config.slip = SlipThresholds {
            risk_enter: 0.8,
            risk_leave: 0.8,
            slipping_enter: 1.0,
            slipping_leave: 1.0,
        };
        let mut monitor: PolygonMonitor<ExactLimit> = Monitor::new(config).unwrap();
        // A calm first sample starts the history.
        let calm = m64.sensor_reading(&Wrench::new([0.0, 0.0, 150.0], [0.0; 3]));
        monitor.update(Sample {
            t: 0,
            wrench: Wrench::new(calm.force.map(|x| x as f32), calm.moment.map(|x| x as f32)),
            saturated: false,
        });
        let (mut checked, mut slipping, mut previous) = (0, 0, State::NoContact);
        // ZMPs from 95 % of the bounding box (a polygon's, about its origin), kept on the sole.
        let (lo, hi) = bounds(sole);
        let tries = if sole.vertices().is_some() {
            6000
        } else {
            3000
        };
        for i in 0..tries {
            let zmp = [
                rng.range(0.95 * lo[0], 0.95 * hi[0]),
                rng.range(0.95 * lo[1], 0.95 * hi[1]),
            ];
            if sole.normalized_tip_margin(zmp) < 0.02 {
                continue;
            }
            let fz = rng.range(60.0, 300.0);
            let (mag, dir) = (
                rng.range(0.0, 1.1) * MU * fz,
                rng.range(0.0, std::f64::consts::TAU),
            );
            let f = [mag * dir.cos(), mag * dir.sin()];
            let mz = rng.range(-1.0, 1.0) * 0.06 * MU * fz + zmp[0] * f[1] - zmp[1] * f[0];
            let ground = Wrench::new([f[0], f[1], fz], [zmp[1] * fz, -zmp[0] * fz, mz]);
            let sensor = m64.sensor_reading(&ground);
            let status = monitor.update(Sample {
                t: 1000 * (i + 1),
                wrench: Wrench::new(
                    sensor.force.map(|x| x as f32),
                    sensor.moment.map(|x| x as f32),
                ),
                saturated: false,
            });

            let contact = Contact::new(sole, MU, fz, zmp, PressureLaw::Clipped).unwrap();
            let u = contact.utilization(f, mz).unwrap();
            let ut = f[0].hypot(f[1]) / (MU * fz);
            let margin = sole.normalized_tip_margin(zmp);
            assert!(status.coupled && status.is_finite(), "{status:?}");
            let close = |a: f32, b: f64, tol: f64| (a as f64 - b).abs() <= tol * (1.0 + b.abs());
            assert!(
                close(status.utilization, u, 2e-3),
                "u {} vs exact {u}",
                status.utilization
            );
            assert!(close(status.mu_required, u * MU, 2e-3));
            assert!(close(status.translational_utilization, ut, 1e-4));
            assert!(close(status.zmp[0], zmp[0], 1e-4) && close(status.zmp[1], zmp[1], 1e-4));
            assert!(close(status.tip_margin_normalized, margin, 1e-4));

            // Skip loads within rounding distance of a threshold; judge the rest.
            let near = |x: f64, t: f64| (x - t).abs() < 5e-3;
            if near(u, 1.0) || near(u, 0.8) || near(margin, 0.2) {
                previous = status.state;
                continue;
            }
            let expected = if u >= 1.0 {
                match (previous, status.state) {
                    // The kind is fixed when Slipping is entered.
                    (State::Slipping(_), State::Slipping(kind)) => State::Slipping(kind),
                    _ => State::Slipping(classify_slip(ut as f32, u as f32)),
                }
            } else if margin < 0.2 {
                State::TipRisk
            } else if u >= 0.8 {
                State::SlipRisk
            } else {
                State::Stable
            };
            assert_eq!(status.state, expected, "u={u} margin={margin} {status:?}");
            slipping += matches!(expected, State::Slipping(_)) as usize;
            checked += 1;
            previous = status.state;
        }
        println!("{sole:?}: {checked} samples judged as the exact model, {slipping} slipping");
        assert!(checked > 2000 && slipping > 300, "{checked} {slipping}");
    }
}

/// The monitor on the shipped tables against the exact model, on loads whose ZMP is inside the
/// tables' range: the relative error of `u` and how often the monitor's `Slipping` disagrees.
#[test]
fn the_shipped_tables_on_the_monitor_path_against_the_exact_model() {
    let mut rng = Rng(0x7ab1_e000_0000_0004);
    for sole in [
        Sole::rectangle(0.104, 0.0708).unwrap(),
        Sole::circle(0.12).unwrap(),
    ] {
        tables_on_the_monitor_path::<0>(sole, &mut rng);
    }
    // The polygon tables on the polygon monitor.
    use soleguard_host_tests::figures::{chamfered_rectangle, shoe_hexagon};
    for sole in [chamfered_rectangle(), shoe_hexagon()] {
        tables_on_the_monitor_path::<{ soleguard::model::sole::MAX_VERTICES }>(sole, &mut rng);
    }
}

/// [`the_shipped_tables_on_the_monitor_path_against_the_exact_model`] for one sole, on a
/// monitor with room for `V` polygon vertices.
fn tables_on_the_monitor_path<const V: usize>(sole: Sole, rng: &mut Rng) {
    {
        let m64 = mounting();
        let m32 = Mounting {
            rotation: m64.rotation.map(|r| r.map(|x| x as f32)),
            offset: m64.offset.map(|x| x as f32),
            mass_below: m64.mass_below as f32,
            mass_centre: m64.mass_centre.map(|x| x as f32),
        };
        let limit = soleguard::tables::shipped_for(sole).expect("shipped table");
        let mut config = Config::new(limit, sole.cast(), MU as f32, m32);
        config.sensor.force_max = [2000.0; 3];
        config.sensor.moment_max = [200.0; 3];
        // Memoryless slip level: `Slipping` iff this sample's u ≥ 1 (after the first sample).
        config.debounce = Debounce {
            enter_us: 1,
            leave_us: 1,
            ..Debounce::default()
        };
        config.slip = SlipThresholds {
            risk_enter: 0.8,
            risk_leave: 0.8,
            slipping_enter: 1.0,
            slipping_leave: 1.0,
        };
        let mut monitor: Monitor<soleguard::LimitTable<'static>, 8, V> =
            Monitor::new(config).unwrap();
        // A calm first sample starts the history.
        let calm = m64.sensor_reading(&Wrench::new([0.0, 0.0, 150.0], [0.0; 3]));
        monitor.update(Sample {
            t: 0,
            wrench: Wrench::new(calm.force.map(|x| x as f32), calm.moment.map(|x| x as f32)),
            saturated: false,
        });
        let (mut n, mut below, mut worst_below, mut worst_above) = (0usize, 0usize, 0f64, 0f64);
        let (mut missed, mut false_alarm, mut exact_slips) = (0usize, 0usize, 0usize);
        for i in 0..4000u32 {
            let ([x0, y0], [x1, y1]) = bounds(sole);
            let zmp = [0.94 * rng.range(x0, x1), 0.94 * rng.range(y0, y1)];
            if sole.normalized_tip_margin(zmp) < 0.06 {
                continue;
            }
            let fz = rng.range(60.0, 300.0);
            let (mag, dir) = (
                rng.range(0.0, 1.1) * MU * fz,
                rng.range(0.0, std::f64::consts::TAU),
            );
            let f = [mag * dir.cos(), mag * dir.sin()];
            let mz = rng.range(-1.0, 1.0) * 0.06 * MU * fz + zmp[0] * f[1] - zmp[1] * f[0];
            let ground = Wrench::new([f[0], f[1], fz], [zmp[1] * fz, -zmp[0] * fz, mz]);
            let sensor = m64.sensor_reading(&ground);
            let status = monitor.update(Sample {
                t: 1000 * (i + 1),
                wrench: Wrench::new(
                    sensor.force.map(|x| x as f32),
                    sensor.moment.map(|x| x as f32),
                ),
                saturated: false,
            });
            let contact = Contact::new(sole, MU, fz, zmp, PressureLaw::Clipped).unwrap();
            let u = contact.utilization(f, mz).unwrap();
            assert!(
                status.coupled,
                "ZMP {zmp:?} inside the table's range: {status:?}"
            );
            let rel = (status.utilization as f64 - u) / u.max(1e-3);
            n += 1;
            if rel < 0.0 {
                below += 1;
                worst_below = worst_below.min(rel);
            }
            worst_above = worst_above.max(rel);
            let slipping = matches!(status.state, State::Slipping(_));
            exact_slips += (u > 1.0) as usize;
            missed += (u > 1.0 && !slipping) as usize;
            false_alarm += (u <= 1.0 && slipping) as usize;
        }
        println!(
            "{sole:?} tables on the monitor path: {n} loads, u_table - u_exact relative in \
             [{worst_below:.2e}, {worst_above:.2e}], {below} below exact; Slipping missed \
             {missed} of {exact_slips} exact slips, {false_alarm} false alarms"
        );
        // Conservative up to f32 rounding of the sensor transform (the tables' guarantee is
        // u_table ≥ u_exact at their check points).
        assert!(worst_below > -2e-3, "table below exact by {worst_below:e}");
        assert!(n > 2000, "{sole:?}: {n}");
    }
}

/// The sole's bounding box about its origin (m): lower and upper corner.
fn bounds(sole: Sole) -> ([f64; 2], [f64; 2]) {
    match sole {
        Sole::Rectangle { l, w } => ([-l, -w], [l, w]),
        Sole::Circle { r } => ([-r, -r], [r, r]),
        Sole::Polygon(ref p) => {
            p.vertices()
                .iter()
                .fold(([f64::MAX; 2], [f64::MIN; 2]), |(lo, hi), v| {
                    (
                        [lo[0].min(v[0]), lo[1].min(v[1])],
                        [hi[0].max(v[0]), hi[1].max(v[1])],
                    )
                })
        }
    }
}
