//! A loaded sole: shape, friction coefficient, normal force and ZMP, and the friction it can
//! supply (paper Eqs. 6–22, Appendices A and B). This is the exact (f64) model's public face.
//!
//! The signatures are the contract between the model, the tables, the monitor and the host
//! tests. Conventions (physics.md): forces and moments are friction *on the sole*, moments about
//! the sole centre `o` unless named otherwise, `Spin::Ccw` (`s = +1`) is counter-clockwise
//! sliding seen from above.

use super::friction::cor_integrals;
use super::limits::Ctx;
use super::pressure::Pressure;
use super::sole::Sole;

/// Which normal-pressure law the contact uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(soleguard_defmt, derive(defmt::Format))]
pub enum PressureLaw {
    /// `ρ = a x + b y + ρ0` (Eqs. 6–12); only valid for a ZMP in the kern.
    Linear,
    /// `ρ = max(0, a x + b y + c)` fitted to the same three moments: any ZMP strictly inside.
    Clipped,
}

/// Sense of the sole's rotation about the centre of rotation, seen from above.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(soleguard_defmt, derive(defmt::Format))]
pub enum Spin {
    /// Counter-clockwise, `s = +1`.
    Ccw,
    /// Clockwise, `s = -1`.
    Cw,
}

/// Why a contact or a query on it is not defined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(soleguard_defmt, derive(defmt::Format))]
pub enum ContactError {
    /// An input is NaN or infinite.
    NonFinite,
    /// `Fz ≤ 0`: no contact.
    NonPositiveFz,
    /// `μ ≤ 0`.
    NonPositiveMu,
    /// The ZMP is on or outside the sole boundary: the foot tips.
    ZmpOutsideSole,
    /// Linear pressure was asked for with the ZMP outside the kern (pressure would go negative).
    ZmpOutsideKern,
    /// `|F| ≥ μ Fz`: no CoR produces this tangential force (the foot slides).
    ForceAtLimit,
    /// A zero sliding direction was given for pure translation.
    ZeroVelocity,
}

/// Friction on the sole for one CoR and spin (Eqs. 19–22).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CorFriction {
    /// Friction force along x (N).
    pub fx: f64,
    /// Friction force along y (N).
    pub fy: f64,
    /// Friction moment about the sole centre `o` (N·m).
    pub mz: f64,
    /// Friction moment about the CoR (N·m).
    pub m_cor: f64,
}

/// Friction force and moment about the sole centre (N, N·m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionWrench {
    /// Friction force along x (N).
    pub fx: f64,
    /// Friction force along y (N).
    pub fy: f64,
    /// Friction moment about the sole centre `o` (N·m).
    pub mz: f64,
}

/// The yaw moments friction can resist together with a given tangential force (Sect. 2.3–2.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Smallest resistible moment about `o` (N·m).
    pub mz_min: f64,
    /// Largest resistible moment about `o` (N·m).
    pub mz_max: f64,
    /// CoR (m, sole frame) whose sliding gives `(F, mz_min)`.
    pub cor_min: [f64; 2],
    /// CoR (m, sole frame) whose sliding gives `(F, mz_max)`.
    pub cor_max: [f64; 2],
}

/// A sole pressed on the ground with normal force `fz` (N) at ZMP `zmp` (m), friction coefficient `mu`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    sole: Sole,
    mu: f64,
    fz: f64,
    zmp: [f64; 2],
    law: PressureLaw,
    pressure: Pressure,
    /// `Mz_max(0)` (N·m), the yaw capacity without tangential load (cached for `utilization`).
    mz_max0: f64,
}

impl Contact {
    /// Validates the inputs and fits the pressure law (Eqs. 6–12; clipped: Newton on the three
    /// moment equations). Errors, in this order: any non-finite input (sole sizes included) →
    /// `NonFinite`; `fz ≤ 0` → `NonPositiveFz`; `mu ≤ 0` → `NonPositiveMu`; ZMP on or outside the
    /// sole (or a sole with a non-positive size) → `ZmpOutsideSole`; `Linear` with the ZMP
    /// outside the kern → `ZmpOutsideKern`.
    pub fn new(
        sole: Sole,
        mu: f64,
        fz: f64,
        zmp: [f64; 2],
        law: PressureLaw,
    ) -> Result<Self, ContactError> {
        let sizes_finite = match sole {
            Sole::Rectangle { l, w } => l.is_finite() && w.is_finite(),
            Sole::Circle { r } => r.is_finite(),
        };
        if !(sizes_finite
            && mu.is_finite()
            && fz.is_finite()
            && zmp[0].is_finite()
            && zmp[1].is_finite())
        {
            return Err(ContactError::NonFinite);
        }
        if fz <= 0.0 {
            return Err(ContactError::NonPositiveFz);
        }
        if mu <= 0.0 {
            return Err(ContactError::NonPositiveMu);
        }
        let positive = match sole {
            Sole::Rectangle { l, w } => l > 0.0 && w > 0.0,
            Sole::Circle { r } => r > 0.0,
        };
        if !positive || sole.tip_margin(zmp) <= 0.0 {
            return Err(ContactError::ZmpOutsideSole);
        }
        let pressure = match law {
            PressureLaw::Linear => {
                if !sole.in_kern(zmp) {
                    return Err(ContactError::ZmpOutsideKern);
                }
                Pressure::linear(sole, fz, zmp)
            }
            // The fit converges for every ZMP strictly inside that we tested (to 99.9 % of the way
            // to the edge); a failure is reported as a ZMP at the edge.
            PressureLaw::Clipped => {
                Pressure::clipped(sole, fz, zmp).ok_or(ContactError::ZmpOutsideSole)?
            }
        };
        let mut contact = Contact {
            sole,
            mu,
            fz,
            zmp,
            law,
            pressure,
            mz_max0: 0.0,
        };
        contact.mz_max0 = contact.ctx().upper([0.0, 0.0], None).mz;
        Ok(contact)
    }

    #[cfg(test)]
    pub(crate) fn pressure(&self) -> &Pressure {
        &self.pressure
    }

    fn ctx(&self) -> Ctx<'_> {
        Ctx {
            pressure: &self.pressure,
            mu: self.mu,
            fz: self.fz,
            zmp: self.zmp,
            lever: self.sole.lever_arm(),
        }
    }

    /// The sole.
    pub fn sole(&self) -> Sole {
        self.sole
    }
    /// Friction coefficient.
    pub fn mu(&self) -> f64 {
        self.mu
    }
    /// Normal force (N).
    pub fn fz(&self) -> f64 {
        self.fz
    }
    /// ZMP (m).
    pub fn zmp(&self) -> [f64; 2] {
        self.zmp
    }
    /// Pressure law in use.
    pub fn law(&self) -> PressureLaw {
        self.law
    }

    /// Normal pressure (Pa) at sole point `p` (m): zero outside the sole and the contact patch.
    pub fn pressure_at(&self, p: [f64; 2]) -> f64 {
        if !self.sole.contains(p) {
            return 0.0;
        }
        self.pressure.affine(p).max(0.0)
    }

    /// Friction when the sole rotates about `cor` (m) with spin `spin` (Eqs. 19–22). Finite for
    /// every finite CoR, including CoRs on the sole and far away.
    ///
    /// `Fx = s∫μρ(y−yc)/r`, `Fy = −s∫μρ(x−xc)/r`, `mz = −s∫μρ(x(x−xc)+y(y−yc))/r`,
    /// `m_cor = −s∫μρ r` (`r = |p − c|`); `mz = m_cor + xc Fy − yc Fx`. A non-finite CoR gives NaN.
    pub fn friction_at_cor(&self, cor: [f64; 2], spin: Spin) -> CorFriction {
        if !(cor[0].is_finite() && cor[1].is_finite()) {
            return CorFriction {
                fx: f64::NAN,
                fy: f64::NAN,
                mz: f64::NAN,
                m_cor: f64::NAN,
            };
        }
        let i = cor_integrals(&self.pressure, cor, false);
        let s = match spin {
            Spin::Ccw => self.mu,
            Spin::Cw => -self.mu,
        };
        CorFriction {
            fx: s * i.iu[1],
            fy: -s * i.iu[0],
            mz: -s * i.im,
            m_cor: -s * i.ir,
        }
    }

    /// Friction for pure translation along the sliding direction `v` (Eqs. 14–18).
    ///
    /// `F = −μ Fz v/|v|` (opposing the sliding velocity), `mz = px Fy − py Fx` (the centre of
    /// friction is the ZMP). Errors: non-finite `v` → `NonFinite`, `v = 0` → `ZeroVelocity`.
    pub fn translation(&self, v: [f64; 2]) -> Result<FrictionWrench, ContactError> {
        if !(v[0].is_finite() && v[1].is_finite()) {
            return Err(ContactError::NonFinite);
        }
        let n = libm::hypot(v[0], v[1]);
        if n == 0.0 {
            return Err(ContactError::ZeroVelocity);
        }
        let fx = -self.mu * self.fz * v[0] / n;
        let fy = -self.mu * self.fz * v[1] / n;
        Ok(FrictionWrench {
            fx,
            fy,
            mz: self.zmp[0] * fy - self.zmp[1] * fx,
        })
    }

    /// The moment limits for the tangential friction force `f` (N); `|f| < μ Fz`.
    ///
    /// `mz_min` is reached by `Spin::Ccw` sliding about `cor_min`, `mz_max` by `Spin::Cw` sliding
    /// about `cor_max` (`friction_at_cor` at those CoRs returns `f` and the limit). Errors:
    /// non-finite `f` → `NonFinite`, `|f| ≥ μ Fz` → `ForceAtLimit`.
    pub fn limits(&self, f: [f64; 2]) -> Result<Limits, ContactError> {
        if !(f[0].is_finite() && f[1].is_finite()) {
            return Err(ContactError::NonFinite);
        }
        if libm::hypot(f[0], f[1]) >= self.mu * self.fz {
            return Err(ContactError::ForceAtLimit);
        }
        let ctx = self.ctx();
        let lo = ctx.solve_ccw(f, None);
        let hi = ctx.upper(f, None);
        Ok(Limits {
            mz_min: lo.mz,
            mz_max: hi.mz,
            cor_min: lo.cor,
            cor_max: hi.cor,
        })
    }

    /// Utilization `u`: the gauge of `(fx, fy, mz)` (N, N, N·m about `o`) with respect to the
    /// limit surface; `u ≤ 1` means no slip and `u μ` is the friction coefficient required.
    ///
    /// `u ≥ 0`, `u(0, 0) = 0`, `u(λ w) = λ u(w)`; `u ≥ |f|/(μ Fz)` with equality when `mz` is the
    /// translational moment `px fy − py fx`. Errors: non-finite input → `NonFinite`.
    pub fn utilization(&self, f: [f64; 2], mz: f64) -> Result<f64, ContactError> {
        if !(f[0].is_finite() && f[1].is_finite() && mz.is_finite()) {
            return Err(ContactError::NonFinite);
        }
        Ok(self.ctx().utilization(f, mz, self.mz_max0))
    }
}
