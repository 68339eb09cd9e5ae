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
//! Any other table (e.g. `[generator]`) is ignored by the reader; any other top-level key is an
//! error naming it and the valid keys (a misspelt optional key must not silently default).

use serde::{Deserialize, Serialize};
use soleguard::{Mounting, MountingError};
use std::fmt::Write as _;

#[derive(Deserialize, Serialize)]
struct MountingToml {
    rotation: [[f64; 3]; 3],
    offset_m: [f64; 3],
    mass_below_kg: f64,
    #[serde(default)]
    mass_centre_m: [f64; 3],
}

/// The top-level keys a mounting file may have (besides tables, which are ignored).
pub const KEYS: [&str; 4] = ["rotation", "offset_m", "mass_below_kg", "mass_centre_m"];

/// Parses and validates a mounting file's text.
pub fn parse_mounting(text: &str) -> Result<Mounting, String> {
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| e.to_string())?;
    for (key, value) in &table {
        if !KEYS.contains(&key.as_str()) && !value.is_table() {
            let valid = KEYS.map(|k| format!("`{k}`")).join(", ");
            let hint = KEYS
                .iter()
                .find(|k| edit_distance(k, key) <= 2)
                .map(|k| format!("; did you mean `{k}`?"))
                .unwrap_or_default();
            return Err(format!(
                "unknown key `{key}`: the valid keys are {valid} (other [tables] are ignored){hint}"
            ));
        }
    }
    let m: MountingToml = table
        .try_into()
        .map_err(|e: toml::de::Error| e.to_string())?;
    let mounting = Mounting {
        rotation: m.rotation,
        offset: m.offset_m,
        mass_below: m.mass_below_kg,
        mass_centre: m.mass_centre_m,
    };
    mounting.validate().map_err(|e| {
        let what = match e {
            MountingError::NegativeMass => {
                format!("`mass_below_kg` = {} is negative", m.mass_below_kg)
            }
            MountingError::NotARotation => {
                "`rotation` is not a proper rotation (rows orthonormal, \
                                            determinant +1; a mirrored axis, i.e. one sign \
                                            flipped, is the usual cause)"
                    .to_string()
            }
            // NonFinite (and anything the model adds later): name every number's key.
            _ => "the values of `rotation`, `offset_m`, `mass_below_kg` and `mass_centre_m` must \
                  be finite and in range"
                .to_string(),
        };
        format!("invalid mounting ({e:?}): {what}")
    })?;
    Ok(mounting)
}

/// Levenshtein distance (for the "did you mean" hint).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (diag + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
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
        let neg = text.replace("mass_below_kg = 0.35", "mass_below_kg = -0.35");
        assert!(
            parse_mounting(&neg)
                .unwrap_err()
                .contains("`mass_below_kg`")
        );
    }

    #[test]
    fn unknown_keys_are_named() {
        let m = Mounting::aligned(0.05);
        let text = format_mounting(&m, "test", "");
        let typo = text.replace("mass_centre_m", "mass_center_m");
        let e = parse_mounting(&typo).unwrap_err();
        assert!(e.contains("unknown key `mass_center_m`"), "{e}");
        for k in KEYS {
            assert!(e.contains(&format!("`{k}`")), "{e}");
        }
        assert!(e.contains("did you mean `mass_centre_m`?"), "{e}");
        let e = parse_mounting(&format!("{text}\nunits = \"mm\"\n")).unwrap_err();
        assert!(
            e.contains("unknown key `units`") && !e.contains("did you mean"),
            "{e}"
        );
        // Tables stay ignored.
        let extra = format!("{text}\n[notes]\nwho = \"me\"\n");
        assert_eq!(parse_mounting(&extra).unwrap(), m);
    }

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("mass_centre_m", "mass_center_m"), 2);
        assert_eq!(edit_distance("offset_m", "offset"), 2);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("rotation", "rotation"), 0);
    }
}
