//! Friction-limit tables: the limit surface of a sole, precomputed with the exact model and
//! read back per sample by piecewise-linear interpolation in `f32` (paper Sect. 2.3–2.4).
//!
//! This module is `core` + `libm` only. The generator crate (`soleguard-gen`), which `build.rs`
//! and the host tools use, builds and certifies tables through this very lookup, so the tables
//! are certified against the code the firmware runs.
//!
//! # What is tabulated, and why this parametrisation
//! The friction wrench set `W` of a sole scales with `μ Fz` (forces) and `μ Fz L` (moments),
//! is convex and centrally symmetric, and depends only on the sole shape (rectangle: the aspect
//! ratio `w/l`; polygon: its outline up to scale about the origin) and the normalised ZMP. The
//! utilization is its gauge `γ`. Choices:
//! - **Moment about the ZMP**, `τ = Moz − (px Fy − py Fx)`: pure translations (the paper's
//!   Eqs. 14–18) then all sit at `τ = 0`, and `W` is centred on the force plane instead of
//!   sheared by the ZMP.
//! - **`τ` normalised by the pure-rotation limit `σ(ZMP)`** (the largest `|Moz|` at `F = 0`;
//!   rectangle and polygon: `1/σ` on a ZMP grid refined `rotation_sub` times, bilinear; circle: a
//!   cubic in the cell fraction per ZMP cell, then one division): the set then passes through
//!   `|F| = 1` on the equator and `c = ±1` at the poles at every ZMP, from the centre to the rim
//!   where `σ` shrinks by orders of magnitude.
//! - **The face gauge, not `1/r`**: on the cube face `k` of the largest component, `q = |q_k| ·
//!   (±e_k + a e_u + b e_v)`, and `u = |q_k| · g(a, b)` with `g` the gauge on the face, a convex
//!   function. Interpolating `g` with non-negative weights that reproduce affine functions is an
//!   upper bound of it (Jensen's inequality) once every node holds at least the exact value: the
//!   lookup is conservative by construction, not by a guard band (the whole argument, its ZMP
//!   and rim steps and what is still checked numerically: `docs/guarantees.md`). It also needs no
//!   `|q|`: no square root on the hot path. The price is the curvature of `g` (about `h²/8` per
//!   cell of width `h`), paid in node count.
//! - **Cube map of the direction**: the face is the largest component, the coordinates are the
//!   other two divided by it — one division, no trigonometry — and the face edges (where the map
//!   folds) are grid lines. Central symmetry (`W = −W`) leaves 3 faces.
//! - **Symmetry folds of the ZMP**: rectangle — the mirrors `x → −x` (`Fx, τ → −Fx, −τ`) and
//!   `y → −y` put the ZMP in the first quadrant (table axes `px/l`, `py/w`); circle — rotating the
//!   load so that the ZMP lies on `+x` leaves one ZMP axis, `|p|/R`; polygon — the mirrors its
//!   vertex set has (found by the build), then the ZMP's **gauge** `t` (0 at the origin, 1 on
//!   the edge: the fraction of the way to the edge along the ray through the ZMP) and its
//!   **chain position** `s` (which segment of the folded boundary that ray hits, plus the
//!   fraction along it), both from two dot products per chain segment, no trigonometry
//!   ([`outline`]). Chain vertices are grid nodes: the map has a kink along their rays.
//! - **ZMP axes as runs of uniform segments** ([`Axis`]): denser near the edge where the clipped
//!   pressure patch shrinks and `W` changes fastest, yet a cell is found without a search (a
//!   bin map prepared at compile time). Every cell fraction is clamped to `[0, 1]`.
//! - **Fixed point**: node values are `u16` with one scale per table, rounded up; the `σ` data
//!   is `f32`.
//!
//! # Conservative by construction
//! The generator (`soleguard_gen::builder::build`) computes every node's face gauge with the
//! exact model, rounds it up, raises it by the ZMP-cell bound of the cells it corners
//! (`soleguard_gen::zmp_bound`) and a stated `f32` slack, rounds it up to fixed point, and then
//! measures the table on a grid `sub ≥ 4` times finer than the table in every dimension: a
//! point below exact there fails the build as a broken premise.
//!
//! # The lookup, operation by operation ([`Table::utilization`])
//! Moment about the ZMP and the fold (a few multiply-adds, sign flips; circle: one `rsqrt` and a
//! 2×2 rotation; polygon: two multiply-adds and a compare per chain segment and one division),
//! two bin-map cell lookups for the ZMP, `σ` (rectangle: `1/σ` bilinear, 4 loads; circle: a
//! cubic, 4 loads and one division), the cube face (3 compares, 1 division), two bin-map cell
//! lookups on the face, then per ZMP corner 4 `u16` loads and a bilinear interpolation on the
//! face: a rectangle's ZMP cell is split along its diagonal into two triangles and the 3 corners
//! of the one holding the ZMP are blended (12 loads; a polygon's likewise), a circle's 2 corners
//! are blended linearly (8 loads). One multiply by `|q_k|`. No `sqrtf`, no trig.

// `!(x >= y)` is used on purpose throughout: it is also true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod direction;
mod errors;
pub mod grid;
pub mod outline;
pub mod table;

pub use grid::{Axis, AxisError, MAX_BINS, MAX_SEGMENTS, PREPARED_BYTES, ROUNDING_SLACK, Segment};
pub use outline::{Edge, Outline};
pub use table::{
    Folded, RIM_ROUNDING, RIM_SIGMA_FACTOR, Table, TableError, TableShape, tau_rounding,
};
