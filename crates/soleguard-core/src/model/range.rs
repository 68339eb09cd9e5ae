//! The inputs the exact model supports. Inside these bounds every intermediate product of the
//! model (pressure slopes `~Fz·|p|/R⁴`, moments `~μ Fz R`, utilizations `~|F|/(μ Fz)`) stays
//! finite and normal with many decades to spare; outside them [`Contact`](super::contact::Contact)
//! answers [`ContactError::OutOfRange`](super::contact::ContactError::OutOfRange) naming the input.
//!
//! | input                               | supported                     |
//! |-------------------------------------|-------------------------------|
//! | sole size `l`, `w`, `r`             | `1e-6 ..= 1e3` m              |
//! | rectangle aspect `max(l/w, w/l)`    | `≤ 1e3`                       |
//! | polygon inradius, largest vertex distance | `1e-6 ..= 1e3` m        |
//! | polygon largest vertex distance / inradius | `≤ 1e3`                |
//! | normal force `Fz`                   | `1e-6 ..= 1e9` N              |
//! | friction coefficient `μ`            | `1e-3 ..= 10`                 |
//! | load force `fx`, `fy` (utilization) | `|·| ≤ 1e12` N                |
//! | load moment `mz` (utilization)      | `|·| ≤ 1e15` N·m              |
//! | CoR `xc`, `yc` (`friction_at_cor`)  | `|·| ≤ 1e12` m                |
//!
//! Zero, subnormal and negative-zero loads and ZMP coordinates are in range.

use core::fmt;

/// Smallest sole size (half-length, half-width or radius), m.
pub const SIZE_MIN: f64 = 1e-6;
/// Largest sole size (half-length, half-width or radius), m.
pub const SIZE_MAX: f64 = 1e3;
/// Largest rectangle aspect ratio `max(l/w, w/l)`.
pub const ASPECT_MAX: f64 = 1e3;
/// Smallest normal force, N.
pub const FZ_MIN: f64 = 1e-6;
/// Largest normal force, N.
pub const FZ_MAX: f64 = 1e9;
/// Smallest friction coefficient.
pub const MU_MIN: f64 = 1e-3;
/// Largest friction coefficient (no real sole–ground pair comes near it).
pub const MU_MAX: f64 = 10.0;
/// Largest `|fx|`, `|fy|` of a load whose utilization is asked, N.
pub const FORCE_MAX: f64 = 1e12;
/// Largest `|mz|` of a load whose utilization is asked, N·m.
pub const MOMENT_MAX: f64 = 1e15;
/// Largest `|xc|`, `|yc|` of a CoR given to `friction_at_cor`, m.
pub const COR_MAX: f64 = 1e12;

/// An input of the model that has a supported range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Field {
    /// Rectangle half-length `l` (m).
    SoleL,
    /// Rectangle half-width `w` (m).
    SoleW,
    /// Circle radius `r` (m).
    SoleR,
    /// Rectangle aspect ratio `max(l/w, w/l)`.
    SoleAspect,
    /// Polygon inradius or largest vertex distance from the origin (m).
    PolygonSize,
    /// Polygon aspect: largest vertex distance over inradius.
    PolygonAspect,
    /// Normal force `Fz` (N).
    Fz,
    /// Friction coefficient `μ`.
    Mu,
    /// Load force `fx` or `fy` (N).
    Force,
    /// Load moment `mz` (N·m).
    Mz,
    /// CoR coordinate (m).
    Cor,
}

impl Field {
    /// The input's name as the error messages spell it.
    pub fn name(self) -> &'static str {
        match self {
            Field::SoleL => "sole half-length l",
            Field::SoleW => "sole half-width w",
            Field::SoleR => "sole radius r",
            Field::SoleAspect => "sole aspect ratio max(l/w, w/l)",
            Field::PolygonSize => "polygon sole size (inradius and largest vertex distance)",
            Field::PolygonAspect => "polygon sole aspect (largest vertex distance / inradius)",
            Field::Fz => "Fz",
            Field::Mu => "mu",
            Field::Force => "force fx/fy",
            Field::Mz => "moment mz",
            Field::Cor => "CoR coordinate",
        }
    }

    /// The supported magnitudes `(min, max)` and their unit.
    pub fn bounds(self) -> (f64, f64, &'static str) {
        match self {
            Field::SoleL | Field::SoleW | Field::SoleR | Field::PolygonSize => {
                (SIZE_MIN, SIZE_MAX, " m")
            }
            Field::SoleAspect | Field::PolygonAspect => (1.0, ASPECT_MAX, ""),
            Field::Fz => (FZ_MIN, FZ_MAX, " N"),
            Field::Mu => (MU_MIN, MU_MAX, ""),
            Field::Force => (0.0, FORCE_MAX, " N"),
            Field::Mz => (0.0, MOMENT_MAX, " N·m"),
            Field::Cor => (0.0, COR_MAX, " m"),
        }
    }

    /// `true` iff `x` (finite or not) lies in the field's range (by magnitude for signed loads).
    pub fn contains(self, x: f64) -> bool {
        let (lo, hi, _) = self.bounds();
        let a = libm::fabs(x);
        a >= lo && a <= hi
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_ordered_and_contain_their_ends() {
        for field in [
            Field::SoleL,
            Field::SoleW,
            Field::SoleR,
            Field::SoleAspect,
            Field::PolygonSize,
            Field::PolygonAspect,
            Field::Fz,
            Field::Mu,
            Field::Force,
            Field::Mz,
            Field::Cor,
        ] {
            let (lo, hi, _) = field.bounds();
            assert!(lo < hi, "{field}");
            assert!(field.contains(lo) && field.contains(hi) && field.contains(-hi));
            assert!(!field.contains(hi * (1.0 + 1e-15)) && !field.contains(f64::NAN));
            if lo > 0.0 {
                assert!(!field.contains(lo * (1.0 - 1e-15)));
            }
        }
    }
}
