//! Replay traces compiled into flash by `build.rs`: ankle F/T samples in the sensor frame.
//!
//! Each channel is stored as `i16` with a per-channel `f32` scale (`value = raw × scale`, scale =
//! the channel's largest magnitude / 32767): 14 bytes per sample instead of 28, quantisation step
//! ≤ 1/65534 of the channel's range. The host side computes expected results from the same
//! dequantised `f32` values, so quantisation cannot cause a mismatch.

use soleguard::Wrench;

/// One trace in flash.
pub struct Trace {
    /// File name of the source trace.
    pub name: &'static str,
    /// Channel scales `fx, fy, fz` (N per count), `mx, my, mz` (N·m per count).
    pub scale: [f32; 6],
    /// Sample times (µs).
    pub t_us: &'static [u32],
    /// Raw channels `fx, fy, fz, mx, my, mz`.
    pub raw: &'static [[i16; 6]],
}

impl Trace {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_us.len().min(self.raw.len())
    }

    /// Sample `i`: time (s) and sensor-frame wrench (N, N·m); `None` past the end.
    #[inline(always)]
    pub fn sample(&self, i: usize) -> Option<(f32, Wrench<f32>)> {
        let (t, r) = (self.t_us.get(i)?, self.raw.get(i)?);
        let v = |c: usize| f32::from(r[c]) * self.scale[c];
        let t = *t as f32 * 1e-6;
        Some((t, Wrench::new([v(0), v(1), v(2)], [v(3), v(4), v(5)])))
    }
}

include!(concat!(env!("OUT_DIR"), "/traces.rs"));
