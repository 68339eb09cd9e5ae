//! The slip test's one question, answered either by the build-time tables (firmware) or by the
//! exact model (host tests, and the firmware's exact-model benchmark).

/// A tangential ground-reaction load on a sole, in the sole frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SlipQuery {
    /// Zero-moment point (m); strictly inside the sole.
    pub zmp: [f32; 2],
    /// Tangential friction force `(Fx, Fy)` on the sole (N).
    pub force: [f32; 2],
    /// Friction moment about the sole centre `o` (N·m).
    pub mz: f32,
    /// Normal force (N), `> 0`.
    pub fz: f32,
}

/// Something that knows the friction limit surface of one sole (Sect. 2.3–2.4).
pub trait SlipLimit {
    /// The friction coefficient this load requires, `μ_required = u μ` (the utilization at
    /// `μ = 1`, since the limit surface scales with `μ`); `None` when the query lies outside what
    /// the implementation covers (non-finite input, `fz ≤ 0`, a ZMP beyond its range).
    fn mu_required(&self, query: &SlipQuery) -> Option<f32>;
}
