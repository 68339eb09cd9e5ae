//! A platform-agnostic, `no_std` driver for the Texas Instruments ADS131M06 6-channel, 24-bit,
//! simultaneous-sampling delta-sigma ADC, on the [`embedded-hal`] 1.0 traits
//! ([`SpiDevice`], [`InputPin`] for DRDY, [`DelayNs`]).
//!
//! This driver allows you to:
//! - Reset the device and check its reset response (`FF26h`). See: [`Ads131m06::reset()`].
//! - Read the device ID and check it is an ADS131M06 (`26xxh`). See: [`Ads131m06::read_id()`].
//! - Read and write any register with the device's command framing. See:
//!   [`Ads131m06::read_register()`], [`Ads131m06::write_register()`].
//! - Set the SPI word length (16, 24 or 32 bits). See: [`Ads131m06::set_word_length()`].
//! - Set the PGA gain of each channel (1 to 128). See: [`Ads131m06::set_gain()`].
//! - Set the oversampling ratio, hence the data rate. See: [`Ads131m06::set_osr()`].
//! - Wait for DRDY with a bounded timeout and read a frame (status word and the six channels),
//!   checked by the device's output CRC. See: [`Ads131m06::read_frame()`].
//! - Convert conversion results to counts and volts. See: [`Frame::volts()`], [`counts_to_volts()`].
//!
//! ## The device
//! Six delta-sigma ADCs sampled simultaneously, a PGA of gain 1 to 128 per channel, an internal
//! 1.2 V reference, up to 32 kSPS per channel, and an SPI interface that talks in *frames*: on DIN
//! a command word followed by zero words, on DOUT the response to the *previous* frame's command,
//! the six conversion results and a CRC word. Datasheet: <https://www.ti.com/product/ADS131M06>;
//! the register map and interface are shared with the ADS131M0x family.
//!
//! | Device    | Channels | ID register | RESET response |
//! |-----------|----------|-------------|----------------|
//! | ADS131M06 | 6        | `26xxh`     | `FF26h`        |
//!
//! ## Framing, as this driver puts it on the wire
//! - A frame is [`FRAME_WORDS`] = 8 words: word 0 = command (DIN) / response (DOUT), words 1–6 =
//!   channel 0–5 data (DOUT; WREG data on DIN word 1), word 7 = output CRC (DOUT). The driver
//!   always clocks whole frames (a RESET is only latched at the end of a full frame).
//! - Command, response, register and CRC words are 16 bits, MSB-aligned, zero-padded to the word
//!   length. Conversion data are 24-bit two's complement: truncated to 16 bits in 16-bit mode,
//!   zero-padded (`WLENGTH = 10b`) or sign-extended in the top byte (`11b`) in 32-bit mode.
//! - A command sent in frame *k* is answered in word 0 of frame *k + 1*, so each command is one
//!   command frame and one NULL frame whose output carries the response.
//! - Output CRC: CRC-16/CCITT (`x¹⁶ + x¹² + x⁵ + 1`, seed `FFFFh`, no reflection, no final XOR)
//!   over every byte of words 0–6, padding included. See [`crc16_ccitt()`].
//!
//! ## Where these facts come from
//! Checked against TI text: the command words and their responses (NULL `0000h` → STATUS,
//! RESET `0011h` → `FF2xh` with x = channel count, STANDBY `0022h`, WAKEUP `0033h`, LOCK `0555h`,
//! UNLOCK `0655h`, RREG `101a aaaa annn nnnn` → register data for one register, WREG
//! `011a aaaa annn nnnn` → `010a aaaa ammm mmmm`) from the ADS131M04-Q1 datasheet's command table
//! (same family and interface); the 16/24/32-bit word layout from the same datasheet; the CRC
//! polynomial, seed and coverage from the ADS131M06-Q1 datasheet; the register map (ID `0x00` =
//! `2` | CHANCNT | REVID, STATUS `0x01`, MODE `0x02` default `0510h`, CLOCK `0x03` default `3F0Eh`
//! with OSR in bits 4:2, GAIN1 `0x04` / GAIN2 `0x05` with 3-bit PGAGAIN fields every 4 bits,
//! CFG `0x06`) from TI's ADS131M0x example-code register header; the code size
//! `1 LSB = VREF / gain / 2²³` from TI's ADS131x datasheets. The CRC coverage (response word and
//! padding included) is also confirmed by a real ADS131M04 frame quoted on TI's forum, which is a
//! test vector in `tests/`.
//!
//! Not verified against ADS131M06 silicon or its own datasheet text: the exact ID/RESET codes for
//! the M06 (derived from the family rule `x = channel count`), the MSB alignment of the STATUS
//! word in the 32-bit sign-extended mode, and that a WLENGTH change applies from the very next
//! frame (the driver assumes so).
//!
//! ## Usage
//! ```no_run
//! # fn run<SPI, DRDY, D>(spi: SPI, drdy: DRDY, delay: D) -> Result<(), ads131m06::Error<SPI::Error>>
//! # where SPI: embedded_hal::spi::SpiDevice, DRDY: embedded_hal::digital::InputPin,
//! #       D: embedded_hal::delay::DelayNs {
//! use ads131m06::{Ads131m06, Channel, Gain, Osr};
//!
//! let mut adc = Ads131m06::new(spi, drdy, delay);
//! adc.reset()?;
//! adc.read_id()?;
//! adc.set_osr(Osr::Osr1024)?; // 4 kSPS with an 8.192 MHz clock
//! for ch in Channel::ALL {
//!     adc.set_gain(ch, Gain::G32)?;
//! }
//! let frame = adc.read_frame()?; // waits for DRDY, checks the CRC
//! let volts = frame.volts(&adc.gains());
//! # let _ = volts; Ok(()) }
//! ```
//!
//! [`embedded-hal`]: https://docs.rs/embedded-hal/1
//! [`SpiDevice`]: embedded_hal::spi::SpiDevice
//! [`InputPin`]: embedded_hal::digital::InputPin
//! [`DelayNs`]: embedded_hal::delay::DelayNs
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

use embedded_hal::{delay::DelayNs, digital::InputPin, spi::SpiDevice};

mod types;

/// The device's output CRC, CRC-16/CCITT-FALSE (polynomial `1021h`, seed `FFFFh`, MSB first, no
/// reflection, no final XOR): the one soleguard's status frame uses, from there.
pub use soleguard::status_frame::crc16_ccitt_false as crc16_ccitt;
pub use types::{Channel, Frame, Gain, Osr, WordLength, counts_to_volts};

/// Words in one SPI frame: response/command, six channels, CRC.
pub const FRAME_WORDS: usize = 8;
/// Internal reference voltage (V).
pub const REFERENCE_VOLTAGE: f32 = 1.2;
/// Response to RESET of a 6-channel device (`FF2xh`, x = channel count).
pub const RESET_RESPONSE: u16 = 0xFF26;
/// Upper byte of the ID register of an ADS131M06 (reserved `2h`, CHANCNT `6h`).
pub const ID_UPPER: u8 = 0x26;
/// Default DRDY timeout (µs): more than two conversion periods at the slowest data rate
/// (OSR 16384 at 8.192 MHz is 250 SPS, 4 ms).
pub const DEFAULT_DRDY_TIMEOUT_US: u32 = 10_000;
/// Wait after a RESET frame before the next frame (µs); the register defaults need a few µs.
pub const RESET_WAIT_US: u32 = 10;

const MAX_WORD_BYTES: usize = 4;
const MAX_FRAME_BYTES: usize = FRAME_WORDS * MAX_WORD_BYTES;

/// Command words (16 bits, MSB-aligned in the first word of a DIN frame).
pub struct Command;
impl Command {
    /// No operation; the response is the STATUS register.
    pub const NULL: u16 = 0x0000;
    /// Reset to the register defaults; the response is [`RESET_RESPONSE`].
    pub const RESET: u16 = 0x0011;
    /// Enter standby; the response echoes the command.
    pub const STANDBY: u16 = 0x0022;
    /// Leave standby; the response echoes the command.
    pub const WAKEUP: u16 = 0x0033;
    /// Lock the interface (only NULL, UNLOCK, RREG accepted); echoed.
    pub const LOCK: u16 = 0x0555;
    /// Unlock the interface; echoed.
    pub const UNLOCK: u16 = 0x0655;
    /// Read registers: `101a aaaa annn nnnn` (address `a`, count − 1 `n`).
    pub const RREG: u16 = 0xA000;
    /// Write registers: `011a aaaa annn nnnn`.
    pub const WREG: u16 = 0x6000;
    /// Response to WREG: `010a aaaa ammm mmmm` (`m` = registers written − 1).
    pub const WREG_RESPONSE: u16 = 0x4000;

    /// RREG of `count` (1..=128) registers from `address` (0..=63).
    pub const fn rreg(address: u8, count: u8) -> u16 {
        Self::RREG | Self::address_count(address, count)
    }

    /// WREG of `count` (1..=128) registers from `address` (0..=63).
    pub const fn wreg(address: u8, count: u8) -> u16 {
        Self::WREG | Self::address_count(address, count)
    }

    /// The device's response to a successful [`Command::wreg`].
    pub const fn wreg_response(address: u8, count: u8) -> u16 {
        Self::WREG_RESPONSE | Self::address_count(address, count)
    }

    const fn address_count(address: u8, count: u8) -> u16 {
        (((address & 0x3F) as u16) << 7) | ((count.wrapping_sub(1) & 0x7F) as u16)
    }
}

/// Register addresses.
pub struct Register;
impl Register {
    /// Device ID (read-only): reserved[15:12] = 2, CHANCNT[11:8], REVID[7:0].
    pub const ID: u8 = 0x00;
    /// Status (read-only); also the response to NULL.
    pub const STATUS: u8 = 0x01;
    /// Mode: CRC settings, RESET flag, WLENGTH[9:8], TIMEOUT, DRDY settings.
    pub const MODE: u8 = 0x02;
    /// Clock: channel enables[13:8], OSR[4:2], power mode[1:0].
    pub const CLOCK: u8 = 0x03;
    /// PGA gains of channels 0–3 (3-bit fields at bits 2:0, 6:4, 10:8, 14:12).
    pub const GAIN1: u8 = 0x04;
    /// PGA gains of channels 4–5 (bits 2:0, 6:4).
    pub const GAIN2: u8 = 0x05;
    /// Global chop and current-detect configuration.
    pub const CFG: u8 = 0x06;
}

/// Register bit fields and defaults.
pub struct BitFlags;
impl BitFlags {
    /// MODE default after reset.
    pub const MODE_DEFAULT: u16 = 0x0510;
    /// MODE.RESET: set by a reset; written 0 by this driver to acknowledge it.
    pub const MODE_RESET: u16 = 1 << 10;
    /// MODE.WLENGTH / STATUS.WLENGTH field mask.
    pub const WLENGTH_MASK: u16 = 0x0300;
    /// CLOCK default after reset on the ADS131M06 (6 channels on, OSR 1024, high resolution).
    pub const CLOCK_DEFAULT: u16 = 0x3F0E;
    /// CLOCK.OSR field mask.
    pub const OSR_MASK: u16 = 0x001C;
}

/// All errors of the driver; `E` is the SPI bus error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Error<E> {
    /// The SPI bus failed.
    Spi(E),
    /// The DRDY pin could not be read.
    Drdy,
    /// The output CRC of a frame does not match its contents.
    Crc {
        /// CRC word sent by the device.
        received: u16,
        /// CRC computed over the received frame.
        computed: u16,
    },
    /// A response word is not the one the command calls for.
    Framing {
        /// The expected word (for a STATUS word: its WLENGTH bits).
        expected: u16,
        /// The word received.
        received: u16,
    },
    /// The device is not an ADS131M06 (ID register or RESET response).
    WrongId(u16),
    /// DRDY did not go low within the timeout.
    Timeout,
}

impl<E: core::fmt::Debug> core::fmt::Display for Error<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Error::Spi(e) => write!(f, "ADS131M06: SPI bus error {e:?}"),
            Error::Drdy => f.write_str("ADS131M06: the DRDY pin could not be read"),
            Error::Crc { received, computed } => write!(
                f,
                "ADS131M06: output CRC {received:#06x} sent, {computed:#06x} computed over the \
                 frame (wiring, SPI mode 1 or the word length?)"
            ),
            Error::Framing { expected, received } => write!(
                f,
                "ADS131M06: response word {received:#06x}, expected {expected:#06x} (word length \
                 out of step?)"
            ),
            Error::WrongId(id) => write!(
                f,
                "ADS131M06: ID/RESET response {id:#06x} is not an ADS131M06's (0x26xx / 0xFF26)"
            ),
            Error::Timeout => f.write_str("ADS131M06: DRDY did not go low within the timeout"),
        }
    }
}

impl<E: core::fmt::Debug> core::error::Error for Error<E> {}

/// ADS131M06 driver; owns the SPI device, the DRDY input and a delay.
#[derive(Debug)]
pub struct Ads131m06<SPI, DRDY, D> {
    spi: SPI,
    drdy: DRDY,
    delay: D,
    word_length: WordLength,
    mode: u16,
    clock: u16,
    gains: [Gain; 6],
    drdy_timeout_us: u32,
}

impl<SPI, DRDY, D> Ads131m06<SPI, DRDY, D>
where
    SPI: SpiDevice,
    DRDY: InputPin,
    D: DelayNs,
{
    /// A driver for a device in its power-on state (24-bit words, defaults); no bus traffic.
    pub fn new(spi: SPI, drdy: DRDY, delay: D) -> Self {
        Self {
            spi,
            drdy,
            delay,
            word_length: WordLength::Bits24,
            mode: BitFlags::MODE_DEFAULT,
            clock: BitFlags::CLOCK_DEFAULT,
            gains: [Gain::G1; 6],
            drdy_timeout_us: DEFAULT_DRDY_TIMEOUT_US,
        }
    }

    /// Gives back the SPI device, the DRDY pin and the delay.
    pub fn destroy(self) -> (SPI, DRDY, D) {
        (self.spi, self.drdy, self.delay)
    }

    /// The word length the driver uses on the wire.
    pub fn word_length(&self) -> WordLength {
        self.word_length
    }

    /// The PGA gains the driver has set (all 1 after a reset).
    pub fn gains(&self) -> [Gain; 6] {
        self.gains
    }

    /// The oversampling ratio the driver has set (1024 after a reset).
    pub fn osr(&self) -> Osr {
        Osr::from_bits(((self.clock & BitFlags::OSR_MASK) >> 2) as u8)
    }

    /// Sets how long [`wait_drdy()`](Self::wait_drdy) polls before [`Error::Timeout`] (µs, at
    /// least; DRDY is polled once per µs of delay).
    pub fn set_drdy_timeout_us(&mut self, timeout_us: u32) {
        self.drdy_timeout_us = timeout_us;
    }

    /// Resets the device and checks the reset response (`FF26h`); the driver's view of the
    /// registers returns to the defaults (24-bit words, gain 1, OSR 1024).
    ///
    /// A response `FFxxh` with another low byte is [`Error::WrongId`] (another ADS131M0x), any
    /// other word is [`Error::Framing`].
    pub fn reset(&mut self) -> Result<(), Error<SPI::Error>> {
        self.frame(Command::RESET, None)?;
        self.delay.delay_us(RESET_WAIT_US);
        self.word_length = WordLength::Bits24;
        self.mode = BitFlags::MODE_DEFAULT;
        self.clock = BitFlags::CLOCK_DEFAULT;
        self.gains = [Gain::G1; 6];
        let response = self.response()?;
        if response == RESET_RESPONSE {
            Ok(())
        } else if response & 0xFF00 == 0xFF00 {
            Err(Error::WrongId(response))
        } else {
            Err(Error::Framing {
                expected: RESET_RESPONSE,
                received: response,
            })
        }
    }

    /// Reads the ID register and checks it is an ADS131M06 (`26xxh`); returns the whole ID.
    pub fn read_id(&mut self) -> Result<u16, Error<SPI::Error>> {
        let id = self.read_register(Register::ID)?;
        if (id >> 8) as u8 == ID_UPPER {
            Ok(id)
        } else {
            Err(Error::WrongId(id))
        }
    }

    /// Reads one register (RREG, then a NULL frame whose word 0 is the register's contents).
    pub fn read_register(&mut self, address: u8) -> Result<u16, Error<SPI::Error>> {
        self.frame(Command::rreg(address, 1), None)?;
        self.response()
    }

    /// Writes one register (WREG with the data in word 1) and checks the WREG response.
    ///
    /// Writing MODE.WLENGTH through here does not change the driver's word length: use
    /// [`set_word_length()`](Self::set_word_length).
    pub fn write_register(&mut self, address: u8, value: u16) -> Result<(), Error<SPI::Error>> {
        self.frame(Command::wreg(address, 1), Some(value))?;
        self.expect_response(Command::wreg_response(address, 1))
    }

    /// Sets the SPI word length (MODE.WLENGTH); it applies from the frame after the WREG on.
    /// Also clears the MODE.RESET flag.
    pub fn set_word_length(&mut self, word_length: WordLength) -> Result<(), Error<SPI::Error>> {
        let mode = (self.mode & !(BitFlags::WLENGTH_MASK | BitFlags::MODE_RESET))
            | ((word_length.bits() as u16) << 8);
        self.frame(Command::wreg(Register::MODE, 1), Some(mode))?;
        let previous = self.word_length;
        self.word_length = word_length;
        match self.expect_response(Command::wreg_response(Register::MODE, 1)) {
            Ok(()) => {
                self.mode = mode;
                Ok(())
            }
            Err(e) => {
                self.word_length = previous;
                Err(e)
            }
        }
    }

    /// Sets the PGA gain of one channel (GAIN1 for channels 0–3, GAIN2 for 4–5).
    pub fn set_gain(&mut self, channel: Channel, gain: Gain) -> Result<(), Error<SPI::Error>> {
        let mut gains = self.gains;
        gains[channel.index()] = gain;
        let (address, value) = if channel.index() < 4 {
            (Register::GAIN1, pack_gains(&gains[0..4]))
        } else {
            (Register::GAIN2, pack_gains(&gains[4..6]))
        };
        self.write_register(address, value)?;
        self.gains = gains;
        Ok(())
    }

    /// Sets the oversampling ratio (CLOCK.OSR), keeping the channel enables and power mode.
    /// Data rate = f_CLKIN / 2 / OSR; see [`Osr::data_rate_hz()`].
    pub fn set_osr(&mut self, osr: Osr) -> Result<(), Error<SPI::Error>> {
        let clock = (self.clock & !BitFlags::OSR_MASK) | ((osr.bits() as u16) << 2);
        self.write_register(Register::CLOCK, clock)?;
        self.clock = clock;
        Ok(())
    }

    /// Polls DRDY (active low) until it is low, or [`Error::Timeout`] after the set timeout.
    pub fn wait_drdy(&mut self) -> Result<(), Error<SPI::Error>> {
        let mut waited_us = 0u32;
        loop {
            if self.drdy.is_low().map_err(|_| Error::Drdy)? {
                return Ok(());
            }
            if waited_us >= self.drdy_timeout_us {
                return Err(Error::Timeout);
            }
            self.delay.delay_us(1);
            waited_us += 1;
        }
    }

    /// Waits for DRDY, then reads and checks one frame. See [`read_frame_now()`](Self::read_frame_now).
    pub fn read_frame(&mut self) -> Result<Frame, Error<SPI::Error>> {
        self.wait_drdy()?;
        self.read_frame_now()
    }

    /// Reads one frame without waiting for DRDY (e.g. from a DRDY interrupt): a NULL frame, CRC
    /// checked, whose STATUS word must carry the driver's word length ([`Error::Framing`] if not,
    /// e.g. a pending command response).
    pub fn read_frame_now(&mut self) -> Result<Frame, Error<SPI::Error>> {
        let (buf, n) = self.frame(Command::NULL, None)?;
        let frame = self.parse(&buf[..n])?;
        let expected = (self.word_length.bits() as u16) << 8;
        if frame.status & BitFlags::WLENGTH_MASK != expected {
            return Err(Error::Framing {
                expected,
                received: frame.status,
            });
        }
        Ok(frame)
    }

    /// Clocks one whole frame: `command` in word 0, `data` (if any) in word 1, zeros elsewhere.
    /// Returns what came back on DOUT and its length in bytes.
    fn frame(
        &mut self,
        command: u16,
        data: Option<u16>,
    ) -> Result<([u8; MAX_FRAME_BYTES], usize), Error<SPI::Error>> {
        let wb = self.word_length.bytes();
        let n = FRAME_WORDS * wb;
        let mut buf = [0u8; MAX_FRAME_BYTES];
        buf[..2].copy_from_slice(&command.to_be_bytes());
        if let Some(d) = data {
            buf[wb..wb + 2].copy_from_slice(&d.to_be_bytes());
        }
        self.spi
            .transfer_in_place(&mut buf[..n])
            .map_err(Error::Spi)?;
        Ok((buf, n))
    }

    /// A NULL frame; returns its CRC-checked word 0 (the response to the previous command).
    fn response(&mut self) -> Result<u16, Error<SPI::Error>> {
        let (buf, n) = self.frame(Command::NULL, None)?;
        Ok(self.parse(&buf[..n])?.status)
    }

    fn expect_response(&mut self, expected: u16) -> Result<(), Error<SPI::Error>> {
        let received = self.response()?;
        if received == expected {
            Ok(())
        } else {
            Err(Error::Framing { expected, received })
        }
    }

    /// Checks the output CRC of a DOUT frame and splits it into word 0 and the six channels.
    fn parse(&self, bytes: &[u8]) -> Result<Frame, Error<SPI::Error>> {
        let wb = self.word_length.bytes();
        let crc_at = (FRAME_WORDS - 1) * wb;
        let received = u16::from_be_bytes([bytes[crc_at], bytes[crc_at + 1]]);
        let computed = crc16_ccitt(&bytes[..crc_at]);
        if received != computed {
            return Err(Error::Crc { received, computed });
        }
        let mut counts = [0i32; 6];
        for (i, c) in counts.iter_mut().enumerate() {
            let at = (i + 1) * wb;
            *c = self.word_length.counts(&bytes[at..at + wb]);
        }
        Ok(Frame {
            status: u16::from_be_bytes([bytes[0], bytes[1]]),
            counts,
        })
    }
}

/// Packs 3-bit PGAGAIN codes, one per 4 bits from bit 0.
fn pack_gains(gains: &[Gain]) -> u16 {
    gains
        .iter()
        .enumerate()
        .fold(0, |acc, (i, g)| acc | ((g.bits() as u16) << (4 * i)))
}
