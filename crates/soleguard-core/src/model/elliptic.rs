//! Complete elliptic integrals by the arithmetic–geometric mean, and the three integrals
//! `P_j(m) = ∫₀^{π/2} sin^{2j}φ √(1 − m sin²φ) dφ`, `j = 0, 1, 2`, that the circular sole's
//! friction needs (paper Appendix B).

use core::f64::consts::FRAC_PI_2;

/// `(E(m), (1 − m) K(m))` for `0 ≤ m ≤ 1` (parameter `m = k²`); the second is finite (0) at `m = 1`.
pub(crate) fn e_and_kc(m: f64) -> (f64, f64) {
    let m = m.clamp(0.0, 1.0);
    let kp = libm::sqrt(1.0 - m);
    if kp == 0.0 {
        return (1.0, 0.0);
    }
    let (mut a, mut g) = (1.0f64, kp);
    let mut sum = 0.5 * m;
    let mut pow = 0.5;
    for _ in 0..40 {
        let c = 0.5 * (a - g);
        pow *= 2.0;
        sum += pow * c * c;
        let an = 0.5 * (a + g);
        g = libm::sqrt(a * g);
        a = an;
        if c.abs() <= 1e-17 * a {
            break;
        }
    }
    let k = FRAC_PI_2 / a;
    (k * (1.0 - sum), kp * kp * k)
}

/// `[P0, P1, P2](m)` for `0 ≤ m ≤ 1`: power series for small `m`, closed forms in `E`, `K` otherwise.
pub(crate) fn p012(m: f64) -> [f64; 3] {
    let m = m.clamp(0.0, 1.0);
    if m < 0.2 {
        return series(m);
    }
    let (e, kc) = e_and_kc(m);
    [
        e,
        (kc + (2.0 * m - 1.0) * e) / (3.0 * m),
        (2.0 * (1.0 + 2.0 * m) * kc + (8.0 * m * m - 3.0 * m - 2.0) * e) / (15.0 * m * m),
    ]
}

/// `P_j = (π/2) Σ_n binom(1/2, n) (−m)^n w_{j+n}`, `w_k = (2k−1)!!/(2k)!!`.
fn series(m: f64) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (j, o) in out.iter_mut().enumerate() {
        let mut w = 1.0;
        for k in 1..=j {
            w *= (2 * k - 1) as f64 / (2 * k) as f64;
        }
        let mut c = 1.0;
        let mut mn = 1.0;
        let mut s = 0.0;
        for n in 0..60 {
            let term = c * mn * w;
            s += term;
            if term.abs() <= 1e-18 * s.abs() {
                break;
            }
            let k = (j + n + 1) as f64;
            w *= (2.0 * k - 1.0) / (2.0 * k);
            c *= (n as f64 - 0.5) / (n as f64 + 1.0);
            mn *= m;
        }
        *o = FRAC_PI_2 * s;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::gauss::gl16;

    fn quad(m: f64, j: i32) -> f64 {
        // Composite Gauss on [0, π/2]; the integrand is smooth for m < 1.
        let mut s = 0.0;
        let n = 64;
        for i in 0..n {
            let a = FRAC_PI_2 * i as f64 / n as f64;
            let b = FRAC_PI_2 * (i + 1) as f64 / n as f64;
            gl16(a, b, |x, w| {
                let sn = libm::sin(x);
                s += w * libm::pow(sn, 2.0 * j as f64) * libm::sqrt(1.0 - m * sn * sn);
            });
        }
        s
    }

    #[test]
    fn known_values() {
        let (e, kc) = e_and_kc(0.5);
        // E(m = 1/2) and K(m = 1/2), e.g. Abramowitz & Stegun table 17.1.
        assert!((e - 1.350_643_881_047_675_5).abs() < 1e-15);
        assert!((kc / 0.5 - 1.854_074_677_301_372).abs() < 1e-14);
        assert_eq!(e_and_kc(1.0), (1.0, 0.0));
        let (e0, kc0) = e_and_kc(0.0);
        assert!((e0 - FRAC_PI_2).abs() < 1e-15 && (kc0 - FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn p012_matches_quadrature() {
        for &m in &[0.0, 1e-9, 0.01, 0.19, 0.2, 0.21, 0.5, 0.9, 0.999] {
            let p = p012(m);
            for j in 0..3 {
                let q = quad(m, j);
                assert!(
                    (p[j as usize] - q).abs() < 1e-14,
                    "m={m} j={j}: {} vs {q}",
                    p[j as usize]
                );
            }
        }
        let p = p012(1.0);
        assert!((p[0] - 1.0).abs() < 1e-15);
        assert!((p[1] - 1.0 / 3.0).abs() < 1e-15);
        assert!((p[2] - 0.2).abs() < 1e-15);
    }
}
