//! The status frame from the host side: round trip of the library encoder through the decoder,
//! rejection of every corrupted frame with one or two flipped bits, and stream resynchronisation.

use proptest::prelude::*;
use soleguard::status_frame::{
    Flags, FrameError, STATUS_FRAME_LEN, StatusFrame, decode, encode, state_code,
};
use soleguard_host_tests::status_stream::decode_stream;

fn sample(i: u32) -> StatusFrame {
    StatusFrame {
        time_us: 1_000 * i + 7,
        state: [
            state_code::STABLE,
            state_code::TIP_RISK,
            state_code::SLIPPING_COUPLED,
        ][i as usize % 3],
        flags: Flags::CONTACT | Flags::COUPLED,
        zmp: [0.01 * i as f32, -0.02],
        utilization: 0.4 + 0.01 * i as f32,
        mu_required: 0.24,
        tip_margin: 0.05,
        time_to_slip: [0.02, -1.0, 0.0][i as usize % 3],
    }
}

fn bytes(f: &StatusFrame) -> [u8; STATUS_FRAME_LEN] {
    let mut out = [0u8; STATUS_FRAME_LEN];
    assert_eq!(encode(f, &mut out), STATUS_FRAME_LEN);
    out
}

/// Bitwise equality, so NaN payloads and signed zeros count too.
fn same(a: &StatusFrame, b: &StatusFrame) -> bool {
    let fl = |f: &StatusFrame| {
        [
            f.zmp[0],
            f.zmp[1],
            f.utilization,
            f.mu_required,
            f.tip_margin,
            f.time_to_slip,
        ]
        .map(f32::to_bits)
    };
    a.time_us == b.time_us && a.state == b.state && a.flags == b.flags && fl(a) == fl(b)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(20_000))]
    #[test]
    fn every_frame_round_trips(
        time_us in any::<u32>(), state in any::<u8>(), flags in any::<u8>(),
        floats in proptest::array::uniform6(any::<u32>()),
    ) {
        let [a, b, c, d, e, g] = floats.map(f32::from_bits);
        let f = StatusFrame { time_us, state, flags, zmp: [a, b], utilization: c, mu_required: d, tip_margin: e, time_to_slip: g };
        let back = decode(&bytes(&f)).unwrap();
        prop_assert!(same(&f, &back));
    }
}

#[test]
fn every_single_bit_flip_is_rejected() {
    for i in 0..50 {
        let good = bytes(&sample(i));
        for bit in 0..8 * STATUS_FRAME_LEN {
            let mut bad = good;
            bad[bit / 8] ^= 1 << (bit % 8);
            let err = decode(&bad).expect_err("a corrupted frame was accepted");
            match bit / 8 {
                0 => assert!(matches!(err, FrameError::Sync(_))),
                1 => assert!(matches!(err, FrameError::Version(_))),
                _ => assert!(matches!(err, FrameError::Crc { .. })),
            }
        }
    }
}

#[test]
fn every_double_bit_flip_is_rejected() {
    let good = bytes(&sample(3));
    let n = 8 * STATUS_FRAME_LEN;
    let mut tried = 0;
    for a in 0..n {
        for b in a + 1..n {
            let mut bad = good;
            bad[a / 8] ^= 1 << (a % 8);
            bad[b / 8] ^= 1 << (b % 8);
            assert!(decode(&bad).is_err(), "bits {a} and {b} flipped, accepted");
            tried += 1;
        }
    }
    assert_eq!(tried, n * (n - 1) / 2);
}

#[test]
fn a_stream_resynchronises_after_noise_and_a_corrupted_frame() {
    let mut stream = vec![0x00, 0xA5, 0x13]; // noise, with a stray sync byte
    let frames: Vec<_> = (0..5).map(sample).collect();
    for (k, f) in frames.iter().enumerate() {
        let mut b = bytes(f);
        if k == 2 {
            b[17] ^= 0x10; // corrupt frame 2
        }
        stream.extend(b);
    }
    stream.extend(&bytes(&sample(9))[..10]); // a partial frame at the end
    let d = decode_stream(&stream);
    let want: Vec<_> = [0, 1, 3, 4].iter().map(|&k| frames[k]).collect();
    assert_eq!(d.frames, want);
    assert_eq!(d.tail, 10);
    assert!(
        d.rejected
            .iter()
            .any(|e| matches!(e, FrameError::Crc { .. }))
    );
}
