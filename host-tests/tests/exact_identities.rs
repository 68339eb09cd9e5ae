//! Identities and known values the exact model must satisfy (docs/model.md): the moment
//! transfer `Moz = M_CoR + xc Fy − yc Fx`, spin flip and central symmetry, the rectangle's mirror
//! and the circle's rotational symmetry, limits → pure translation (Eqs. 14–18), the utilization
//! gauge (`u = 1` on the limit surface, linear in the load), clipped == linear in the kern, the
//! closed-form maxima for a centred ZMP, and the limits' CoRs reproducing their wrenches.
//!
//! Tolerances: forces relative to `μ Fz`, moments relative to `μ Fz L` (`L = sole.lever_arm()`).

use core::f64::consts::PI;
use proptest::prelude::*;
use soleguard::{Contact, ContactError, CorFriction, PressureLaw, Sole, Spin};

mod common;
use common::{edge_point, kern_point};

const TOL: f64 = 1e-9;

/// A random loaded sole: shape and size, law, ZMP (in the kern for linear, up to 95 % of the
/// way to the edge for clipped), μ and Fz.
#[derive(Clone, Copy, Debug)]
struct Setup {
    sole: Sole,
    mu: f64,
    fz: f64,
    zmp: [f64; 2],
    law: PressureLaw,
}

impl Setup {
    fn contact(&self) -> Contact {
        Contact::new(self.sole, self.mu, self.fz, self.zmp, self.law).unwrap()
    }
    fn with_zmp(&self, zmp: [f64; 2]) -> Contact {
        Contact::new(self.sole, self.mu, self.fz, zmp, self.law).unwrap()
    }
    fn force_scale(&self) -> f64 {
        self.mu * self.fz
    }
    fn moment_scale(&self) -> f64 {
        self.mu * self.fz * self.sole.lever_arm()
    }
}

fn setup_with(shape: impl Strategy<Value = u8>) -> impl Strategy<Value = Setup> {
    (
        shape,
        0.03f64..0.2,
        0.03f64..0.2,
        any::<bool>(),
        0.0f64..2.0 * PI,
        0.0f64..1.0,
        0.1f64..1.0,
        10.0f64..1000.0,
    )
        .prop_map(|(shape, a, b, clipped, ang, frac, mu, fz)| {
            let sole = match shape {
                0 => Sole::circle(a).unwrap(),
                // A test polygon (its origin off the centroid for two of them), scaled.
                3 => {
                    let polygons = common::test_polygons();
                    let k = ((b * 1e4) as usize) % polygons.len();
                    polygons[k].1.scaled(a / 0.1)
                }
                _ => Sole::rectangle(a, b).unwrap(),
            };
            let dir = [ang.cos(), ang.sin()];
            let (zmp, law) = if clipped {
                (edge_point(sole, dir, 0.95 * frac), PressureLaw::Clipped)
            } else {
                (kern_point(sole, dir, frac), PressureLaw::Linear)
            };
            Setup {
                sole,
                mu,
                fz,
                zmp,
                law,
            }
        })
}

/// Circles, rectangles (twice as often) and polygons.
fn setup() -> impl Strategy<Value = Setup> {
    setup_with(0u8..4)
}

/// A CoR within `k` lever arms of `o`, as fractions of the lever arm.
fn cor_frac(k: f64) -> impl Strategy<Value = [f64; 2]> {
    [-k..k, -k..k]
}

fn spin() -> impl Strategy<Value = Spin> {
    prop_oneof![Just(Spin::Ccw), Just(Spin::Cw)]
}

fn scale2(a: [f64; 2], s: f64) -> [f64; 2] {
    [a[0] * s, a[1] * s]
}

fn rot(a: [f64; 2], ang: f64) -> [f64; 2] {
    let (s, c) = ang.sin_cos();
    [c * a[0] - s * a[1], s * a[0] + c * a[1]]
}

fn flip(s: Spin) -> Spin {
    match s {
        Spin::Ccw => Spin::Cw,
        Spin::Cw => Spin::Ccw,
    }
}

/// `|got - want| ≤ TOL · scale`, with a message naming the quantity.
fn close(what: &str, got: f64, want: f64, scale: f64) -> Result<(), TestCaseError> {
    prop_assert!(
        (got - want).abs() <= TOL * scale,
        "{what}: got {got}, want {want} (rel err {:.2e})",
        (got - want).abs() / scale
    );
    Ok(())
}

fn close_friction(
    what: &str,
    s: &Setup,
    got: CorFriction,
    want: [f64; 4],
) -> Result<(), TestCaseError> {
    let (fs, ms) = (s.force_scale(), s.moment_scale());
    close(&format!("{what} fx"), got.fx, want[0], fs)?;
    close(&format!("{what} fy"), got.fy, want[1], fs)?;
    close(&format!("{what} mz"), got.mz, want[2], ms)?;
    close(&format!("{what} m_cor"), got.m_cor, want[3], ms)
}

/// A tangential force strictly inside the friction disc: fraction `frac` of `μ Fz` at `ang`.
fn force(s: &Setup, frac: f64, ang: f64) -> [f64; 2] {
    scale2([ang.cos(), ang.sin()], frac * s.force_scale())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn moment_transfer_and_spin_flip(s in setup(), c in cor_frac(4.0), sp in spin()) {
        let contact = s.contact();
        let c = scale2(c, s.sole.lever_arm());
        let f = contact.friction_at_cor(c, sp);
        // Moz = M_CoR + xc Fy − yc Fx (docs/model.md; the paper prints the sign wrong).
        let scale = s.moment_scale() * (1.0 + c[0].hypot(c[1]) / s.sole.lever_arm());
        close("Moz transfer", f.mz, f.m_cor + c[0] * f.fy - c[1] * f.fx, scale)?;
        // |F| ≤ μ Fz, M_CoR opposes the spin.
        prop_assert!(f.fx.hypot(f.fy) <= s.force_scale() * (1.0 + TOL));
        let opposes = match sp {
            Spin::Ccw => f.m_cor < 0.0,
            Spin::Cw => f.m_cor > 0.0,
        };
        prop_assert!(opposes, "M_CoR = {} for {:?}", f.m_cor, sp);
        // Spin flip negates all four.
        let g = contact.friction_at_cor(c, flip(sp));
        close_friction("spin flip", &s, g, [-f.fx, -f.fy, -f.mz, -f.m_cor])?;
    }

    #[test]
    // Circles and rectangles: the sole itself must be symmetric about o.
    fn central_symmetry(s in setup_with(0u8..3), c in cor_frac(3.0), sp in spin(),
                        frac in 0.0f64..0.99, ang in 0.0f64..2.0 * PI) {
        // Rotating everything by π about o: forces negate, moments stay.
        let (a, b) = (s.contact(), s.with_zmp(scale2(s.zmp, -1.0)));
        let c = scale2(c, s.sole.lever_arm());
        let f = a.friction_at_cor(c, sp);
        let g = b.friction_at_cor(scale2(c, -1.0), sp);
        close_friction("rotated by π", &s, g, [-f.fx, -f.fy, f.mz, f.m_cor])?;
        // The limit surface is centrally symmetric: Mz_min(F) = −Mz_max(−F).
        let fv = force(&s, frac, ang);
        let l = a.limits(fv).unwrap();
        let m = a.limits(scale2(fv, -1.0)).unwrap();
        close("Mz_min(F) vs -Mz_max(-F)", l.mz_min, -m.mz_max, s.moment_scale())?;
        close("Mz_max(F) vs -Mz_min(-F)", l.mz_max, -m.mz_min, s.moment_scale())?;
        let lb = b.limits(scale2(fv, -1.0)).unwrap();
        close("limits rotated by π: min", lb.mz_min, l.mz_min, s.moment_scale())?;
        close("limits rotated by π: max", lb.mz_max, l.mz_max, s.moment_scale())?;
    }

    #[test]
    fn rectangle_mirror_symmetry(s in setup_with(1u8..2), c in cor_frac(3.0), sp in spin(),
                                 frac in 0.0f64..0.99, ang in 0.0f64..2.0 * PI) {
        // Mirroring x → −x (or y → −y) reverses the spin and the sign of z-moments; the mirrored
        // force is the mirror image of the force.
        let contact = s.contact();
        let c = scale2(c, s.sole.lever_arm());
        let f = contact.friction_at_cor(c, sp);
        let fv = force(&s, frac, ang);
        let l = contact.limits(fv).unwrap();
        for m in [[-1.0, 1.0], [1.0, -1.0]] {
            let mir = |p: [f64; 2]| [m[0] * p[0], m[1] * p[1]];
            let b = s.with_zmp(mir(s.zmp));
            let g = b.friction_at_cor(mir(c), flip(sp));
            close_friction(&format!("mirror {m:?}"), &s, g, [m[0] * f.fx, m[1] * f.fy, -f.mz, -f.m_cor])?;
            let lm = b.limits(mir(fv)).unwrap();
            close("mirrored mz_max", lm.mz_max, -l.mz_min, s.moment_scale())?;
            close("mirrored mz_min", lm.mz_min, -l.mz_max, s.moment_scale())?;
        }
    }

    #[test]
    fn circle_rotational_symmetry(s in setup_with(0u8..1), c in cor_frac(3.0), sp in spin(),
                                  alpha in -PI..PI, frac in 0.0f64..0.99, ang in 0.0f64..2.0 * PI) {
        // Rotating ZMP, CoR and force about o by α rotates the force and leaves the moments.
        let a = s.contact();
        let b = s.with_zmp(rot(s.zmp, alpha));
        let c = scale2(c, s.sole.lever_arm());
        let f = a.friction_at_cor(c, sp);
        let g = b.friction_at_cor(rot(c, alpha), sp);
        let fr = rot([f.fx, f.fy], alpha);
        close_friction("rotated circle", &s, g, [fr[0], fr[1], f.mz, f.m_cor])?;
        let fv = force(&s, frac, ang);
        let la = a.limits(fv).unwrap();
        let lb = b.limits(rot(fv, alpha)).unwrap();
        close("rotated circle mz_min", lb.mz_min, la.mz_min, s.moment_scale())?;
        close("rotated circle mz_max", lb.mz_max, la.mz_max, s.moment_scale())?;
    }

    #[test]
    fn utilization_is_one_on_the_limit_surface(s in setup(), c in cor_frac(5.0), sp in spin()) {
        // Every CoR's friction wrench lies on the limit surface.
        let contact = s.contact();
        let f = contact.friction_at_cor(scale2(c, s.sole.lever_arm()), sp);
        let u = contact.utilization([f.fx, f.fy], f.mz).unwrap();
        prop_assert!((u - 1.0).abs() <= TOL, "u = {u} for the wrench of CoR {c:?} {sp:?}");
    }

    #[test]
    fn utilization_is_a_gauge(s in setup(), fx in -2.0f64..2.0, fy in -2.0f64..2.0,
                              mz in -2.0f64..2.0, t in 0.05f64..20.0) {
        // u(t w) = t u(w), for loads inside and outside the surface; u(0) = 0.
        let contact = s.contact();
        let f = [fx * s.force_scale(), fy * s.force_scale()];
        let m = mz * s.moment_scale();
        let u = contact.utilization(f, m).unwrap();
        let ut = contact.utilization(scale2(f, t), t * m).unwrap();
        prop_assert!(u > 0.0);
        prop_assert!((ut - t * u).abs() <= TOL * t * u, "u(w) = {u}, u({t} w) = {ut}");
        prop_assert_eq!(contact.utilization([0.0, 0.0], 0.0).unwrap(), 0.0);
        // μ_required = u μ does not depend on the μ assumed.
        let other = Contact::new(s.sole, 0.5 * s.mu, s.fz, s.zmp, s.law).unwrap();
        let u2 = other.utilization(f, m).unwrap();
        prop_assert!((u2 * 0.5 * s.mu - u * s.mu).abs() <= TOL * u * s.mu, "{u} at μ, {u2} at μ/2");
    }

    #[test]
    fn utilization_scales_the_load_onto_the_surface(s in setup(), fx in -2.0f64..2.0,
                                                    fy in -2.0f64..2.0, mz in -2.0f64..2.0) {
        // w / u(w) lies on the limit surface: its moment is one of the two limits of its force.
        let contact = s.contact();
        let f = [fx * s.force_scale(), fy * s.force_scale()];
        let m = mz * s.moment_scale();
        let u = contact.utilization(f, m).unwrap();
        let g = scale2(f, 1.0 / u);
        let n = g[0].hypot(g[1]) / s.force_scale();
        prop_assert!(n <= 1.0 + TOL, "|F|/u = {n} μFz");
        if n < 1.0 - 1e-6 {
            let l = contact.limits(g).unwrap();
            let mu = m / u;
            let d = (mu - l.mz_max).abs().min((mu - l.mz_min).abs());
            prop_assert!(d <= TOL * s.moment_scale(),
                "u = {u}: w/u = ({g:?}, {mu}) vs limits [{}, {}]", l.mz_min, l.mz_max);
        } else {
            // At the rim the only moment is the translation moment px Fy − py Fx.
            let t = s.zmp[0] * g[1] - s.zmp[1] * g[0];
            prop_assert!((m / u - t).abs() <= 1e-3 * s.moment_scale());
        }
    }

    #[test]
    fn utilization_agrees_with_the_limits(s in setup(), frac in 0.0f64..0.98,
                                          ang in 0.0f64..2.0 * PI, pos in 0.01f64..0.99) {
        // Inside [Mz_min, Mz_max] u < 1, at the ends u = 1, beyond them u > 1.
        let contact = s.contact();
        let fv = force(&s, frac, ang);
        let l = contact.limits(fv).unwrap();
        prop_assert!(l.mz_min < l.mz_max);
        let u = |m: f64| contact.utilization(fv, m).unwrap();
        prop_assert!((u(l.mz_max) - 1.0).abs() <= TOL, "u(Mz_max) = {}", u(l.mz_max));
        prop_assert!((u(l.mz_min) - 1.0).abs() <= TOL, "u(Mz_min) = {}", u(l.mz_min));
        let inside = l.mz_min + pos * (l.mz_max - l.mz_min);
        prop_assert!(u(inside) < 1.0);
        let gap = 0.01 * s.moment_scale();
        prop_assert!(u(l.mz_max + gap) > 1.0 && u(l.mz_min - gap) > 1.0);
    }

    #[test]
    fn limit_cors_reproduce_the_limits(s in setup(), frac in 0.0f64..0.99, ang in 0.0f64..2.0 * PI) {
        // The maximum is produced by clockwise rotation about cor_max, the minimum by
        // counter-clockwise rotation about cor_min (at F = 0 the CW moment is the positive one,
        // and the two branches meet only at |F| = μ Fz).
        let contact = s.contact();
        let fv = force(&s, frac, ang);
        let l = contact.limits(fv).unwrap();
        let hi = contact.friction_at_cor(l.cor_max, Spin::Cw);
        let lo = contact.friction_at_cor(l.cor_min, Spin::Ccw);
        for (name, g, m) in [("max", hi, l.mz_max), ("min", lo, l.mz_min)] {
            close(&format!("cor_{name} fx"), g.fx, fv[0], s.force_scale())?;
            close(&format!("cor_{name} fy"), g.fy, fv[1], s.force_scale())?;
            close(&format!("cor_{name} mz"), g.mz, m, s.moment_scale())?;
        }
    }

    #[test]
    fn limits_invert_friction_at_cor(s in setup(), c in cor_frac(3.0), sp in spin()) {
        // For the force of a CoR's friction, that CoR is the limit CoR of its spin (clockwise
        // → maximum, counter-clockwise → minimum) and its moment is the limit.
        let contact = s.contact();
        let lev = s.sole.lever_arm();
        let c = scale2(c, lev);
        let f = contact.friction_at_cor(c, sp);
        let l = contact.limits([f.fx, f.fy]).unwrap();
        let (m, cor) = match sp {
            Spin::Cw => (l.mz_max, l.cor_max),
            Spin::Ccw => (l.mz_min, l.cor_min),
        };
        close("limit moment of a CoR's force", m, f.mz, s.moment_scale())?;
        let d = (cor[0] - c[0]).hypot(cor[1] - c[1]);
        prop_assert!(d <= 1e-8 * lev, "limit CoR {cor:?} vs {c:?} ({sp:?})");
    }

    #[test]
    fn clipped_equals_linear_in_the_kern(s in setup(), c in cor_frac(3.0), sp in spin(),
                                         frac in 0.0f64..0.99, ang in 0.0f64..2.0 * PI,
                                         kf in 0.0f64..1.0, kang in 0.0f64..2.0 * PI) {
        let zmp = kern_point(s.sole, [kang.cos(), kang.sin()], kf);
        let lin = Contact::new(s.sole, s.mu, s.fz, zmp, PressureLaw::Linear).unwrap();
        let cl = Contact::new(s.sole, s.mu, s.fz, zmp, PressureLaw::Clipped).unwrap();
        let c = scale2(c, s.sole.lever_arm());
        let rho = s.fz / s.sole.area();
        for p in [[0.0, 0.0], zmp, c] {
            close("pressure", cl.pressure_at(p), lin.pressure_at(p), rho)?;
        }
        let (a, b) = (lin.friction_at_cor(c, sp), cl.friction_at_cor(c, sp));
        close_friction("clipped vs linear", &s, b, [a.fx, a.fy, a.mz, a.m_cor])?;
        let fv = force(&s, frac, ang);
        let (la, lb) = (lin.limits(fv).unwrap(), cl.limits(fv).unwrap());
        close("clipped vs linear mz_min", lb.mz_min, la.mz_min, s.moment_scale())?;
        close("clipped vs linear mz_max", lb.mz_max, la.mz_max, s.moment_scale())?;
    }

    #[test]
    fn pure_translation(s in setup(), ang in 0.0f64..2.0 * PI, speed in 1e-3f64..1e3) {
        // Eqs. 14–18: |F| = μ Fz against the sliding direction, through the ZMP; u = 1.
        let contact = s.contact();
        let v = scale2([ang.cos(), ang.sin()], speed);
        let w = contact.translation(v).unwrap();
        close("translation fx", w.fx, -s.force_scale() * ang.cos(), s.force_scale())?;
        close("translation fy", w.fy, -s.force_scale() * ang.sin(), s.force_scale())?;
        close("translation mz", w.mz, s.zmp[0] * w.fy - s.zmp[1] * w.fx, s.moment_scale())?;
        let u = contact.utilization([w.fx, w.fy], w.mz).unwrap();
        prop_assert!((u - 1.0).abs() <= TOL, "u = {u} for pure translation");
    }
}

#[test]
fn limits_tend_to_translation() {
    // As |F| → μ Fz both limits close on the translation moment px Fy − py Fx (the CoRs run off
    // to infinity); the gap shrinks roughly like sqrt(1 − |F|/(μ Fz)).
    let cases = [
        (
            Sole::rectangle(0.104, 0.0708).unwrap(),
            [0.01, -0.005],
            PressureLaw::Linear,
        ),
        (
            Sole::rectangle(0.104, 0.0708).unwrap(),
            [0.08, 0.05],
            PressureLaw::Clipped,
        ),
        (
            Sole::circle(0.12).unwrap(),
            [-0.02, 0.01],
            PressureLaw::Linear,
        ),
        (
            Sole::circle(0.12).unwrap(),
            [0.05, -0.09],
            PressureLaw::Clipped,
        ),
    ];
    let (mu, fz) = (0.6, 176.4);
    for (sole, zmp, law) in cases {
        let contact = Contact::new(sole, mu, fz, zmp, law).unwrap();
        let ms = mu * fz * sole.lever_arm();
        for ang in [0.3f64, 2.0, -1.2] {
            let w = contact.translation([ang.cos(), ang.sin()]).unwrap();
            let mut prev = f64::INFINITY;
            for eps in [1e-2, 1e-4, 1e-6, 1e-8] {
                let l = contact
                    .limits([(1.0 - eps) * w.fx, (1.0 - eps) * w.fy])
                    .unwrap();
                let dev = (l.mz_max - w.mz).abs().max((l.mz_min - w.mz).abs()) / ms;
                assert!(l.mz_min <= w.mz + TOL * ms && w.mz <= l.mz_max + TOL * ms);
                assert!(
                    dev < 0.3 * prev,
                    "{sole:?} {zmp:?} ε={eps}: deviation {dev:.3e} after {prev:.3e}"
                );
                prev = dev;
            }
            assert!(
                prev < 1e-3,
                "{sole:?} {zmp:?}: deviation {prev:.3e} at ε = 1e-8"
            );
        }
    }
}

#[test]
fn closed_form_maxima_at_the_centre() {
    // ZMP at o, F = 0: circle (2/3) μ Fz R; rectangle
    // μ Fz/(4 l w) (2/3) [2 l w d + l³ ln((w + d)/l) + w³ ln((l + d)/w)], d = √(l² + w²);
    // attained with the CoR at o (Eq. 37).
    let (mu, fz) = (0.6, 176.4);
    let mut cases = vec![];
    for r in [0.12f64, 0.03, 0.5] {
        cases.push((Sole::circle(r).unwrap(), (2.0 / 3.0) * mu * fz * r));
    }
    for (l, w) in [(0.104f64, 0.0708f64), (0.05, 0.15), (0.2, 0.2)] {
        let d = l.hypot(w);
        let m = mu * fz / (4.0 * l * w)
            * (2.0 / 3.0)
            * (2.0 * l * w * d + l.powi(3) * ((w + d) / l).ln() + w.powi(3) * ((l + d) / w).ln());
        cases.push((Sole::rectangle(l, w).unwrap(), m));
    }
    for (sole, want) in cases {
        let lev = sole.lever_arm();
        for law in [PressureLaw::Linear, PressureLaw::Clipped] {
            let contact = Contact::new(sole, mu, fz, [0.0, 0.0], law).unwrap();
            let l = contact.limits([0.0, 0.0]).unwrap();
            let ms = mu * fz * lev;
            assert!(
                (l.mz_max - want).abs() <= TOL * ms,
                "{sole:?}: Mz_max {} vs {want}",
                l.mz_max
            );
            assert!(
                (l.mz_min + want).abs() <= TOL * ms,
                "{sole:?}: Mz_min {} vs {}",
                l.mz_min,
                -want
            );
            for c in [l.cor_max, l.cor_min] {
                assert!(
                    c[0].hypot(c[1]) <= TOL * lev,
                    "{sole:?}: CoR {c:?} is not o"
                );
            }
            let f = contact.friction_at_cor([0.0, 0.0], Spin::Cw);
            assert!((f.mz - want).abs() <= TOL * ms && (f.m_cor - want).abs() <= TOL * ms);
            assert!(f.fx.abs() <= TOL * mu * fz && f.fy.abs() <= TOL * mu * fz);
            // No CoR gives more yaw moment than o.
            for k in 0..16 {
                let c = scale2(
                    [(k as f64).cos(), (k as f64).sin()],
                    0.05 * lev * (1 + k % 4) as f64,
                );
                assert!(contact.friction_at_cor(c, Spin::Cw).mz < want);
            }
        }
    }
}

#[test]
fn the_model_refuses_undefined_inputs() {
    let rect = Sole::rectangle(0.104, 0.0708).unwrap();
    let new = |mu, fz, zmp, law| Contact::new(rect, mu, fz, zmp, law);
    let lin = PressureLaw::Linear;
    assert_eq!(
        new(0.6, 0.0, [0.0, 0.0], lin),
        Err(ContactError::NonPositiveFz)
    );
    assert_eq!(
        new(0.6, -3.0, [0.0, 0.0], lin),
        Err(ContactError::NonPositiveFz)
    );
    assert_eq!(
        new(0.0, 10.0, [0.0, 0.0], lin),
        Err(ContactError::NonPositiveMu)
    );
    assert_eq!(
        new(f64::NAN, 10.0, [0.0, 0.0], lin),
        Err(ContactError::NonFinite)
    );
    assert_eq!(
        new(0.6, f64::INFINITY, [0.0, 0.0], lin),
        Err(ContactError::NonFinite)
    );
    assert_eq!(
        new(0.6, 10.0, [f64::NAN, 0.0], lin),
        Err(ContactError::NonFinite)
    );
    for law in [lin, PressureLaw::Clipped] {
        assert_eq!(
            new(0.6, 10.0, [0.2, 0.0], law),
            Err(ContactError::ZmpOutsideSole)
        );
        assert_eq!(
            new(0.6, 10.0, [0.104, 0.0], law),
            Err(ContactError::ZmpOutsideSole)
        );
    }
    assert_eq!(
        new(0.6, 10.0, [0.05, 0.0], lin),
        Err(ContactError::ZmpOutsideKern)
    );
    let c = new(0.6, 10.0, [0.05, 0.0], PressureLaw::Clipped).unwrap();
    assert_eq!(c.limits([6.0, 0.0]), Err(ContactError::ForceAtLimit));
    assert_eq!(c.limits([3.6, 4.8]), Err(ContactError::ForceAtLimit));
    assert_eq!(c.limits([f64::NAN, 0.0]), Err(ContactError::NonFinite));
    assert_eq!(c.translation([0.0, 0.0]), Err(ContactError::ZeroVelocity));
    assert_eq!(
        c.translation([f64::INFINITY, 0.0]),
        Err(ContactError::NonFinite)
    );
    assert_eq!(
        c.utilization([0.0, 0.0], f64::NAN),
        Err(ContactError::NonFinite)
    );
    // Pressure is zero off the sole and never negative.
    assert_eq!(c.pressure_at([0.2, 0.0]), 0.0);
    assert_eq!(c.pressure_at([-0.1, 0.0]), 0.0);
    // Friction stays finite at and next to every CoR singularity.
    for cor in [
        [0.0, 0.0],
        [0.05, 0.0],
        [0.104, 0.0708],
        [0.104, 0.0],
        [1e9, -1e9],
    ] {
        for spin in [Spin::Ccw, Spin::Cw] {
            let f = c.friction_at_cor(cor, spin);
            assert!(
                f.fx.is_finite() && f.fy.is_finite() && f.mz.is_finite() && f.m_cor.is_finite()
            );
        }
    }
}
