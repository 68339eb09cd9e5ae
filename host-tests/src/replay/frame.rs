//! From the recording's columns to the ground-reaction wrench on the foot in the sole frame,
//! about the sole centre: the sensor mounting (Eqs. 1–2) or, for force-plate data, the axes map,
//! the sign and the per-stance sole centre.

use super::stances::{Stance, find_stances};
use crate::trace::TraceSample;
use soleguard::{Mounting, Wrench};

/// How the trace's columns relate to the sole frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InputFrame {
    /// Sensor readings (the wrench the leg exerts on the foot, sensor axes), turned into the
    /// ground reaction by the mounting (Eqs. 1–2).
    Sensor(Mounting),
    /// Already the ground-reaction wrench on the foot, as a force plate reports it: the columns are
    /// turned into sole axes by `axes` and the moments moved to the sole centre `origin`.
    Ground {
        /// Rotation input axes → sole axes (row-major).
        axes: [[f64; 3]; 3],
        /// Where the sole centre is, in sole axes relative to the data's origin (m), on `z = 0`.
        origin: Origin,
        /// Treadmill belt speed (m/s): the belt, and a foot standing on it, moves along sole
        /// `−x` at this speed, so within a stance the sole centre is at
        /// `origin − (belt_speed (t − t_stance), 0)` (`t_stance`: the stance's first loaded
        /// sample). `0` for a fixed floor.
        belt_speed: f64,
        /// The columns hold the wrench the foot exerts on the ground (the action force, as some
        /// plates report it): every force and moment is negated first.
        negate: bool,
    },
}

impl InputFrame {
    /// Ground-frame data on a fixed floor, ground reaction sign (no belt, no negation).
    pub fn ground(axes: [[f64; 3]; 3], origin: Origin) -> Self {
        InputFrame::Ground {
            axes,
            origin,
            belt_speed: 0.0,
            negate: false,
        }
    }
}

/// The sole centre for ground-frame data, per stance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Origin {
    /// At this point `(x, y)` (m, sole axes, relative to the data origin) in every stance (with
    /// a belt: at each stance's first loaded sample).
    At([f64; 2]),
    /// Per stance, the centre of the bounding box of the centre of pressure (on a treadmill, in
    /// the belt's frame) over the stance's samples with `Fz` above a quarter of its peak (a foot
    /// on a force plate).
    Auto,
}

/// Parses `--axes` text like `y,-x,z`: sole x = input y, sole y = −input x, sole z = input z.
pub fn parse_axes(s: &str) -> Result<[[f64; 3]; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "`{s}`: expected three comma-separated axes like `y,-x,z`"
        ));
    }
    let mut q = [[0.0; 3]; 3];
    for (row, p) in parts.iter().enumerate() {
        let (sign, name) = match p.strip_prefix('-') {
            Some(n) => (-1.0, n),
            None => (1.0, p.strip_prefix('+').unwrap_or(p)),
        };
        let col = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return Err(format!("`{p}`: an axis is x, y or z with an optional sign")),
        };
        q[row][col] = sign;
    }
    let m = Mounting {
        rotation: q,
        ..Mounting::aligned(0.0)
    };
    m.validate()
        .map_err(|_| format!("`{s}` is not a right-handed set of axes"))?;
    Ok(q)
}

/// Turns trace rows into ground-reaction wrenches in the sole frame about the sole centre, split
/// into stances ([`find_stances`] with `fz_min`); for ground-frame data each stance says where
/// its sole centre is.
pub fn to_ground(
    samples: &[TraceSample],
    frame: &InputFrame,
    fz_min: f64,
) -> (Vec<Wrench>, Vec<Stance>) {
    match frame {
        InputFrame::Sensor(m) => {
            let g: Vec<Wrench> = samples
                .iter()
                .map(|s| m.ground_reaction(&s.wrench))
                .collect();
            let fz: Vec<f64> = g.iter().map(|w| w.force[2]).collect();
            (g, find_stances(&fz, fz_min))
        }
        InputFrame::Ground {
            axes,
            origin,
            belt_speed,
            negate,
        } => {
            let sign = if *negate { -1.0 } else { 1.0 };
            let rot = |v: [f64; 3]| soleguard::model::wrench::rotate(axes, v.map(|x| sign * x));
            let rotated: Vec<Wrench> = samples
                .iter()
                .map(|s| Wrench::new(rot(s.wrench.force), rot(s.wrench.moment)))
                .collect();
            let fz: Vec<f64> = rotated.iter().map(|w| w.force[2]).collect();
            let mut stances = find_stances(&fz, fz_min);
            // Belt travel since the stance's first loaded sample (m along sole −x).
            let travel = |t: f64, t0: f64| belt_speed * (t - t0);
            for st in &mut stances {
                let t0 = samples[st.loaded.start].t;
                let c = match origin {
                    Origin::At(c) => *c,
                    Origin::Auto => {
                        let run = st.loaded.clone();
                        // The CoP in the belt's frame: the data origin moves with the belt.
                        let belt: Vec<Wrench> = run
                            .clone()
                            .map(|i| shift(&rotated[i], [-travel(samples[i].t, t0), 0.0]))
                            .collect();
                        cop_centre(&belt)
                    }
                };
                st.origin = Some(c);
            }
            let fixed = match origin {
                Origin::At(c) => *c,
                Origin::Auto => [0.0, 0.0],
            };
            let mut moved = Vec::with_capacity(samples.len());
            let mut k = 0;
            for (i, w) in rotated.iter().enumerate() {
                while k + 1 < stances.len() && i >= stances[k].samples.end {
                    k += 1;
                }
                let c = match stances.get(k) {
                    Some(st) => {
                        let c = st.origin.unwrap_or(fixed);
                        let d = travel(samples[i].t, samples[st.loaded.start].t);
                        [c[0] - d, c[1]]
                    }
                    None => fixed,
                };
                moved.push(shift(w, c));
            }
            (moved, stances)
        }
    }
}

/// The same wrench about the point `(c, 0)` (sole axes): `M − r × F`.
fn shift(w: &Wrench, c: [f64; 2]) -> Wrench {
    let rxf = soleguard::model::wrench::cross([c[0], c[1], 0.0], w.force);
    Wrench::new(
        w.force,
        [
            w.moment[0] - rxf[0],
            w.moment[1] - rxf[1],
            w.moment[2] - rxf[2],
        ],
    )
}

/// Centre of the bounding box of the CoP over samples with `Fz > 0.25 max Fz` (m).
pub fn cop_centre(w: &[Wrench]) -> [f64; 2] {
    let peak = w.iter().map(|w| w.force[2]).fold(0.0, f64::max);
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    for p in w
        .iter()
        .filter(|w| w.force[2] > 0.25 * peak && peak > 0.0)
        .filter_map(Wrench::zmp)
    {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if lo[0].is_finite() {
        [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0]
    } else {
        [0.0, 0.0]
    }
}
