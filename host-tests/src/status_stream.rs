//! Host-side reader of the status-frame byte stream a board sends over its UART: finds frames by
//! their sync byte, checks each with `soleguard::status_frame::decode`, and resynchronises after
//! noise or a corrupted frame.

use soleguard::status_frame::{FrameError, STATUS_FRAME_LEN, SYNC, StatusFrame, decode};

/// What a pass over a byte stream found.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Decoded {
    /// Valid frames, in stream order.
    pub frames: Vec<StatusFrame>,
    /// Candidate frames (starting with the sync byte) rejected by `decode`.
    pub rejected: Vec<FrameError>,
    /// Bytes skipped while looking for a sync byte or after a rejected candidate.
    pub skipped: usize,
    /// Bytes at the end too few for a whole frame (keep them for the next read).
    pub tail: usize,
}

/// Decodes every frame in `bytes`. After a rejected candidate the search resumes one byte
/// later, so a sync value inside a corrupted frame cannot hide the next good one.
pub fn decode_stream(bytes: &[u8]) -> Decoded {
    let mut out = Decoded::default();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] != SYNC {
            out.skipped += 1;
            i += 1;
            continue;
        }
        if bytes.len() - i < STATUS_FRAME_LEN {
            out.tail = bytes.len() - i;
            break;
        }
        match decode(&bytes[i..]) {
            Ok(f) => {
                out.frames.push(f);
                i += STATUS_FRAME_LEN;
            }
            Err(e) => {
                out.rejected.push(e);
                out.skipped += 1;
                i += 1;
            }
        }
    }
    out
}
