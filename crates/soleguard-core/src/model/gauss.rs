//! The 16-point Gauss–Legendre rule (exact for polynomials of degree ≤ 31), used where the
//! model integrates smooth functions numerically: arcs of the circular sole, far-away CoRs.

/// Positive nodes and weights of the 16-point rule on `[-1, 1]` (the rule is symmetric).
const GL16: [(f64, f64); 8] = [
    (0.989_400_934_991_649_9, 0.027_152_459_411_754_095),
    (0.944_575_023_073_232_6, 0.062_253_523_938_647_89),
    (0.865_631_202_387_831_7, 0.095_158_511_682_492_78),
    (0.755_404_408_355_003, 0.124_628_971_255_533_87),
    (0.617_876_244_402_643_7, 0.149_595_988_816_576_73),
    (0.458_016_777_657_227_4, 0.169_156_519_395_002_54),
    (0.281_603_550_779_258_9, 0.182_603_415_044_923_6),
    (0.095_012_509_837_637_44, 0.189_450_610_455_068_5),
];

/// Calls `f(x, w)` for the 16 nodes `x` and weights `w` of the rule mapped to `[a, b]`.
#[inline]
pub(crate) fn gl16(a: f64, b: f64, mut f: impl FnMut(f64, f64)) {
    let h = 0.5 * (b - a);
    let m = 0.5 * (a + b);
    for &(x, w) in GL16.iter() {
        f(m - h * x, w * h);
        f(m + h * x, w * h);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_polynomials_exactly() {
        for k in 0..32 {
            let mut s = 0.0;
            gl16(0.0, 2.0, |x, w| s += w * libm::pow(x, k as f64));
            let exact = libm::pow(2.0, (k + 1) as f64) / (k + 1) as f64;
            assert!((s - exact).abs() <= 1e-13 * exact, "k={k}: {s} vs {exact}");
        }
    }
}
