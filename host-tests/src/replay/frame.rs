//! From the recording's columns to the ground-reaction wrench on the foot in the sole frame,
//! about the sole centre: the sensor mounting (Eqs. 1–2) or, for force-plate data, the axes map,
//! the sign and the per-stance sole centre.

use super::stances::{Stance, StanceScanner};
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
    /// Per stance, the middle of the centre of pressure's range (on a treadmill, in the belt's
    /// frame) over the stance's samples with `Fz` above a quarter of its peak (a foot on a force
    /// plate); peak and range are trimmed by [`super::stances::TRIM`] at each end, so a few
    /// outlier samples do not move it ([`super::stances::CopSamples`]).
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

impl InputFrame {
    /// A sample's wrench with the frame's axes, sign and mounting applied, before the sole is
    /// placed: the ground reaction in sole axes, about the sole centre (sensor frame) or about
    /// the data origin (ground frame).
    pub fn unplaced(&self, w: &Wrench) -> Wrench {
        match self {
            InputFrame::Sensor(m) => m.ground_reaction(w),
            InputFrame::Ground { axes, negate, .. } => {
                let sign = if *negate { -1.0 } else { 1.0 };
                let rot = |v: [f64; 3]| soleguard::model::wrench::rotate(axes, v.map(|x| sign * x));
                Wrench::new(rot(w.force), rot(w.moment))
            }
        }
    }

    /// An [`Self::unplaced`] wrench at time `t` (s) moved to the sole centre of its stance: for
    /// ground-frame data the stance's origin (or the fixed one) less the belt's travel since the
    /// stance's first loaded sample; sensor-frame wrenches are already about it.
    pub fn place(&self, w: &Wrench, t: f64, stance: Option<&Stance>) -> Wrench {
        match self {
            InputFrame::Sensor(_) => *w,
            InputFrame::Ground {
                origin, belt_speed, ..
            } => {
                let fixed = match origin {
                    Origin::At(c) => *c,
                    Origin::Auto => [0.0, 0.0],
                };
                let c = match stance {
                    Some(st) => {
                        let c = st.origin.unwrap_or(fixed);
                        let d = belt_speed * (t - st.start_s);
                        [c[0] - d, c[1]]
                    }
                    None => fixed,
                };
                shift(w, c)
            }
        }
    }
}

/// Turns trace rows into ground-reaction wrenches in the sole frame about the sole centre, split
/// into stances ([`StanceScanner`] with `fz_min`); for ground-frame data each stance says where
/// its sole centre is.
pub fn to_ground(
    samples: &[TraceSample],
    frame: &InputFrame,
    fz_min: f64,
) -> (Vec<Wrench>, Vec<Stance>) {
    let mut scan = StanceScanner::new(*frame, fz_min);
    for s in samples {
        scan.push(s.t, &frame.unplaced(&s.wrench));
    }
    let stances = scan.finish();
    let mut k = 0;
    let ground = samples
        .iter()
        .enumerate()
        .map(|(i, s)| {
            while k + 1 < stances.len() && i >= stances[k].samples.end {
                k += 1;
            }
            frame.place(&frame.unplaced(&s.wrench), s.t, stances.get(k))
        })
        .collect();
    (ground, stances)
}

/// The same wrench about the point `(c, 0)` (sole axes): `M − r × F`.
pub(super) fn shift(w: &Wrench, c: [f64; 2]) -> Wrench {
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
