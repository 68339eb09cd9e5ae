//! Sole geometry shared by the host tests: points at a fraction of the way to the kern or the
//! sole boundary.
#![allow(dead_code)]

use soleguard::Sole;

/// The point at `frac` of the way from `o` to the kern boundary along `dir`.
pub fn kern_point(sole: Sole, dir: [f64; 2], frac: f64) -> [f64; 2] {
    if dir == [0.0, 0.0] {
        return [0.0, 0.0];
    }
    let t = match sole {
        Sole::Rectangle { l, w } => 1.0 / (3.0 * (dir[0].abs() / l + dir[1].abs() / w)),
        Sole::Circle { r } => r / 4.0 / dir[0].hypot(dir[1]),
    };
    [frac * t * dir[0], frac * t * dir[1]]
}

/// The point at `frac` of the way from `o` to the sole boundary along `dir`.
pub fn edge_point(sole: Sole, dir: [f64; 2], frac: f64) -> [f64; 2] {
    let t = match sole {
        Sole::Rectangle { l, w } => {
            let tx = if dir[0] != 0.0 {
                l / dir[0].abs()
            } else {
                f64::INFINITY
            };
            let ty = if dir[1] != 0.0 {
                w / dir[1].abs()
            } else {
                f64::INFINITY
            };
            tx.min(ty)
        }
        Sole::Circle { r } => r / dir[0].hypot(dir[1]),
    };
    [frac * t * dir[0], frac * t * dir[1]]
}
