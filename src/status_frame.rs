//! The status frame: a compact, versioned, CRC-protected binary record of one monitor result,
//! streamed by a board to the main controller (ZMP of Eq. 4, tip margin of Eq. 5, utilization of
//! Sect. 2.4).
//!
//! Layout of version 2 ([`STATUS_FRAME_LEN`] = 34 bytes, multi-byte fields little-endian):
//!
//! | offset | size | field | |
//! |---|---|---|---|
//! | 0 | 1 | sync | [`SYNC`] = `A5h` |
//! | 1 | 1 | version | [`VERSION`] = 1 |
//! | 2 | 4 | `time_us` | `u32`, sample time (µs, wrapping) |
//! | 6 | 1 | `state` | `u8`, a [`state_code`] |
//! | 7 | 1 | `flags` | `u8`, bits of [`Flags`] |
//! | 8 | 4 | `zmp[0]` | `f32`, ZMP x in the sole frame (m) |
//! | 12 | 4 | `zmp[1]` | `f32`, ZMP y (m) |
//! | 16 | 4 | `utilization` | `f32`, coupled utilization `u` (`≥ 1` slips) |
//! | 20 | 4 | `mu_required` | `f32`, friction coefficient the sample requires, `u μ` |
//! | 24 | 4 | `tip_margin` | `f32`, signed ZMP-to-edge distance (m, positive inside) |
//! | 28 | 4 | `time_to_slip` | `f32`, forecast time until `u` reaches 1 (s), [`NO_FORECAST`] when none |
//! | 32 | 2 | CRC | CRC-16/CCITT-FALSE of bytes 0–31 |
//!
//! CRC-16/CCITT-FALSE: polynomial `1021h`, seed `FFFFh`, MSB first, no final XOR; it detects
//! every error of up to 3 bits in a frame this long, and every burst of up to 16 bits.

/// First byte of every frame.
pub const SYNC: u8 = 0xA5;
/// Layout version written by [`encode`] and accepted by [`decode`].
pub const VERSION: u8 = 2;
/// Bytes in a version-2 frame.
pub const STATUS_FRAME_LEN: usize = 34;
/// `time_to_slip` of a frame without a forecast (`u` not rising, or the sample not judged).
pub const NO_FORECAST: f32 = -1.0;

const CRC_AT: usize = STATUS_FRAME_LEN - 2;

use crate::monitor::{Fault, State, Status};

/// Codes of the monitor's states in the `state` byte.
pub mod state_code {
    /// `Fz` below the contact threshold.
    pub const NO_CONTACT: u8 = 0;
    /// In contact, ZMP well inside, friction well within the limit.
    pub const STABLE: u8 = 1;
    /// ZMP close to the sole edge.
    pub const TIP_RISK: u8 = 2;
    /// ZMP outside the sole.
    pub const TIPPING: u8 = 3;
    /// Utilization high but below 1.
    pub const SLIP_RISK: u8 = 4;
    /// Slipping, the foot slides as a whole.
    pub const SLIPPING_TRANSLATIONAL: u8 = 5;
    /// Slipping, the foot spins near the ZMP.
    pub const SLIPPING_ROTATIONAL: u8 = 6;
    /// Slipping, force and moment together beyond the limit surface.
    pub const SLIPPING_COUPLED: u8 = 7;
    /// Fault: a wrench component was NaN or ±inf.
    pub const FAULT_NON_FINITE: u8 = 0x10;
    /// Fault: the sensor reported saturation.
    pub const FAULT_SATURATED: u8 = 0x11;
    /// Fault: the sample time did not advance.
    pub const FAULT_TIMESTAMP: u8 = 0x12;
    /// Fault: too long since the previous sample.
    pub const FAULT_STALE: u8 = 0x13;
    /// Fault: the ground would have to pull the foot.
    pub const FAULT_PULLING: u8 = 0x14;
    /// Fault: the contact keeps switching on and off.
    pub const FAULT_CHATTER: u8 = 0x15;
    /// Fault: the sensor could not be read (ADC bus, CRC or DRDY timeout); no monitor result.
    pub const FAULT_SENSOR: u8 = 0x1F;

    use crate::monitor::{Fault, SlipKind, State};

    /// The code of a monitor [`State`].
    pub const fn of(state: State) -> u8 {
        match state {
            State::NoContact => NO_CONTACT,
            State::Stable => STABLE,
            State::TipRisk => TIP_RISK,
            State::Tipping => TIPPING,
            State::SlipRisk => SLIP_RISK,
            State::Slipping(SlipKind::Translational) => SLIPPING_TRANSLATIONAL,
            State::Slipping(SlipKind::Rotational) => SLIPPING_ROTATIONAL,
            State::Slipping(SlipKind::Coupled) => SLIPPING_COUPLED,
            State::Fault(Fault::NonFinite) => FAULT_NON_FINITE,
            State::Fault(Fault::Saturated) => FAULT_SATURATED,
            State::Fault(Fault::Timestamp) => FAULT_TIMESTAMP,
            State::Fault(Fault::Stale) => FAULT_STALE,
            State::Fault(Fault::Pulling) => FAULT_PULLING,
            State::Fault(Fault::Chatter) => FAULT_CHATTER,
        }
    }
}

/// Bits of the `flags` byte.
pub struct Flags;
impl Flags {
    /// The foot is in judged contact.
    pub const CONTACT: u8 = 1 << 0;
    /// `utilization` came from the coupled limit surface (else: translational lower bound).
    pub const COUPLED: u8 = 1 << 1;
    /// A tare (zero offset) is in effect.
    pub const TARED: u8 = 1 << 2;
    /// The sensor could not be read for this sample.
    pub const SENSOR_FAULT: u8 = 1 << 3;
    /// A sensor channel is at or beyond its full scale.
    pub const SATURATED: u8 = 1 << 4;
    /// The monitor's `slip_imminent`: the forecast is inside its horizon or the slip level is up.
    pub const SLIP_IMMINENT: u8 = 1 << 5;
}

/// The content of one status frame.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StatusFrame {
    /// Sample time (µs, wrapping).
    pub time_us: u32,
    /// A [`state_code`].
    pub state: u8,
    /// Bits of [`Flags`].
    pub flags: u8,
    /// ZMP in the sole frame (m; Eq. 4).
    pub zmp: [f32; 2],
    /// Coupled utilization `u` (Sect. 2.4).
    pub utilization: f32,
    /// Friction coefficient this sample requires, `u μ`.
    pub mu_required: f32,
    /// Signed distance from the ZMP to the sole edge (m, positive inside; Eq. 5).
    pub tip_margin: f32,
    /// Forecast time until `u` reaches 1 at its current trend (s), [`NO_FORECAST`] when none.
    pub time_to_slip: f32,
}

impl Default for StatusFrame {
    /// All zero, no forecast.
    fn default() -> Self {
        Self {
            time_us: 0,
            state: 0,
            flags: 0,
            zmp: [0.0; 2],
            utilization: 0.0,
            mu_required: 0.0,
            tip_margin: 0.0,
            time_to_slip: NO_FORECAST,
        }
    }
}

/// Why bytes are not a valid status frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FrameError {
    /// Fewer than [`STATUS_FRAME_LEN`] bytes.
    TooShort(usize),
    /// The first byte is not [`SYNC`].
    Sync(u8),
    /// A version this decoder does not know.
    Version(u8),
    /// The CRC does not match the contents.
    Crc {
        /// CRC in the frame.
        received: u16,
        /// CRC of the received bytes.
        computed: u16,
    },
}

impl core::fmt::Display for FrameError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FrameError::TooShort(n) => {
                write!(f, "status frame: {n} bytes, a frame is {STATUS_FRAME_LEN}")
            }
            FrameError::Sync(b) => write!(
                f,
                "status frame: sync byte is {b:#04x}, expected {SYNC:#04x} (out of step with \
                 the stream?)"
            ),
            FrameError::Version(v) => write!(
                f,
                "status frame: version {v} is unknown to this decoder (knows {VERSION})"
            ),
            FrameError::Crc { received, computed } => write!(
                f,
                "status frame: CRC {received:#06x} in the frame, {computed:#06x} computed over \
                 bytes 0..32"
            ),
        }
    }
}

impl core::error::Error for FrameError {}

impl From<&Status> for StatusFrame {
    /// The frame of one monitor result; the board adds [`Flags::TARED`] and
    /// [`Flags::SENSOR_FAULT`] itself.
    fn from(status: &Status) -> Self {
        let mut flags = 0;
        if status.state.in_contact() {
            flags |= Flags::CONTACT;
        }
        if status.coupled {
            flags |= Flags::COUPLED;
        }
        if status.state == State::Fault(Fault::Saturated) {
            flags |= Flags::SATURATED;
        }
        if status.slip_imminent {
            flags |= Flags::SLIP_IMMINENT;
        }
        Self {
            time_us: status.t,
            state: state_code::of(status.state),
            flags,
            zmp: status.zmp,
            utilization: status.utilization,
            mu_required: status.mu_required,
            tip_margin: status.tip_margin,
            time_to_slip: status.time_to_slip.unwrap_or(NO_FORECAST),
        }
    }
}

/// Writes `frame` into `out`; returns the number of bytes written ([`STATUS_FRAME_LEN`]).
pub fn encode(frame: &StatusFrame, out: &mut [u8; STATUS_FRAME_LEN]) -> usize {
    out[0] = SYNC;
    out[1] = VERSION;
    out[2..6].copy_from_slice(&frame.time_us.to_le_bytes());
    out[6] = frame.state;
    out[7] = frame.flags;
    let floats = [
        frame.zmp[0],
        frame.zmp[1],
        frame.utilization,
        frame.mu_required,
        frame.tip_margin,
        frame.time_to_slip,
    ];
    for (i, x) in floats.iter().enumerate() {
        out[8 + 4 * i..12 + 4 * i].copy_from_slice(&x.to_le_bytes());
    }
    let crc = crc16_ccitt_false(&out[..CRC_AT]);
    out[CRC_AT..].copy_from_slice(&crc.to_le_bytes());
    STATUS_FRAME_LEN
}

/// Reads a frame from the first [`STATUS_FRAME_LEN`] bytes of `bytes` (sync, version, CRC checked).
pub fn decode(bytes: &[u8]) -> Result<StatusFrame, FrameError> {
    let Some(b) = bytes.get(..STATUS_FRAME_LEN) else {
        return Err(FrameError::TooShort(bytes.len()));
    };
    if b[0] != SYNC {
        return Err(FrameError::Sync(b[0]));
    }
    if b[1] != VERSION {
        return Err(FrameError::Version(b[1]));
    }
    let received = u16::from_le_bytes([b[CRC_AT], b[CRC_AT + 1]]);
    let computed = crc16_ccitt_false(&b[..CRC_AT]);
    if received != computed {
        return Err(FrameError::Crc { received, computed });
    }
    let f = |at: usize| f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]);
    Ok(StatusFrame {
        time_us: u32::from_le_bytes([b[2], b[3], b[4], b[5]]),
        state: b[6],
        flags: b[7],
        zmp: [f(8), f(12)],
        utilization: f(16),
        mu_required: f(20),
        tip_margin: f(24),
        time_to_slip: f(28),
    })
}

/// CRC-16/CCITT-FALSE of `bytes` (the frame's CRC): polynomial `x¹⁶ + x¹² + x⁵ + 1` (`1021h`),
/// seed `FFFFh`, MSB first, no reflection, no final XOR. Bit by bit, no table (no flash for one).
/// Also the output CRC of the ADS131M0x ADCs, whose driver (`boards/ads131m06`) uses this one.
pub fn crc16_ccitt_false(bytes: &[u8]) -> u16 {
    bytes.iter().fold(0xFFFF, |crc, &b| {
        (0..8).fold(crc ^ ((b as u16) << 8), |c, _| {
            if c & 0x8000 != 0 {
                (c << 1) ^ 0x1021
            } else {
                c << 1
            }
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_check_value() {
        // The standard check input of every CRC catalogue entry.
        assert_eq!(crc16_ccitt_false(b"123456789"), 0x29B1);
        // No input: the seed.
        assert_eq!(crc16_ccitt_false(&[]), 0xFFFF);
    }

    #[test]
    fn layout_offsets() {
        let frame = StatusFrame {
            time_us: 0x0403_0201,
            state: state_code::TIP_RISK,
            flags: Flags::CONTACT | Flags::TARED,
            zmp: [1.0, -2.0],
            utilization: 0.5,
            mu_required: 0.25,
            tip_margin: 0.125,
            time_to_slip: 0.0625,
        };
        let mut out = [0u8; STATUS_FRAME_LEN];
        assert_eq!(encode(&frame, &mut out), STATUS_FRAME_LEN);
        assert_eq!(out[..8], [0xA5, 2, 0x01, 0x02, 0x03, 0x04, 2, 0b101]);
        // 1.0f32 = 3F80_0000h, -2.0 = C000_0000h, 0.5 = 3F00_0000h, 0.25 = 3E80_0000h,
        // 0.125 = 3E00_0000h, 0.0625 = 3D80_0000h, little-endian.
        assert_eq!(out[8..12], [0, 0, 0x80, 0x3F]);
        assert_eq!(out[12..16], [0, 0, 0, 0xC0]);
        assert_eq!(out[16..20], [0, 0, 0, 0x3F]);
        assert_eq!(out[20..24], [0, 0, 0x80, 0x3E]);
        assert_eq!(out[24..28], [0, 0, 0, 0x3E]);
        assert_eq!(out[28..32], [0, 0, 0x80, 0x3D]);
        let crc = u16::from_le_bytes([out[32], out[33]]);
        assert_eq!(crc, crc16_ccitt_false(&out[..32]));
        assert_eq!(decode(&out), Ok(frame));
    }

    #[test]
    fn from_a_monitor_status() {
        use crate::monitor::SlipKind;
        let mut status = Status::empty(42, State::Slipping(SlipKind::Rotational));
        status.zmp = [0.01, -0.02];
        status.tip_margin = 0.03;
        status.utilization = 1.25;
        status.mu_required = 0.75;
        status.coupled = true;
        status.time_to_slip = Some(0.0);
        status.slip_imminent = true;
        let f = StatusFrame::from(&status);
        assert_eq!(f.time_us, 42);
        assert_eq!(f.state, state_code::SLIPPING_ROTATIONAL);
        assert_eq!(
            f.flags,
            Flags::CONTACT | Flags::COUPLED | Flags::SLIP_IMMINENT
        );
        assert_eq!(
            (f.zmp, f.tip_margin, f.utilization, f.mu_required),
            ([0.01, -0.02], 0.03, 1.25, 0.75)
        );
        assert_eq!(f.time_to_slip, 0.0);
        let f = StatusFrame::from(&Status::empty(7, State::Fault(Fault::Saturated)));
        assert_eq!(
            (f.state, f.flags),
            (state_code::FAULT_SATURATED, Flags::SATURATED)
        );
        let f = StatusFrame::from(&Status::empty(7, State::NoContact));
        assert_eq!((f.state, f.flags), (state_code::NO_CONTACT, 0));
        assert_eq!(f.time_to_slip, NO_FORECAST);
        assert_eq!(StatusFrame::default().time_to_slip, NO_FORECAST);
    }

    #[test]
    fn state_codes_are_distinct() {
        use crate::monitor::SlipKind;
        let all = [
            State::NoContact,
            State::Stable,
            State::TipRisk,
            State::Tipping,
            State::SlipRisk,
            State::Slipping(SlipKind::Translational),
            State::Slipping(SlipKind::Rotational),
            State::Slipping(SlipKind::Coupled),
            State::Fault(Fault::NonFinite),
            State::Fault(Fault::Saturated),
            State::Fault(Fault::Timestamp),
            State::Fault(Fault::Stale),
            State::Fault(Fault::Pulling),
            State::Fault(Fault::Chatter),
        ];
        for (i, a) in all.iter().enumerate() {
            assert_ne!(state_code::of(*a), state_code::FAULT_SENSOR);
            for b in &all[i + 1..] {
                assert_ne!(state_code::of(*a), state_code::of(*b));
            }
        }
    }

    #[test]
    fn short_wrong_sync_and_wrong_version_are_named() {
        let mut out = [0u8; STATUS_FRAME_LEN];
        encode(&StatusFrame::default(), &mut out);
        assert_eq!(
            decode(&out[..STATUS_FRAME_LEN - 1]),
            Err(FrameError::TooShort(STATUS_FRAME_LEN - 1))
        );
        let mut bad = out;
        bad[0] = 0x5A;
        assert_eq!(decode(&bad), Err(FrameError::Sync(0x5A)));
        let mut bad = out;
        bad[1] = 1; // the 30-byte layout without the forecast
        assert_eq!(decode(&bad), Err(FrameError::Version(1)));
    }
}
