//! The limit surface (Sect. 2.3–2.4): for a tangential load the CoR whose sliding produces it,
//! the extreme resistible yaw moments, and the utilization (gauge) of a friction wrench.
//!
//! With `G(c) = μ∫ρ|p − c|` (convex in `c`), counter-clockwise sliding (`s = +1`) about `c` gives
//! the force `F(c)` with `∇G = (Fy, −Fx)` and the moment `Moz = −G + c·∇G`; hence
//! `Mz_min(f) = −min_c [G(c) − (xc fy − yc fx)]` (spin `Ccw`) and, by central symmetry,
//! `Mz_max(f) = −Mz_min(−f) = min_c [G(c) + (xc fy − yc fx)]` (spin `Cw`). Both minimisations are
//! solved by Newton on the CoR with the analytic Jacobian `∂F/∂c`.

use super::cor_integrals::CorIntegrals;
use super::friction::cor_integrals;
use super::pressure::Pressure;

/// What the solvers need to know about a contact.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ctx<'a> {
    /// Pressure.
    pub pressure: &'a Pressure,
    /// Friction coefficient.
    pub mu: f64,
    /// Normal force (N).
    pub fz: f64,
    /// ZMP (m).
    pub zmp: [f64; 2],
    /// Lever arm of the sole (m).
    pub lever: f64,
}

/// A CoR that produces a wanted force with counter-clockwise sliding, and its moment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CcwSolution {
    /// CoR (m).
    pub cor: [f64; 2],
    /// `Moz` (N·m) of `Ccw` sliding about `cor`, corrected to first order for the force residual:
    /// `Mz_min` of the wanted force.
    pub mz: f64,
    /// `G(cor) = μ∫ρ|p − cor|` (N·m) = `−M_CoR` for `Ccw`.
    pub g: f64,
}

impl Ctx<'_> {
    fn eval(&self, c: [f64; 2], want_k: bool) -> CorIntegrals {
        cor_integrals(self.pressure, c, want_k)
    }

    /// Standard deviation (m) of the contact patch along the unit direction `d`.
    fn spread(&self, d: [f64; 2]) -> f64 {
        let m = self.pressure.area_moments;
        let a = m[0].max(f64::MIN_POSITIVE);
        let s1 = d[0] * m[1] + d[1] * m[2];
        let s2 = d[0] * d[0] * m[3] + 2.0 * d[0] * d[1] * m[4] + d[1] * d[1] * m[5];
        let var = (s2 - s1 * s1 / a) / a;
        libm::sqrt(var.max(1e-6 * self.lever * self.lever))
    }

    /// Solves `F_ccw(c) = f` for `|f| < μ Fz`. `guess` is a CoR to start from (warm start).
    pub(crate) fn solve_ccw(&self, f: [f64; 2], guess: Option<[f64; 2]>) -> CcwSolution {
        let mf = self.mu * self.fz;
        let fn_ = libm::hypot(f[0], f[1]);
        let t = (fn_ / mf).min(1.0);
        // Direction from the ZMP towards a far CoR producing f: n = (f̂y, −f̂x).
        let nhat = if fn_ > 0.0 {
            [f[1] / fn_, -f[0] / fn_]
        } else {
            [1.0, 0.0]
        };
        let le = self.spread([nhat[1], -nhat[0]]);
        let z = self.zmp;
        let param = if t <= 0.9 { Param::Disc } else { Param::Polar };
        // Initial parameters.
        let mut x = match (guess, param) {
            (Some(g), _) => param.params_of(g, z, le),
            (None, Param::Disc) => [t * nhat[0], t * nhat[1]],
            (None, Param::Polar) => [(1.0 - t * t) / (t * t), libm::atan2(nhat[1], nhat[0])],
        };
        if !param.valid(x) {
            x = match param {
                Param::Disc => [0.0, 0.0],
                Param::Polar => [1.0, 0.0],
            };
        }
        let tol = 2e-15 * mf;
        let residual = |i: &CorIntegrals| [self.mu * i.iu[1] - f[0], -self.mu * i.iu[0] - f[1]];
        let mut c = param.cor(x, z, le);
        let mut ints = self.eval(c, true);
        let mut r = residual(&ints);
        let mut rn = libm::hypot(r[0], r[1]);
        for _ in 0..80 {
            if rn <= tol {
                break;
            }
            // J = (∂F/∂c)(∂c/∂x), ∂F/∂c = μ [[−kxy, −kyy], [kxx, kxy]].
            let k = ints.k;
            let jc = [
                [-self.mu * k[1], -self.mu * k[2]],
                [self.mu * k[0], self.mu * k[1]],
            ];
            let dc = param.jacobian(x, le);
            let j = mat_mul(jc, dc);
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            if det == 0.0 || !det.is_finite() {
                break;
            }
            let d = [
                -(j[1][1] * r[0] - j[0][1] * r[1]) / det,
                -(-j[1][0] * r[0] + j[0][0] * r[1]) / det,
            ];
            let mut step = 1.0;
            let mut accepted = false;
            for _ in 0..40 {
                let xn = [x[0] + step * d[0], x[1] + step * d[1]];
                if param.valid(xn) {
                    let cn = param.cor(xn, z, le);
                    let in_ = self.eval(cn, true);
                    let rr = residual(&in_);
                    let rnn = libm::hypot(rr[0], rr[1]);
                    if rnn < (1.0 - 1e-4 * step) * rn || rnn <= tol {
                        x = xn;
                        c = cn;
                        ints = in_;
                        r = rr;
                        rn = rnn;
                        accepted = true;
                        break;
                    }
                }
                step *= 0.5;
            }
            if !accepted {
                break;
            }
        }
        // Moz (Ccw) and its first-order correction for the remaining force error:
        // ∂Mz_min/∂f = (−yc, xc).
        let mz = -self.mu * ints.im + c[0] * (-r[1]) - c[1] * (-r[0]);
        CcwSolution {
            cor: c,
            mz,
            g: self.mu * ints.ir,
        }
    }

    /// `Mz_max(f)` (N·m), its CoR (spin `Cw`) and `G` at that CoR (N·m).
    pub(crate) fn upper(&self, f: [f64; 2], guess: Option<[f64; 2]>) -> CcwSolution {
        let s = self.solve_ccw([-f[0], -f[1]], guess);
        CcwSolution {
            cor: s.cor,
            mz: -s.mz,
            g: s.g,
        }
    }

    /// Utilization of the friction wrench `(f, mz)`: `min {t > 0 : (f, mz)/t ∈ W}`.
    /// `mz0` is `Mz_max(0)` (N·m).
    pub(crate) fn utilization(&self, f: [f64; 2], mz: f64, mz0: f64) -> f64 {
        let mf = self.mu * self.fz;
        let fn_ = libm::hypot(f[0], f[1]);
        if fn_ == 0.0 && mz == 0.0 {
            return 0.0;
        }
        if fn_ == 0.0 {
            return libm::fabs(mz) / mz0;
        }
        let tf = fn_ / mf;
        let mtr = self.zmp[0] * f[1] - self.zmp[1] * f[0];
        if mz == mtr {
            return tf;
        }
        // Exit through the top surface for mz above the translation moment, else (by central
        // symmetry) the top surface of the mirrored load.
        let (g, m) = if mz > mtr {
            (f, mz)
        } else {
            ([-f[0], -f[1]], -mz)
        };
        let mtr_g = self.zmp[0] * g[1] - self.zmp[1] * g[0];
        // ζ(t) = t Mz_max(g/t) is increasing and concave, ζ(tf) = mtr_g, ζ' = G(c) > 0, and
        // ζ(t) ≥ mtr_g + (t − tf) Mz_max(0): the root lies in [tf, tf + (m − mtr_g)/Mz_max(0)].
        let excess = m - mtr_g;
        let mut lo = tf;
        let mut hi = tf + excess / mz0;
        // `max`/`min`, not `clamp`: never panics, even if a bound were NaN (the inputs' range
        // keeps them finite, see `range`).
        let mut t = libm::hypot(tf, excess / mz0).max(lo).min(hi);
        let scale = libm::fabs(m) + mf * self.lever * t;
        let mut guess = None;
        for _ in 0..100 {
            let gt = [g[0] / t, g[1] / t];
            let (zeta, dzeta) = if libm::hypot(gt[0], gt[1]) < mf {
                let s = self.upper(gt, guess);
                guess = Some(s.cor);
                (t * s.mz, s.g)
            } else {
                (mtr_g, f64::INFINITY)
            };
            let err = zeta - m;
            if err < 0.0 {
                lo = lo.max(t);
            } else {
                hi = hi.min(t);
            }
            if libm::fabs(err) <= 1e-14 * scale || hi - lo <= 4e-16 * t {
                return t;
            }
            let mut tn = t - err / dzeta;
            if !(tn > lo && tn < hi) {
                tn = 0.5 * (lo + hi);
            }
            t = tn;
        }
        t
    }
}

fn mat_mul(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

/// How the CoR is parametrised during Newton.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Param {
    /// `c = z + L w/√(1 − |w|²)`, `|w| < 1`: covers the whole plane; `|w| → 1` is translation.
    Disc,
    /// `c = z + L ê(φ)/√u`, `u > 0`: for CoRs far away; the force is nearly affine in `u`.
    Polar,
}

impl Param {
    fn valid(self, x: [f64; 2]) -> bool {
        match self {
            Param::Disc => x[0] * x[0] + x[1] * x[1] < 1.0,
            Param::Polar => x[0] > 0.0 && x[0].is_finite() && x[1].is_finite(),
        }
    }

    fn cor(self, x: [f64; 2], z: [f64; 2], le: f64) -> [f64; 2] {
        match self {
            Param::Disc => {
                let g = le / libm::sqrt(1.0 - (x[0] * x[0] + x[1] * x[1]));
                [z[0] + g * x[0], z[1] + g * x[1]]
            }
            Param::Polar => {
                let d = le / libm::sqrt(x[0]);
                [z[0] + d * libm::cos(x[1]), z[1] + d * libm::sin(x[1])]
            }
        }
    }

    fn params_of(self, c: [f64; 2], z: [f64; 2], le: f64) -> [f64; 2] {
        let v = [(c[0] - z[0]) / le, (c[1] - z[1]) / le];
        let n2 = v[0] * v[0] + v[1] * v[1];
        match self {
            Param::Disc => {
                let s = 1.0 / libm::sqrt(1.0 + n2);
                [v[0] * s, v[1] * s]
            }
            Param::Polar => [1.0 / n2, libm::atan2(v[1], v[0])],
        }
    }

    /// `∂c/∂x` as a 2×2 matrix (rows: c components).
    fn jacobian(self, x: [f64; 2], le: f64) -> [[f64; 2]; 2] {
        match self {
            Param::Disc => {
                let g2 = 1.0 / (1.0 - (x[0] * x[0] + x[1] * x[1]));
                let g = libm::sqrt(g2);
                let g3 = g * g2;
                [
                    [le * (g + g3 * x[0] * x[0]), le * g3 * x[0] * x[1]],
                    [le * g3 * x[0] * x[1], le * (g + g3 * x[1] * x[1])],
                ]
            }
            Param::Polar => {
                let (s, c) = (libm::sin(x[1]), libm::cos(x[1]));
                let d = le / libm::sqrt(x[0]);
                let dd = -0.5 * d / x[0];
                [[dd * c, -d * s], [dd * s, d * c]]
            }
        }
    }
}
