//! What the C-ABI tests share: configurations, the shipped shoe hexagon in `f32`, an event slot
//! and a sample stream.

use crate::types::{SoleguardConfig, SoleguardEvent, SoleguardSample, SoleguardSoleShape};

/// An event slot for `pop_event` to fill.
pub(crate) fn blank_event() -> SoleguardEvent {
    SoleguardEvent::from(&soleguard::Event {
        t: 0,
        from: soleguard::State::Stable,
        to: soleguard::State::Stable,
        zmp: [0.0; 2],
        utilization: 0.0,
        mu_required: 0.0,
    })
}

pub(crate) fn circle_config() -> SoleguardConfig {
    let mut c = SoleguardConfig::library_default();
    c.sole_shape = SoleguardSoleShape::Circle as u32;
    c.sole_size = [0.12, 0.0];
    c.mu = 0.6;
    c
}

/// The shoe-like hexagon the shipped `SHOE_HEXAGON` table serves (m): the library's outline
/// ([`soleguard::outlines::SHOE_HEXAGON`]) in `f32`.
pub(crate) const SHOE: [[f32; 2]; 6] = {
    let v = soleguard::outlines::SHOE_HEXAGON;
    let mut out = [[0.0f32; 2]; 6];
    let mut i = 0;
    while i < v.len() {
        out[i] = [v[i][0] as f32, v[i][1] as f32];
        i += 1;
    }
    out
};

/// [`circle_config`] with a polygon sole: the first vertices of `v`, `n` of them declared.
pub(crate) fn polygon_config(v: &[[f32; 2]], n: u32) -> SoleguardConfig {
    let mut c = circle_config();
    c.sole_shape = SoleguardSoleShape::Polygon as u32;
    c.sole_vertex_count = n;
    for (o, i) in c.sole_vertices.iter_mut().zip(v) {
        *o = *i;
    }
    c
}

/// A deterministic stream of loads around the paper's stance (xorshift), with contact
/// changes, large yaw moments, ZMPs beyond the edge and the odd NaN.
pub(crate) fn samples(n: usize) -> impl Iterator<Item = SoleguardSample> {
    let mut x: u32 = 0x9e37_79b9;
    let mut next = move || {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        x as f32 / u32::MAX as f32
    };
    (0..n).map(move |i| {
        let fz = if next() < 0.1 {
            5.0
        } else {
            80.0 + 150.0 * next()
        };
        let (px, py) = (0.3 * (next() - 0.5), 0.3 * (next() - 0.5));
        let mut force = [-(120.0 * (next() - 0.5)), -(120.0 * (next() - 0.5)), -fz];
        let moment = [-(py * fz), px * fz, -(16.0 * (next() - 0.5))];
        if next() < 0.01 {
            force[0] = f32::NAN;
        }
        SoleguardSample {
            t_us: 1000 * i as u32,
            force,
            moment,
            saturated: u8::from(next() < 0.005),
        }
    })
}
