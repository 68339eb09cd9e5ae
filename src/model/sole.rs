//! Sole shapes (rectangle, circle), the tip test and the tip margin (paper Eq. 5).

use super::real::Real;

/// A rigid flat sole, centred on the sole frame origin `o` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(soleguard_defmt, derive(defmt::Format))]
pub enum Sole<T = f64> {
    /// Rectangle `x ∈ [-l, l]`, `y ∈ [-w, w]`: half-length `l` and half-width `w` (m).
    Rectangle {
        /// Half-length along x (m).
        l: T,
        /// Half-width along y (m).
        w: T,
    },
    /// Disc of radius `r` (m).
    Circle {
        /// Radius (m).
        r: T,
    },
}

/// Why a sole could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(soleguard_defmt, derive(defmt::Format))]
pub enum SoleError {
    /// A size is NaN or infinite.
    NonFinite,
    /// A size is zero or negative.
    NonPositive,
}

impl core::fmt::Display for SoleError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            SoleError::NonFinite => "a sole size is NaN or infinite",
            SoleError::NonPositive => {
                "a sole size is zero or negative (sizes are half-lengths, radii: > 0 m)"
            }
        })
    }
}

impl core::error::Error for SoleError {}

fn check<T: Real>(x: T) -> Result<T, SoleError> {
    if !x.is_finite() {
        Err(SoleError::NonFinite)
    } else if x <= T::ZERO {
        Err(SoleError::NonPositive)
    } else {
        Ok(x)
    }
}

impl<T: Real> Sole<T> {
    /// A rectangle of half-length `l` and half-width `w` (m).
    pub fn rectangle(l: T, w: T) -> Result<Self, SoleError> {
        Ok(Sole::Rectangle {
            l: check(l)?,
            w: check(w)?,
        })
    }

    /// A circle of radius `r` (m).
    pub fn circle(r: T) -> Result<Self, SoleError> {
        Ok(Sole::Circle { r: check(r)? })
    }

    /// The same sole in another float type.
    pub fn cast<U: Real>(self) -> Sole<U> {
        match self {
            Sole::Rectangle { l, w } => Sole::Rectangle {
                l: U::from_f64(l.to_f64()),
                w: U::from_f64(w.to_f64()),
            },
            Sole::Circle { r } => Sole::Circle {
                r: U::from_f64(r.to_f64()),
            },
        }
    }

    /// Largest distance from `o` to a point of the sole (m): the moment arm used to normalise moments.
    pub fn lever_arm(&self) -> T {
        match *self {
            Sole::Rectangle { l, w } => (l * l + w * w).sqrt(),
            Sole::Circle { r } => r,
        }
    }

    /// `true` iff the point `p` (m) lies in the closed sole: no tipping (Eq. 5).
    pub fn contains(&self, p: [T; 2]) -> bool {
        self.tip_margin(p) >= T::ZERO
    }

    /// Signed distance (m) from `p` to the sole boundary: positive inside, negative outside (Eq. 5).
    ///
    /// Outside a rectangle the value is minus the distance to the nearest edge line, which is
    /// the distance to the boundary except beyond a corner; the sign is exact everywhere.
    pub fn tip_margin(&self, p: [T; 2]) -> T {
        match *self {
            Sole::Rectangle { l, w } => (l - p[0].abs()).min(w - p[1].abs()),
            Sole::Circle { r } => r - (p[0] * p[0] + p[1] * p[1]).sqrt(),
        }
    }

    /// Tip margin normalised to 1 at the centre and 0 on the edge (negative outside).
    pub fn normalized_tip_margin(&self, p: [T; 2]) -> T {
        match *self {
            Sole::Rectangle { l, w } => (T::ONE - p[0].abs() / l).min(T::ONE - p[1].abs() / w),
            Sole::Circle { r } => self.tip_margin(p) / r,
        }
    }

    /// Area of the sole (m²).
    pub fn area(&self) -> T {
        match *self {
            Sole::Rectangle { l, w } => T::from_f64(4.0) * l * w,
            Sole::Circle { r } => T::from_f64(core::f64::consts::PI) * r * r,
        }
    }

    /// `true` iff the linear pressure law (Eqs. 6–12) is non-negative on the whole sole for ZMP `p`:
    /// the kern, rectangle `|px|/l + |py|/w ≤ 1/3`, circle `|p| ≤ R/4`. Exact (no slack):
    /// `Contact::new` accepts linear pressure up to a rounding error (8 ε) beyond it.
    pub fn in_kern(&self, p: [T; 2]) -> bool {
        match *self {
            Sole::Rectangle { l, w } => {
                T::from_f64(3.0) * (p[0].abs() / l + p[1].abs() / w) <= T::ONE
            }
            Sole::Circle { r } => T::from_f64(16.0) * (p[0] * p[0] + p[1] * p[1]) <= r * r,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constructors_reject_bad_sizes() {
        assert_eq!(Sole::circle(0.0), Err(SoleError::NonPositive));
        assert_eq!(Sole::circle(-1.0), Err(SoleError::NonPositive));
        assert_eq!(Sole::circle(f64::NAN), Err(SoleError::NonFinite));
        assert_eq!(
            Sole::rectangle(0.1, f64::INFINITY),
            Err(SoleError::NonFinite)
        );
        assert_eq!(Sole::rectangle(0.1f32, -0.0), Err(SoleError::NonPositive));
        assert!(Sole::rectangle(0.104, 0.0708).is_ok());
    }

    #[test]
    fn tip_margin_signs_and_normalisation() {
        let s = Sole::rectangle(0.1, 0.05).unwrap();
        assert!((s.tip_margin([0.0, 0.0]) - 0.05).abs() < 1e-12);
        assert!((s.normalized_tip_margin([0.0, 0.0]) - 1.0).abs() < 1e-12);
        assert!(s.tip_margin([0.11, 0.0]) < 0.0);
        assert!(!s.contains([0.0, -0.051]));
        let c = Sole::circle(0.12).unwrap();
        assert!((c.normalized_tip_margin([0.06, 0.0]) - 0.5).abs() < 1e-12);
        assert!(c.contains([0.12, 0.0]));
        assert!(!c.contains([0.09, 0.09]));
    }

    #[test]
    fn kern() {
        let s = Sole::rectangle(0.3, 0.3).unwrap();
        assert!(s.in_kern([0.05, 0.05]));
        assert!(!s.in_kern([0.06, 0.05]));
        let c = Sole::circle(0.4).unwrap();
        assert!(c.in_kern([0.1, 0.0]));
        assert!(!c.in_kern([0.08, 0.07]));
    }
}
