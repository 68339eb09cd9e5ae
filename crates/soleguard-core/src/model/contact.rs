//! A loaded sole: shape, friction coefficient, normal force and ZMP, and the friction it can
//! supply (paper Eqs. 6–22, Appendices A and B). This is the exact (f64) model's public face.
//!
//! The signatures are the contract between the model, the tables, the monitor and the host
//! tests. Conventions (docs/model.md): forces and moments are friction *on the sole*, moments about
//! the sole centre `o` unless named otherwise, `Spin::Ccw` (`s = +1`) is counter-clockwise
//! sliding seen from above.

use super::friction::cor_integrals;
use super::limits::Ctx;
use super::pressure::Pressure;
use super::range::Field;
use super::sole::{Sole, SoleError};
use core::fmt;

/// Which normal-pressure law the contact uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum PressureLaw {
    /// `ρ = a x + b y + ρ0` (Eqs. 6–12); only valid for a ZMP in the kern.
    Linear,
    /// `ρ = max(0, a x + b y + c)` fitted to the same three moments: any ZMP strictly inside.
    Clipped,
}

/// Sense of the sole's rotation about the centre of rotation, seen from above.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Spin {
    /// Counter-clockwise, `s = +1`.
    Ccw,
    /// Clockwise, `s = -1`.
    Cw,
}

/// Why a contact or a query on it is not defined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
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
    /// A finite input lies outside the range the model supports (see [`range`](super::range)).
    OutOfRange {
        /// The input.
        field: Field,
    },
}

impl fmt::Display for ContactError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ContactError::NonFinite => f.write_str("an input is NaN or infinite"),
            ContactError::NonPositiveFz => f.write_str(
                "Fz must be > 0 N (the sole pressing on the ground); plate data often use the \
                 action-force sign (the foot's force on the plate): negate Fz",
            ),
            ContactError::NonPositiveMu => f.write_str("mu must be > 0"),
            ContactError::ZmpOutsideSole => f.write_str(
                "the ZMP is on or outside the sole boundary: the foot tips (if the load looks \
                 normal, check the moment signs and frame: px = -My/Fz, py = Mx/Fz about the \
                 sole centre)",
            ),
            ContactError::ZmpOutsideKern => f.write_str(
                "the ZMP is outside the kern: linear pressure would go negative (use the \
                 clipped law)",
            ),
            ContactError::ForceAtLimit => f.write_str(
                "|F| >= mu Fz: no centre of rotation gives this force (the foot slides)",
            ),
            ContactError::ZeroVelocity => f.write_str("the sliding direction v is zero"),
            ContactError::OutOfRange { field } => {
                let (lo, hi, unit) = field.bounds();
                if lo > 0.0 {
                    write!(
                        f,
                        "{field} is outside the model's supported range {lo:e} ..= {hi:e}{unit}"
                    )
                } else {
                    write!(
                        f,
                        "{field} is outside the model's supported range |x| <= {hi:e}{unit}"
                    )
                }
            }
        }
    }
}

impl core::error::Error for ContactError {}

/// Linear pressure is accepted this far (relative) beyond the kern boundary, so that a ZMP
/// computed on the boundary (`(R/4)(cos θ, sin θ)`, `|px|/l + |py|/w = 1/3`) is not refused for
/// a rounding error; the pressure at the far rim is then `≥ −KERN_SLACK ρ0`, i.e. zero to rounding.
const KERN_SLACK: f64 = 8.0 * f64::EPSILON;

/// Range of the sole's sizes and the normal load (the contact's own inputs).
fn check_range(sole: Sole, mu: f64, fz: f64) -> Result<(), ContactError> {
    let out = |field| Err(ContactError::OutOfRange { field });
    if let Some(field) = sole.out_of_range() {
        return out(field);
    }
    if !Field::Fz.contains(fz) {
        return out(Field::Fz);
    }
    if !Field::Mu.contains(mu) {
        return out(Field::Mu);
    }
    Ok(())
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
pub struct YawLimits {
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
    /// `NonFinite`; `fz ≤ 0` → `NonPositiveFz`; `mu ≤ 0` → `NonPositiveMu`; a sole with a
    /// non-positive size (or a polygon that [`Sole::validate`] refuses) → `ZmpOutsideSole`; a
    /// size, the aspect ratio, `fz` or `mu` outside the supported [`range`](super::range) →
    /// `OutOfRange`; ZMP on or outside the sole → `ZmpOutsideSole`;
    /// `Linear` with the ZMP outside the kern (beyond rounding, 8 ε relative) → `ZmpOutsideKern`.
    pub fn new(
        sole: Sole,
        mu: f64,
        fz: f64,
        zmp: [f64; 2],
        law: PressureLaw,
    ) -> Result<Self, ContactError> {
        let valid = sole.validate();
        if !(valid != Err(SoleError::NonFinite)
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
        if valid.is_err() {
            return Err(ContactError::ZmpOutsideSole);
        }
        check_range(sole, mu, fz)?;
        if sole.tip_margin(zmp) <= 0.0 {
            return Err(ContactError::ZmpOutsideSole);
        }
        let pressure = match law {
            PressureLaw::Linear => {
                if !sole.in_kern_within(zmp, KERN_SLACK) {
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
    /// every CoR with `|xc|, |yc| ≤` [`range::COR_MAX`](super::range::COR_MAX), including CoRs
    /// on the sole and far away.
    ///
    /// `Fx = s∫μρ(y−yc)/r`, `Fy = −s∫μρ(x−xc)/r`, `mz = −s∫μρ(x(x−xc)+y(y−yc))/r`,
    /// `m_cor = −s∫μρ r` (`r = |p − c|`); `mz = m_cor + xc Fy − yc Fx`. A non-finite CoR, or one
    /// beyond `COR_MAX`, gives NaN in every component.
    pub fn friction_at_cor(&self, cor: [f64; 2], spin: Spin) -> CorFriction {
        if !(Field::Cor.contains(cor[0]) && Field::Cor.contains(cor[1])) {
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
        let big = libm::fabs(v[0]).max(libm::fabs(v[1]));
        if big == 0.0 {
            return Err(ContactError::ZeroVelocity);
        }
        // Only the direction matters: a huge or tiny (subnormal) `v` is brought to magnitude ~1
        // by an exact power-of-two scaling, so that neither `|v|` nor `μ Fz v` over- or underflows.
        let v = if (1e-100..=1e100).contains(&big) {
            v
        } else {
            let (_, e) = libm::frexp(big);
            [libm::scalbn(v[0], -e), libm::scalbn(v[1], -e)]
        };
        let n = libm::hypot(v[0], v[1]);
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
    pub fn limits(&self, f: [f64; 2]) -> Result<YawLimits, ContactError> {
        if !(f[0].is_finite() && f[1].is_finite()) {
            return Err(ContactError::NonFinite);
        }
        if libm::hypot(f[0], f[1]) >= self.mu * self.fz {
            return Err(ContactError::ForceAtLimit);
        }
        let ctx = self.ctx();
        let lo = ctx.solve_ccw(f, None);
        let hi = ctx.upper(f, None);
        Ok(YawLimits {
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
    /// translational moment `px fy − py fx`. Errors: non-finite input → `NonFinite`;
    /// `|fx|` or `|fy|` above [`range::FORCE_MAX`](super::range::FORCE_MAX) or `|mz|` above
    /// [`range::MOMENT_MAX`](super::range::MOMENT_MAX) → `OutOfRange`.
    pub fn utilization(&self, f: [f64; 2], mz: f64) -> Result<f64, ContactError> {
        if !(f[0].is_finite() && f[1].is_finite() && mz.is_finite()) {
            return Err(ContactError::NonFinite);
        }
        if !(Field::Force.contains(f[0]) && Field::Force.contains(f[1])) {
            return Err(ContactError::OutOfRange {
                field: Field::Force,
            });
        }
        if !Field::Mz.contains(mz) {
            return Err(ContactError::OutOfRange { field: Field::Mz });
        }
        // u is homogeneous: a tiny (e.g. subnormal) load is first scaled up by an exact power of
        // two so that the solver's products keep their precision; normal loads are untouched.
        let big = libm::fabs(f[0])
            .max(libm::fabs(f[1]))
            .max(libm::fabs(mz) / self.sole.lever_arm());
        if big > 0.0 && big < 1e-100 {
            let (_, e) = libm::frexp(big);
            let s = |x: f64| libm::scalbn(x, -e);
            let u = self
                .ctx()
                .utilization([s(f[0]), s(f[1])], s(mz), self.mz_max0);
            return Ok(libm::scalbn(u, e));
        }
        Ok(self.ctx().utilization(f, mz, self.mz_max0))
    }
}
