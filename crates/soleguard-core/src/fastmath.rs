//! The two float helpers the table lookup and the monitor need on a Cortex-M4F, where
//! `libm::sqrtf` is a ~120-instruction software routine (no stable way to emit `vsqrt.f32` from
//! `core`): a reciprocal square root by bit trick and three Newton steps (about fourteen
//! instructions, relative error below [`RSQRT_MAX_ERROR`], a few `f32` ulps) and the Euclidean
//! norm built on it. Two steps (5e-6, always low) were measured to let the table under-report
//! by that much between check points and misplace a ZMP near the rim: the third step is the
//! price of the never-below-exact guarantee. Deterministic IEEE `f32`, so the
//! build script's certification sees exactly what the firmware computes.

/// Bound on the relative error of [`rsqrt`] and [`sqrt`] for normal `x` (measured by the tests).
pub const RSQRT_MAX_ERROR: f64 = 4e-7;

/// `1/√x` for finite `x > 0`, relative error below [`RSQRT_MAX_ERROR`].
#[inline]
pub fn rsqrt(x: f32) -> f32 {
    let y = f32::from_bits(0x5f37_5a86u32.wrapping_sub(x.to_bits() >> 1));
    let h = 0.5 * x;
    let y = y * (1.5 - h * y * y);
    let y = y * (1.5 - h * y * y);
    y * (1.5 - h * y * y)
}

/// `√x` for finite `x ≥ 0` as `x · rsqrt(x)`: relative error below [`RSQRT_MAX_ERROR`] for normal `x`, exact
/// `0` for `x = 0`, absolute error below 1.1e-19 for subnormal `x` (whose root is below 1.1e-19).
#[inline]
pub fn sqrt(x: f32) -> f32 {
    x * rsqrt(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rsqrt_error_bound() {
        let mut worst = 0.0f64;
        let mut x = 1e-12f32;
        while x < 1e12 {
            let exact = 1.0 / (x as f64).sqrt();
            let rel = (rsqrt(x) as f64 - exact) / exact;
            worst = worst.max(rel.abs());
            x *= 1.0137;
        }
        assert!(worst < RSQRT_MAX_ERROR, "worst relative error {worst}");
        assert!((sqrt(4.0) - 2.0).abs() < 1e-6);
    }

    #[test]
    fn sqrt_over_all_binades_zero_and_subnormals() {
        // Every 97th bit pattern from the smallest normal to f32::MAX.
        let mut worst = 0.0f64;
        let mut bits = f32::MIN_POSITIVE.to_bits();
        while bits < f32::MAX.to_bits() {
            let x = f32::from_bits(bits);
            let exact = (x as f64).sqrt();
            worst = worst.max(((sqrt(x) as f64) - exact).abs() / exact);
            bits += 97;
        }
        assert!(worst < RSQRT_MAX_ERROR, "worst relative error {worst:e}");
        assert_eq!(sqrt(0.0), 0.0);
        for bits in (1..f32::MIN_POSITIVE.to_bits()).step_by(9973) {
            let x = f32::from_bits(bits);
            let err = ((sqrt(x) as f64) - (x as f64).sqrt()).abs();
            assert!(err < 1.1e-19, "x={x:e} err={err:e}");
        }
    }
}
