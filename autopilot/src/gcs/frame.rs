//! MAVLink frames on the GCS link: a decoder that parses each UDP datagram on its own (a
//! corrupt or truncated frame never swallows the next datagram's good frame, PROTOCOL.md), a
//! stream decoder for TCP, and the MAVLink 2 encoder. Every dropped frame is counted.

use mav_dialect::mavlink_core::{
    calculate_crc, MAVLinkV2MessageRaw, MavHeader, MavlinkVersion, Message,
};
use mav_dialect::saucer::MavMessage;

/// MAVLink 1 start byte.
const STX_V1: u8 = 0xFE;
/// MAVLink 2 start byte.
const STX_V2: u8 = 0xFD;
/// MAVLink 2 incompatibility flag: the frame carries a 13-byte signature.
const IFLAG_SIGNED: u8 = 0x01;

/// One received frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Sender and sequence.
    pub header: MavHeader,
    /// MAVLink 1 or 2.
    pub version: MavlinkVersion,
    /// Message id.
    pub msg_id: u32,
    /// The payload, zero-extended to 255 bytes (MAVLink 2 truncation undone), so raw field
    /// readers (see `raw.rs`) may index any offset of a known message.
    pub payload: Vec<u8>,
    /// The generated message, if it parsed (an unknown enum value in a field makes it `None`
    /// while the raw payload is still there: COMMAND_LONG with an unknown command must still be
    /// answered).
    pub message: Option<MavMessage>,
    /// The frame exactly as received (for the .tlog).
    pub bytes: Vec<u8>,
}

/// Counters of the decoder; nothing is dropped silently.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DecodeStats {
    /// Frames with a good checksum.
    pub frames: u64,
    /// Frames dropped: bad checksum, truncated, or an id this dialect does not know.
    pub dropped: u64,
    /// Bytes skipped while looking for a start byte.
    pub junk_bytes: u64,
}

/// Outcome of looking at the bytes at one position.
enum Step {
    /// A good frame of `len` bytes.
    Good(Box<Frame>, usize),
    /// Not a frame here: skip one byte.
    Bad,
    /// Could be a frame but the bytes end first.
    Incomplete,
}

fn step(bytes: &[u8]) -> Step {
    let Some(&stx) = bytes.first() else {
        return Step::Incomplete;
    };
    let (header_len, len, msg_id, seq, sys, comp, version, extra_tail) = match stx {
        STX_V2 => {
            if bytes.len() < 10 {
                return Step::Incomplete;
            }
            let id = u32::from(bytes[7]) | (u32::from(bytes[8]) << 8) | (u32::from(bytes[9]) << 16);
            let sig = if bytes[2] & IFLAG_SIGNED != 0 { 13 } else { 0 };
            if bytes[2] & !IFLAG_SIGNED != 0 {
                // Unknown incompatibility flags: the spec says drop the frame.
                return Step::Bad;
            }
            (
                10,
                usize::from(bytes[1]),
                id,
                bytes[4],
                bytes[5],
                bytes[6],
                MavlinkVersion::V2,
                sig,
            )
        }
        STX_V1 => {
            if bytes.len() < 6 {
                return Step::Incomplete;
            }
            let id = u32::from(bytes[5]);
            (
                6,
                usize::from(bytes[1]),
                id,
                bytes[2],
                bytes[3],
                bytes[4],
                MavlinkVersion::V1,
                0,
            )
        }
        _ => return Step::Bad,
    };
    let total = header_len + len + 2 + extra_tail;
    if bytes.len() < total {
        return Step::Incomplete;
    }
    let extra = MavMessage::extra_crc(msg_id);
    let crc = calculate_crc(&bytes[1..header_len + len], extra);
    let got = u16::from_le_bytes([bytes[header_len + len], bytes[header_len + len + 1]]);
    if crc != got {
        return Step::Bad;
    }
    let raw = &bytes[header_len..header_len + len];
    let message = MavMessage::parse(version, msg_id, raw).ok();
    if message.is_none() && MavMessage::default_message_from_id(msg_id).is_none() {
        // Good checksum by chance (extra_crc 0) or a dialect we do not speak.
        return Step::Bad;
    }
    let mut payload = raw.to_vec();
    payload.resize(255, 0);
    Step::Good(
        Box::new(Frame {
            header: MavHeader {
                system_id: u32::from(sys),
                component_id: comp,
                sequence: seq,
            },
            version,
            msg_id,
            payload,
            message,
            bytes: bytes[..total].to_vec(),
        }),
        total,
    )
}

/// Decodes every frame of one UDP datagram; whatever is left at its end is dropped (datagrams
/// never continue each other).
pub fn decode_datagram(bytes: &[u8], stats: &mut DecodeStats) -> Vec<Frame> {
    let mut out = Vec::new();
    let mut at = 0;
    let mut in_junk = false;
    while at < bytes.len() {
        match step(&bytes[at..]) {
            Step::Good(f, len) => {
                stats.frames += 1;
                out.push(*f);
                at += len;
                in_junk = false;
            }
            Step::Bad => {
                note_junk(stats, bytes[at], &mut in_junk);
                at += 1;
            }
            Step::Incomplete => {
                if matches!(bytes[at], STX_V1 | STX_V2) {
                    stats.dropped += 1;
                    // A truncated frame may hide a complete one later in the datagram.
                    at += 1;
                    in_junk = true;
                    continue;
                }
                note_junk(stats, bytes[at], &mut in_junk);
                at += 1;
            }
        }
    }
    out
}

/// A start byte that did not begin a good frame counts as a dropped frame; other bytes as junk.
fn note_junk(stats: &mut DecodeStats, byte: u8, in_junk: &mut bool) {
    if matches!(byte, STX_V1 | STX_V2) && !*in_junk {
        stats.dropped += 1;
    }
    stats.junk_bytes += 1;
    *in_junk = true;
}

/// A byte-stream decoder (TCP): keeps an incomplete frame until more bytes arrive.
#[derive(Debug, Default)]
pub struct StreamDecoder {
    buf: Vec<u8>,
    /// Counters.
    pub stats: DecodeStats,
}

impl StreamDecoder {
    /// Appends `bytes` and returns the frames now complete.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Frame> {
        self.buf.extend_from_slice(bytes);
        let mut out = Vec::new();
        let mut at = 0;
        while at < self.buf.len() {
            match step(&self.buf[at..]) {
                Step::Good(f, len) => {
                    self.stats.frames += 1;
                    out.push(*f);
                    at += len;
                }
                Step::Bad => {
                    if matches!(self.buf[at], STX_V1 | STX_V2) {
                        self.stats.dropped += 1;
                    }
                    self.stats.junk_bytes += 1;
                    at += 1;
                }
                Step::Incomplete => break,
            }
        }
        self.buf.drain(..at);
        out
    }
}

/// What the core asks the shell to send.
#[allow(clippy::large_enum_variant)] // short-lived, one per outgoing frame
#[derive(Debug, Clone, PartialEq)]
pub enum Outbound {
    /// A generated message.
    Message(MavMessage),
    /// A payload built field by field (`raw.rs`), for values the generated enums cannot hold
    /// (e.g. COMMAND_ACK of an unknown command).
    Raw {
        /// Message id.
        msg_id: u32,
        /// Payload in wire order, untruncated.
        payload: Vec<u8>,
    },
}

/// Encodes one MAVLink 2 frame from system `sys`, component `comp` with sequence `seq`.
#[must_use]
pub fn encode(out: &Outbound, sys: u8, comp: u8, seq: u8) -> Vec<u8> {
    let header = MavHeader {
        system_id: u32::from(sys),
        component_id: comp,
        sequence: seq,
    };
    match out {
        Outbound::Message(m) => {
            let mut raw = MAVLinkV2MessageRaw::new();
            raw.serialize_message(header, m);
            raw.raw_bytes().to_vec()
        }
        Outbound::Raw { msg_id, payload } => encode_raw(header, *msg_id, payload),
    }
}

fn encode_raw(h: MavHeader, msg_id: u32, payload: &[u8]) -> Vec<u8> {
    let mut len = payload.len().min(255);
    while len > 1 && payload[len - 1] == 0 {
        len -= 1;
    }
    let id = msg_id.to_le_bytes();
    let mut f = Vec::with_capacity(12 + len);
    f.extend_from_slice(&[
        STX_V2,
        len as u8,
        0,
        0,
        h.sequence,
        u8::try_from(h.system_id).unwrap_or(u8::MAX),
        h.component_id,
        id[0],
        id[1],
        id[2],
    ]);
    f.extend_from_slice(&payload[..len]);
    let crc = calculate_crc(&f[1..], MavMessage::extra_crc(msg_id));
    f.extend_from_slice(&crc.to_le_bytes());
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use mav_dialect::saucer::{MavAutopilot, MavModeFlag, MavState, MavType, HEARTBEAT_DATA};

    fn heartbeat() -> Vec<u8> {
        let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: 2,
            mavtype: MavType::MAV_TYPE_SURFACE_BOAT,
            autopilot: MavAutopilot::MAV_AUTOPILOT_GENERIC,
            base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
            system_status: MavState::MAV_STATE_STANDBY,
            mavlink_version: 3,
        });
        encode(&Outbound::Message(hb), 1, 1, 9)
    }

    #[test]
    fn good_frame_after_truncated_one_in_same_datagram() {
        let good = heartbeat();
        let mut dgram = good[..7].to_vec(); // truncated frame
        dgram.extend_from_slice(&good);
        let mut stats = DecodeStats::default();
        let frames = decode_datagram(&dgram, &mut stats);
        assert_eq!(frames.len(), 1);
        assert_eq!(frames[0].msg_id, 0);
        assert_eq!(stats.dropped, 1);
    }

    #[test]
    fn corrupt_crc_is_counted_and_next_datagram_parses() {
        let mut bad = heartbeat();
        let n = bad.len();
        bad[n - 1] ^= 0xFF;
        let mut stats = DecodeStats::default();
        assert!(decode_datagram(&bad, &mut stats).is_empty());
        assert_eq!(stats.dropped, 1);
        assert_eq!(decode_datagram(&heartbeat(), &mut stats).len(), 1);
        assert_eq!(stats.frames, 1);
    }

    #[test]
    fn stream_decoder_joins_split_frames() {
        let f = heartbeat();
        let mut d = StreamDecoder::default();
        assert!(d.push(&f[..5]).is_empty());
        assert_eq!(d.push(&f[5..]).len(), 1);
        assert_eq!(d.stats.dropped, 0);
    }

    #[test]
    fn raw_encoding_matches_generated() {
        let hb = heartbeat();
        let payload = hb[10..hb.len() - 2].to_vec();
        let raw = encode(&Outbound::Raw { msg_id: 0, payload }, 1, 1, 9);
        assert_eq!(raw, hb);
    }
}
