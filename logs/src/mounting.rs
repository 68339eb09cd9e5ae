//! The sensor mounting as a TOML file (paper Eqs. 1–2), read by `soleguard-replay --mounting` and
//! by `boards/qemu-f405`'s build script, and written next to every generated trace as
//! `<trace>.mounting.toml` ([`mounting_path`]).
//!
//! ```toml
//! # Q: sensor axes -> sole axes, row-major, proper rotation
//! rotation = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
//! offset_m = [0.005, 0.0, 0.065]       # sensor origin r1 in the sole frame (m)
//! mass_below_kg = 0.35                 # m0, everything below the sensor (kg)
//! mass_centre_m = [0.0, 0.0, 0.02]     # r_cm of m0 in the sole frame (m); optional, default o
//!
//! [generator]                          # optional: how soleguard-tracegen made the trace
//! scenario = "turn-slow-mu060"
//! seed = 20130916
//! sole = "circle:0.12"                 # as `--sole` takes it
//! mu = 0.6
//! slip_expected = false
//! ```
//! [`parse_mounting`] refuses any key it does not know, in `[generator]` too, naming it and the
//! valid keys (a misspelt optional key must not silently default).
//! [`parse_generator`] reads the `[generator]` table.

use crate::sole::{format_sole, parse_sole};
use serde::{Deserialize, Serialize};
use soleguard::{Mounting, MountingError, Sole};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Deserialize, Serialize)]
struct MountingToml {
    rotation: [[f64; 3]; 3],
    offset_m: [f64; 3],
    mass_below_kg: f64,
    #[serde(default)]
    mass_centre_m: [f64; 3],
}

/// The top-level keys a mounting file may have (besides the `[generator]` table).
pub const KEYS: [&str; 4] = ["rotation", "offset_m", "mass_below_kg", "mass_centre_m"];

/// The keys of the `[generator]` table.
pub const GENERATOR_KEYS: [&str; 5] = ["scenario", "seed", "sole", "mu", "slip_expected"];

/// A TOML parse error as text, cut to a few hundred characters (the parser quotes the offending
/// line, which may be huge).
fn toml_error(e: &toml::de::Error) -> String {
    let text = e.to_string();
    if text.len() <= 600 {
        return text;
    }
    let cut: String = text.chars().take(600).collect();
    format!("{cut}… (message cut)")
}

/// The error for an unknown key `key` in the table `table` (`None`: top level) whose valid keys
/// are `valid`, with a hint for a near miss or a mounting key written below `[generator]`.
fn unknown_key(key: &str, table: Option<&str>, valid: &[&str]) -> String {
    let list = valid
        .iter()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let key_text = crate::excerpt::excerpt(key);
    let hint = valid
        .iter()
        .find(|k| edit_distance(k, key) <= 2)
        .map(|k| format!("; did you mean `{k}`?"))
        .unwrap_or_default();
    match table {
        None => format!(
            "unknown key `{key_text}`: the valid keys are {list} and the table [generator]{hint}"
        ),
        Some(t) => {
            let moved = KEYS
                .iter()
                .find(|k| edit_distance(k, key) <= 2)
                .map(|k| {
                    format!(
                        "; `{k}` is a mounting key: TOML puts every key after a [{t}] line into \
                         that table, so write it above [{t}]"
                    )
                })
                .unwrap_or(hint);
            format!("unknown key `{key_text}` in [{t}]: its valid keys are {list}{moved}")
        }
    }
}

/// Parses and validates a mounting file's text. Every key must be known: the mounting's
/// ([`KEYS`]) at the top level and the generator's ([`GENERATOR_KEYS`]) in `[generator]`; any
/// other key or table is an error naming it (a misspelt optional key must not silently default,
/// and a mounting key written below `[generator]` must not be silently dropped).
pub fn parse_mounting(text: &str) -> Result<Mounting, String> {
    let mut table: toml::Table = text.parse().map_err(|e| toml_error(&e))?;
    for (key, value) in &table {
        if key == "generator" {
            let Some(g) = value.as_table() else {
                return Err("`generator` must be a table ([generator])".to_string());
            };
            if let Some(k) = g.keys().find(|k| !GENERATOR_KEYS.contains(&k.as_str())) {
                return Err(unknown_key(k, Some("generator"), &GENERATOR_KEYS));
            }
        } else if !KEYS.contains(&key.as_str()) {
            return Err(unknown_key(key, None, &KEYS));
        }
    }
    table.remove("generator");
    let m: MountingToml = table
        .try_into()
        .map_err(|e: toml::de::Error| toml_error(&e))?;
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

/// The mounting as the monitor takes it (`Config` is `f32`): every field rounded to `f32`.
pub fn mounting_f32(m: &Mounting) -> Mounting<f32> {
    let v = |a: [f64; 3]| a.map(|x| x as f32);
    Mounting {
        rotation: m.rotation.map(v),
        offset: v(m.offset),
        mass_below: m.mass_below as f32,
        mass_centre: v(m.mass_centre),
    }
}

/// The mounting file of a trace: `NAME.mounting.toml` next to `NAME.csv` (a path without the
/// `.csv` ending gets `.mounting.toml` appended).
pub fn mounting_path(trace: &Path) -> PathBuf {
    let s = trace.to_string_lossy();
    PathBuf::from(format!(
        "{}.mounting.toml",
        s.strip_suffix(".csv").unwrap_or(&s)
    ))
}

/// A mounting file's `[generator]` table: the settings `soleguard-tracegen` made the trace
/// with, and what the trace should show.
#[derive(Clone, Debug, PartialEq)]
pub struct Generator {
    /// The scenario's name.
    pub scenario: String,
    /// The noise seed.
    pub seed: u64,
    /// The sole the trace was made for (`sole = "circle:R"`, `"rect:LxW"` or
    /// `"polygon:x1,y1;x2,y2;..."`).
    pub sole: Sole,
    /// The friction coefficient it was made for.
    pub mu: f64,
    /// Whether a slip is expected on it.
    pub slip_expected: bool,
}

#[derive(Deserialize)]
struct GeneratorToml {
    scenario: String,
    seed: u64,
    sole: String,
    mu: f64,
    slip_expected: bool,
}

impl Generator {
    /// The `[generator]` table as TOML, starting with a blank line (to append to
    /// [`format_mounting`]'s text).
    pub fn to_toml(&self) -> String {
        let text = |s: &str| toml::Value::from(s).to_string();
        format!(
            "\n[generator]\nscenario = {}\nseed = {}\nsole = {}\nmu = {:?}\nslip_expected = {}\n",
            text(&self.scenario),
            self.seed,
            text(&format_sole(&self.sole)),
            self.mu,
            self.slip_expected
        )
    }
}

/// Reads a mounting file's `[generator]` table (`None` when the file has none). Errors name
/// the table and the key.
pub fn parse_generator(text: &str) -> Result<Option<Generator>, String> {
    let mut table: toml::Table = text.parse().map_err(|e| toml_error(&e))?;
    let Some(value) = table.remove("generator") else {
        return Ok(None);
    };
    let g: GeneratorToml = value
        .try_into()
        .map_err(|e: toml::de::Error| format!("[generator]: {e}"))?;
    let sole = parse_sole(&g.sole).map_err(|e| format!("[generator] `sole`: {e}"))?;
    Ok(Some(Generator {
        scenario: g.scenario,
        seed: g.seed,
        sole,
        mu: g.mu,
        slip_expected: g.slip_expected,
    }))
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

    /// The bundled traces' mounting: sensor x, y swapped and z down, 6.5 cm above the sole.
    fn paper_mounting() -> Mounting {
        Mounting {
            rotation: [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
            offset: [0.005, 0.0, 0.065],
            mass_below: 0.35,
            mass_centre: [0.0, 0.0, 0.02],
        }
    }

    #[test]
    fn round_trip_and_rejects() {
        let m = paper_mounting();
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
        // Another table is an unknown key too.
        let extra = format!("{text}\n[notes]\nwho = \"me\"\n");
        assert!(
            parse_mounting(&extra)
                .unwrap_err()
                .contains("unknown key `notes`")
        );
        // A mounting key after [generator] lands in that table: named, with the reason.
        let g = format!(
            "{}\n[generator]\nscenario = \"x\"\nmass_centre_m = [0.0, 0.0, 0.02]\n",
            text.replace("mass_centre_m", "# mass_centre_m")
        );
        let e = parse_mounting(&g).unwrap_err();
        assert!(
            e.contains("unknown key `mass_centre_m` in [generator]")
                && e.contains("write it above [generator]"),
            "{e}"
        );
        let e = parse_mounting(&format!("{text}\n[generator]\nsead = 3\n")).unwrap_err();
        assert!(
            e.contains("`sead` in [generator]") && e.contains("`seed`"),
            "{e}"
        );
        // A huge key or value is not echoed whole.
        let long = format!("{text}\n{} = 1\n", "k".repeat(100_000));
        assert!(parse_mounting(&long).unwrap_err().len() < 1000);
        let long = format!("{text}\nrotation = {}\n", "[".repeat(100_000));
        assert!(parse_mounting(&long).unwrap_err().len() < 1000);
    }

    #[test]
    fn generator_round_trip_and_errors() {
        let m = Mounting::aligned(0.05);
        let g = Generator {
            scenario: "walk-rect".into(),
            seed: 20130916,
            sole: Sole::rectangle(0.104, 0.0708).unwrap(),
            mu: 0.6,
            slip_expected: false,
        };
        let text = format_mounting(&m, "test", &g.to_toml());
        assert!(
            text.contains("\n[generator]\nscenario = \"walk-rect\"\n"),
            "{text}"
        );
        assert!(
            text.contains("\nsole = \"rect:0.104x0.0708\"\nmu = 0.6\n"),
            "{text}"
        );
        assert_eq!(parse_generator(&text).unwrap(), Some(g.clone()));
        // The mounting reader ignores the table; a file without one has no generator.
        assert_eq!(parse_mounting(&text).unwrap(), m);
        assert_eq!(parse_generator(&format_mounting(&m, "", "")).unwrap(), None);
        let e = parse_generator(&text.replace("rect:0.104x", "rect:0.104*")).unwrap_err();
        assert!(e.starts_with("[generator] `sole`: "), "{e}");
        let e = parse_generator(&text.replace("mu = 0.6\n", "")).unwrap_err();
        assert!(e.contains("[generator]") && e.contains("mu"), "{e}");
        let e = parse_generator(&text.replace("slip_expected = false", "slip_expected = 1"))
            .unwrap_err();
        assert!(e.contains("[generator]"), "{e}");
    }

    #[test]
    fn f32_cast_and_file_name() {
        let m = Mounting {
            offset: [0.1, 0.0, 0.065],
            mass_centre: [0.0, 0.0, 1.0 / 3.0],
            ..paper_mounting()
        };
        let f = mounting_f32(&m);
        assert_eq!(
            f.rotation,
            [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
        );
        assert_eq!(f.offset, [0.1f32, 0.0, 0.065]);
        assert_eq!(f.mass_below, 0.35f32);
        assert_eq!(f.mass_centre[2], 1.0f32 / 3.0);
        let p = |s: &str| mounting_path(Path::new(s));
        assert_eq!(p("traces/a.csv"), PathBuf::from("traces/a.mounting.toml"));
        assert_eq!(p("run.log"), PathBuf::from("run.log.mounting.toml"));
    }

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("mass_centre_m", "mass_center_m"), 2);
        assert_eq!(edit_distance("offset_m", "offset"), 2);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("rotation", "rotation"), 0);
    }
}
