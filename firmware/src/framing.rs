//! MAVLink 2 framing without an allocator: bytes in, CRC-checked frames out (sans-IO).
//!
//! The boat link is a byte stream, so frames arrive split across reads and after line noise.
//! [`Framer`] collects a candidate from each `0xFD` marker, checks its length and CRC (with the
//! dialect's CRC_EXTRA via `mavlink-core`), and on a bad candidate rescans from the byte after
//! the marker, so a marker inside garbage never hides the real frame behind it. Encoding and
//! payload parsing are `mavlink-core`'s; this module only finds frame boundaries. The daemon
//! uses the same framer (`autopilot::boatlink`).

use mavlink_core::{
    consts, error::ParserError, MAVLinkV2MessageRaw, MavHeader, MavlinkVersion, Message, MAV_STX_V2,
};

/// Counters of what the framer saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FramerStats {
    /// Frames with a valid CRC.
    pub frames: u32,
    /// Candidates whose CRC did not match (corrupt, or an unknown message id).
    pub bad_crc: u32,
    /// Candidates with incompatibility flags we cannot handle.
    pub bad_flags: u32,
    /// Bytes skipped outside any frame.
    pub garbage_bytes: u32,
    /// Partial frames discarded by [`Framer::reset`] (a datagram ended mid-frame).
    pub truncated: u32,
}

/// Length of the frame whose first bytes are `head` (at least 3), or `None` if the flags are
/// not supported.
fn frame_len(head: &[u8]) -> Option<usize> {
    let payload = usize::from(*head.get(consts::PAYLOAD_LEN_OFFSET)?);
    let flags = *head.get(consts::v2::INCOMPAT_FLAGS_OFFSET)?;
    if flags & !consts::v2::SUPPORTED_IFLAGS != 0 {
        return None;
    }
    let header = if flags & consts::v2::IFLAG_SYSID32 != 0 {
        consts::v2::MAX_HEADER_SIZE
    } else {
        consts::v2::MIN_HEADER_SIZE
    };
    let signature = if flags & consts::v2::IFLAG_SIGNED != 0 {
        consts::v2::SIGNATURE_SIZE
    } else {
        0
    };
    Some(consts::STX_SIZE + header + payload + consts::CHECKSUM_SIZE + signature)
}

/// The MAVLink 2 frame splitter.
#[derive(Debug, Clone)]
pub struct Framer {
    buf: [u8; consts::MAX_FRAME_SIZE],
    len: usize,
    stats: FramerStats,
}

impl Default for Framer {
    fn default() -> Self {
        Self::new()
    }
}

impl Framer {
    /// An empty framer.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            buf: [0; consts::MAX_FRAME_SIZE],
            len: 0,
            stats: FramerStats {
                frames: 0,
                bad_crc: 0,
                bad_flags: 0,
                garbage_bytes: 0,
                truncated: 0,
            },
        }
    }

    /// Counters.
    #[must_use]
    pub fn stats(&self) -> FramerStats {
        self.stats
    }

    /// Discards a partial frame (at a datagram boundary: each UDP datagram is parsed on its
    /// own, DESIGN.md "Known traps").
    pub fn reset(&mut self) {
        if self.len > 0 {
            self.stats.truncated += 1;
        }
        self.len = 0;
    }

    /// Feeds one byte; returns a frame when one completed with a valid CRC for dialect `M`.
    /// Call [`Self::drain`] afterwards until it returns `None`: a rejected candidate can leave
    /// a complete frame in the buffer.
    pub fn push<M: Message>(&mut self, byte: u8) -> Option<MAVLinkV2MessageRaw> {
        if self.len == 0 && byte != MAV_STX_V2 {
            self.stats.garbage_bytes += 1;
            return None;
        }
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = byte;
            self.len += 1;
        }
        self.drain::<M>()
    }

    /// Looks for a complete frame in what is already buffered.
    pub fn drain<M: Message>(&mut self) -> Option<MAVLinkV2MessageRaw> {
        loop {
            if self.len < 3 {
                return None;
            }
            let Some(need) = frame_len(&self.buf[..self.len]) else {
                self.stats.bad_flags += 1;
                self.resync();
                continue;
            };
            if self.len < need {
                return None;
            }
            let mut raw = MAVLinkV2MessageRaw::new();
            raw.as_mut_slice()[..need].copy_from_slice(&self.buf[..need]);
            if raw.has_valid_crc::<M>() {
                self.stats.frames += 1;
                self.buf.copy_within(need..self.len, 0);
                self.len -= need;
                return Some(raw);
            }
            self.stats.bad_crc += 1;
            self.resync();
        }
    }

    /// Drops the marker at the front and moves the next marker (if any) to the front.
    fn resync(&mut self) {
        let next = self.buf[1..self.len]
            .iter()
            .position(|&b| b == MAV_STX_V2)
            .map(|p| p + 1);
        let keep_from = next.unwrap_or(self.len);
        self.stats.garbage_bytes += u32::try_from(keep_from).unwrap_or(u32::MAX);
        self.buf.copy_within(keep_from..self.len, 0);
        self.len -= keep_from;
    }
}

/// A frame's header and its parsed message.
///
/// # Errors
/// `mavlink-core`'s [`ParserError`] (unknown id, bad enum value).
pub fn decode<M: Message>(raw: &MAVLinkV2MessageRaw) -> Result<(MavHeader, M), ParserError> {
    let header = MavHeader {
        system_id: raw.system_id(),
        component_id: raw.component_id(),
        sequence: raw.sequence(),
    };
    M::parse(MavlinkVersion::V2, raw.message_id(), raw.payload()).map(|m| (header, m))
}

/// Serialises `msg` as a MAVLink 2 frame into `out`; returns the length, or `None` if `out` is
/// too small (280 bytes always suffice).
pub fn encode<M: Message>(header: MavHeader, msg: &M, out: &mut [u8]) -> Option<usize> {
    let mut raw = MAVLinkV2MessageRaw::new();
    raw.serialize_message(header, msg);
    let bytes = raw.raw_bytes();
    out.get_mut(..bytes.len())?.copy_from_slice(bytes);
    Some(bytes.len())
}

/// Detects lost frames from the MAVLink sequence byte of one sender.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SequenceTracker {
    last: Option<u8>,
    lost: u32,
    received: u32,
}

impl SequenceTracker {
    /// Records a frame with MAVLink sequence `seq`; returns how many frames were skipped.
    pub fn record(&mut self, seq: u8) -> u32 {
        let gap = match self.last {
            Some(last) => u32::from(seq.wrapping_sub(last).wrapping_sub(1)),
            None => 0,
        };
        self.last = Some(seq);
        self.lost += gap;
        self.received += 1;
        gap
    }

    /// Forgets the last sequence (after a reconnect the sender may have restarted).
    pub fn restart(&mut self) {
        self.last = None;
    }

    /// Frames lost so far.
    #[must_use]
    pub fn lost(&self) -> u32 {
        self.lost
    }

    /// Frames received so far.
    #[must_use]
    pub fn received(&self) -> u32 {
        self.received
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mav_dialect::saucer::{MavMessage, BOAT_THRUSTER_COMMAND_DATA};

    fn frame(seq: u16) -> Vec<u8> {
        let msg = MavMessage::BOAT_THRUSTER_COMMAND(BOAT_THRUSTER_COMMAND_DATA {
            thrust: [0.5, -0.25, 0.0],
            angle: [0.0, 1.0, -1.0],
            seq,
            target_system: 1,
            target_component: 158,
            armed: 1,
        });
        let mut buf = [0u8; 280];
        let n = encode(
            MavHeader {
                system_id: 1,
                component_id: 1,
                sequence: seq as u8,
            },
            &msg,
            &mut buf,
        )
        .unwrap();
        buf[..n].to_vec()
    }

    fn feed(f: &mut Framer, bytes: &[u8]) -> Vec<MavMessage> {
        let mut out = Vec::new();
        for &b in bytes {
            let mut next = f.push::<MavMessage>(b);
            while let Some(raw) = next {
                out.push(decode::<MavMessage>(&raw).unwrap().1);
                next = f.drain::<MavMessage>();
            }
        }
        out
    }

    #[test]
    fn header_layout_is_mavlink_2() {
        let b = frame(7);
        // STX, len, incompat, compat, seq, sys, comp, msgid 53002 = 0x00CF0A LE.
        assert_eq!(&b[..10], &[0xFD, b[1], 0, 0, 7, 1, 1, 0x0A, 0xCF, 0x00]);
        assert_eq!(b.len(), 12 + usize::from(b[1]));
    }

    #[test]
    fn split_frames_reassemble_and_garbage_is_skipped() {
        let mut stream = vec![0x00, 0x42];
        for s in 0..5 {
            stream.extend(frame(s));
        }
        // A truncated frame (marker inside) followed by a good one.
        let cut = frame(99);
        stream.extend(&cut[..9]);
        stream.extend(frame(5));
        let mut f = Framer::new();
        let mut got = Vec::new();
        for chunk in stream.chunks(3) {
            got.extend(feed(&mut f, chunk));
        }
        let seqs: Vec<u16> = got
            .iter()
            .map(|m| match m {
                MavMessage::BOAT_THRUSTER_COMMAND(c) => c.seq,
                m => panic!("{m:?}"),
            })
            .collect();
        assert_eq!(seqs, [0, 1, 2, 3, 4, 5]);
        let s = f.stats();
        assert_eq!(s.frames, 6);
        assert!(s.bad_crc >= 1 && s.garbage_bytes >= 2, "{s:?}");
    }

    #[test]
    fn a_flipped_bit_is_a_crc_error() {
        let mut b = frame(3);
        b[15] ^= 0x10;
        let mut f = Framer::new();
        assert!(feed(&mut f, &b).is_empty());
        assert_eq!(f.stats().bad_crc, 1);
        // Reset mid-frame counts a truncation.
        feed(&mut f, &frame(4)[..5]);
        f.reset();
        assert_eq!(f.stats().truncated, 1);
        assert_eq!(feed(&mut f, &frame(5)).len(), 1);
    }

    #[test]
    fn sequence_tracker_counts_gaps_across_wrap() {
        let mut t = SequenceTracker::default();
        for s in [250u8, 251, 253, 254, 255, 0, 1] {
            t.record(s);
        }
        assert_eq!(t.lost(), 1);
        assert_eq!(t.received(), 7);
    }
}
