//! Channels, PGA gains, oversampling ratios, word lengths and the frame of conversion results.

use crate::REFERENCE_VOLTAGE;

/// One of the six input channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Channel {
    /// Channel 0.
    Ch0,
    /// Channel 1.
    Ch1,
    /// Channel 2.
    Ch2,
    /// Channel 3.
    Ch3,
    /// Channel 4.
    Ch4,
    /// Channel 5.
    Ch5,
}

impl Channel {
    /// All channels in order.
    pub const ALL: [Channel; 6] = [
        Channel::Ch0,
        Channel::Ch1,
        Channel::Ch2,
        Channel::Ch3,
        Channel::Ch4,
        Channel::Ch5,
    ];

    /// Index 0..=5.
    pub const fn index(self) -> usize {
        self as usize
    }
}

/// PGA gain of a channel (PGAGAINn codes 0–7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Gain {
    /// Gain 1 (full scale ±1.2 V); the reset default.
    #[default]
    G1,
    /// Gain 2.
    G2,
    /// Gain 4.
    G4,
    /// Gain 8.
    G8,
    /// Gain 16.
    G16,
    /// Gain 32.
    G32,
    /// Gain 64.
    G64,
    /// Gain 128 (full scale ±9.375 mV).
    G128,
}

impl Gain {
    /// The register code (0 for gain 1 … 7 for gain 128).
    pub const fn bits(self) -> u8 {
        self as u8
    }

    /// The gain as a number (1 … 128).
    pub const fn factor(self) -> u32 {
        1 << (self as u32)
    }
}

/// Oversampling ratio (CLOCK.OSR codes 0–7); data rate = f_CLKIN / 2 / OSR.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Osr {
    /// OSR 128 (32 kSPS at 8.192 MHz).
    Osr128,
    /// OSR 256.
    Osr256,
    /// OSR 512.
    Osr512,
    /// OSR 1024 (4 kSPS at 8.192 MHz); the reset default.
    Osr1024,
    /// OSR 2048.
    Osr2048,
    /// OSR 4096.
    Osr4096,
    /// OSR 8192.
    Osr8192,
    /// OSR 16384 (250 SPS at 8.192 MHz).
    Osr16384,
}

impl Osr {
    /// The register code.
    pub const fn bits(self) -> u8 {
        self as u8
    }

    /// From a 3-bit register code.
    pub const fn from_bits(bits: u8) -> Self {
        match bits & 7 {
            0 => Osr::Osr128,
            1 => Osr::Osr256,
            2 => Osr::Osr512,
            3 => Osr::Osr1024,
            4 => Osr::Osr2048,
            5 => Osr::Osr4096,
            6 => Osr::Osr8192,
            _ => Osr::Osr16384,
        }
    }

    /// The ratio (128 … 16384).
    pub const fn ratio(self) -> u32 {
        128 << (self as u32)
    }

    /// Output data rate (samples/s) for a master clock `f_clkin_hz` (Hz): `f_CLKIN / 2 / OSR`.
    pub fn data_rate_hz(self, f_clkin_hz: f32) -> f32 {
        f_clkin_hz / 2.0 / self.ratio() as f32
    }
}

/// SPI word length (MODE.WLENGTH).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum WordLength {
    /// 16-bit words; conversion data truncated to their 16 MSBs.
    Bits16,
    /// 24-bit words; the reset default.
    Bits24,
    /// 32-bit words, conversion data in the top 24 bits, low byte zero.
    Bits32ZeroPad,
    /// 32-bit words, conversion data in the low 24 bits, sign-extended into the top byte.
    Bits32SignExtend,
}

impl WordLength {
    /// The register code (WLENGTH[1:0]).
    pub const fn bits(self) -> u8 {
        self as u8
    }

    /// Bytes per word.
    pub const fn bytes(self) -> usize {
        match self {
            WordLength::Bits16 => 2,
            WordLength::Bits24 => 3,
            _ => 4,
        }
    }

    /// Conversion result of one channel word, in 24-bit LSBs (sign-extended; in 16-bit mode the
    /// low 8 bits are zero).
    pub(crate) fn counts(self, w: &[u8]) -> i32 {
        let top24 = |a: u8, b: u8, c: u8| i32::from_be_bytes([a, b, c, 0]) >> 8;
        match self {
            WordLength::Bits16 => top24(w[0], w[1], 0),
            WordLength::Bits24 | WordLength::Bits32ZeroPad => top24(w[0], w[1], w[2]),
            WordLength::Bits32SignExtend => top24(w[1], w[2], w[3]),
        }
    }
}

/// Volts at the input of a channel for a conversion result in 24-bit LSBs:
/// `counts · VREF / gain / 2²³` with VREF = 1.2 V.
pub fn counts_to_volts(counts: i32, gain: Gain) -> f32 {
    counts as f32 * (REFERENCE_VOLTAGE / gain.factor() as f32 / 8_388_608.0)
}

/// One frame of conversion results.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Frame {
    /// Word 0: the STATUS register (response to NULL).
    pub status: u16,
    /// Channels 0–5 in 24-bit LSBs, sign-extended.
    pub counts: [i32; 6],
}

impl Frame {
    /// The six channel voltages (V) for the given PGA gains.
    pub fn volts(&self, gains: &[Gain; 6]) -> [f32; 6] {
        core::array::from_fn(|i| counts_to_volts(self.counts[i], gains[i]))
    }

    /// STATUS.DRDYn for the six channels (bit n set = new data on channel n).
    pub fn new_data(&self) -> u8 {
        (self.status & 0x3F) as u8
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gain_and_osr_codes() {
        assert_eq!(Gain::G1.factor(), 1);
        assert_eq!(Gain::G128.factor(), 128);
        assert_eq!(Gain::G32.bits(), 5);
        assert_eq!(Osr::Osr128.ratio(), 128);
        assert_eq!(Osr::Osr16384.ratio(), 16384);
        for b in 0..8 {
            assert_eq!(Osr::from_bits(b).bits(), b);
        }
        assert_eq!(Osr::Osr1024.data_rate_hz(8_192_000.0), 4000.0);
    }

    #[test]
    fn sign_extension_in_every_word_length() {
        // -1 LSB and +full scale in each layout.
        assert_eq!(WordLength::Bits24.counts(&[0xFF, 0xFF, 0xFF]), -1);
        assert_eq!(WordLength::Bits24.counts(&[0x7F, 0xFF, 0xFF]), 8_388_607);
        assert_eq!(WordLength::Bits24.counts(&[0x80, 0x00, 0x00]), -8_388_608);
        assert_eq!(WordLength::Bits16.counts(&[0xFF, 0xFF]), -256);
        assert_eq!(WordLength::Bits16.counts(&[0x00, 0x01]), 256);
        assert_eq!(
            WordLength::Bits32ZeroPad.counts(&[0xFF, 0xFF, 0xFE, 0x00]),
            -2
        );
        assert_eq!(
            WordLength::Bits32SignExtend.counts(&[0xFF, 0xFF, 0xFF, 0xFE]),
            -2
        );
        assert_eq!(
            WordLength::Bits32SignExtend.counts(&[0x00, 0x00, 0x00, 0x05]),
            5
        );
    }

    #[test]
    fn volts_scale() {
        // +full scale at gain 1 is VREF (1 − 2⁻²³); 2²² LSB at gain 2 is VREF / 4.
        let fs = counts_to_volts(8_388_607, Gain::G1);
        assert!((fs - 1.2 * (1.0 - 1.0 / 8_388_608.0)).abs() < 1e-6);
        assert_eq!(counts_to_volts(1 << 22, Gain::G2), 0.3);
        assert_eq!(counts_to_volts(-(1 << 23), Gain::G128), -1.2 / 128.0);
    }
}
