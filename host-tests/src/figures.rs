//! The paper's figures from the exact model, for its parameters (Sect. 3.3–4.1): μ = 0.6,
//! rectangle l = 0.104 m, w = 0.0708 m, circle R = 0.12 m, Fz = 176.4 N, ZMP at the centre.
//!
//! - Figs. 5–7: `Fx`, `Fy`, `Moz` of the rectangle as the CoR scans the x and the y axis.
//! - Figs. 8–9: `Fθ` and `M_CoR` of the circle against the CoR distance `λ` (Eq. 38).
//! - Figs. 11–13: the coupled `(|F|, Moz)` curves (circle; rectangle with the CoR on the x axis,
//!   then on the y axis), with the contact wrench cone (Caron et al. 2015) and the ellipsoid limit
//!   surface (Howe & Cutkosky 1996) overlaid.
//! - Polygon soles (not in the paper): the limit surface's section `Mz_min(F)`,
//!   `Mz_max(F)` for `F` along y, ZMP at `o`, of the rectangle beside a chamfered rectangle and a
//!   shoe-like hexagon whose origin is the ankle's projection.

use crate::baselines::mz_max_centred;
use crate::plots::{PlotResult, Series, line_chart, palette};
use soleguard::{Contact, PressureLaw, Sole, Spin, outlines};
use std::path::{Path, PathBuf};

/// Friction coefficient of the paper's figures.
pub const MU: f64 = 0.6;
/// Normal force of the paper's figures (N).
pub const FZ: f64 = 176.4;
/// Rectangle half-length (m).
pub const L: f64 = 0.104;
/// Rectangle half-width (m).
pub const W: f64 = 0.0708;
/// Circle radius (m).
pub const R: f64 = 0.12;

/// The paper's rectangular contact, ZMP at the centre, linear pressure.
pub fn rect_contact() -> Contact {
    Contact::new(
        Sole::Rectangle { l: L, w: W },
        MU,
        FZ,
        [0.0, 0.0],
        PressureLaw::Linear,
    )
    .expect("the paper's rectangle is a valid contact")
}

/// The paper's circular contact, ZMP at the centre, linear pressure.
pub fn circle_contact() -> Contact {
    Contact::new(
        Sole::Circle { r: R },
        MU,
        FZ,
        [0.0, 0.0],
        PressureLaw::Linear,
    )
    .expect("the paper's circle is a valid contact")
}

/// Contact-wrench-cone yaw bound `τz_max` (Caron et al. 2015) for a rectangle `X = l`, `Y = w`
/// with corner pyramids of coefficient `mu`, tangential force `f`, ZMP at the centre (τx = τy = 0):
/// `μ(X+Y)fz - |Y fx| - |X fy|`; `None` when `f` is outside the pyramid (`|fx|` or `|fy| > μ fz`).
pub fn cwc_yaw_max(l: f64, w: f64, mu: f64, fz: f64, f: [f64; 2]) -> Option<f64> {
    if f[0].abs() > mu * fz || f[1].abs() > mu * fz {
        return None;
    }
    let t = mu * (l + w) * fz - (w * f[0]).abs() - (l * f[1]).abs();
    (t >= 0.0).then_some(t)
}

/// Ellipsoid limit surface yaw bound `Mz_max √(1 - (|F|/(μFz))²)` (N·m).
pub fn ellipsoid_yaw_max(mz_max: f64, mu_fz: f64, f: f64) -> Option<f64> {
    let s = f / mu_fz;
    (s <= 1.0).then(|| mz_max * (1.0 - s * s).max(0.0).sqrt())
}

/// CoR distances for a scan from the centre to (almost) infinity: `λ = scale tan(π s / 2)`,
/// `s ∈ [0, 0.9995]`, `n` points.
pub fn lambda_grid(scale: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| {
            let s = 0.9995 * k as f64 / (n - 1) as f64;
            scale * (std::f64::consts::FRAC_PI_2 * s).tan()
        })
        .collect()
}

/// One point of a coupled curve: `|F|` (N), `Moz` (N·m about `o`), and the CoR that gave it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoupledPoint {
    /// Magnitude of the friction force (N).
    pub force: f64,
    /// Friction moment about `o` (N·m), clockwise spin so that it is positive.
    pub mz: f64,
    /// The CoR (m).
    pub cor: [f64; 2],
}

/// `(|F|, Moz)` for CoRs `λ · dir` (Figs. 11–13), clockwise spin.
pub fn coupled_curve(c: &Contact, dir: [f64; 2], lambdas: &[f64]) -> Vec<CoupledPoint> {
    lambdas
        .iter()
        .map(|&lam| {
            let cor = [lam * dir[0], lam * dir[1]];
            let f = c.friction_at_cor(cor, Spin::Cw);
            CoupledPoint {
                force: f.fx.hypot(f.fy),
                mz: f.mz,
                cor,
            }
        })
        .collect()
}

/// The chamfered rectangle of the figure: the shipped outline
/// ([`soleguard::outlines::CHAMFERED_RECT`]: the paper's half-sizes, 15 mm chamfers).
pub fn chamfered_rectangle() -> Sole {
    Sole::polygon(&outlines::CHAMFERED_RECT).expect("a convex polygon")
}

/// The shoe-like hexagon of the figure: the shipped outline
/// ([`soleguard::outlines::SHOE_HEXAGON`]: 0.25 m long, 0.10 m wide at the forefoot, 0.07 m at
/// the heel, origin at the ankle's projection 6 cm in front of the heel).
pub fn shoe_hexagon() -> Sole {
    Sole::polygon(&outlines::SHOE_HEXAGON).expect("a convex polygon")
}

/// The limit surface's section for forces `t μ Fz dir` (`t` from 0 to 0.999, unit `dir`), ZMP
/// at `o`, clipped pressure: `(|F|, Mz_max)` out and `(|F|, Mz_min)` back, a closed outline.
pub fn limit_section(sole: Sole, dir: [f64; 2], n: usize) -> Vec<(f64, f64)> {
    let Ok(c) = Contact::new(sole, MU, FZ, [0.0, 0.0], PressureLaw::Clipped) else {
        return vec![];
    };
    let ts: Vec<f64> = (0..n)
        .map(|k| 0.999 * (1.0 - (1.0 - k as f64 / (n - 1) as f64).powi(2)))
        .collect();
    let lims: Vec<(f64, f64, f64)> = ts
        .iter()
        .filter_map(|&t| {
            let f = [t * MU * FZ * dir[0], t * MU * FZ * dir[1]];
            c.limits(f).ok().map(|l| (t * MU * FZ, l.mz_min, l.mz_max))
        })
        .collect();
    let mut out: Vec<(f64, f64)> = lims.iter().map(|&(f, _, hi)| (f, hi)).collect();
    out.extend(lims.iter().rev().map(|&(f, lo, _)| (f, lo)));
    out
}

fn scan(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect()
}

/// Writes the figures as PNGs into `dir`; returns the files written.
pub fn write_figures(dir: &Path) -> Result<Vec<PathBuf>, Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    let mut files = Vec::new();
    let mut out = |name: &str, draw: &dyn Fn(&Path) -> PlotResult| -> PlotResult {
        let p = dir.join(name);
        draw(&p)?;
        files.push(p);
        Ok(())
    };

    // Figs. 5–7: rectangle, CoR on the x axis (yc = 0) and on the y axis (xc = 0), s = +1.
    let rect = rect_contact();
    let xs = scan(-0.4, 0.4, 321);
    let along = |f: &dyn Fn([f64; 2]) -> f64, axis: usize| -> Vec<(f64, f64)> {
        xs.iter()
            .map(|&s| {
                let mut cor = [0.0, 0.0];
                cor[axis] = s;
                (s, f(cor))
            })
            .collect()
    };
    let comp = |k: usize| {
        move |cor: [f64; 2]| {
            let f = rect.friction_at_cor(cor, Spin::Ccw);
            [f.fx, f.fy, f.mz][k]
        }
    };
    for (k, (file, label)) in [
        ("fig05-rect-fx.png", "Fx (N)"),
        ("fig06-rect-fy.png", "Fy (N)"),
        ("fig07-rect-moz.png", "Moz (N·m)"),
    ]
    .into_iter()
    .enumerate()
    {
        let f = comp(k);
        out(file, &|p| {
            line_chart(
                p,
                &format!(
                    "Fig. {}: rectangle {label} vs CoR (l = {L}, w = {W}, μ = {MU}, Fz = {FZ} N)",
                    5 + k
                ),
                "CoR coordinate (m)",
                label,
                &[
                    Series::new("CoR on x axis (yc = 0), vs xc", palette::BLUE, along(&f, 0)),
                    Series::new(
                        "CoR on y axis (xc = 0), vs yc",
                        palette::ORANGE,
                        along(&f, 1),
                    )
                    .dashed(),
                ],
                &[],
            )
        })?;
    }

    // Figs. 8–9: circle, Fθ and M_CoR against λ/R (Eq. 38).
    let circle = circle_contact();
    let lam = scan(0.0, 5.0, 251);
    let f_theta: Vec<(f64, f64)> = lam
        .iter()
        .map(|&s| {
            let f = circle.friction_at_cor([s * R, 0.0], Spin::Ccw);
            (s, f.fx.hypot(f.fy))
        })
        .collect();
    let m_cor: Vec<(f64, f64)> = lam
        .iter()
        .map(|&s| (s, circle.friction_at_cor([s * R, 0.0], Spin::Ccw).m_cor))
        .collect();
    out("fig08-circle-ftheta.png", &|p| {
        line_chart(
            p,
            &format!("Fig. 8: circle Fθ vs CoR distance (R = {R}, μ = {MU}, Fz = {FZ} N)"),
            "λ / R",
            "Fθ (N)",
            &[Series::new("Fθ", palette::BLUE, f_theta.clone())],
            &[(MU * FZ, palette::RED)],
        )
    })?;
    out("fig09-circle-mcor.png", &|p| {
        line_chart(
            p,
            &format!("Fig. 9: circle M_CoR vs CoR distance (R = {R}, μ = {MU}, Fz = {FZ} N)"),
            "λ / R",
            "M_CoR (N·m)",
            &[Series::new("M_CoR (s = +1)", palette::BLUE, m_cor.clone())],
            &[],
        )
    })?;

    // Figs. 11–13: coupled curves with the CWC and the ellipsoid.
    let mu_fz = MU * FZ;
    let fgrid = scan(0.0, mu_fz, 201);
    let ellipse = |mz_max: f64| -> Vec<(f64, f64)> {
        fgrid
            .iter()
            .filter_map(|&f| ellipsoid_yaw_max(mz_max, mu_fz, f).map(|m| (f, m)))
            .collect()
    };
    let pts =
        |v: Vec<CoupledPoint>| -> Vec<(f64, f64)> { v.iter().map(|p| (p.force, p.mz)).collect() };
    let circle_sole = Sole::Circle { r: R };
    let rect_sole = Sole::Rectangle { l: L, w: W };
    let circle_curve = pts(coupled_curve(&circle, [1.0, 0.0], &lambda_grid(R, 400)));
    out("fig11-circle-f-moz.png", &|p| {
        line_chart(
            p,
            "Fig. 11: circle, friction force and moment as λ/R runs 0 → ∞",
            "|F| (N)",
            "Moz (N·m)",
            &[
                Series::new("limit surface (exact)", palette::BLUE, circle_curve.clone()),
                Series::new(
                    "ellipsoid",
                    palette::GREEN,
                    ellipse(mz_max_centred(&circle_sole, MU, FZ)),
                )
                .dashed(),
            ],
            &[],
        )
    })?;
    let rect_mz_max = mz_max_centred(&rect_sole, MU, FZ);
    for (fig, file, dir, what) in [
        (
            12,
            "fig12-rect-f-moz-eta0.png",
            [1.0, 0.0],
            "ηc = 0 (CoR on the x axis, F along y)",
        ),
        (
            13,
            "fig13-rect-f-moz-zeta0.png",
            [0.0, 1.0],
            "ζc = 0 (CoR on the y axis, F along x)",
        ),
    ] {
        let curve = pts(coupled_curve(&rect, dir, &lambda_grid(L.max(W), 400)));
        // Force direction: CoR on x gives F along y, and vice versa.
        let fdir = [dir[1], dir[0]];
        let cwc = |mu: f64| -> Vec<(f64, f64)> {
            scan(0.0, mu * FZ, 101)
                .into_iter()
                .filter_map(|f| {
                    cwc_yaw_max(L, W, mu, FZ, [f * fdir[0], f * fdir[1]]).map(|m| (f, m))
                })
                .collect()
        };
        out(file, &|p| {
            line_chart(
                p,
                &format!("Fig. {fig}: rectangle, {what}"),
                "|F| (N)",
                "Moz (N·m)",
                &[
                    Series::new("limit surface (exact)", palette::BLUE, curve.clone()),
                    Series::new("ellipsoid", palette::GREEN, ellipse(rect_mz_max)).dashed(),
                    Series::new("contact wrench cone, pyramids μ", palette::PURPLE, cwc(MU)),
                    Series::new(
                        "contact wrench cone, inner μ/√2",
                        palette::ORANGE,
                        cwc(MU / std::f64::consts::SQRT_2),
                    )
                    .dashed(),
                ],
                &[],
            )
        })?;
    }

    // Polygon soles beside the rectangle: the section for F along y (sideways), ZMP at o.
    let sections = [
        ("rectangle 0.104 × 0.0708 (paper)", palette::BLUE, rect_sole),
        (
            "chamfered rectangle, 15 mm chamfers",
            palette::ORANGE,
            chamfered_rectangle(),
        ),
        (
            "shoe hexagon, origin at the ankle",
            palette::GREEN,
            shoe_hexagon(),
        ),
    ]
    .map(|(name, colour, sole)| (name, colour, limit_section(sole, [0.0, 1.0], 120)));
    out("polygon-rect-f-moz.png", &|p| {
        let series: Vec<Series> = sections
            .iter()
            .map(|(name, colour, pts)| Series::new(*name, *colour, pts.clone()))
            .collect();
        line_chart(
            p,
            &format!(
                "Limit-surface section, F along y, ZMP at the sole origin (μ = {MU}, Fz = {FZ} N)"
            ),
            "|F| (N)",
            "Mz_min(F), Mz_max(F) (N·m about o)",
            &series,
            &[],
        )
    })?;
    Ok(files)
}
