//! The outlines of the shipped polygon tables: the vertices (m, sole frame, counter-clockwise)
//! of `tables/chamfered-rect.toml` and `tables/shoe-hexagon.toml`. A polygon sole similar to one
//! of them about the origin (any scale, listed from any vertex) binds to its table
//! ([`tables::shipped_for`](crate::tables::shipped_for)); the bundled polygon traces were made
//! for them.
//!
//! ```
//! use soleguard::{LimitTable, Sole, outlines, tables};
//!
//! let shoe = Sole::polygon(&outlines::SHOE_HEXAGON)?;
//! let limit = LimitTable::for_sole(&tables::SHOE_HEXAGON, shoe.scaled(1.1))?; // 10 % larger
//! # let _ = limit;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

/// The paper's foot (half-sizes 0.104 × 0.0708 m) with 15 mm corner chamfers, origin at its
/// centre: the polygon of [`tables::CHAMFERED_RECT`](crate::tables::CHAMFERED_RECT).
pub const CHAMFERED_RECT: [[f64; 2]; 8] = [
    [-0.089, -0.0708],
    [0.089, -0.0708],
    [0.104, -0.0558],
    [0.104, 0.0558],
    [0.089, 0.0708],
    [-0.089, 0.0708],
    [-0.104, 0.0558],
    [-0.104, -0.0558],
];

/// A shoe-like hexagon, 0.25 m long, 0.10 m wide at the forefoot and 0.07 m at the heel, origin
/// at the ankle's projection 6 cm in front of the heel: the polygon of
/// [`tables::SHOE_HEXAGON`](crate::tables::SHOE_HEXAGON).
pub const SHOE_HEXAGON: [[f64; 2]; 6] = [
    [-0.06, -0.035],
    [0.08, -0.05],
    [0.19, -0.03],
    [0.19, 0.03],
    [0.08, 0.05],
    [-0.06, 0.035],
];

/// Every shipped outline with the name of its table in [`tables::ALL`](crate::tables::ALL).
pub const SHIPPED: [(&str, &[[f64; 2]]); 2] = [
    ("CHAMFERED_RECT", &CHAMFERED_RECT),
    ("SHOE_HEXAGON", &SHOE_HEXAGON),
];

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use crate::Sole;
    use crate::tables::{ALL, LimitTable};
    use std::vec::Vec;

    /// The numbers of the spec's `vertices = [...]`, in order.
    fn spec_vertices(spec: &str) -> Vec<[f64; 2]> {
        let start = spec.find("\nvertices = [").expect("a vertices key") + 13;
        let end = start + spec[start..].find("\n]").expect("the array's end");
        let numbers: Vec<f64> = spec[start..end]
            .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
            .filter(|s| !s.is_empty())
            .map(|s| s.parse().expect("a number"))
            .collect();
        assert!(numbers.len().is_multiple_of(2), "{numbers:?}");
        numbers.chunks(2).map(|p| [p[0], p[1]]).collect()
    }

    #[test]
    fn the_outlines_are_the_specs_vertices_bit_for_bit() {
        let specs = [
            include_str!("../tables/chamfered-rect.toml"),
            include_str!("../tables/shoe-hexagon.toml"),
        ];
        for ((name, v), spec) in SHIPPED.iter().zip(specs) {
            assert_eq!(spec_vertices(spec), v.to_vec(), "{name}");
        }
    }

    #[test]
    fn each_outline_binds_to_its_table_and_no_other() {
        for (name, v) in SHIPPED {
            let sole = Sole::polygon(v).unwrap();
            for (table_name, table) in ALL {
                let bound = LimitTable::for_sole(table, sole).is_ok();
                assert_eq!(bound, *table_name == name, "{name} on {table_name}");
            }
        }
    }
}
