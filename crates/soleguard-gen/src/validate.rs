//! Random-load validation of a finished table against its model, and the build loop that
//! holds every table to it: a table whose lookup is below the model at any random load is
//! rebuilt with a larger guard band (a bounded number of times) or refused, never used.
//!
//! The loads, in the reference sole's units (`μ = 1`, `Fz = 1`, lengths in `L`), seeded: the
//! ZMP is `g b`, `b` a random point of the sole's boundary (a polygon: a random edge, uniform
//! along it; a rectangle: uniform along the perimeter; a circle: a uniform angle) and `g` the
//! fraction of the way to the edge: in turn uniform over the area (`g = √U`, 2 of 5 loads),
//! the origin's neighbourhood (`g` uniform in `[0, ORIGIN_BAND)`, 1 of 5) and the rim band (`g
//! = 1 − 0.05 U³`, out to the last `f32` before the edge, 2 of 5). The wrench is a point of
//! the model's limit surface (a random centre of rotation at any distance, `ρ = tan(πU/2)`,
//! either spin; 1 in 20 a pure translation) scaled by a magnitude `m` uniform in `[0.05, 3)`,
//! so `u_exact = m`; where the lookup of the `f32`-rounded wrench is below `m`, the exact
//! utilization of that rounded wrench is solved and is the reference. One load in 5 (and every
//! load of a model without forward points) is instead a uniformly random direction of
//! `(F, τ/σ)`, `σ` the pure-rotation limit at the ZMP, scaled by `m`, its `u_exact` solved.
//! A load is *below exact* when `u_table < u_exact (1 − SLACK)`.

use super::surface::{LimitSurface, LoadedSurface};
use super::table::{Table, TableShape};

/// Relative slack for rounding: a load is below exact when `u_table < u_exact (1 − SLACK)`.
pub const SLACK: f64 = 1e-6;

/// The origin's neighbourhood of the random loads: ZMPs up to this fraction of the way to the
/// edge (5.4 mm on a sole whose farthest vertex is 0.18 m from the origin).
pub const ORIGIN_BAND: f64 = 0.03;

/// Random loads every table gets before it is used ([`build_validated`] in `build.rs` and the
/// host tools' run-time tables).
pub const BUILD_LOADS: u64 = 20_000;

/// The seed of the loads of [`BUILD_LOADS`].
pub const BUILD_SEED: u64 = 20_261_222;

/// Builds a table this many times at most: once. A table is conservative by construction
/// (`docs/guarantees.md`), so a load below exact is a failed premise, not a margin to widen, and
/// the table is refused with the load named.
pub const MAX_ATTEMPTS: u32 = 1;

/// xorshift64*: a small deterministic generator, the same sequence on every machine.
#[derive(Clone, Copy, Debug)]
pub struct XorShift(u64);

impl XorShift {
    /// The generator for `seed` (any value; 0 is remapped).
    pub fn new(seed: u64) -> Self {
        let s = seed ^ 0x9e37_79b9_7f4a_7c15;
        XorShift(if s == 0 { 0x2545_f491_4f6c_dd1d } else { s })
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_f491_4f6c_dd1d)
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

/// Where on the sole a random load's ZMP was drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Region {
    /// Uniform over the area.
    #[default]
    Area,
    /// Within [`ORIGIN_BAND`] of the way to the edge.
    Origin,
    /// From 95 % of the way to the edge to the edge.
    Rim,
}

/// One random load and what the table and the model said (reference-sole units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Load {
    /// ZMP as the lookup takes it (table axes: rectangle `(px/l, py/w)`, else `p/L`).
    pub zmp: [f32; 2],
    /// Force `(fx, fy)` (units of `μ Fz`).
    pub force: [f32; 2],
    /// Moment about the sole centre (units of `μ Fz L`).
    pub mz: f32,
    /// Fraction of the way from the origin to the edge along the ray through the ZMP.
    pub edge_fraction: f64,
    /// Where the ZMP was drawn.
    pub region: Region,
    /// The table's utilization (NaN if it gave none).
    pub u_table: f64,
    /// The model's utilization.
    pub u_exact: f64,
    /// `(u_table − u_exact) / u_exact`.
    pub relative: f64,
}

/// What a validation run measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report {
    /// Loads drawn.
    pub loads: u64,
    /// Of them near the origin ([`Region::Origin`]).
    pub origin_loads: u64,
    /// Of them in the rim band ([`Region::Rim`]).
    pub rim_loads: u64,
    /// Loads with `u_table < u_exact (1 − SLACK)`.
    pub below: u64,
    /// Loads the table gave no answer for (the ZMP is strictly inside: a failure too).
    pub unanswered: u64,
    /// Loads the model could not judge (a ZMP within `f64` rounding of the edge): not judged.
    pub model_unanswered: u64,
    /// The load with the smallest relative error.
    pub worst: Load,
    /// Largest relative error (over-report) with the ZMP up to 95 % of the way to the edge.
    pub max_inner: f64,
}

impl Report {
    /// No load yet.
    pub const EMPTY: Report = Report {
        loads: 0,
        origin_loads: 0,
        rim_loads: 0,
        below: 0,
        unanswered: 0,
        model_unanswered: 0,
        worst: Load {
            zmp: [0.0; 2],
            force: [0.0; 2],
            mz: 0.0,
            edge_fraction: 0.0,
            region: Region::Area,
            u_table: f64::NAN,
            u_exact: f64::NAN,
            relative: f64::INFINITY,
        },
        max_inner: f64::NEG_INFINITY,
    };

    /// `true` iff no load was below exact or unanswered.
    pub fn passed(&self) -> bool {
        self.below == 0 && self.unanswered == 0
    }

    /// Adds `o`'s counts and extremes to this report.
    pub fn merge(&mut self, o: &Report) {
        self.loads += o.loads;
        self.origin_loads += o.origin_loads;
        self.rim_loads += o.rim_loads;
        self.below += o.below;
        self.unanswered += o.unanswered;
        self.model_unanswered += o.model_unanswered;
        // An unanswered load (NaN relative) is the worst of all.
        if o.worst.relative < self.worst.relative
            || (o.worst.relative.is_nan() && !self.worst.relative.is_nan())
        {
            self.worst = o.worst;
        }
        self.max_inner = self.max_inner.max(o.max_inner);
    }
}

/// Batches the loads are split into (each its own seed), so that a run is the same on any
/// number of threads.
pub const BATCHES: usize = 64;

/// Checks `loads` seeded random loads ([module docs](self)) of `table` (its rim parts and rim
/// bound included) against `model` (the table's reference sole), spread over `runner`.
pub fn validate<S: LimitSurface, R: super::builder::Runner>(
    table: &Table,
    model: &S,
    loads: u64,
    seed: u64,
    runner: &R,
) -> Report {
    let mut parts = [Report::EMPTY; BATCHES];
    let _ = runner.chunks(&mut parts, 1, &|b, out: &mut [Report]| {
        let n = loads / BATCHES as u64 + u64::from((b as u64) < loads % BATCHES as u64);
        let seed = seed ^ ((b as u64 + 1).wrapping_mul(0xd1b5_4a32_d192_ed03));
        if let Some(o) = out.first_mut() {
            *o = run(table, model, n, seed);
        }
        Ok::<(), ()>(())
    });
    let mut total = Report::EMPTY;
    for p in &parts {
        total.merge(p);
    }
    total
}

/// A random boundary point of `table`'s reference sole (lengths in `L`).
fn boundary_point(table: &Table, rng: &mut XorShift) -> [f64; 2] {
    match table.shape {
        TableShape::Circle => {
            let th = rng.range(0.0, core::f64::consts::TAU);
            [libm::cos(th), libm::sin(th)]
        }
        TableShape::Rectangle { aspect } => {
            let w = aspect as f64;
            // Uniform along the perimeter: a side by its length.
            let s = rng.range(0.0, 2.0 + 2.0 * w);
            let sign = if rng.unit() < 0.5 { -1.0 } else { 1.0 };
            if s < 2.0 {
                [s - 1.0, sign * w]
            } else {
                [sign, s - 2.0 - w]
            }
        }
        TableShape::Polygon { .. } => {
            let v = table.outline.vertices;
            let n = v.len().max(1);
            let i = ((rng.unit() * n as f64) as usize).min(n - 1);
            let (Some(a), Some(b)) = (v.get(i), v.get((i + 1) % n)) else {
                return [f64::NAN; 2];
            };
            let f = rng.unit();
            let (a, b) = (a.map(f64::from), b.map(f64::from));
            [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
        }
    }
}

/// The lookup's ZMP (table axes) of reference-sole ZMP `p`, and back.
fn table_axes(table: &Table, p: [f64; 2]) -> [f32; 2] {
    match table.shape {
        TableShape::Rectangle { aspect } => [p[0] as f32, (p[1] / aspect as f64) as f32],
        TableShape::Circle | TableShape::Polygon { .. } => [p[0] as f32, p[1] as f32],
    }
}

fn reference_zmp(table: &Table, z: [f32; 2]) -> [f64; 2] {
    match table.shape {
        TableShape::Rectangle { aspect } => [z[0] as f64, aspect as f64 * z[1] as f64],
        TableShape::Circle | TableShape::Polygon { .. } => [z[0] as f64, z[1] as f64],
    }
}

fn run<S: LimitSurface>(table: &Table, model: &S, n: u64, seed: u64) -> Report {
    let mut rng = XorShift::new(seed);
    let mut r = Report::EMPTY;
    // Draws until `n` loads are counted: a draw whose `f32` ZMP rounded onto the edge is not a
    // load (below), and is replaced; the cap only guards against a table no draw is inside.
    let mut i = 0u64;
    while r.loads < n && i < 4 * n + 64 {
        i += 1;
        let region = match (i - 1) % 5 {
            0 | 1 => Region::Area,
            2 => Region::Origin,
            _ => Region::Rim,
        };
        let b = boundary_point(table, &mut rng);
        let g = match region {
            Region::Area => libm::sqrt(rng.unit()),
            Region::Origin => ORIGIN_BAND * rng.unit(),
            Region::Rim => 1.0 - 0.05 * rng.unit() * rng.unit() * rng.unit(),
        };
        let z = table_axes(table, [g * b[0], g * b[1]]);
        let m = rng.range(0.05, 3.0);
        let (kind, pick, spin, th, rho) = (
            rng.unit(),
            rng.unit(),
            rng.unit(),
            rng.range(0.0, core::f64::consts::TAU),
            libm::tan(core::f64::consts::FRAC_PI_2 * rng.unit()),
        );
        // A ZMP the f32 rounding put on or past the edge is not a load the table must answer.
        let folded = table.fold(z, [0.0, 0.0], 0.0);
        let below_one = folded.zmp[0] < 1.0 && (!table.rim_axes()[1] || folded.zmp[1] < 1.0);
        if !table.strictly_inside(folded.zmp) || !below_one {
            continue;
        }
        r.loads += 1;
        match region {
            Region::Origin => r.origin_loads += 1,
            Region::Rim => r.rim_loads += 1,
            Region::Area => {}
        }
        let p = reference_zmp(table, z);
        let Some(loaded) = model.load(p) else {
            r.model_unanswered += 1;
            continue;
        };
        let (dir, c) = (libm::sin(th), libm::cos(th));
        let surface = if kind < 0.8 {
            if pick < 0.05 {
                loaded.surface_point([c, dir], true, true)
            } else {
                let cor = [p[0] + rho * c, p[1] + rho * dir];
                loaded.surface_point(cor, spin < 0.5, false)
            }
        } else {
            None
        };
        let (w, known) = match surface {
            Some(w) => ([w[0] * m, w[1] * m, w[2] * m], true),
            None => {
                // Uniform on the sphere of (F, τ/σ): `pick` the height, `th` the azimuth.
                let Some(sigma) = loaded
                    .rotation_moment()
                    .filter(|s| s.is_finite() && *s > 0.0)
                else {
                    r.model_unanswered += 1;
                    continue;
                };
                let a = 2.0 * pick - 1.0;
                let s = libm::sqrt((1.0 - a * a).max(0.0));
                let (fx, fy, tau) = (s * c, s * dir, a * sigma);
                let mz = tau + p[0] * fy - p[1] * fx;
                ([fx * m, fy * m, mz * m], false)
            }
        };
        let wf = [w[0] as f32, w[1] as f32, w[2] as f32];
        let wr = [wf[0] as f64, wf[1] as f64, wf[2] as f64];
        let u_table = table.utilization(z, [wf[0], wf[1]], wf[2]);
        let exact_of_rounded = || {
            loaded
                .utilization([wr[0], wr[1]], wr[2])
                .filter(|u| u.is_finite() && *u > 0.0)
        };
        let u_exact = match (known, u_table) {
            (true, Some(ut)) if (ut as f64) >= m * (1.0 - SLACK) => m,
            _ => match exact_of_rounded() {
                Some(u) => u,
                None => {
                    r.model_unanswered += 1;
                    continue;
                }
            },
        };
        let u_table = u_table.map_or(f64::NAN, f64::from);
        let relative = (u_table - u_exact) / u_exact;
        let load = Load {
            zmp: z,
            force: [wf[0], wf[1]],
            mz: wf[2],
            edge_fraction: g,
            region,
            u_table,
            u_exact,
            relative,
        };
        if u_table.is_nan() {
            r.unanswered += 1;
        } else if relative < -SLACK {
            r.below += 1;
        }
        if relative < r.worst.relative || (relative.is_nan() && !r.worst.relative.is_nan()) {
            r.worst = load;
        }
        if g < 0.95 && relative > r.max_inner {
            r.max_inner = relative;
        }
    }
    r
}

/// Why [`build_validated`] gave no table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Refusal<E> {
    /// Attempt `attempt` failed to build (e.g. it missed its error budget).
    Build {
        /// The attempt (0 the first).
        attempt: u32,
        /// The build's error.
        error: E,
    },
    /// Every attempt had loads below exact; the last attempt's report (its worst load).
    Below {
        /// Attempts made.
        attempts: u32,
        /// The last attempt's validation.
        report: Report,
    },
}

impl<E: core::fmt::Display> core::fmt::Display for Refusal<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Refusal::Build { attempt, error } => {
                write!(f, "table build attempt {}: {error}", attempt + 1)
            }
            Refusal::Below { attempts, report } => {
                let w = &report.worst;
                write!(
                    f,
                    "table refused after {attempts} build(s): {} of {} random loads are below \
                     the exact model ({} unanswered), a premise of its conservatism failed; worst: ZMP \
                     ({}, {}) (table axes, {:.4} of the way to the edge, {:?}), force ({}, {}) \
                     μFz, moment {} μFz·L about the sole centre: u_table {} against u_exact {} \
                     ({:+.3e} relative)",
                    report.below,
                    report.loads,
                    report.unanswered,
                    w.zmp[0],
                    w.zmp[1],
                    w.edge_fraction,
                    w.region,
                    w.force[0],
                    w.force[1],
                    w.mz,
                    w.u_table,
                    w.u_exact,
                    w.relative
                )
            }
        }
    }
}

/// What [`build_validated`] gives with a table: the validation that passed, and the attempt
/// (0 the first) that built it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Validated {
    /// The passing validation.
    pub report: Report,
    /// The attempt that built the table (0 the first).
    pub attempt: u32,
}

/// Builds a table with `build(attempt)` and validates it with `check`; a table with any load
/// below exact or unanswered is rebuilt, up to `attempts` builds in all ([`MAX_ATTEMPTS`]: one),
/// then refused. Only a table that passed is returned.
pub fn build_validated<T, E>(
    attempts: u32,
    mut build: impl FnMut(u32) -> Result<T, E>,
    mut check: impl FnMut(&T) -> Report,
) -> Result<(T, Validated), Refusal<E>> {
    let mut last = Report::EMPTY;
    for attempt in 0..attempts.max(1) {
        let t = build(attempt).map_err(|error| Refusal::Build { attempt, error })?;
        let report = check(&t);
        if report.passed() && report.loads > 0 {
            return Ok((t, Validated { report, attempt }));
        }
        last = report;
    }
    Err(Refusal::Below {
        attempts: attempts.max(1),
        report: last,
    })
}
