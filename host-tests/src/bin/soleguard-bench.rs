//! `soleguard-bench`: host timing of one exact-model `limits` call (and of `utilization` and
//! `friction_at_cor`), median over many calls. Run in release: `cargo run --release --bin
//! soleguard-bench`. Loads are the paper's (Fz = 176.4 N, μ = 0.6); tangential forces sweep
//! 0–95 % of μ Fz in all directions.
#![forbid(unsafe_code)]

use soleguard::{Contact, PressureLaw, Sole, Spin};
use std::hint::black_box;
use std::time::Instant;

/// Median, 10th and 90th percentile (ns) of `f` over `rounds` passes of the inputs.
fn time<T: Copy>(inputs: &[T], rounds: usize, mut f: impl FnMut(T)) -> [f64; 3] {
    for &x in inputs {
        f(x); // warm-up
    }
    let mut ns = Vec::with_capacity(inputs.len() * rounds);
    for _ in 0..rounds {
        for &x in inputs {
            let t = Instant::now();
            f(black_box(x));
            ns.push(t.elapsed().as_nanos() as f64);
        }
    }
    ns.sort_by(f64::total_cmp);
    let at = |q: f64| ns[((ns.len() - 1) as f64 * q) as usize];
    [at(0.5), at(0.1), at(0.9)]
}

fn main() {
    let (mu, fz) = (0.6, 176.4);
    let forces: Vec<[f64; 2]> = (0..64)
        .map(|k| {
            let frac = 0.95 * (k % 16) as f64 / 15.0;
            let ang = 2.399_963 * k as f64; // golden angle: spread over the circle
            [frac * mu * fz * ang.cos(), frac * mu * fz * ang.sin()]
        })
        .collect();
    let cases = [
        (
            "rect 0.104x0.0708 linear ",
            Sole::rectangle(0.104, 0.0708),
            [0.01, -0.005],
            PressureLaw::Linear,
        ),
        (
            "rect 0.104x0.0708 clipped",
            Sole::rectangle(0.104, 0.0708),
            [0.08, 0.05],
            PressureLaw::Clipped,
        ),
        (
            "circle 0.12 linear       ",
            Sole::circle(0.12),
            [-0.02, 0.01],
            PressureLaw::Linear,
        ),
        (
            "circle 0.12 clipped      ",
            Sole::circle(0.12),
            [0.05, -0.09],
            PressureLaw::Clipped,
        ),
    ];
    println!(
        "soleguard-bench: exact model on host, ns per call (median [p10, p90]), {} inputs",
        forces.len()
    );
    for (name, sole, zmp, law) in cases {
        let contact = Contact::new(sole.expect("sole"), mu, fz, zmp, law).expect("contact");
        let lim = time(&forces, 20, |f| {
            black_box(contact.limits(f).ok());
        });
        let util = time(&forces, 20, |f| {
            black_box(contact.utilization(f, 0.5).ok());
        });
        let cor = time(&forces, 20, |f| {
            black_box(contact.friction_at_cor([f[0] * 1e-3, f[1] * 1e-3], Spin::Ccw));
        });
        println!(
            "{name}: limits {:>8.0} [{:.0}, {:.0}]  utilization {:>8.0} [{:.0}, {:.0}]  friction_at_cor {:>7.0} [{:.0}, {:.0}]",
            lim[0], lim[1], lim[2], util[0], util[1], util[2], cor[0], cor[1], cor[2]
        );
    }
}
