//! The sensor mounting as a TOML file (paper Eqs. 1–2), read by `soleguard-replay --mounting` and
//! written next to every generated trace as `<trace>.mounting.toml`.
//!
//! ```toml
//! # Q: sensor axes -> sole axes, row-major, proper rotation
//! rotation = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
//! offset_m = [0.005, 0.0, 0.065]       # sensor origin r1 in the sole frame (m)
//! mass_below_kg = 0.35                 # m0, everything below the sensor (kg)
//! mass_centre_m = [0.0, 0.0, 0.02]     # r_cm of m0 in the sole frame (m); optional, default o
//! ```
//! Any other table (e.g. `[generator]`) is ignored by the reader.

use serde::{Deserialize, Serialize};
use soleguard::Mounting;
use std::fmt::Write as _;

#[derive(Deserialize, Serialize)]
struct MountingToml {
    rotation: [[f64; 3]; 3],
    offset_m: [f64; 3],
    mass_below_kg: f64,
    #[serde(default)]
    mass_centre_m: [f64; 3],
}

/// Parses and validates a mounting file's text.
pub fn parse_mounting(text: &str) -> Result<Mounting, String> {
    let m: MountingToml = toml::from_str(text).map_err(|e| e.to_string())?;
    let mounting = Mounting {
        rotation: m.rotation,
        offset: m.offset_m,
        mass_below: m.mass_below_kg,
        mass_centre: m.mass_centre_m,
    };
    mounting
        .validate()
        .map_err(|e| format!("invalid mounting: {e:?}"))?;
    Ok(mounting)
}

/// Formats a mounting as the TOML above; `extra` is appended verbatim (e.g. a `[generator]` table).
pub fn format_mounting(m: &Mounting, header: &str, extra: &str) -> String {
    let mut s = String::new();
    for line in header.lines() {
        let _ = writeln!(s, "# {line}");
    }
    let v = |a: [f64; 3]| format!("[{:?}, {:?}, {:?}]", a[0], a[1], a[2]);
    let _ = writeln!(
        s,
        "# Q: sensor axes -> sole axes (row-major, proper rotation)"
    );
    let _ = writeln!(
        s,
        "rotation = [{}, {}, {}]",
        v(m.rotation[0]),
        v(m.rotation[1]),
        v(m.rotation[2])
    );
    let _ = writeln!(s, "# sensor origin r1 in the sole frame (m)");
    let _ = writeln!(s, "offset_m = {}", v(m.offset));
    let _ = writeln!(
        s,
        "# mass below the sensor m0 (kg) and its centre in the sole frame (m)"
    );
    let _ = writeln!(s, "mass_below_kg = {:?}", m.mass_below);
    let _ = writeln!(s, "mass_centre_m = {}", v(m.mass_centre));
    s.push_str(extra);
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_rejects() {
        let m = Mounting {
            rotation: [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
            offset: [0.005, 0.0, 0.065],
            mass_below: 0.35,
            mass_centre: [0.0, 0.0, 0.02],
        };
        let text = format_mounting(&m, "test", "\n[generator]\nseed = 1\n");
        assert_eq!(parse_mounting(&text).unwrap(), m);
        let bad = text.replace("[0.0, 0.0, -1.0]]", "[0.0, 0.0, 1.0]]");
        assert!(parse_mounting(&bad).unwrap_err().contains("NotARotation"));
        assert!(parse_mounting("rotation = 3").is_err());
    }
}
