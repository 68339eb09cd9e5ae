//! Every byte on the wire, against the ADS131M0x framing: a frame is 8 words (word 0 command /
//! response, words 1–6 channels, word 7 CRC), 16-bit command/response/register/CRC words are
//! MSB-aligned and zero-padded, a command is answered in word 0 of the next frame.

use ads131m06::{
    Ads131m06, Channel, Command, Error, Gain, Osr, Register, WordLength, counts_to_volts,
    crc16_ccitt,
};
use embedded_hal_mock::eh1::delay::NoopDelay;
use embedded_hal_mock::eh1::digital::{Mock as PinMock, State, Transaction as PinTx};
use embedded_hal_mock::eh1::spi::{Mock as SpiMock, Transaction as SpiTx};

type Adc = Ads131m06<SpiMock<u8>, PinMock, NoopDelay>;

fn adc(spi: &[SpiTx<u8>], drdy: &[PinTx]) -> Adc {
    Ads131m06::new(SpiMock::new(spi), PinMock::new(drdy), NoopDelay::new())
}

/// Checks that every expected transaction happened, and nothing else.
fn done(adc: Adc) {
    let (mut spi, mut drdy, _) = adc.destroy();
    spi.done();
    drdy.done();
}

/// One full-duplex frame as an `SpiDevice` transaction.
fn frame(din: Vec<u8>, dout: Vec<u8>) -> [SpiTx<u8>; 3] {
    [
        SpiTx::transaction_start(),
        SpiTx::transfer_in_place(din, dout),
        SpiTx::transaction_end(),
    ]
}

/// DIN of 8 words of `wb` bytes: `command` in word 0, `data` in word 1.
fn din(wb: usize, command: u16, data: Option<u16>) -> Vec<u8> {
    let mut v = vec![0u8; 8 * wb];
    v[..2].copy_from_slice(&command.to_be_bytes());
    if let Some(d) = data {
        v[wb..wb + 2].copy_from_slice(&d.to_be_bytes());
    }
    v
}

/// DOUT of 8 words of `wb` bytes: word 0, the six channel words as given, the CRC word.
fn dout(wb: usize, word0: u16, channels: [&[u8]; 6]) -> Vec<u8> {
    let mut v = vec![0u8; wb];
    v[..2].copy_from_slice(&word0.to_be_bytes());
    for c in channels {
        assert_eq!(c.len(), wb);
        v.extend_from_slice(c);
    }
    let crc = crc16_ccitt(&v);
    v.extend_from_slice(&crc.to_be_bytes());
    v.resize(8 * wb, 0);
    v
}

/// DOUT in 24-bit words, all channels zero.
fn response24(word0: u16) -> Vec<u8> {
    dout(3, word0, [&[0; 3]; 6])
}

/// Whatever the device sends while it receives a command (the driver ignores it).
fn anything24() -> Vec<u8> {
    (0..24).map(|i| (i * 37 + 11) as u8).collect()
}

/// A command frame followed by the NULL frame that carries its response.
fn command24(command: u16, data: Option<u16>, response: u16) -> Vec<SpiTx<u8>> {
    let mut v = frame(din(3, command, data), anything24()).to_vec();
    v.extend(frame(din(3, Command::NULL, None), response24(response)));
    v
}

#[test]
fn crc_matches_a_real_device_frame() {
    // A 24-bit ADS131M04 frame quoted on TI's forum: STATUS 8100h, four zero channels, CRC B42Dh.
    // It fixes the coverage: the response word and the padding bytes are included.
    let frame = [
        0x81, 0x00, 0x00, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xB4, 0x2D, 0x00,
    ];
    assert_eq!(crc16_ccitt(&frame[..15]), 0xB42D);
}

#[test]
fn reset_sends_a_full_frame_and_checks_ff26() {
    let spi = command24(0x0011, None, 0xFF26);
    // RESET frame: 00 11 00 then 7 zero words.
    let mut expected = vec![0x00, 0x11, 0x00];
    expected.extend([0u8; 21]);
    assert_eq!(din(3, Command::RESET, None), expected);
    let mut adc = adc(&spi, &[]);
    adc.reset().unwrap();
    assert_eq!(adc.word_length(), WordLength::Bits24);
    done(adc);
}

#[test]
fn reset_answered_by_another_ads131m0x_is_wrong_id() {
    // FF24h is what a 4-channel ADS131M04 answers.
    let mut adc = adc(&command24(Command::RESET, None, 0xFF24), &[]);
    assert_eq!(adc.reset(), Err(Error::WrongId(0xFF24)));
    done(adc);
}

#[test]
fn reset_answered_by_a_status_word_is_framing() {
    let mut adc = adc(&command24(Command::RESET, None, 0x0511), &[]);
    assert_eq!(
        adc.reset(),
        Err(Error::Framing {
            expected: 0xFF26,
            received: 0x0511
        })
    );
    done(adc);
}

#[test]
fn read_id_is_rreg_a000_and_accepts_26xx() {
    // RREG of one register at 00h: 101 000000 0000000 = A000h.
    assert_eq!(Command::rreg(Register::ID, 1), 0xA000);
    let mut adc = adc(&command24(0xA000, None, 0x2603), &[]);
    assert_eq!(adc.read_id(), Ok(0x2603));
    done(adc);
}

#[test]
fn a_device_with_the_wrong_id_is_rejected() {
    // 28xxh is an 8-channel ADS131M08.
    let mut adc = adc(&command24(0xA000, None, 0x2801), &[]);
    assert_eq!(adc.read_id(), Err(Error::WrongId(0x2801)));
    done(adc);
}

#[test]
fn read_register_mode() {
    // RREG MODE (02h): 101 000010 0000000 = A100h.
    let mut adc = adc(&command24(0xA100, None, 0x0510), &[]);
    assert_eq!(adc.read_register(Register::MODE), Ok(0x0510));
    done(adc);
}

#[test]
fn write_register_puts_data_in_word_1_and_checks_the_ack() {
    // WREG CFG (06h) of one register: 011 000110 0000000 = 6300h; ack 010 000110 0000000 = 4300h.
    let spi = command24(0x6300, Some(0x0600), 0x4300);
    let mut expected = vec![0x63, 0x00, 0x00, 0x06, 0x00, 0x00];
    expected.extend([0u8; 18]);
    assert_eq!(din(3, 0x6300, Some(0x0600)), expected);
    let mut adc = adc(&spi, &[]);
    adc.write_register(Register::CFG, 0x0600).unwrap();
    done(adc);
}

#[test]
fn write_register_with_a_wrong_ack_is_framing() {
    let mut adc = adc(&command24(0x6300, Some(0x0600), 0x0510), &[]);
    assert_eq!(
        adc.write_register(Register::CFG, 0x0600),
        Err(Error::Framing {
            expected: 0x4300,
            received: 0x0510
        })
    );
    done(adc);
}

#[test]
fn gains_go_to_gain1_and_gain2_fields() {
    // Channel 1 gain 32 (code 5 at bits 6:4) → GAIN1 (04h) = 0050h: WREG 6200h, ack 4200h.
    // Channel 5 gain 128 (code 7 at bits 6:4) → GAIN2 (05h) = 0070h: WREG 6280h, ack 4280h.
    // Channel 0 gain 2 keeps channel 1's field: GAIN1 = 0051h.
    let mut spi = command24(0x6200, Some(0x0050), 0x4200);
    spi.extend(command24(0x6280, Some(0x0070), 0x4280));
    spi.extend(command24(0x6200, Some(0x0051), 0x4200));
    let mut adc = adc(&spi, &[]);
    adc.set_gain(Channel::Ch1, Gain::G32).unwrap();
    adc.set_gain(Channel::Ch5, Gain::G128).unwrap();
    adc.set_gain(Channel::Ch0, Gain::G2).unwrap();
    assert_eq!(
        adc.gains(),
        [
            Gain::G2,
            Gain::G32,
            Gain::G1,
            Gain::G1,
            Gain::G1,
            Gain::G128
        ]
    );
    done(adc);
}

#[test]
fn osr_goes_to_clock_bits_4_2_keeping_the_rest() {
    // CLOCK (03h) default 3F0Eh; OSR 256 (code 1) → 3F06h. WREG 6180h, ack 4180h.
    let mut adc = adc(&command24(0x6180, Some(0x3F06), 0x4180), &[]);
    adc.set_osr(Osr::Osr256).unwrap();
    assert_eq!(adc.osr(), Osr::Osr256);
    done(adc);
}

fn channel24(c: i32) -> [u8; 3] {
    let b = c.to_be_bytes();
    [b[1], b[2], b[3]]
}

#[test]
fn read_frame_waits_for_drdy_then_reads_status_and_six_channels() {
    let counts = [1, -1, 8_388_607, -8_388_608, 123_456, -654_321];
    let ch = counts.map(channel24);
    // STATUS 053Fh: RESET flag, WLENGTH 01b (24 bits), DRDY0–5 set.
    let out = dout(3, 0x053F, [&ch[0], &ch[1], &ch[2], &ch[3], &ch[4], &ch[5]]);
    let spi = frame(din(3, Command::NULL, None), out);
    let drdy = [PinTx::get(State::High), PinTx::get(State::Low)];
    let mut adc = adc(&spi, &drdy);
    let f = adc.read_frame().unwrap();
    assert_eq!(f.status, 0x053F);
    assert_eq!(f.new_data(), 0x3F);
    assert_eq!(f.counts, counts);
    let v = f.volts(&adc.gains());
    assert_eq!(v[2], counts_to_volts(8_388_607, Gain::G1));
    assert!((v[3] + 1.2).abs() < 1e-7);
    done(adc);
}

#[test]
fn a_corrupted_frame_is_a_crc_error() {
    let ch = [7, 7, 7, 7, 7, 7].map(channel24);
    let mut out = dout(3, 0x053F, [&ch[0], &ch[1], &ch[2], &ch[3], &ch[4], &ch[5]]);
    let good = u16::from_be_bytes([out[21], out[22]]);
    out[10] ^= 0x04; // one bit of channel 2
    let computed = crc16_ccitt(&out[..21]);
    assert_ne!(good, computed);
    let spi = frame(din(3, Command::NULL, None), out);
    let mut adc = adc(&spi, &[PinTx::get(State::Low)]);
    assert_eq!(
        adc.read_frame(),
        Err(Error::Crc {
            received: good,
            computed
        })
    );
    done(adc);
}

#[test]
fn a_corrupted_register_response_is_a_crc_error() {
    let mut spi = frame(din(3, 0xA000, None), anything24()).to_vec();
    let mut out = response24(0x2603);
    out[1] ^= 0x80;
    spi.extend(frame(din(3, Command::NULL, None), out));
    let mut adc = adc(&spi, &[]);
    assert!(matches!(adc.read_id(), Err(Error::Crc { .. })));
    done(adc);
}

#[test]
fn a_missing_drdy_times_out_without_touching_the_bus() {
    // Timeout 3 µs: polled at 0, 1, 2, 3 µs, never low.
    let drdy: [PinTx; 4] = core::array::from_fn(|_| PinTx::get(State::High));
    let mut adc = adc(&[], &drdy);
    adc.set_drdy_timeout_us(3);
    assert_eq!(adc.read_frame(), Err(Error::Timeout));
    done(adc);
}

#[test]
fn a_frame_whose_status_has_the_wrong_word_length_is_framing() {
    // A pending command response (here the ID register, 2603h: WLENGTH bits 10b) where STATUS
    // (WLENGTH 01b) should be. The check only sees the WLENGTH bits: a WREG ack such as 4180h
    // would pass it, and is caught by the command sequence instead.
    let out = response24(0x2603);
    let spi = frame(din(3, Command::NULL, None), out);
    let mut adc = adc(&spi, &[PinTx::get(State::Low)]);
    assert_eq!(
        adc.read_frame(),
        Err(Error::Framing {
            expected: 0x0100,
            received: 0x2603
        })
    );
    done(adc);
}

#[test]
fn word_length_32_bit_zero_pad_then_a_frame() {
    // MODE (02h) default 0510h → WLENGTH 10b, RESET flag cleared: 0210h. WREG 6100h sent in
    // 24-bit words; the ack 4100h and everything after come in 32-bit words.
    let mut spi = frame(din(3, 0x6100, Some(0x0210)), anything24()).to_vec();
    spi.extend(frame(
        din(4, Command::NULL, None),
        dout(4, 0x4100, [&[0; 4]; 6]),
    ));
    let c = [0x12, 0x34, 0x56, 0x00]; // 123456h in the top 24 bits
    let n = [0xFF, 0xFF, 0xFE, 0x00]; // −2
    spi.extend(frame(
        din(4, Command::NULL, None),
        dout(4, 0x023F, [&c, &n, &c, &n, &c, &n]),
    ));
    let mut adc = adc(&spi, &[PinTx::get(State::Low)]);
    adc.set_word_length(WordLength::Bits32ZeroPad).unwrap();
    assert_eq!(adc.word_length(), WordLength::Bits32ZeroPad);
    let f = adc.read_frame().unwrap();
    assert_eq!(f.counts, [0x123456, -2, 0x123456, -2, 0x123456, -2]);
    done(adc);
}

#[test]
fn word_length_16_bit_counts_are_in_24_bit_lsbs() {
    // MODE → WLENGTH 00b: 0010h. Ack and frames in 16-bit words.
    let mut spi = frame(din(3, 0x6100, Some(0x0010)), anything24()).to_vec();
    spi.extend(frame(
        din(2, Command::NULL, None),
        dout(2, 0x4100, [&[0; 2]; 6]),
    ));
    let p = [0x40, 0x00]; // +half scale
    let m = [0xFF, 0xFF]; // −1 16-bit LSB
    spi.extend(frame(
        din(2, Command::NULL, None),
        dout(2, 0x003F, [&p, &m, &p, &m, &p, &m]),
    ));
    let mut adc = adc(&spi, &[PinTx::get(State::Low)]);
    adc.set_word_length(WordLength::Bits16).unwrap();
    let f = adc.read_frame().unwrap();
    assert_eq!(f.counts, [1 << 22, -256, 1 << 22, -256, 1 << 22, -256]);
    assert_eq!(f.volts(&adc.gains())[0], 0.6);
    done(adc);
}

#[test]
fn a_failed_word_length_change_keeps_the_old_length() {
    // The ack is wrong: the driver reports Framing and goes back to 24-bit words.
    let mut spi = frame(din(3, 0x6100, Some(0x0310)), anything24()).to_vec();
    spi.extend(frame(
        din(4, Command::NULL, None),
        dout(4, 0x0000, [&[0; 4]; 6]),
    ));
    let mut adc = adc(&spi, &[]);
    assert!(matches!(
        adc.set_word_length(WordLength::Bits32SignExtend),
        Err(Error::Framing { .. })
    ));
    assert_eq!(adc.word_length(), WordLength::Bits24);
    done(adc);
}
