//! The numbers behind the paper's figures (Figs. 5–9, 11–13), checked at their closed-form ends:
//! pure rotation about the centre gives the closed-form maximum moment (Eq. 37, docs/model.md), pure
//! translation gives `|F| = μ Fz` with no moment about the centre (ZMP at the centre).

use soleguard::{Sole, Spin};
use soleguard_host_tests::baselines::mz_max_centred;
use soleguard_host_tests::figures::*;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn coupled_curves_end_at_the_closed_forms() {
    let cases = [
        (circle_contact(), Sole::Circle { r: R }, [1.0, 0.0], R),
        (
            rect_contact(),
            Sole::Rectangle { l: L, w: W },
            [1.0, 0.0],
            L,
        ),
        (
            rect_contact(),
            Sole::Rectangle { l: L, w: W },
            [0.0, 1.0],
            L,
        ),
    ];
    for (c, sole, dir, scale) in cases {
        let curve = coupled_curve(&c, dir, &lambda_grid(scale, 400));
        let first = curve[0];
        let last = curve[curve.len() - 1];
        let mz_max = mz_max_centred(&sole, MU, FZ);
        // Pure rotation about o: no force, the closed-form largest moment.
        assert!(
            first.force < 1e-9 * MU * FZ,
            "{sole:?}: F at CoR = o is {}",
            first.force
        );
        assert!(
            rel(first.mz, mz_max) < 1e-6,
            "{sole:?}: {} vs {mz_max}",
            first.mz
        );
        // CoR ~1000 sizes away: pure translation, |F| -> μ Fz, Moz -> px Fy - py Fx = 0.
        assert!(rel(last.force, MU * FZ) < 1e-3, "{sole:?}: {}", last.force);
        assert!(last.mz.abs() < 2e-3 * mz_max, "{sole:?}: {}", last.mz);
        // The coupling the paper describes: force rises, moment falls as the CoR moves out.
        for w in curve.windows(2) {
            assert!(w[1].force >= w[0].force - 1e-9 && w[1].mz <= w[0].mz + 1e-9);
        }
    }
    // The paper's numbers (Sect. 4.2 quotes the circle's limit): (2/3) μ Fz R = 8.467 N·m.
    assert!((mz_max_centred(&Sole::Circle { r: R }, MU, FZ) - 8.4672).abs() < 1e-4);
}

#[test]
fn ellipsoid_and_wrench_cone_lie_outside_the_exact_limit_surface() {
    // Both alternatives promise more yaw capacity than distributed friction delivers.
    for (dir, fdir) in [([1.0, 0.0], [0.0, 1.0]), ([0.0, 1.0], [1.0, 0.0])] {
        let c = rect_contact();
        let mz_max = mz_max_centred(&Sole::Rectangle { l: L, w: W }, MU, FZ);
        for p in coupled_curve(&c, dir, &lambda_grid(L, 200)) {
            let e = ellipsoid_yaw_max(mz_max, MU * FZ, p.force.min(MU * FZ)).unwrap();
            assert!(
                p.mz <= e + 1e-6,
                "ellipsoid below exact at |F| = {}",
                p.force
            );
            let f = [p.force * fdir[0], p.force * fdir[1]];
            let cwc = cwc_yaw_max(L, W, MU, FZ, f).unwrap();
            assert!(p.mz < cwc, "CWC below exact at |F| = {}", p.force);
        }
    }
    // CWC's zero-force bound: μ (X + Y) Fz.
    let t0 = cwc_yaw_max(L, W, MU, FZ, [0.0, 0.0]).unwrap();
    assert!(rel(t0, MU * (L + W) * FZ) < 1e-12);
    assert_eq!(cwc_yaw_max(L, W, MU, FZ, [MU * FZ * 1.01, 0.0]), None);
}

#[test]
fn axis_scans_of_figs_5_to_9() {
    let rect = rect_contact();
    // CoR at o: no force, moment -Mz_max for s = +1 (friction opposes counter-clockwise spin).
    let f0 = rect.friction_at_cor([0.0, 0.0], Spin::Ccw);
    let mz_max = mz_max_centred(&Sole::Rectangle { l: L, w: W }, MU, FZ);
    assert!(f0.fx.abs() < 1e-9 && f0.fy.abs() < 1e-9);
    assert!(rel(-f0.mz, mz_max) < 1e-6);
    // CoR on the x axis: the force is along y only; far away it tends to μ Fz (Figs. 5–6).
    let far = rect.friction_at_cor([100.0, 0.0], Spin::Ccw);
    assert!(far.fx.abs() < 1e-6 * MU * FZ);
    assert!(rel(far.fy.abs(), MU * FZ) < 1e-3);
    let far = rect.friction_at_cor([0.0, 100.0], Spin::Ccw);
    assert!(far.fy.abs() < 1e-6 * MU * FZ && rel(far.fx.abs(), MU * FZ) < 1e-3);
    // Circle (Figs. 8–9, Eq. 38): M_CoR(0) = -(2/3) μ Fz R, Fθ(∞) = μ Fz, Moz = M_CoR - λ Fγ.
    let circle = circle_contact();
    let c0 = circle.friction_at_cor([0.0, 0.0], Spin::Ccw);
    assert!(rel(-c0.m_cor, 2.0 / 3.0 * MU * FZ * R) < 1e-6);
    let lam = 0.3;
    let c1 = circle.friction_at_cor([lam, 0.0], Spin::Ccw);
    assert!(c1.fx.abs() < 1e-9, "Fλ = 0 on the ray");
    // Moz = M_CoR + xc Fy - yc Fx (docs/model.md).
    assert!((c1.mz - (c1.m_cor + lam * c1.fy)).abs() < 1e-9);
}

#[test]
fn polygon_sections_end_at_rotation_and_translation() {
    // The rectangle's section starts at the closed-form pure-rotation moment; every section
    // closes towards |F| = μ Fz with the translational moment (0 for the ZMP at o); a sole
    // inside another resists less moment at zero force.
    let rect = limit_section(Sole::rectangle(L, W).unwrap(), [0.0, 1.0], 60);
    let closed = mz_max_centred(&Sole::Rectangle { l: L, w: W }, MU, FZ);
    assert!(rel(rect[0].1, closed) < 1e-9, "{} vs {closed}", rect[0].1);
    for sole in [
        Sole::rectangle(L, W).unwrap(),
        chamfered_rectangle(),
        shoe_hexagon(),
    ] {
        let s = limit_section(sole, [0.0, 1.0], 60);
        assert_eq!(s.len(), 120, "{sole:?}");
        let (top, bottom) = (s[59], s[60]);
        assert!((top.0 - 0.999 * MU * FZ).abs() < 1e-9);
        let m0 = s[0].1;
        assert!(
            top.1.abs() < 0.1 * m0 && bottom.1.abs() < 0.1 * m0,
            "{sole:?}: {top:?}"
        );
        // Upper above lower along the whole section.
        for k in 0..60 {
            assert!(s[k].1 >= s[119 - k].1, "{sole:?} at {k}");
        }
    }
    let chamfered = limit_section(chamfered_rectangle(), [0.0, 1.0], 60);
    assert!(chamfered[0].1 < rect[0].1);
}

#[test]
fn figures_are_written() {
    let dir = std::env::temp_dir().join(format!("soleguard-figures-{}", std::process::id()));
    let files = write_figures(&dir).unwrap();
    assert_eq!(files.len(), 9);
    for f in &files {
        let bytes = std::fs::read(f).unwrap();
        assert_eq!(&bytes[1..4], b"PNG", "{}", f.display());
        // The README shows the committed copies of the same files.
        let committed = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../docs/figures")
            .join(f.file_name().unwrap());
        assert!(
            committed.exists(),
            "{} is not in docs/figures",
            committed.display()
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
