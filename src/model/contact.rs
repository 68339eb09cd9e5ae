//! A loaded sole: shape, friction coefficient, normal force and ZMP, and the friction it can
//! supply (paper Eqs. 6–22, Appendices A and B). This is the exact (f64) model's public face.
//!
//! INTERFACE SKELETON: the signatures are the contract between the model, the tables, the
//! monitor and the host tests. The bodies are filled in by the model work (issue 2).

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
}

impl Contact {
    /// Validates the inputs and fits the pressure law.
    pub fn new(
        sole: Sole,
        mu: f64,
        fz: f64,
        zmp: [f64; 2],
        law: PressureLaw,
    ) -> Result<Self, ContactError> {
        let _ = (sole, mu, fz, zmp, law);
        todo!("issue 2")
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
        let _ = p;
        todo!("issue 2")
    }

    /// Friction when the sole rotates about `cor` (m) with spin `spin` (Eqs. 19–22). Finite for
    /// every finite CoR, including CoRs on the sole and far away.
    pub fn friction_at_cor(&self, cor: [f64; 2], spin: Spin) -> CorFriction {
        let _ = (cor, spin);
        todo!("issue 2")
    }

    /// Friction for pure translation along the sliding direction `v` (Eqs. 14–18).
    pub fn translation(&self, v: [f64; 2]) -> Result<FrictionWrench, ContactError> {
        let _ = v;
        todo!("issue 2")
    }

    /// The moment limits for the tangential friction force `f` (N); `|f| < μ Fz`.
    pub fn limits(&self, f: [f64; 2]) -> Result<Limits, ContactError> {
        let _ = f;
        todo!("issue 2")
    }

    /// Utilization `u`: the gauge of `(fx, fy, mz)` (N, N, N·m about `o`) with respect to the
    /// limit surface; `u ≤ 1` means no slip and `u μ` is the friction coefficient required.
    pub fn utilization(&self, f: [f64; 2], mz: f64) -> Result<f64, ContactError> {
        let _ = (f, mz);
        todo!("issue 2")
    }
}
