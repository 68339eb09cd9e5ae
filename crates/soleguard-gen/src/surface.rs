//! What the table generator asks of a limit-surface model, and the adapter to the exact model.
//!
//! Units are those of a reference sole with `μ = 1`, `Fz = 1` and `L = 1` (rectangle `l = 1`,
//! `w = aspect`; circle `R = 1`; polygon: largest vertex distance 1): forces in `μ Fz`, moments in `μ Fz L`, lengths in `L`.

use super::table::{Table, TableShape};
use crate::model::contact::{Contact, PressureLaw, Spin};
use crate::model::sole::{MAX_VERTICES, Sole};

/// A family of limit surfaces indexed by the ZMP.
pub trait LimitSurface: Sync {
    /// The surface for one ZMP.
    type Loaded: LoadedSurface;
    /// The surface at ZMP `zmp` (reference-sole lengths); `None` where the model is undefined.
    fn load(&self, zmp: [f64; 2]) -> Option<Self::Loaded>;
}

/// The limit surface at one ZMP.
pub trait LoadedSurface {
    /// Largest `|Moz|` friction resists with zero tangential force (pure rotation).
    fn rotation_moment(&self) -> Option<f64>;
    /// Utilization (gauge) of the friction wrench `(f, mz)`, `mz` about the sole centre.
    fn utilization(&self, f: [f64; 2], mz: f64) -> Option<f64>;
    /// Calls `f` with points `(fx, fy, mz)` of the limit surface spread over all of it, about
    /// `4 n²` of them, each from a cheap forward evaluation.
    fn sweep(&self, n: usize, f: &mut dyn FnMut([f64; 3]));
    /// The friction wrench `w = (fx, fy, mz about o)` that maximises the power `w · t` over the
    /// friction set for the twist `t = (velocity of o, angular rate)`: the wrench of sliding
    /// with that twist, with the sign that makes `w · t` (the support function at `t`) positive.
    /// `None` for a zero or non-finite twist, or where the model gives no finite wrench (the
    /// default: a model without forward evaluation cannot bound a table's ZMP cells).
    fn support_point(&self, t: [f64; 3]) -> Option<[f64; 3]> {
        let _ = t;
        None
    }
    /// The limit-surface point `(fx, fy, mz)` of sliding about the centre of rotation `cor`
    /// (counter-clockwise if `ccw`), or of pure translation along `cor` when `translate`;
    /// `None` where the model gives no finite point, or has no forward evaluation (the
    /// default: random validation, [`super::validate`], then solves random directions).
    fn surface_point(&self, cor: [f64; 2], ccw: bool, translate: bool) -> Option<[f64; 3]> {
        let _ = (cor, ccw, translate);
        None
    }
}

/// The exact model (clipped pressure) on the reference sole of a table shape.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactSurface {
    sole: Sole<f64>,
}

impl ExactSurface {
    /// The reference sole of `table` (rectangle `l = 1`, `w = aspect`; circle `R = 1`; polygon
    /// its outline's vertices); `None` for a non-positive aspect ratio or an invalid outline.
    pub fn new(table: &Table) -> Option<Self> {
        let sole = match table.shape {
            TableShape::Circle => Sole::circle(1.0),
            TableShape::Rectangle { aspect } => Sole::rectangle(1.0, aspect as f64),
            TableShape::Polygon { .. } => {
                let mut v = [[0.0f64; 2]; MAX_VERTICES];
                let n = table.outline.vertices.len();
                if n > MAX_VERTICES {
                    return None;
                }
                for (o, p) in v.iter_mut().zip(table.outline.vertices) {
                    *o = [p[0] as f64, p[1] as f64];
                }
                Sole::polygon(&v[..n])
            }
        };
        sole.ok().map(|sole| ExactSurface { sole })
    }

    /// The reference sole.
    pub fn sole(&self) -> Sole<f64> {
        self.sole
    }
}

impl LimitSurface for ExactSurface {
    type Loaded = Contact;
    fn load(&self, zmp: [f64; 2]) -> Option<Contact> {
        Contact::new(self.sole, 1.0, 1.0, zmp, PressureLaw::Clipped).ok()
    }
}

impl LoadedSurface for Contact {
    fn rotation_moment(&self) -> Option<f64> {
        self.limits([0.0, 0.0]).ok().map(|l| l.mz_max)
    }
    fn utilization(&self, f: [f64; 2], mz: f64) -> Option<f64> {
        Contact::utilization(self, f, mz).ok()
    }
    /// CoRs on a polar grid about the pure-rotation CoR, radius `ρ = 2σ t/(1 − t)` for `n`
    /// values of `t` in `(0, 1)` and `2n` angles, both spins, plus `2n` pure translations.
    fn sweep(&self, n: usize, f: &mut dyn FnMut([f64; 3])) {
        let Ok(lim) = self.limits([0.0, 0.0]) else {
            return;
        };
        let (centre, scale) = (lim.cor_max, 2.0 * lim.mz_max / (self.mu() * self.fz()));
        let m = 2 * n;
        for j in 0..m {
            let th = core::f64::consts::TAU * (j as f64 + 0.5) / m as f64;
            let (s, c) = (libm::sin(th), libm::cos(th));
            for i in 0..n {
                let t = (i as f64 + 0.5) / n as f64;
                let rho = scale * t / (1.0 - t);
                let cor = [centre[0] + rho * c, centre[1] + rho * s];
                for spin in [Spin::Ccw, Spin::Cw] {
                    let w = self.friction_at_cor(cor, spin);
                    f([w.fx, w.fy, w.mz]);
                }
            }
            if let Ok(w) = self.translation([c, s]) {
                f([w.fx, w.fy, w.mz]);
            }
        }
    }
    fn support_point(&self, t: [f64; 3]) -> Option<[f64; 3]> {
        let [vx, vy, omega] = t;
        let w = if omega == 0.0 {
            let f = self.translation([vx, vy]).ok()?;
            [f.fx, f.fy, f.mz]
        } else {
            // The point whose velocity `v + ω × r` is zero.
            let cor = [-vy / omega, vx / omega];
            let spin = if omega > 0.0 { Spin::Ccw } else { Spin::Cw };
            let c = self.friction_at_cor(cor, spin);
            [c.fx, c.fy, c.mz]
        };
        let p = w[0] * vx + w[1] * vy + w[2] * omega;
        if !(p.is_finite() && w.iter().all(|x| x.is_finite())) {
            return None;
        }
        Some(if p < 0.0 { [-w[0], -w[1], -w[2]] } else { w })
    }
    fn surface_point(&self, cor: [f64; 2], ccw: bool, translate: bool) -> Option<[f64; 3]> {
        let w = if translate {
            let t = self.translation(cor).ok()?;
            [t.fx, t.fy, t.mz]
        } else {
            let spin = if ccw { Spin::Ccw } else { Spin::Cw };
            let c = self.friction_at_cor(cor, spin);
            [c.fx, c.fy, c.mz]
        };
        w.iter().all(|x| x.is_finite()).then_some(w)
    }
}
