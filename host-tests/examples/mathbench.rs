//! Why the table lookup keeps its own `fastmath::rsqrt` and `f32` interpolation instead of
//! `micromath` and `fixed`: accuracy against `f64`, set against the slack the shipped tables
//! are certified with, plus host timings. Results are recorded in `docs/fastmath.md`.
//!
//! ```sh
//! cargo run --release -p soleguard-host-tests --example mathbench
//! ```

use fixed::types::I16F16;
use micromath::F32Ext;
use soleguard::fastmath;
use soleguard::tables::{CIRCLE, CIRCLE_MAX_ERROR, RECT_PAPER, RECT_PAPER_MAX_ERROR};
use std::hint::black_box;
use std::time::Instant;

/// Every `step`-th bit pattern of a positive normal `f32`.
fn normals(step: u32) -> impl Iterator<Item = f32> {
    (f32::MIN_POSITIVE.to_bits()..f32::MAX.to_bits())
        .step_by(step as usize)
        .map(f32::from_bits)
}

/// Relative errors of `f` against the exact `1/√x` or `√x`: (max |err|, share of inputs whose
/// result is *low* by more than `slack`).
fn rel_errors(f: impl Fn(f32) -> f32, exact: impl Fn(f64) -> f64, slack: f64) -> (f64, f64) {
    let (mut worst, mut low, mut n) = (0.0f64, 0usize, 0usize);
    for x in normals(97) {
        let e = exact(x as f64);
        let rel = (f(x) as f64 - e) / e;
        worst = worst.max(rel.abs());
        low += (rel < -slack) as usize;
        n += 1;
    }
    (worst, low as f64 / n as f64)
}

fn ns_per_call(f: impl Fn(f32) -> f32) -> f64 {
    let xs: Vec<f32> = (0..4096).map(|i| 0.01 + i as f32 * 0.37).collect();
    let t = Instant::now();
    let mut acc = 0.0f32;
    for _ in 0..2000 {
        for &x in &xs {
            acc += f(black_box(x));
        }
    }
    black_box(acc);
    t.elapsed().as_secs_f64() * 1e9 / (2000.0 * xs.len() as f64)
}

/// Trilinear interpolation of 8 node values (raw `u16`, the tables' storage) at `t`, in `f32`.
fn lerp8_f32(v: &[u16; 8], t: [f32; 3]) -> f32 {
    let l = |a: f32, b: f32, t: f32| a + (b - a) * t;
    let f = |i: usize| v[i] as f32;
    let x0 = l(l(f(0), f(1), t[0]), l(f(2), f(3), t[0]), t[1]);
    let x1 = l(l(f(4), f(5), t[0]), l(f(6), f(7), t[0]), t[1]);
    l(x0, x1, t[2])
}

/// The same in `fixed::I16F16` (nodes as fractions `raw / 65536`, weights quantised to 2⁻¹⁶).
fn lerp8_fixed(v: &[u16; 8], t: [f32; 3]) -> f32 {
    let l = |a: I16F16, b: I16F16, t: I16F16| a + (b - a) * t;
    let f = |i: usize| I16F16::from_bits(v[i] as i32);
    let t = t.map(I16F16::from_num);
    let x0 = l(l(f(0), f(1), t[0]), l(f(2), f(3), t[0]), t[1]);
    let x1 = l(l(f(4), f(5), t[0]), l(f(6), f(7), t[0]), t[1]);
    l(x0, x1, t[2]).to_num::<f32>() * 65536.0
}

fn lerp8_f64(v: &[u16; 8], t: [f64; 3]) -> f64 {
    let l = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let f = |i: usize| v[i] as f64;
    let x0 = l(l(f(0), f(1), t[0]), l(f(2), f(3), t[0]), t[1]);
    let x1 = l(l(f(4), f(5), t[0]), l(f(6), f(7), t[0]), t[1]);
    l(x0, x1, t[2])
}

/// xorshift64*, seeded: uniform in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn main() {
    // The relative slack of the certified tables at u = 2 (their budgets' `u_max`): a norm
    // computed low by more than this can push u_table below u_exact at the tightest check point.
    // tables/REPORT.md: smallest u_table − u_exact at u = 2 over the check grid.
    let slack_circle = 0.00011 / 2.0;
    let slack_rect = 0.00137 / 2.0;
    println!(
        "certified slack at u = 2 (tables/REPORT.md): CIRCLE {slack_circle:.1e}, RECT_PAPER {slack_rect:.1e} relative"
    );
    println!(
        "budgets: CIRCLE max error {CIRCLE_MAX_ERROR}, RECT_PAPER {RECT_PAPER_MAX_ERROR} (at u = 2)"
    );

    println!("\n1/sqrt(x) and sqrt(x), every 97th normal f32 (22.0e6 inputs):");
    println!(
        "  routine                       max rel err  share low by > circle slack  ns/call (host)"
    );
    type Row = (&'static str, Box<dyn Fn(f32) -> f32>, bool);
    let rows: [Row; 5] = [
        (
            "fastmath::rsqrt (3 Newton)",
            Box::new(fastmath::rsqrt),
            true,
        ),
        ("micromath invsqrt", Box::new(|x: f32| x.invsqrt()), true),
        ("fastmath::sqrt", Box::new(fastmath::sqrt), false),
        ("micromath sqrt", Box::new(|x: f32| F32Ext::sqrt(x)), false),
        ("libm::sqrtf", Box::new(libm::sqrtf), false),
    ];
    for (name, f, inverse) in rows {
        let exact = move |x: f64| if inverse { 1.0 / x.sqrt() } else { x.sqrt() };
        let (worst, low) = rel_errors(&f, exact, slack_circle);
        let (_, low_rect) = rel_errors(&f, exact, slack_rect);
        println!(
            "  {name:<29} {worst:>11.2e}  {:>10.4} % (rect: {:.4} %)  {:>8.2}",
            100.0 * low,
            100.0 * low_rect,
            ns_per_call(&f)
        );
    }

    // The circle's ZMP fold rotates the load so the ZMP lies on +x: with fastmath that is one
    // rsqrt and a 2×2 rotation; micromath would take atan2 and sin/cos. Angle error of that.
    let (mut worst_angle, mut worst_unit) = (0.0f64, 0.0f64);
    let mut rng = Rng(0x5eed_1234_5678_9abc);
    for _ in 0..1_000_000 {
        let (x, y) = (
            (rng.next() * 2.0 - 1.0) as f32,
            (rng.next() * 2.0 - 1.0) as f32,
        );
        let a = (y as f64).atan2(x as f64);
        worst_angle =
            worst_angle.max(((F32Ext::atan2(y, x) as f64) - a).abs().min(
                (((F32Ext::atan2(y, x) as f64) - a).abs() - 2.0 * std::f64::consts::PI).abs(),
            ));
        // fastmath: the unit vector p/|p| directly.
        let inv = fastmath::rsqrt(x * x + y * y);
        let (c, s) = ((x * inv) as f64, (y * inv) as f64);
        let h = (x as f64).hypot(y as f64);
        worst_unit = worst_unit.max((c - x as f64 / h).abs().max((s - y as f64 / h).abs()));
    }
    println!("\ncircle fold, 1e6 random ZMP directions:");
    println!(
        "  micromath atan2: max angle error {worst_angle:.2e} rad (a {:.2e} m sideways shift of a ZMP at R = 0.12 m)",
        worst_angle * 0.12
    );
    println!("  fastmath rsqrt unit vector: max component error {worst_unit:.2e}");

    // Fixed point for the interpolation (the node storage already is fixed point: u16 + one
    // f32 scale per table).
    for (name, table, slack) in [
        ("CIRCLE", &CIRCLE, slack_circle),
        ("RECT_PAPER", &RECT_PAPER, slack_rect),
    ] {
        let vals = table.values;
        let (mut e32, mut efx, mut low_fx, mut n) = (0.0f64, 0.0f64, 0usize, 0usize);
        let mut cases = Vec::new();
        for k in 0..200_000 {
            let i = (rng.next() * (vals.len() - 8) as f64) as usize;
            let v: [u16; 8] = vals[i..i + 8].try_into().unwrap();
            let t = [rng.next(), rng.next(), rng.next()];
            let tf = t.map(|x| x as f32);
            let exact = lerp8_f64(&v, tf.map(|x| x as f64));
            let r32 = lerp8_f32(&v, tf) as f64;
            let rfx = lerp8_fixed(&v, tf) as f64;
            e32 = e32.max(((r32 - exact) / exact).abs());
            let rel = (rfx - exact) / exact;
            efx = efx.max(rel.abs());
            low_fx += (rel < -slack) as usize;
            n += 1;
            if k < 4096 {
                cases.push((v, tf));
            }
        }
        let time = |f: &dyn Fn(&[u16; 8], [f32; 3]) -> f32| {
            let t0 = Instant::now();
            let mut acc = 0.0f32;
            for _ in 0..500 {
                for (v, t) in &cases {
                    acc += f(black_box(v), black_box(*t));
                }
            }
            black_box(acc);
            t0.elapsed().as_secs_f64() * 1e9 / (500.0 * cases.len() as f64)
        };
        println!(
            "\ntrilinear interpolation of 8 consecutive {name} node values, 2e5 random points:"
        );
        println!(
            "  f32:           max rel err {e32:.2e}   {:.2} ns/call (host)",
            time(&lerp8_f32)
        );
        println!(
            "  fixed I16F16:  max rel err {efx:.2e}   {:.2} ns/call (host); low by more than the certified slack at {:.3} % of points",
            time(&lerp8_fixed),
            100.0 * low_fx as f64 / n as f64
        );
    }
}
