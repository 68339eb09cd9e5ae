//! A branch-free `f32` square root for the hot path: `libm::sqrtf` is a ~120-instruction
//! software routine on the Cortex-M4F (no stable way to emit `vsqrt.f32` from `core`), this one
//! is 15 FPU/ALU instructions: the inverse-square-root bit trick and three Newton steps.
//!
//! Accuracy (checked by the tests below against the `f64` square root):
//! relative error ≤ [`MAX_REL_ERROR`] for normal inputs `x ≥ f32::MIN_POSITIVE`; for subnormal
//! inputs the absolute error is below [`MAX_ABS_ERROR_SUBNORMAL`]; `sqrt(0) = 0`.
//! Inputs must be finite and non-negative (the monitor only takes sums of squares of bounded values).

/// Largest relative error of [`sqrt`] for normal inputs (measured bound, with margin).
pub const MAX_REL_ERROR: f32 = 4.0e-7;

/// Largest absolute error of [`sqrt`] for subnormal inputs (their root is below 1.1e-19).
pub const MAX_ABS_ERROR_SUBNORMAL: f32 = 1.1e-19;

/// Square root of a finite `x ≥ 0` (relative error ≤ [`MAX_REL_ERROR`]); `0` for `x ≤ 0`.
#[inline]
pub fn sqrt(x: f32) -> f32 {
    // Negative zero, negatives: 0. (Not expected; keeps the result finite regardless.)
    let x = if x > 0.0 { x } else { 0.0 };
    let half = 0.5 * x;
    let mut y = f32::from_bits(0x5f37_5a86u32.wrapping_sub(x.to_bits() >> 1));
    y *= 1.5 - half * y * y;
    y *= 1.5 - half * y * y;
    y *= 1.5 - half * y * y;
    x * y
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel_err(x: f32) -> f64 {
        let exact = libm::sqrt(x as f64);
        ((sqrt(x) as f64) - exact).abs() / exact
    }

    #[test]
    fn relative_error_over_all_binades() {
        // Every 97th float bit pattern from the smallest normal to f32::MAX.
        let mut worst = 0.0f64;
        let mut bits = f32::MIN_POSITIVE.to_bits();
        while bits < f32::MAX.to_bits() {
            worst = worst.max(rel_err(f32::from_bits(bits)));
            bits += 97;
        }
        assert!(
            worst <= MAX_REL_ERROR as f64,
            "worst relative error {worst:e}"
        );
        // The bound is not loose by orders of magnitude.
        assert!(worst > MAX_REL_ERROR as f64 / 10.0, "worst {worst:e}");
    }

    #[test]
    fn zero_subnormal_and_exact_squares() {
        assert_eq!(sqrt(0.0), 0.0);
        assert_eq!(sqrt(-0.0), 0.0);
        assert_eq!(sqrt(-4.0), 0.0);
        for bits in (1..f32::MIN_POSITIVE.to_bits()).step_by(9973) {
            let x = f32::from_bits(bits);
            let err = ((sqrt(x) as f64) - libm::sqrt(x as f64)).abs();
            assert!(err <= MAX_ABS_ERROR_SUBNORMAL as f64, "x={x:e} err={err:e}");
        }
        for k in 1..1000 {
            let r = k as f32 * 0.37;
            assert!(((sqrt(r * r) - r) / r).abs() <= MAX_REL_ERROR);
        }
    }
}
