//! The questions a `soleguard-eval` request asks (its `query`), shared by the exact-model
//! answers (`eval`) and the table answers (`eval_table`).

use serde::Deserialize;

/// The question of a request.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(rename_all = "lowercase")]
pub enum Query {
    /// Friction for rotation about a CoR.
    Cor(CorQuery),
    /// Friction for pure translation.
    Translation(TranslationQuery),
    /// Moment limits for a tangential force.
    Limits(ForceQuery),
    /// Utilization of a tangential wrench.
    Utilization(UtilizationQuery),
}

/// `{"c": [xc, yc], "s": ±1}`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CorQuery {
    /// CoR (m).
    pub c: [f64; 2],
    /// Spin: `1` counter-clockwise, `-1` clockwise.
    pub s: f64,
}

/// `{"v": [vx, vy]}`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TranslationQuery {
    /// Sliding-velocity direction.
    pub v: [f64; 2],
}

/// `{"f": [fx, fy]}`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ForceQuery {
    /// Tangential friction force (N).
    pub f: [f64; 2],
}

/// `{"f": [fx, fy], "mz": m}`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct UtilizationQuery {
    /// Tangential friction force (N).
    pub f: [f64; 2],
    /// Friction moment about `o` (N·m).
    pub mz: f64,
}
