//! Unit checks of the contact model against facts that do not depend on its closed forms:
//! a numerical polar quadrature of Eqs. 19–22, closed-form maxima, identities and symmetries.

use super::contact::{Contact, ContactError, PressureLaw, Spin};
use super::gauss::gl16;
use super::sole::Sole;

const MU: f64 = 0.6;
const FZ: f64 = 176.4;

fn rect() -> Sole {
    Sole::rectangle(0.104, 0.0708).unwrap()
}
fn circ() -> Sole {
    Sole::circle(0.12).unwrap()
}

/// The chord `[r0, r1]` of the ray `cor + r e`, `r ≥ 0`, inside the sole (slab / quadratic).
fn chord(sole: Sole, cor: [f64; 2], e: [f64; 2]) -> Option<(f64, f64)> {
    match sole {
        Sole::Rectangle { l, w } => {
            let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
            for (c, d, h) in [(cor[0], e[0], l), (cor[1], e[1], w)] {
                if d == 0.0 {
                    if c.abs() > h {
                        return None;
                    }
                } else {
                    let (a, b) = ((-h - c) / d, (h - c) / d);
                    lo = lo.max(a.min(b));
                    hi = hi.min(a.max(b));
                }
            }
            (hi > lo).then_some((lo, hi))
        }
        Sole::Circle { r } => {
            let b = cor[0] * e[0] + cor[1] * e[1];
            let cc = cor[0] * cor[0] + cor[1] * cor[1] - r * r;
            let disc = b * b - cc;
            if disc <= 0.0 {
                return None;
            }
            let sq = libm::sqrt(disc);
            let (r0, r1) = ((-b - sq).max(0.0), -b + sq);
            (r1 > r0).then_some((r0, r1))
        }
        Sole::Polygon(_) => unreachable!("rectangles and circles here; polygons: host-tests"),
    }
}

/// The radial integrals `(∫ρ r dr, ∫ρ r² dr, ∫ρ r (p·e) dr)` along one ray, by Gauss–Legendre,
/// split where the clipped pressure reaches zero.
fn ray(c: &Contact, cor: [f64; 2], phi: f64) -> [f64; 4] {
    let e = [libm::cos(phi), libm::sin(phi)];
    let mut acc = [0.0; 4];
    let Some((r0, r1)) = chord(c.sole(), cor, e) else {
        return acc;
    };
    let rho = |r: f64| c.pressure_at([cor[0] + r * e[0], cor[1] + r * e[1]]);
    let mut cuts = [r0, r1, r1];
    let g0 = rho(r0 + 1e-13 * (r1 - r0));
    let g1 = rho(r1 - 1e-13 * (r1 - r0));
    if (g0 > 0.0) != (g1 > 0.0) {
        let (mut lo, mut hi) = (r0, r1);
        for _ in 0..100 {
            let m = 0.5 * (lo + hi);
            if (rho(m) > 0.0) == (g0 > 0.0) {
                lo = m
            } else {
                hi = m
            }
        }
        cuts = [r0, 0.5 * (lo + hi), r1];
    }
    for s in 0..2 {
        let (ra, rb) = (cuts[s], cuts[s + 1]);
        if rb > ra {
            gl16(ra, rb, |r, wr| {
                let p = [cor[0] + r * e[0], cor[1] + r * e[1]];
                let w = wr * r * rho(r);
                acc[0] += w * e[0];
                acc[1] += w * e[1];
                acc[2] += w * r;
                acc[3] += w * (p[0] * e[0] + p[1] * e[1]);
            });
        }
    }
    acc
}

fn adaptive(
    c: &Contact,
    cor: [f64; 2],
    a: f64,
    b: f64,
    whole: [f64; 4],
    tol: [f64; 4],
    depth: u32,
) -> [f64; 4] {
    let m = 0.5 * (a + b);
    let half = |x: f64, y: f64| {
        let mut s = [0.0; 4];
        gl16(x, y, |phi, w| {
            let r = ray(c, cor, phi);
            for i in 0..4 {
                s[i] += w * r[i];
            }
        });
        s
    };
    let (l, r) = (half(a, m), half(m, b));
    let ok = (0..4).all(|i| (l[i] + r[i] - whole[i]).abs() <= tol[i] * (b - a));
    if ok || depth > 18 {
        return [l[0] + r[0], l[1] + r[1], l[2] + r[2], l[3] + r[3]];
    }
    let x = adaptive(c, cor, a, m, l, tol, depth + 1);
    let y = adaptive(c, cor, m, b, r, tol, depth + 1);
    [x[0] + y[0], x[1] + y[1], x[2] + y[2], x[3] + y[3]]
}

/// Brute force: `(∫ρ û, ∫ρ r, ∫ρ p·û)` in polar coordinates about the CoR, adaptive Gauss in
/// the angle, Gauss in the radius on the ray's chord through the sole (not the closed forms).
fn brute(c: &Contact, cor: [f64; 2]) -> [f64; 4] {
    let tau = 2.0 * core::f64::consts::PI;
    let mut acc = [0.0; 4];
    let n = 64;
    // Outside the sole's bounding circle only a cone of directions meets the sole.
    let (lev, dc) = (c.sole().lever_arm(), libm::hypot(cor[0], cor[1]));
    let (start, tau) = if dc > 1.01 * lev {
        let half = libm::asin(lev / dc);
        (libm::atan2(-cor[1], -cor[0]) - half, 2.0 * half)
    } else {
        (0.0, tau)
    };
    // Absolute error per radian of angle (∫ρr grows with the CoR's distance).
    let t0 = 1e-13 * c.fz() * lev / tau;
    let tol = [t0, t0, t0 * (1.0 + dc / lev), t0];
    for k in 0..n {
        let (a, b) = (
            start + tau * k as f64 / n as f64,
            start + tau * (k + 1) as f64 / n as f64,
        );
        let mut whole = [0.0; 4];
        gl16(a, b, |phi, w| {
            let r = ray(c, cor, phi);
            for i in 0..4 {
                whole[i] += w * r[i];
            }
        });
        let s = adaptive(c, cor, a, b, whole, tol, 0);
        for i in 0..4 {
            acc[i] += s[i];
        }
    }
    acc
}

fn assert_close_to_brute(c: &Contact, cor: [f64; 2], tol: f64) {
    let b = brute(c, cor);
    let f = c.friction_at_cor(cor, Spin::Ccw);
    let mf = c.mu() * c.fz();
    let ml = mf * c.sole().lever_arm();
    let got = [f.fx, f.fy, f.m_cor, f.mz];
    let want = [MU * b[1], -MU * b[0], -MU * b[2], -MU * b[3]];
    let scale = [mf, mf, ml, ml];
    for i in 0..4 {
        let e = (got[i] - want[i]).abs() / scale[i];
        assert!(
            e <= tol,
            "{:?} {:?} cor {cor:?} comp {i}: {} vs {} (rel {e:e})",
            c.sole(),
            c.law(),
            got[i],
            want[i]
        );
    }
}

fn cors(s: Sole) -> [[f64; 2]; 9] {
    match s {
        Sole::Rectangle { l, w } => [
            [0.0, 0.0],
            [0.3 * l, -0.6 * w],
            [l, 0.2 * w],
            [l, w],
            [-1.3 * l, 0.5 * w],
            [0.2 * l, 2.0 * w],
            [3.0 * l, -2.0 * w],
            [0.999 * l, 0.0],
            [0.1 * l, -1.001 * w],
        ],
        Sole::Circle { r } => [
            [0.0, 0.0],
            [0.3 * r, -0.5 * r],
            [r, 0.0],
            [0.6 * r, 0.8 * r],
            [-1.3 * r, 0.5 * r],
            [0.2 * r, 2.0 * r],
            [3.0 * r, -2.0 * r],
            [0.999 * r, 0.0],
            [0.0, -1.001 * r],
        ],
        Sole::Polygon(_) => unreachable!("rectangles and circles here; polygons: host-tests"),
    }
}

#[test]
fn friction_at_cor_matches_brute_force_linear() {
    for sole in [rect(), circ()] {
        let z = match sole {
            Sole::Rectangle { l, w } => [0.1 * l, -0.15 * w],
            Sole::Circle { r } => [0.1 * r, 0.12 * r],
            Sole::Polygon(_) => unreachable!("rectangles and circles here; polygons: host-tests"),
        };
        let c = Contact::new(sole, MU, FZ, z, PressureLaw::Linear).unwrap();
        for cor in cors(sole) {
            assert_close_to_brute(&c, cor, 1e-9);
        }
    }
}

#[test]
fn friction_at_cor_matches_brute_force_clipped() {
    for sole in [rect(), circ()] {
        let z = match sole {
            Sole::Rectangle { l, w } => [0.55 * l, 0.4 * w],
            Sole::Circle { r } => [-0.5 * r, 0.4 * r],
            Sole::Polygon(_) => unreachable!("rectangles and circles here; polygons: host-tests"),
        };
        let c = Contact::new(sole, MU, FZ, z, PressureLaw::Clipped).unwrap();
        for cor in cors(sole) {
            assert_close_to_brute(&c, cor, 1e-9);
        }
    }
}

#[test]
fn new_validates() {
    let s = rect();
    let e = |mu, fz, z, law| Contact::new(s, mu, fz, z, law).err();
    assert_eq!(
        e(f64::NAN, 1.0, [0.0, 0.0], PressureLaw::Linear),
        Some(ContactError::NonFinite)
    );
    assert_eq!(
        e(0.5, 0.0, [0.0, 0.0], PressureLaw::Linear),
        Some(ContactError::NonPositiveFz)
    );
    assert_eq!(
        e(0.0, 1.0, [0.0, 0.0], PressureLaw::Linear),
        Some(ContactError::NonPositiveMu)
    );
    assert_eq!(
        e(0.5, 1.0, [0.104, 0.0], PressureLaw::Clipped),
        Some(ContactError::ZmpOutsideSole)
    );
    assert_eq!(
        e(0.5, 1.0, [0.05, 0.0], PressureLaw::Linear),
        Some(ContactError::ZmpOutsideKern)
    );
    assert!(e(0.5, 1.0, [0.05, 0.0], PressureLaw::Clipped).is_none());
}

fn contacts() -> [Contact; 6] {
    let r = rect();
    let c = circ();
    [
        Contact::new(r, MU, FZ, [0.0, 0.0], PressureLaw::Linear).unwrap(),
        Contact::new(c, MU, FZ, [0.0, 0.0], PressureLaw::Linear).unwrap(),
        Contact::new(r, MU, FZ, [0.01, -0.006], PressureLaw::Linear).unwrap(),
        Contact::new(c, 0.25, FZ, [-0.02, 0.01], PressureLaw::Linear).unwrap(),
        Contact::new(r, MU, FZ, [0.08, 0.03], PressureLaw::Clipped).unwrap(),
        Contact::new(c, MU, FZ, [0.05, -0.07], PressureLaw::Clipped).unwrap(),
    ]
}

#[test]
fn closed_form_maxima_at_centre() {
    let [rc, cc, ..] = contacts();
    let lim = cc.limits([0.0, 0.0]).unwrap();
    let want = 2.0 / 3.0 * MU * FZ * 0.12;
    assert!(
        (lim.mz_max - want).abs() <= 1e-12 * want,
        "{} vs {want}",
        lim.mz_max
    );
    assert!((lim.mz_min + want).abs() <= 1e-12 * want);
    assert!(libm::hypot(lim.cor_max[0], lim.cor_max[1]) < 1e-9);
    let (l, w) = (0.104f64, 0.0708f64);
    let d = libm::hypot(l, w);
    let want = MU * FZ / (4.0 * l * w)
        * (2.0 / 3.0)
        * (2.0 * l * w * d
            + l * l * l * libm::log((w + d) / l)
            + w * w * w * libm::log((l + d) / w));
    let lim = rc.limits([0.0, 0.0]).unwrap();
    assert!(
        (lim.mz_max - want).abs() <= 1e-12 * want,
        "{} vs {want}",
        lim.mz_max
    );
    assert!(libm::hypot(lim.cor_min[0], lim.cor_min[1]) < 1e-9);
    // Also directly: the CoR at o.
    let f = rc.friction_at_cor([0.0, 0.0], Spin::Cw);
    assert!((f.mz - want).abs() <= 1e-12 * want);
}

#[test]
fn moment_identity_and_symmetries() {
    for c in contacts() {
        let s = c.sole().lever_arm();
        for cor in [
            [0.3 * s, -0.2 * s],
            [2.0 * s, 1.0 * s],
            [1e3 * s, -2e3 * s],
            [0.0, 0.0],
        ] {
            let f = c.friction_at_cor(cor, Spin::Ccw);
            let g = c.friction_at_cor(cor, Spin::Cw);
            let ml = c.mu() * c.fz() * s;
            assert!(
                (f.mz - (f.m_cor + cor[0] * f.fy - cor[1] * f.fx)).abs()
                    <= 1e-12 * ml * (1.0 + libm::hypot(cor[0], cor[1]) / s)
            );
            assert_eq!((f.fx, f.fy, f.mz, f.m_cor), (-g.fx, -g.fy, -g.mz, -g.m_cor));
        }
    }
    // Mirror symmetry of the rectangle (ZMP on the x axis): y → −y maps F to its mirror image
    // and flips the moment and the spin.
    let c = Contact::new(rect(), MU, FZ, [0.06, 0.0], PressureLaw::Clipped).unwrap();
    let a = c.friction_at_cor([0.02, 0.03], Spin::Ccw);
    let b = c.friction_at_cor([0.02, -0.03], Spin::Cw);
    assert!((a.fx - b.fx).abs() < 1e-12 * FZ && (a.fy + b.fy).abs() < 1e-12 * FZ);
    assert!((a.mz + b.mz).abs() < 1e-12 * FZ);
    // Rotational symmetry of the circle.
    let th: f64 = 0.7;
    let (cs, sn) = (libm::cos(th), libm::sin(th));
    let rot = |p: [f64; 2]| [cs * p[0] - sn * p[1], sn * p[0] + cs * p[1]];
    let z = [0.05, 0.02];
    let c1 = Contact::new(circ(), MU, FZ, z, PressureLaw::Clipped).unwrap();
    let c2 = Contact::new(circ(), MU, FZ, rot(z), PressureLaw::Clipped).unwrap();
    for cor in [[0.01, 0.02], [0.13, -0.05], [0.5, 0.4]] {
        let a = c1.friction_at_cor(cor, Spin::Ccw);
        let b = c2.friction_at_cor(rot(cor), Spin::Ccw);
        let fa = rot([a.fx, a.fy]);
        assert!((fa[0] - b.fx).abs() < 1e-11 * FZ && (fa[1] - b.fy).abs() < 1e-11 * FZ);
        assert!((a.mz - b.mz).abs() < 1e-11 * FZ * 0.12);
    }
}

#[test]
fn far_cor_approaches_translation() {
    for c in contacts() {
        let s = c.sole().lever_arm();
        for d in [1e3, 1e6, 1e9] {
            let cor = [c.zmp()[0] + 0.6 * d * s, c.zmp()[1] - 0.8 * d * s];
            let f = c.friction_at_cor(cor, Spin::Ccw);
            // CCW about a far CoR in direction n: the sole moves along −ẑ×n, friction along ẑ×n.
            let v = [-0.8, -0.6];
            let t = c.translation(v).unwrap();
            let tol = 2.0 / (d * d) + 1e-13;
            let mf = c.mu() * c.fz();
            assert!(
                (f.fx - t.fx).abs() <= tol * mf * 10.0,
                "{d} {} {}",
                f.fx,
                t.fx
            );
            assert!((f.fy - t.fy).abs() <= tol * mf * 10.0);
            assert!(
                (f.mz - t.mz).abs() <= (10.0 / d + 1e-12) * mf * s,
                "{d} {} {}",
                f.mz,
                t.mz
            );
        }
    }
}

#[test]
fn limits_cors_reproduce_the_force_and_bound_the_moment() {
    for c in contacts() {
        let mf = c.mu() * c.fz();
        let ml = mf * c.sole().lever_arm();
        for (fx, fy) in [
            (0.0, 0.0),
            (0.3, 0.1),
            (-0.5, 0.6),
            (0.9, -0.2),
            (0.0, -0.99),
            (0.999_999, 0.0),
        ] {
            let f = [fx * mf, fy * mf];
            let lim = c.limits(f).unwrap();
            let lo = c.friction_at_cor(lim.cor_min, Spin::Ccw);
            let hi = c.friction_at_cor(lim.cor_max, Spin::Cw);
            assert!(
                libm::hypot(lo.fx - f[0], lo.fy - f[1]) <= 1e-11 * mf,
                "{:?} {f:?} {lo:?}",
                c.sole()
            );
            assert!(
                libm::hypot(hi.fx - f[0], hi.fy - f[1]) <= 1e-11 * mf,
                "{:?} {f:?} {hi:?}",
                c.sole()
            );
            assert!((lo.mz - lim.mz_min).abs() <= 1e-9 * ml);
            assert!((hi.mz - lim.mz_max).abs() <= 1e-9 * ml);
            assert!(lim.mz_min < lim.mz_max);
            // No CoR with the same force beats them: perturbed wrenches with any spin stay inside.
            let neg = c.limits([-f[0], -f[1]]).unwrap();
            assert!((neg.mz_max + lim.mz_min).abs() <= 1e-12 * ml);
            let mtr = c.zmp()[0] * f[1] - c.zmp()[1] * f[0];
            assert!(lim.mz_min <= mtr + 1e-12 * ml && mtr <= lim.mz_max + 1e-12 * ml);
        }
        // Towards the rim the limits close on the translational moment.
        let f = [0.0, (1.0 - 1e-12) * mf];
        let lim = c.limits(f).unwrap();
        let mtr = c.zmp()[0] * f[1];
        assert!((lim.mz_max - mtr).abs() <= 1e-4 * ml && (lim.mz_min - mtr).abs() <= 1e-4 * ml);
        assert_eq!(c.limits([mf, 0.0]), Err(ContactError::ForceAtLimit));
    }
}

#[test]
fn utilization_is_one_on_the_surface_and_scales() {
    for c in contacts() {
        let s = c.sole().lever_arm();
        for (cor, spin) in [
            ([0.1 * s, 0.2 * s], Spin::Ccw),
            ([-0.5 * s, 0.05 * s], Spin::Cw),
            ([3.0 * s, 1.0 * s], Spin::Ccw),
            ([40.0 * s, -30.0 * s], Spin::Cw),
        ] {
            let w = c.friction_at_cor(cor, spin);
            for k in [0.5, 1.0, 3.0, 10.0] {
                let u = c.utilization([k * w.fx, k * w.fy], k * w.mz).unwrap();
                assert!(
                    (u - k).abs() <= 1e-9 * k,
                    "{:?} {cor:?} k={k}: u={u}",
                    c.sole()
                );
            }
        }
        let mf = c.mu() * c.fz();
        let lim0 = c.limits([0.0, 0.0]).unwrap();
        assert!((c.utilization([0.0, 0.0], 0.5 * lim0.mz_max).unwrap() - 0.5).abs() < 1e-12);
        assert!((c.utilization([0.0, 0.0], 2.0 * lim0.mz_min).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(c.utilization([0.0, 0.0], 0.0).unwrap(), 0.0);
        let f = [0.3 * mf, -0.4 * mf];
        let mtr = c.zmp()[0] * f[1] - c.zmp()[1] * f[0];
        assert!((c.utilization(f, mtr).unwrap() - 0.5).abs() < 1e-12);
    }
}

/// Prints the largest deviation from the brute force over a sweep of CoRs (run with
/// `cargo test --release --lib accuracy_sweep -- --ignored --nocapture`).
#[test]
#[ignore]
fn accuracy_sweep() {
    extern crate std;
    let mut worst = [0.0f64; 4];
    for law in [PressureLaw::Linear, PressureLaw::Clipped] {
        for sole in [rect(), circ()] {
            let zs: [[f64; 2]; 3] = match (sole, law) {
                (Sole::Rectangle { l, w }, PressureLaw::Linear) => {
                    [[0.0, 0.0], [0.1 * l, -0.15 * w], [-0.2 * l, 0.1 * w]]
                }
                (Sole::Rectangle { l, w }, _) => [
                    [0.55 * l, 0.4 * w],
                    [-0.9 * l, 0.05 * w],
                    [0.97 * l, -0.97 * w],
                ],
                (Sole::Circle { r }, PressureLaw::Linear) => {
                    [[0.0, 0.0], [0.1 * r, 0.12 * r], [-0.24 * r, 0.0]]
                }
                (Sole::Circle { r }, _) => [[-0.5 * r, 0.4 * r], [0.9 * r, 0.0], [0.0, -0.98 * r]],
                (Sole::Polygon(_), _) => {
                    unreachable!("rectangles and circles here; polygons: host-tests")
                }
            };
            let s = sole.lever_arm();
            for z in zs {
                let c = Contact::new(sole, MU, FZ, z, law).unwrap();
                let mut cs = std::vec::Vec::new();
                for cor in cors(sole) {
                    cs.push(cor);
                }
                for d in [3.9, 4.1, 10.0, 30.0] {
                    cs.push([0.6 * d * s, -0.8 * d * s]);
                    cs.push([-d * s, 0.1 * s]);
                }
                for cor in cs {
                    let b = brute(&c, cor);
                    let f = c.friction_at_cor(cor, Spin::Ccw);
                    let mf = MU * FZ;
                    let ml = mf * s;
                    let got = [f.fx, f.fy, f.m_cor, f.mz];
                    let want = [MU * b[1], -MU * b[0], -MU * b[2], -MU * b[3]];
                    let scale = [mf, mf, ml * (1.0 + libm::hypot(cor[0], cor[1]) / s), ml];
                    for i in 0..4 {
                        let e = (got[i] - want[i]).abs() / scale[i];
                        if e > worst[i] {
                            worst[i] = e;
                            std::println!(
                                "new worst comp {i}: {e:e} {sole:?} {law:?} z {z:?} cor {cor:?}"
                            );
                        }
                    }
                }
            }
        }
    }
    std::println!("worst relative errors fx, fy, m_cor (to μFz(L+|c|)), mz: {worst:?}");
    far_field_agrees_with_closed_forms_far_away();
}

/// Far away the brute force above loses accuracy; there the two independent evaluations of the
/// model (closed forms, which lose ~log10(D/L) digits, and the area quadrature) must agree.
#[test]
fn far_field_agrees_with_closed_forms_far_away() {
    use super::friction::{far_field, near_field};
    let mut worst = 0.0f64;
    for law in [PressureLaw::Linear, PressureLaw::Clipped] {
        for sole in [rect(), circ()] {
            let s = sole.lever_arm();
            let z = match law {
                PressureLaw::Linear => [0.05 * s, -0.04 * s],
                PressureLaw::Clipped => [0.5 * s, 0.3 * s],
            };
            let c = Contact::new(sole, MU, FZ, z, law).unwrap();
            for d in [4.1, 10.0, 30.0] {
                for dir in [[0.6, -0.8], [-1.0, 0.01], [0.0, 1.0]] {
                    let cor = [dir[0] * d * s, dir[1] * d * s];
                    let a = near_field(c.pressure(), cor, false);
                    let b = far_field(c.pressure(), cor, false);
                    // Closed-form cancellation: allow ~1e-15 per unit of D/L.
                    let tol = 1e-13 * (1.0 + d) * (1.0 + d);
                    for (x, y) in [(a.iu[0], b.iu[0]), (a.iu[1], b.iu[1])] {
                        let e = (x - y).abs() / FZ;
                        worst = worst.max(e / (1.0 + d));
                        assert!(e <= tol, "{sole:?} {law:?} d={d}: {x} vs {y}");
                    }
                    // im = ir + c·iu in the closed forms cancels twice: ~(D/L)².
                    let e = (a.im - b.im).abs() / (FZ * s);
                    let tol_im = 1e-13 * (1.0 + d) * (1.0 + d);
                    assert!(
                        e <= tol_im,
                        "{sole:?} {law:?} d={d} im: {} vs {}",
                        a.im,
                        b.im
                    );
                }
            }
        }
    }
    extern crate std;
    std::println!("far field vs closed forms: worst |Δ|/(Fz (1 + D/L)) = {worst:e}");
}

/// Far CoRs (D = 1e3, 1e6 lever arms) against the asymptotic expansion of Eq. 19–20 about the
/// ZMP, `∫ρ q̂ ≈ n̂(−Fz + S_ηη/(2D²)) + t̂ S_ξη/D²` (error O(Fz (L/D)³)), linear law where the
/// pressure's second moments are known in closed form.
#[test]
fn far_cor_matches_asymptotic_expansion() {
    for sole in [rect(), circ()] {
        let s = sole.lever_arm();
        let z = [0.05 * s, -0.03 * s];
        let c = Contact::new(sole, MU, FZ, z, PressureLaw::Linear).unwrap();
        // Second moments of ρ about o: rectangle Fz diag(l²/3, w²/3), circle Fz R²/4 I.
        let (sxx, syy) = match sole {
            Sole::Rectangle { l, w } => (FZ * l * l / 3.0, FZ * w * w / 3.0),
            Sole::Circle { r } => (FZ * r * r / 4.0, FZ * r * r / 4.0),
            Sole::Polygon(_) => unreachable!("rectangles and circles here; polygons: host-tests"),
        };
        // About the ZMP.
        let (sxx, sxy, syy) = (
            sxx - FZ * z[0] * z[0],
            -FZ * z[0] * z[1],
            syy - FZ * z[1] * z[1],
        );
        for d in [1e3, 1e6] {
            for ang in [0.3f64, 2.0, -1.2] {
                let n = [libm::cos(ang), libm::sin(ang)];
                let t = [-n[1], n[0]];
                let dd = d * s;
                let cor = [z[0] + dd * n[0], z[1] + dd * n[1]];
                let s_tt = t[0] * t[0] * sxx + 2.0 * t[0] * t[1] * sxy + t[1] * t[1] * syy;
                let s_nt =
                    n[0] * t[0] * sxx + (n[0] * t[1] + n[1] * t[0]) * sxy + n[1] * t[1] * syy;
                let a = -FZ + s_tt / (2.0 * dd * dd);
                let b = s_nt / (dd * dd);
                let iu = [a * n[0] + b * t[0], a * n[1] + b * t[1]];
                let f = c.friction_at_cor(cor, Spin::Ccw);
                let want = [MU * iu[1], -MU * iu[0]];
                let tol = 10.0 / (d * d * d) + 1e-14;
                assert!(
                    (f.fx - want[0]).abs() <= tol * MU * FZ,
                    "{sole:?} d={d}: {} vs {}",
                    f.fx,
                    want[0]
                );
                assert!(
                    (f.fy - want[1]).abs() <= tol * MU * FZ,
                    "{sole:?} d={d}: {} vs {}",
                    f.fy,
                    want[1]
                );
            }
        }
    }
}

#[test]
fn limits_and_utilization_near_the_edges_of_their_domain() {
    for sole in [rect(), circ()] {
        let z = match sole {
            Sole::Rectangle { l, w } => [0.99 * l, -0.5 * w],
            Sole::Circle { r } => [0.0, 0.99 * r],
            Sole::Polygon(_) => unreachable!("rectangles and circles here; polygons: host-tests"),
        };
        let c = Contact::new(sole, MU, FZ, z, PressureLaw::Clipped).unwrap();
        let mf = MU * FZ;
        let ml = mf * sole.lever_arm();
        for frac in [0.0, 0.5, 0.99, 1.0 - 1e-6, 1.0 - 1e-10] {
            for ang in [0.0f64, 1.0, 2.5, 4.0] {
                let f = [frac * mf * libm::cos(ang), frac * mf * libm::sin(ang)];
                let lim = c.limits(f).unwrap();
                assert!(lim.mz_min.is_finite() && lim.mz_max.is_finite());
                let lo = c.friction_at_cor(lim.cor_min, Spin::Ccw);
                let hi = c.friction_at_cor(lim.cor_max, Spin::Cw);
                assert!(
                    libm::hypot(lo.fx - f[0], lo.fy - f[1]) <= 1e-10 * mf,
                    "{sole:?} {f:?}"
                );
                assert!(
                    libm::hypot(hi.fx - f[0], hi.fy - f[1]) <= 1e-10 * mf,
                    "{sole:?} {f:?}"
                );
                assert!((hi.mz - lim.mz_max).abs() <= 1e-8 * ml);
                // u = 1 at both limits, u = 10 at ten times the load.
                for m in [lim.mz_min, lim.mz_max] {
                    if frac > 0.0 && frac < 0.999 {
                        let u = c.utilization(f, m).unwrap();
                        assert!((u - 1.0).abs() <= 1e-9, "{sole:?} {f:?} {m}: {u}");
                        let u10 = c.utilization([10.0 * f[0], 10.0 * f[1]], 10.0 * m).unwrap();
                        assert!((u10 - 10.0).abs() <= 1e-8, "{u10}");
                    }
                }
            }
        }
    }
}

/// Inputs that once panicked in `f64::clamp` (a NaN bound in the utilization
/// bracket) are refused up front, naming the input.
#[test]
fn extreme_contact_inputs_are_out_of_range() {
    use super::range::Field;
    let out = |field| Some(ContactError::OutOfRange { field });
    let e = |sole: Sole, mu, fz| Contact::new(sole, mu, fz, [0.0, 0.0], PressureLaw::Clipped).err();
    assert_eq!(e(Sole::Circle { r: 1e300 }, MU, FZ), out(Field::SoleR));
    assert_eq!(e(Sole::Circle { r: 1e-100 }, MU, FZ), out(Field::SoleR));
    assert_eq!(
        e(
            Sole::Rectangle {
                l: 1e-100,
                w: 1e-100
            },
            MU,
            FZ
        ),
        out(Field::SoleL)
    );
    assert_eq!(
        e(Sole::Rectangle { l: 0.1, w: 1e4 }, MU, FZ),
        out(Field::SoleW)
    );
    assert_eq!(
        e(Sole::Rectangle { l: 1.0, w: 1e-4 }, MU, FZ),
        out(Field::SoleAspect)
    );
    assert_eq!(e(circ(), MU, 1e308), out(Field::Fz));
    assert_eq!(e(circ(), MU, 1e-12), out(Field::Fz));
    assert_eq!(e(circ(), 1e308, FZ), out(Field::Mu));
    assert_eq!(e(circ(), 1e306, FZ), out(Field::Mu));
    assert_eq!(e(circ(), 5e-324, FZ), out(Field::Mu));
    // The ends of the range are accepted and answer finite utilizations.
    for (sole, mu, fz) in [
        (Sole::Circle { r: 1e3 }, 10.0, 1e9),
        (Sole::Circle { r: 1e-6 }, 1e-3, 1e-6),
        (Sole::Rectangle { l: 1e-6, w: 1e-3 }, 1e-3, 1e9),
        (Sole::Rectangle { l: 1e3, w: 1.0 }, 10.0, 1e-6),
    ] {
        let c = Contact::new(sole, mu, fz, [0.0, 0.0], PressureLaw::Clipped).unwrap();
        for (f, mz) in [
            ([1e12, -1e12], 1e15),
            ([5e-324, 0.0], -5e-324),
            ([0.0, -0.0], 1e-300),
            ([1.0, 2.0], 0.5),
        ] {
            let u = c.utilization(f, mz).unwrap();
            assert!(
                u.is_finite() && u >= 0.0,
                "{sole:?} {mu} {fz} {f:?} {mz}: {u}"
            );
        }
        assert_eq!(
            c.utilization([1e13, 0.0], 0.0),
            Err(ContactError::OutOfRange {
                field: Field::Force
            })
        );
        assert_eq!(
            c.utilization([0.0, 0.0], -1e16),
            Err(ContactError::OutOfRange { field: Field::Mz })
        );
    }
}

/// A tiny load is scaled by a power of two: the same utilization as the load scaled up.
#[test]
fn subnormal_loads_keep_homogeneity() {
    let c = Contact::new(circ(), MU, FZ, [0.03, -0.01], PressureLaw::Clipped).unwrap();
    let (f, mz) = ([20.0, -30.0], 1.5);
    let u = c.utilization(f, mz).unwrap();
    for e in [-400, -1000, -1060] {
        let k = libm::scalbn(1.0, e);
        let us = c.utilization([f[0] * k, f[1] * k], mz * k).unwrap();
        // Relative 1e-9, or a few units of the smallest subnormal for a subnormal result.
        let tol = 1e-9 * u * k + 4.0 * f64::from_bits(1);
        assert!((us - u * k).abs() <= tol, "2^{e}: {us:e} vs {:e}", u * k);
    }
}

/// Pure translation for huge and subnormal sliding directions: `|F| = μ Fz` along `−v`.
#[test]
fn translation_of_extreme_directions() {
    let c = Contact::new(rect(), MU, FZ, [0.01, 0.0], PressureLaw::Linear).unwrap();
    for v in [
        [1e308, 1e308],
        [-f64::MAX, 1.0],
        [5e-324, 5e-324],
        [0.0, -5e-324],
        [3.0, -4.0],
    ] {
        let w = c.translation(v).unwrap();
        let n = libm::hypot(w.fx, w.fy);
        assert!((n - MU * FZ).abs() <= 1e-12 * MU * FZ, "{v:?}: {w:?}");
        assert!(w.fx * v[0] <= 0.0 && w.fy * v[1] <= 0.0, "{v:?}: {w:?}");
    }
    assert_eq!(c.translation([0.0, -0.0]), Err(ContactError::ZeroVelocity));
}

/// `friction_at_cor` beyond `COR_MAX` is NaN (documented), within it finite.
#[test]
fn friction_at_far_cors() {
    for c in contacts() {
        for cor in [[1e12, -1e12], [5e-324, 0.0], [-0.0, 1e-300]] {
            let f = c.friction_at_cor(cor, Spin::Cw);
            assert!(
                f.fx.is_finite() && f.fy.is_finite() && f.mz.is_finite() && f.m_cor.is_finite(),
                "{cor:?}: {f:?}"
            );
        }
        let f = c.friction_at_cor([1e300, 0.0], Spin::Ccw);
        assert!(f.fx.is_nan() && f.m_cor.is_nan());
    }
}

/// A ZMP computed on the kern boundary is a valid linear law.
#[test]
fn kern_boundary_is_accepted_for_linear_pressure() {
    let n = 20_000;
    let mut refused_by_exact_test = 0;
    for r in [0.12, 0.1, 1.0, 7.3e-3, 0.333] {
        let sole = Sole::circle(r).unwrap();
        for i in 0..n {
            let th = 2.0 * core::f64::consts::PI * i as f64 / n as f64;
            let z = [r / 4.0 * libm::cos(th), r / 4.0 * libm::sin(th)];
            refused_by_exact_test += usize::from(!sole.in_kern(z));
            let c = Contact::new(sole, MU, FZ, z, PressureLaw::Linear)
                .unwrap_or_else(|e| panic!("r {r} θ {th}: {e:?}"));
            // Non-negative pressure on the rim, to rounding.
            let far = [-r * libm::cos(th), -r * libm::sin(th)];
            let rho0 = FZ / (core::f64::consts::PI * r * r);
            assert!(c.pressure().affine(far) >= -1e-13 * rho0);
            // Clearly beyond the boundary (1e-12 relative) is still refused.
            let out = [z[0] * (1.0 + 1e-12), z[1] * (1.0 + 1e-12)];
            assert_eq!(
                Contact::new(sole, MU, FZ, out, PressureLaw::Linear).err(),
                Some(ContactError::ZmpOutsideKern)
            );
        }
    }
    for (l, w) in [(0.104, 0.0708), (0.13, 0.05), (1.0, 1.0), (0.3, 0.017)] {
        let sole = Sole::rectangle(l, w).unwrap();
        for i in 0..=n {
            let t = i as f64 / n as f64;
            for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
                let z = [sx * l * t / 3.0, sy * w * (1.0 - t) / 3.0];
                refused_by_exact_test += usize::from(!sole.in_kern(z));
                assert!(
                    Contact::new(sole, MU, FZ, z, PressureLaw::Linear).is_ok(),
                    "{l}×{w} {z:?}"
                );
                let out = [z[0] * (1.0 + 1e-12), z[1] * (1.0 + 1e-12)];
                assert_eq!(
                    Contact::new(sole, MU, FZ, out, PressureLaw::Linear).err(),
                    Some(ContactError::ZmpOutsideKern)
                );
            }
        }
    }
    // The exact (slack-free) test refuses a good share of these points: the slack matters.
    assert!(refused_by_exact_test > 1000, "{refused_by_exact_test}");
}

#[test]
fn errors_display_with_hints() {
    use super::range::Field;
    let s = |e: ContactError| alloc_free_display(e);
    assert!(s(ContactError::NonPositiveFz).contains("action-force sign"));
    assert!(s(ContactError::ZmpOutsideSole).contains("px = -My/Fz"));
    assert!(s(ContactError::OutOfRange { field: Field::Fz }).contains("Fz is outside"));
    assert!(s(ContactError::OutOfRange { field: Field::Mu }).contains("1e1"));
}

/// `Display` into a fixed buffer (the library is `no_std` without `alloc`).
fn alloc_free_display(e: ContactError) -> heapless::String<256> {
    use core::fmt::Write;
    let mut out = heapless::String::new();
    write!(out, "{e}").unwrap();
    out
}
