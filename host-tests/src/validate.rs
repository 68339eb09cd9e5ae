//! The tables' guarantee between check points, measured: random loads on the whole sole (rim
//! band included) through the firmware's lookup ([`LimitTable`]), against the exact model at
//! the very `f32` inputs the lookup received.
//!
//! Two kinds of load, both with the ZMP drawn half uniformly over the sole's area and half
//! uniformly in the rim band (95 % of the way to the edge up to the f32 just below it), `Fz`
//! log-uniform in [10, 5000] N, and a magnitude `m` uniform in [0.05, 3]:
//! - **surface loads**: a random centre of rotation (any distance, both spins) or a pure
//!   translation gives a point of the exact limit surface (`u_exact = 1`), scaled by `m`:
//!   `u_exact = m` without solving, so millions of loads are cheap;
//! - **direction loads**: a direction uniform on the sphere of `(F/(μFz), τ/(μFz L σ0))`, scaled
//!   by `m`, with `u_exact` solved by the model (slower, fewer).
//!
//! A load is *below exact* when `u_table < u_exact (1 − slack)`, `slack` = [`SLACK`].

use soleguard::limit_table::outline::{gauge, ring_edges};
use soleguard::model::contact::{Contact, PressureLaw, Spin};
use soleguard::{LimitTable, Sole};

/// Relative slack for rounding in the comparison `u_table ≥ u_exact (1 − SLACK)`.
pub const SLACK: f64 = 1e-6;

/// A small deterministic generator (SplitMix64).
#[derive(Clone, Copy, Debug)]
pub struct Rng(pub u64);

impl Rng {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in `[a, b)`.
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }
}

/// Which kind of random load ([module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoadKind {
    /// A scaled point of the exact limit surface.
    Surface,
    /// A scaled uniformly random direction, `u_exact` solved.
    Direction,
}

/// The worst load seen.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WorstLoad {
    /// `(u_table − u_exact) / u_exact`.
    pub relative: f64,
    /// ZMP (m).
    pub zmp: [f32; 2],
    /// `(fx, fy)` (N), `mz` about the sole centre (N·m), `fz` (N).
    pub load: [f32; 4],
    /// `u_exact`.
    pub u_exact: f64,
}

/// What a validation run measured for one table and one load kind.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Validation {
    /// Loads checked.
    pub loads: u64,
    /// Of them with the ZMP 95 % or more of the way to the edge.
    pub rim_loads: u64,
    /// Loads with `u_table < u_exact (1 − SLACK)`.
    pub below_exact: u64,
    /// Loads the table did not answer (must be 0: every ZMP is strictly inside).
    pub unanswered: u64,
    /// Loads the exact model could not judge (a ZMP within rounding of the edge in `f64`, or
    /// an `f32` overflow of the wrench): not a table miss, counted apart.
    pub model_unanswered: u64,
    /// Surface loads whose table answer was below `m`, re-judged against the exact
    /// utilization of the f32-rounded wrench (solved).
    pub resolved: u64,
    /// Smallest relative error `(u_table − u_exact)/u_exact`.
    pub min: WorstLoad,
    /// Largest relative error with the ZMP up to 95 % of the way to the edge.
    pub max_inner: f64,
    /// Largest relative error with the ZMP from 95 % to 99.5 % of the way to the edge.
    pub max_band: f64,
    /// Largest relative error from 99.5 % to 99.95 % (the rim parts' last cells).
    pub max_sliver: f64,
    /// Loads with the ZMP beyond 99.95 %, judged by the conservative rim bound alone (its
    /// over-report grows without bound towards the rim and is not summarised).
    pub rim_bound_loads: u64,
}

impl Validation {
    /// No loads yet (the smallest error `+∞`).
    fn empty() -> Self {
        Validation {
            min: WorstLoad {
                relative: f64::INFINITY,
                ..WorstLoad::default()
            },
            ..Validation::default()
        }
    }

    fn merge(&mut self, o: &Validation) {
        self.loads += o.loads;
        self.rim_loads += o.rim_loads;
        self.below_exact += o.below_exact;
        self.unanswered += o.unanswered;
        self.model_unanswered += o.model_unanswered;
        self.resolved += o.resolved;
        if o.min.relative < self.min.relative {
            self.min = o.min;
        }
        self.max_inner = self.max_inner.max(o.max_inner);
        self.max_band = self.max_band.max(o.max_band);
        self.max_sliver = self.max_sliver.max(o.max_sliver);
        self.rim_bound_loads += o.rim_bound_loads;
    }
}

/// How far to the edge a ZMP is: rectangle the larger of `|px|/l`, `|py|/w`; circle `|p|/R`;
/// polygon its gauge (the fraction of the way from the origin to the edge along the ray through
/// the ZMP, the coordinate its table reaches 95 % and 99.95 % of).
fn edge_fraction(sole: Sole, z: [f64; 2]) -> f64 {
    match sole {
        Sole::Rectangle { l, w } => (z[0].abs() / l).max(z[1].abs() / w),
        Sole::Circle { r } => libm::hypot(z[0], z[1]) / r,
        Sole::Polygon(ref p) => gauge(ring_edges(p.vertices().iter().copied()), z),
    }
}

/// A random f32 ZMP strictly inside `sole`: uniform over the area, or (`rim`) in the band from
/// 95 % of the way to the edge to the last f32 before it.
fn random_zmp(sole: Sole, rng: &mut Rng, rim: bool) -> [f32; 2] {
    loop {
        let z = match (sole, rim) {
            (Sole::Circle { r }, false) => {
                let (rho, th) = (r * rng.unit().sqrt(), rng.range(0.0, std::f64::consts::TAU));
                [rho * th.cos(), rho * th.sin()]
            }
            (Sole::Circle { r }, true) => {
                let th = rng.range(0.0, std::f64::consts::TAU);
                let rho = r * (1.0 - 0.05 * rng.unit().powi(3));
                [rho * th.cos(), rho * th.sin()]
            }
            (Sole::Rectangle { l, w }, false) => [rng.range(-l, l), rng.range(-w, w)],
            (Sole::Rectangle { l, w }, true) => {
                // One coordinate in the band (denser towards the edge), the other anywhere.
                let f = 1.0 - 0.05 * rng.unit().powi(3);
                let s = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
                if rng.unit() < 0.5 {
                    [s * f * l, rng.range(-w, w)]
                } else {
                    [rng.range(-l, l), s * f * w]
                }
            }
            (Sole::Polygon(ref p), rim) => {
                // A point of a random edge, pulled towards the origin (inside: the polygon is
                // star-shaped about it): uniform fraction, or the rim band.
                let v = p.vertices();
                let i = ((rng.unit() * v.len() as f64) as usize).min(v.len() - 1);
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                let t = rng.unit();
                let e = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                let f = if rim {
                    1.0 - 0.05 * rng.unit().powi(3)
                } else {
                    rng.unit().sqrt()
                };
                [f * e[0], f * e[1]]
            }
        };
        let zf = [z[0] as f32, z[1] as f32];
        if sole.contains([zf[0] as f64, zf[1] as f64])
            && edge_fraction(sole, [zf[0] as f64, zf[1] as f64]) < 1.0
        {
            return zf;
        }
    }
}

/// Checks `n` random loads of `kind` against `table` bound to `sole`, on `threads` threads,
/// from `seed`.
pub fn validate(
    table: &LimitTable<'_>,
    sole: Sole,
    kind: LoadKind,
    n: u64,
    threads: usize,
    seed: u64,
) -> Validation {
    let threads = threads.max(1);
    let mut total = Validation::empty();
    let parts: Vec<Validation> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|k| {
                let share = n / threads as u64 + u64::from((k as u64) < n % threads as u64);
                s.spawn(move || run(table, sole, kind, share, seed ^ (k as u64 + 1) << 32))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for p in &parts {
        total.merge(p);
    }
    total
}

fn run(table: &LimitTable<'_>, sole: Sole, kind: LoadKind, n: u64, seed: u64) -> Validation {
    let mut rng = Rng(seed);
    let mut v = Validation::empty();
    let lever = sole.lever_arm();
    for i in 0..n {
        let zf = random_zmp(sole, &mut rng, i % 2 == 1);
        let zmp = [zf[0] as f64, zf[1] as f64];
        let fz = (rng.range(10f64.ln(), 5000f64.ln()).exp() as f32) as f64;
        let m = rng.range(0.05, 3.0);
        let frac = edge_fraction(sole, zmp);
        v.loads += 1;
        if frac >= 0.95 {
            v.rim_loads += 1;
        }
        let Ok(contact) = Contact::new(sole, 1.0, fz, zmp, PressureLaw::Clipped) else {
            v.model_unanswered += 1;
            continue;
        };
        // The load in N, N·m, rounded to what the f32 lookup receives.
        let (w, exact_of_rounded): ([f64; 3], Option<f64>) = match kind {
            LoadKind::Surface => {
                let w = if rng.unit() < 0.05 {
                    let th = rng.range(0.0, std::f64::consts::TAU);
                    contact
                        .translation([th.cos(), th.sin()])
                        .map(|t| [t.fx, t.fy, t.mz])
                        .unwrap_or([f64::NAN; 3])
                } else {
                    // CoR at any distance: ρ = L tan(πt/2), t uniform.
                    let rho = lever * (std::f64::consts::FRAC_PI_2 * rng.unit()).tan();
                    let th = rng.range(0.0, std::f64::consts::TAU);
                    let cor = [zmp[0] + rho * th.cos(), zmp[1] + rho * th.sin()];
                    let spin = if rng.unit() < 0.5 {
                        Spin::Ccw
                    } else {
                        Spin::Cw
                    };
                    let c = contact.friction_at_cor(cor, spin);
                    [c.fx, c.fy, c.mz]
                };
                ([w[0] * m, w[1] * m, w[2] * m], None)
            }
            LoadKind::Direction => {
                // Uniform on the sphere of (F/Fz, τ/(Fz L σ0)), σ0 the centre's rotation limit.
                let (a, b) = (rng.range(-1.0, 1.0), rng.range(0.0, std::f64::consts::TAU));
                let s = (1.0 - a * a).sqrt();
                let q = [s * b.cos(), s * b.sin(), a];
                let sigma0 = 0.5;
                let tau = q[2] * sigma0 * fz * lever;
                let (fx, fy) = (q[0] * fz, q[1] * fz);
                let mz = tau + zmp[0] * fy - zmp[1] * fx;
                let w = [fx * m, fy * m, mz * m];
                let wr = [w[0] as f32 as f64, w[1] as f32 as f64, w[2] as f32 as f64];
                (w, contact.utilization([wr[0], wr[1]], wr[2]).ok())
            }
        };
        let wf = [w[0] as f32, w[1] as f32, w[2] as f32];
        if !wf.iter().all(|x| x.is_finite()) {
            v.model_unanswered += 1;
            continue;
        }
        let u_exact = match kind {
            // `u_exact = m` for the f64 wrench; where the table is below it, the f32 rounding of
            // the wrench may be why (near the rim `τ` is a small difference of large moments):
            // then the exact utilization of the rounded wrench itself is the reference.
            LoadKind::Surface => {
                let wr = [wf[0] as f64, wf[1] as f64, wf[2] as f64];
                match table.utilization(zf, [wf[0], wf[1]], wf[2], fz as f32) {
                    Some(ut) if (ut as f64) < m * (1.0 - SLACK) => {
                        v.resolved += 1;
                        match contact.utilization([wr[0], wr[1]], wr[2]) {
                            Ok(u) if u.is_finite() && u > 0.0 => u,
                            _ => {
                                v.model_unanswered += 1;
                                continue;
                            }
                        }
                    }
                    _ => m,
                }
            }
            LoadKind::Direction => match exact_of_rounded {
                Some(u) if u.is_finite() && u > 0.0 => u,
                _ => {
                    v.model_unanswered += 1;
                    continue;
                }
            },
        };
        let Some(u_table) = table.utilization(zf, [wf[0], wf[1]], wf[2], fz as f32) else {
            v.unanswered += 1;
            continue;
        };
        let rel = (u_table as f64 - u_exact) / u_exact;
        if rel < -SLACK {
            v.below_exact += 1;
        }
        if rel < v.min.relative {
            v.min = WorstLoad {
                relative: rel,
                zmp: zf,
                load: [wf[0], wf[1], wf[2], fz as f32],
                u_exact,
            };
        }
        let slot = if frac < 0.95 {
            &mut v.max_inner
        } else if frac < 0.995 {
            &mut v.max_band
        } else if frac < 0.9995 {
            &mut v.max_sliver
        } else {
            v.rim_bound_loads += 1;
            continue;
        };
        *slot = slot.max(rel);
    }
    v
}
