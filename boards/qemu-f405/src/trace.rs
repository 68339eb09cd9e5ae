//! Replay traces compiled into flash by `build.rs`: ankle F/T samples in the sensor frame.
//!
//! Each channel is stored as `i16` with a per-channel `f32` scale (`value = raw × scale`, scale =
//! the channel's largest magnitude / 32767): 14 bytes per sample instead of 28, quantisation step
//! ≤ 1/65534 of the channel's range. The host side computes expected results from the same
//! dequantised `f32` values, so quantisation cannot cause a mismatch.

use soleguard::{Mounting, Sample, Sole, State, Wrench};

/// A trace's sole as `build.rs` writes it. A polygon cannot be a `Sole` constant (its vertices
/// are checked and prepared by `Sole::polygon` at run time), so it is kept as its vertices and
/// the inradius the host computed from them; [`Trace::sole`] builds the `Sole`.
#[derive(Clone, Copy)]
pub enum TraceSole {
    /// Disc of radius `r` (m).
    Circle {
        /// Radius (m).
        r: f32,
    },
    /// Rectangle of half-length `l` and half-width `w` (m).
    Rectangle {
        /// Half-length along x (m).
        l: f32,
        /// Half-width along y (m).
        w: f32,
    },
    /// Convex polygon, counter-clockwise vertices about the sole origin (m).
    Polygon {
        /// The vertices (m).
        vertices: &'static [[f32; 2]],
        /// Its inradius as the host's `Sole::polygon` computed it (m).
        inradius: f32,
    },
}

/// A state transition the exact model produced on the host for this trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Expected {
    /// Sample time (µs).
    pub t: u32,
    /// State before.
    pub from: State,
    /// State after.
    pub to: State,
    /// Coupled utilization of the exact model at that sample.
    pub utilization: f32,
}

/// One trace in flash.
pub struct Trace {
    /// File name of the source trace (without `.csv`).
    pub name: &'static str,
    /// The sole the trace was generated for (m); [`Trace::sole`] gives it as a `Sole`.
    pub sole: TraceSole,
    /// Friction coefficient of the trace.
    pub mu: f32,
    /// The sensor mounting the trace assumes.
    pub mounting: Mounting<f32>,
    /// What the trace generator says about slipping (`None`: no claim).
    pub slip_expected: Option<bool>,
    /// The events the exact model produces on this trace, in order.
    pub expected: &'static [Expected],
    /// Samples the monitor judges in contact (`Status::state.in_contact()`), counted by
    /// `build.rs` on the host.
    pub contact_samples: u32,
    /// Channel scales `fx, fy, fz` (N per count), `mx, my, mz` (N·m per count).
    pub scale: [f32; 6],
    /// Sample times (µs).
    pub t_us: &'static [u32],
    /// Raw channels `fx, fy, fz, mx, my, mz`.
    pub raw: &'static [[i16; 6]],
}

impl Trace {
    /// The sole the trace was generated for; `None` for a polygon the library refuses or whose
    /// inradius differs from the one `build.rs` computed on the host (the expected events
    /// assume the host's).
    pub fn sole(&self) -> Option<Sole<f32>> {
        match self.sole {
            TraceSole::Circle { r } => Some(Sole::Circle { r }),
            TraceSole::Rectangle { l, w } => Some(Sole::Rectangle { l, w }),
            TraceSole::Polygon { vertices, inradius } => {
                let sole = Sole::polygon(vertices).ok()?;
                match sole {
                    Sole::Polygon(p) if p.inradius().to_bits() == inradius.to_bits() => Some(sole),
                    _ => None,
                }
            }
        }
    }

    /// `true` for a polygon sole (its monitor needs room for the vertices).
    pub fn is_polygon(&self) -> bool {
        matches!(self.sole, TraceSole::Polygon { .. })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_us.len().min(self.raw.len())
    }

    /// Sample `i` (time in µs, sensor-frame wrench in N, N·m); `None` past the end.
    /// `build.rs` rebuilds the samples with the same `f32` operations.
    #[inline(always)]
    pub fn sample(&self, i: usize) -> Option<Sample> {
        let (t, r) = (self.t_us.get(i)?, self.raw.get(i)?);
        let v = |c: usize| f32::from(r[c]) * self.scale[c];
        Some(Sample {
            t: *t,
            wrench: Wrench::new([v(0), v(1), v(2)], [v(3), v(4), v(5)]),
            saturated: false,
        })
    }
}

/// The rectangle trace the baselines (`src/baselines.rs`) are timed on, and what the baseline
/// formulas of `soleguard-baselines` (run by `build.rs` on the same samples) say about its
/// contact samples.
#[derive(Clone, Copy)]
pub struct RectBaseline {
    /// Index of the trace in [`TRACES`].
    pub trace: usize,
    /// Half-length along x (m).
    pub l: f32,
    /// Half-width along y (m).
    pub w: f32,
    /// Friction coefficient.
    pub mu: f32,
    /// Centred pure-spin capacity at `μ = Fz = 1` (m):
    /// `soleguard_baselines::mz_max_centred(sole, 1, 1)`.
    pub k: f32,
    /// Contact samples of the trace.
    pub contact_samples: u32,
    /// Contact samples outside `soleguard-baselines`' contact wrench cone (friction pyramids of `μ`).
    pub cwc_outside: u32,
    /// Contact samples outside `soleguard-baselines`' ellipsoid limit surface.
    pub ellipsoid_outside: u32,
    /// A smaller friction coefficient (a fraction of `mu`) at which the verdicts are compared too.
    pub check_mu: f32,
    /// Contact samples outside `soleguard-baselines`' contact wrench cone at `check_mu`.
    pub cwc_outside_check_mu: u32,
    /// Contact samples outside `soleguard-baselines`' ellipsoid limit surface at `check_mu`.
    pub ellipsoid_outside_check_mu: u32,
}

include!(concat!(env!("OUT_DIR"), "/traces.rs"));
