//! Reproductions of missed slips, as regressions: a rotational slip with the ZMP in
//! the rim band, and a load between check points where the table was below exact.

use soleguard::model::contact::{Contact, PressureLaw};
use soleguard::monitor::Config;
use soleguard::{
    ExactLimit, LimitTable, Monitor, Mounting, Sample, SlipKind, Sole, State, Wrench, tables,
};

/// 20 samples at 1 kHz of the ground reaction `(0, 0, 150 N)`, `(0, −17.4, 2.0) N·m` on a 12 cm
/// circle, μ = 0.6: the ZMP 0.116 m from the centre (96.7 % of the radius), a yaw moment the
/// sliver of contact there cannot hold (exact `u` 1.486). It used to be `TipRisk` with `u` 0.
#[test]
fn a_rotational_slip_in_the_rim_band_is_slipping_with_the_tables() {
    let sole = Sole::circle(0.12).unwrap();
    let ground = Wrench::new([0.0, 0.0, 150.0], [0.0, -17.4, 2.0]);
    let exact = Contact::new(sole.cast(), 0.6, 150.0, [0.116, 0.0], PressureLaw::Clipped)
        .unwrap()
        .utilization([0.0, 0.0], 2.0)
        .unwrap();
    assert!(exact > 1.4, "{exact}");
    let run = |states: &mut Vec<(State, f32)>, update: &mut dyn FnMut(Sample) -> (State, f32)| {
        for i in 0..20u32 {
            let s = Sample {
                t: 1000 * i,
                wrench: Mounting::<f32>::aligned(0.0).sensor_reading(&ground),
                saturated: false,
            };
            states.push(update(s));
        }
    };
    let mut with_table = Vec::new();
    let table = tables::shipped_for(sole).unwrap();
    let mut m: Monitor<LimitTable> =
        Monitor::new(Config::new(table, sole, 0.6, Mounting::aligned(0.0))).unwrap();
    run(&mut with_table, &mut |s| {
        let st = m.update(s);
        (st.state, st.utilization)
    });
    let mut with_exact = Vec::new();
    let mut m: Monitor<ExactLimit> = Monitor::new(Config::new(
        ExactLimit::new(sole.cast()),
        sole,
        0.6,
        Mounting::aligned(0.0),
    ))
    .unwrap();
    run(&mut with_exact, &mut |s| {
        let st = m.update(s);
        (st.state, st.utilization)
    });
    let slipping = State::Slipping(SlipKind::Rotational);
    for (i, ((st, ut), (se, ue))) in with_table.iter().zip(&with_exact).enumerate() {
        assert!(
            *ut as f64 >= exact * (1.0 - 1e-6) && *ut as f64 <= exact * 1.1,
            "sample {i}: table u {ut}, exact {exact}"
        );
        assert!(
            (*ue as f64 - exact).abs() < 1e-5 * exact,
            "sample {i}: {ue}"
        );
        // The table monitor is slipping whenever the exact-limit one is.
        if *se == slipping {
            assert_eq!(*st, slipping, "sample {i}");
        }
    }
    // Confirmed within the default 3 ms of evidence.
    assert_eq!(with_table[3].0, slipping, "{with_table:?}");
}

/// Circle 0.12 m, μ 0.6, a load between check points (clipped pressure) where
/// the table was 8.1e-5 (relative) below exact.
#[test]
fn the_load_between_check_points_is_not_below_exact() {
    let sole = Sole::circle(0.12).unwrap();
    let (fz, zmp, f, mz) = (
        420.28894f32,
        [0.099253304f32, -0.03703361],
        [-82.18642f32, -220.26422],
        -31.594547f32,
    );
    let table = tables::shipped_for(sole).unwrap();
    let mu_req = table.utilization(zmp, f, mz, fz).unwrap() as f64;
    let exact = Contact::new(
        sole.cast(),
        1.0,
        fz as f64,
        [zmp[0] as f64, zmp[1] as f64],
        PressureLaw::Clipped,
    )
    .unwrap()
    .utilization([f[0] as f64, f[1] as f64], mz as f64)
    .unwrap();
    assert!(
        mu_req >= exact * (1.0 - 1e-6),
        "table {mu_req}, exact {exact}"
    );
    assert!(mu_req <= exact * 1.01, "table {mu_req}, exact {exact}");
}
