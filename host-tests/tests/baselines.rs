//! Side-by-side: how often soleguard's shipped tables, the contact wrench cone (Caron et al. 2015) and the ellipsoid limit
//! surface (Howe & Cutkosky 1996) call a load "safe" that the exact model (distributed pressure,
//! clipped law, Sect. 2.3–2.4) says slips, and the reverse, on a fixed seeded set of loads.
//! Prints the table that README "Baselines" quotes:
//! `cargo test --release -p soleguard-host-tests --test baselines -- --nocapture`.

use soleguard::model::sole::Sole;
use soleguard::{Contact, PressureLaw};
use soleguard_host_tests::baselines::{contact_wrench_cone, ellipsoid_utilization, mz_max_centred};

/// SplitMix64, seeded: the same loads every run.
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

/// One tangential load on a sole.
struct Load {
    fz: f64,
    zmp: [f64; 2],
    f: [f64; 2],
    mz: f64,
}

/// Loads around the limit surface: ZMP uniform over 90 % of the sole (by size), force up to
/// 1.1 μFz in a random direction, yaw moment about the ZMP up to ±1.2 of the centred capacity.
fn loads(rng: &mut Rng, sole: &Sole<f64>, mu: f64, n: usize) -> Vec<Load> {
    let (a, b) = match *sole {
        Sole::Rectangle { l, w } => (l, w),
        Sole::Circle { r } => (r, r),
        Sole::Polygon(_) => (sole.lever_arm(), sole.lever_arm()),
    };
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let zmp = [rng.range(-0.9 * a, 0.9 * a), rng.range(-0.9 * b, 0.9 * b)];
        if sole.normalized_tip_margin(zmp) < 0.1 {
            continue;
        }
        let fz = rng.range(50.0, 300.0);
        let (mag, dir) = (
            rng.range(0.0, 1.1) * mu * fz,
            rng.range(0.0, std::f64::consts::TAU),
        );
        let f = [mag * dir.cos(), mag * dir.sin()];
        let mz_zmp = rng.range(-1.2, 1.2) * mz_max_centred(sole, mu, fz);
        let mz = mz_zmp + zmp[0] * f[1] - zmp[1] * f[0];
        out.push(Load { fz, zmp, f, mz });
    }
    out
}

/// Confusion counts of a baseline against the exact model.
#[derive(Default)]
struct Tally {
    n: usize,
    exact_slips: usize,
    missed: usize,      // baseline safe, exact slips
    false_alarm: usize, // baseline slips, exact safe
}

impl Tally {
    fn add(&mut self, exact_safe: bool, baseline_safe: bool) {
        self.n += 1;
        self.exact_slips += !exact_safe as usize;
        self.missed += (baseline_safe && !exact_safe) as usize;
        self.false_alarm += (!baseline_safe && exact_safe) as usize;
    }
    fn row(&self, name: &str) -> String {
        let pct = |k: usize, of: usize| 100.0 * k as f64 / of.max(1) as f64;
        format!(
            "| {name} | {} | {:.1} % ({} of {} exact slips) | {:.1} % ({} of {} exact safe) |",
            self.n,
            pct(self.missed, self.exact_slips),
            self.missed,
            self.exact_slips,
            pct(self.false_alarm, self.n - self.exact_slips),
            self.false_alarm,
            self.n - self.exact_slips,
        )
    }
}

const MU: f64 = 0.6;
const N: usize = 4000;

#[test]
fn baselines_against_the_exact_model() {
    let rect = Sole::rectangle(0.104, 0.0708).unwrap();
    let circle = Sole::circle(0.12).unwrap();
    let mut rng = Rng(0x0ba5_e11e_5eed_0004);
    let mut rows = Vec::new();
    for (name, sole) in [
        ("rectangle 0.208 × 0.1416 m", rect),
        ("circle R 0.12 m", circle),
    ] {
        let (mut ell, mut ell_zmp, mut cwc_inner, mut cwc_outer, mut table): (
            Tally,
            Tally,
            Tally,
            Tally,
            Tally,
        ) = Default::default();
        let limit = soleguard::tables::shipped_for(sole).expect("a shipped table");
        for load in loads(&mut rng, &sole, MU, N) {
            let contact = Contact::new(sole, MU, load.fz, load.zmp, PressureLaw::Clipped)
                .expect("ZMP inside the sole");
            let u = contact.utilization(load.f, load.mz).expect("finite load");
            let exact_safe = u <= 1.0;
            let e = ellipsoid_utilization(&sole, MU, load.fz, load.zmp, load.f, load.mz);
            ell.add(exact_safe, e <= 1.0);
            // The same ellipsoid with the exact pure-spin capacity at this ZMP instead of the
            // centred closed form: what is left is the ellipsoid's shape error alone.
            let spin_cap = contact.limits([0.0, 0.0]).expect("zero force").mz_max;
            let mz_zmp = load.mz - (load.zmp[0] * load.f[1] - load.zmp[1] * load.f[0]);
            let e_zmp = (load.f[0].hypot(load.f[1]) / (MU * load.fz)).hypot(mz_zmp / spin_cap);
            ell_zmp.add(exact_safe, e_zmp <= 1.0);
            // What the monitor uses: the shipped table (f32, at μ = 1, so u = μ_required / μ).
            let mu_req = limit
                .utilization(
                    load.zmp.map(|x| x as f32),
                    load.f.map(|x| x as f32),
                    load.mz as f32,
                    load.fz as f32,
                )
                .expect("ZMP inside the table's range");
            table.add(exact_safe, mu_req as f64 / MU <= 1.0);
            // The cone's wrench about o: τx = py fz, τy = -px fz, τz = Mz (sole axes).
            let force = [load.f[0], load.f[1], load.fz];
            let tau = [load.zmp[1] * load.fz, -load.zmp[0] * load.fz, load.mz];
            if let Some(safe) =
                contact_wrench_cone(&sole, MU / std::f64::consts::SQRT_2, force, tau)
            {
                cwc_inner.add(exact_safe, safe);
            }
            if let Some(safe) = contact_wrench_cone(&sole, MU, force, tau) {
                cwc_outer.add(exact_safe, safe);
            }
        }
        rows.push(table.row(&format!("{name}: soleguard tables (monitor)")));
        rows.push(ell.row(&format!("{name}: ellipsoid, centred Mz_max")));
        rows.push(ell_zmp.row(&format!(
            "{name}: ellipsoid, exact spin capacity at the ZMP"
        )));
        if cwc_inner.n > 0 {
            rows.push(cwc_inner.row(&format!("{name}: CWC, pyramids μ/√2")));
            rows.push(cwc_outer.row(&format!("{name}: CWC, pyramids μ")));
        }
        // The set straddles the limit surface: both classes are well populated.
        assert!(ell.exact_slips > N / 5 && ell.exact_slips < 4 * N / 5);
    }
    println!("| baseline | loads | says safe, exact slips | says slips, exact safe |");
    println!("|---|---|---|---|");
    for r in &rows {
        println!("{r}");
    }
}

/// The facts behind the table, each checkable on its own: where the baselines agree with the
/// exact model exactly, and the cone's larger yaw capacity (docs/model.md).
#[test]
fn where_the_baselines_are_exact_and_where_not() {
    let rect = Sole::rectangle(0.104, 0.0708).unwrap();
    let (fz, mu) = (176.4, MU);
    let c = Contact::new(rect, mu, fz, [0.0, 0.0], PressureLaw::Clipped).unwrap();
    let mz_max = mz_max_centred(&rect, mu, fz);
    // Pure spin at the centre: exact and ellipsoid both put the limit at the closed form.
    let u = c.utilization([0.0, 0.0], mz_max).unwrap();
    assert!(
        (u - 1.0).abs() < 1e-6,
        "exact u at the closed-form Mz_max: {u}"
    );
    // Pure translation: both at |F| = μFz.
    let u = c.utilization([mu * fz, 0.0], 0.0).unwrap();
    assert!((u - 1.0).abs() < 1e-6, "exact u at pure translation: {u}");
    // The cone (μ pyramids) resists a pure yaw moment of μ(X+Y)Fz at the centre: more than the
    // distributed-pressure limit, so it misses rotational slips.
    let cone_cap = mu * (0.104 + 0.0708) * fz;
    assert!(cone_cap > 1.2 * mz_max, "cone {cone_cap} vs exact {mz_max}");
    let between = 0.5 * (cone_cap + mz_max);
    assert_eq!(
        contact_wrench_cone(&rect, mu, [0.0, 0.0, fz], [0.0, 0.0, between]),
        Some(true)
    );
    assert!(c.utilization([0.0, 0.0], between).unwrap() > 1.0);
}
