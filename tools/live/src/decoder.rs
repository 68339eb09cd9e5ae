//! The status-frame byte stream, read incrementally: finds frames by their sync and version
//! bytes, checks each with [`soleguard::status_frame::decode`], resynchronises after noise, and
//! says what the bytes between good frames were.
//!
//! (`soleguard_host_tests::status_stream::decode_stream` decodes a whole recorded stream; a live
//! link needs the same search across reads of any size, and the damage classified as below.)
//!
//! A *candidate* is a sync byte followed by the known version. After a rejected candidate the
//! search resumes one byte later, so a sync value inside a damaged frame cannot hide the next
//! good one. A rejected candidate is
//! - **truncated** when a good frame starts inside its 34 bytes (a frame cut short: a board
//!   reset mid-frame, a byte lost, or noise that happened to look like a frame header), or when
//!   the link ends before its 34 bytes arrived;
//! - a **CRC error** otherwise (34 bytes arrived, and they are not the frame they claim to be).
//!
//! Further rejected candidates inside the 34 bytes of one already counted are the same damage
//! and are not counted again. Every byte outside a good frame is counted as skipped.

use soleguard::status_frame::{FrameError, STATUS_FRAME_LEN, SYNC, StatusFrame, VERSION, decode};

/// Counters of what the decoder found, since it was made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DecodeCounts {
    /// Good frames.
    pub frames: u64,
    /// Candidates whose 34 bytes failed the CRC, not cut by a following good frame.
    pub crc_errors: u64,
    /// Candidates cut short by the next good frame or by the end of the link.
    pub truncated: u64,
    /// Bytes not part of a good frame.
    pub skipped_bytes: u64,
    /// All bytes pushed.
    pub bytes: u64,
}

/// An incremental status-frame decoder. Holds at most one partial frame between pushes.
#[derive(Debug)]
pub struct Decoder {
    buf: Vec<u8>,
    /// Stream position of `buf[0]`.
    base: u64,
    /// End (stream position) of the last rejected candidate not yet classified.
    pending_end: Option<u64>,
    counts: DecodeCounts,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new()
    }
}

impl Decoder {
    /// An empty decoder.
    pub fn new() -> Self {
        Self {
            buf: Vec::with_capacity(4 * 1024),
            base: 0,
            pending_end: None,
            counts: DecodeCounts::default(),
        }
    }

    /// What was found so far.
    pub fn counts(&self) -> DecodeCounts {
        self.counts
    }

    /// Decodes the frames that `bytes` completes, calling `on_frame` for each in stream order.
    pub fn push(&mut self, bytes: &[u8], mut on_frame: impl FnMut(StatusFrame)) {
        self.counts.bytes += bytes.len() as u64;
        self.buf.extend_from_slice(bytes);
        let mut i = 0;
        let n = self.buf.len();
        while i < n {
            let pos = self.base + i as u64;
            if let Some(end) = self.pending_end
                && pos >= end
            {
                self.counts.crc_errors += 1;
                self.pending_end = None;
            }
            if self.buf[i] != SYNC {
                self.counts.skipped_bytes += 1;
                i += 1;
                continue;
            }
            if n - i < 2 {
                break;
            }
            if self.buf[i + 1] != VERSION {
                self.counts.skipped_bytes += 1;
                i += 1;
                continue;
            }
            if n - i < STATUS_FRAME_LEN {
                break;
            }
            match decode(&self.buf[i..i + STATUS_FRAME_LEN]) {
                Ok(frame) => {
                    if self.pending_end.take().is_some() {
                        self.counts.truncated += 1;
                    }
                    self.counts.frames += 1;
                    i += STATUS_FRAME_LEN;
                    on_frame(frame);
                }
                Err(FrameError::Crc { .. } | FrameError::Sync(_) | FrameError::Version(_)) => {
                    if self.pending_end.is_none() {
                        self.pending_end = Some(pos + STATUS_FRAME_LEN as u64);
                    }
                    self.counts.skipped_bytes += 1;
                    i += 1;
                }
                Err(FrameError::TooShort(_)) => break,
            }
        }
        self.buf.drain(..i);
        self.base += i as u64;
    }

    /// The link ended (disconnect, port closed): what is held is classified and dropped, and the
    /// next push starts a new stream.
    pub fn end_of_link(&mut self) {
        // A pending rejected candidate had its 34 bytes: a CRC error. A held partial candidate
        // (sync, and version if it arrived) was cut by the end of the link.
        let held = self.buf.len() as u64;
        if let Some(end) = self.pending_end.take() {
            if self.base + held >= end {
                self.counts.crc_errors += 1;
            } else {
                self.counts.truncated += 1;
            }
        } else if self.buf.first() == Some(&SYNC) {
            self.counts.truncated += 1;
        }
        self.counts.skipped_bytes += held;
        self.base += held;
        self.buf.clear();
    }

    /// Bytes held for the next push (a partial frame; never more than one frame's worth).
    pub fn held(&self) -> usize {
        self.buf.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use soleguard::status_frame::encode;

    fn frame(t: u32) -> [u8; STATUS_FRAME_LEN] {
        let f = StatusFrame {
            time_us: t,
            state: 1,
            flags: 1,
            zmp: [0.01, -0.02],
            utilization: 0.3,
            mu_required: 0.18,
            tip_margin: 0.05,
            time_to_slip: -1.0,
        };
        let mut b = [0; STATUS_FRAME_LEN];
        encode(&f, &mut b);
        b
    }

    fn run(chunks: &[&[u8]]) -> (Vec<u32>, DecodeCounts) {
        let mut d = Decoder::new();
        let mut times = Vec::new();
        for c in chunks {
            d.push(c, |f| times.push(f.time_us));
        }
        (times, d.counts())
    }

    #[test]
    fn frames_split_across_pushes_at_every_byte() {
        let mut s = Vec::new();
        for t in 0..3 {
            s.extend_from_slice(&frame(t * 1000));
        }
        for cut in 0..s.len() {
            let (times, c) = run(&[&s[..cut], &s[cut..]]);
            assert_eq!(times, [0, 1000, 2000], "cut at {cut}");
            assert_eq!((c.crc_errors, c.truncated, c.skipped_bytes), (0, 0, 0));
        }
    }

    #[test]
    fn corrupted_truncated_and_noise_are_told_apart() {
        let mut s = Vec::new();
        s.extend_from_slice(&frame(0));
        s.extend_from_slice(&[0x00, 0x13, 0x37]); // noise
        let mut bad = frame(1000);
        bad[20] ^= 0x10;
        s.extend_from_slice(&bad); // CRC error
        s.extend_from_slice(&frame(2000));
        s.extend_from_slice(&frame(3000)[..17]); // truncated by the next frame
        s.extend_from_slice(&frame(4000));
        let (times, c) = run(&[&s]);
        assert_eq!(times, [0, 2000, 4000]);
        assert_eq!(c.crc_errors, 1);
        assert_eq!(c.truncated, 1);
        assert_eq!(c.skipped_bytes, 3 + 34 + 17);
        assert_eq!(c.frames, 3);
    }

    #[test]
    fn end_of_link_counts_the_cut_frame() {
        let mut d = Decoder::new();
        let f = frame(0);
        d.push(&f[..10], |_| panic!("no frame yet"));
        assert_eq!(d.held(), 10);
        d.end_of_link();
        assert_eq!(d.counts().truncated, 1);
        assert_eq!(d.counts().skipped_bytes, 10);
        let mut n = 0;
        d.push(&f, |_| n += 1);
        assert_eq!(n, 1);
    }
}
