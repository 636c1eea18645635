//! MAVLink 2 message signing (<https://mavlink.io/en/guide/message_signing.html>) as a pure core:
//! signing a frame, checking a received one against a key with the spec's replay rules, and the
//! secret key. Time is passed in as a signing timestamp (10 µs units since 2015-01-01 UTC; see
//! [`timestamp_from_unix_us`]); nothing here reads a clock.
//!
//! The signature is the first 48 bits of SHA-256(key ‖ header ‖ payload ‖ CRC ‖ link id ‖
//! timestamp), the header being the ten bytes from the start byte on. The `mavlink` crate's own
//! implementation (feature `mav2-message-signing`) is the independent peer the tests check this
//! one against; this one exists because the daemon's frame reader keeps every frame's bytes
//! (for the .tlog and for raw field access) and needs time as a value, not `SystemTime::now()`
//! under a mutex.

use mav_dialect::mavlink_core::{calculate_crc, Message};
use mav_dialect::saucer::MavMessage;
use sha2::{Digest, Sha256};
use std::collections::HashMap;

/// MAVLink 2 start byte.
const STX_V2: u8 = 0xFD;
/// Incompatibility flag: the frame carries a signature.
pub const IFLAG_SIGNED: u8 = 0x01;
/// Bytes of the signature block: link id (1), timestamp (6), signature (6).
pub const SIGNATURE_LEN: usize = 13;
/// MAVLink 2 header bytes, start byte included.
const HEADER_LEN: usize = 10;
/// 2015-01-01T00:00:00Z in Unix seconds: the signing epoch.
const SIGNING_EPOCH_UNIX_S: u64 = 1_420_070_400;
/// A stream never seen before is accepted only if its timestamp is at most one minute (in 10 µs
/// units) behind ours (the spec's rule against replaying old captures).
pub const NEW_STREAM_WINDOW: u64 = 6_000_000;
/// Streams (link id, system, component) remembered for replay protection; the least recently
/// heard is forgotten beyond this (its next frame then passes the new-stream rule only).
pub const MAX_STREAMS: usize = 64;

/// Errors of key parsing and of signing a frame.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SigningError {
    /// The key text is not 64 hexadecimal digits.
    #[error("a signing key is 64 hexadecimal digits (32 bytes), got {0} characters")]
    KeyLength(usize),
    /// The key text has a non-hexadecimal character.
    #[error("a signing key is hexadecimal: {0:?} is not a hex digit")]
    KeyDigit(char),
    /// An all-zero key means "signing off" in SETUP_SIGNING and cannot be a key.
    #[error("an all-zero signing key is not a key (SETUP_SIGNING uses it to switch signing off)")]
    ZeroKey,
    /// Only complete, unsigned MAVLink 2 frames can be signed.
    #[error("only a complete unsigned MAVLink 2 frame can be signed")]
    NotUnsignedV2,
}

/// A 32-byte signing secret. Its `Debug` does not print it.
#[derive(Clone, PartialEq, Eq)]
pub struct SecretKey([u8; 32]);

impl std::fmt::Debug for SecretKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SecretKey(..)")
    }
}

impl SecretKey {
    /// The key `bytes`.
    ///
    /// # Errors
    /// [`SigningError::ZeroKey`] for all zeros.
    pub fn new(bytes: [u8; 32]) -> Result<Self, SigningError> {
        if bytes.iter().all(|b| *b == 0) {
            return Err(SigningError::ZeroKey);
        }
        Ok(Self(bytes))
    }

    /// Parses 64 hexadecimal digits.
    ///
    /// # Errors
    /// The wrong length, a non-hex digit, or all zeros.
    pub fn from_hex(text: &str) -> Result<Self, SigningError> {
        let text = text.trim();
        if text.chars().count() != 64 {
            return Err(SigningError::KeyLength(text.chars().count()));
        }
        let mut bytes = [0u8; 32];
        let digits: Vec<char> = text.chars().collect();
        for (i, pair) in digits.chunks(2).enumerate() {
            let hi = pair[0]
                .to_digit(16)
                .ok_or(SigningError::KeyDigit(pair[0]))?;
            let lo = pair[1]
                .to_digit(16)
                .ok_or(SigningError::KeyDigit(pair[1]))?;
            // Two hex digits are at most 255.
            bytes[i] = u8::try_from(hi * 16 + lo).unwrap_or(u8::MAX);
        }
        Self::new(bytes)
    }

    /// The key as 64 lowercase hexadecimal digits (for the state file).
    #[must_use]
    pub fn to_hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The raw bytes.
    #[must_use]
    pub fn bytes(&self) -> &[u8; 32] {
        &self.0
    }
}

/// The signing timestamp (10 µs units since 2015-01-01 UTC) of a Unix time in microseconds;
/// 0 before 2015.
#[must_use]
pub fn timestamp_from_unix_us(unix_us: u64) -> u64 {
    unix_us.saturating_sub(SIGNING_EPOCH_UNIX_S * 1_000_000) / 10
}

/// SHA-256 of the key and `signed` (header through timestamp), first 48 bits.
fn sha256_48(key: &SecretKey, signed: &[u8]) -> [u8; 6] {
    let mut h = Sha256::new();
    h.update(key.bytes());
    h.update(signed);
    let digest = h.finalize();
    let mut out = [0u8; 6];
    out.copy_from_slice(&digest[..6]);
    out
}

/// Length of a MAVLink 2 frame from its header (signature included), if `frame` starts one.
fn v2_len(frame: &[u8]) -> Option<usize> {
    if frame.len() < HEADER_LEN || frame[0] != STX_V2 {
        return None;
    }
    let sig = if frame[2] & IFLAG_SIGNED != 0 {
        SIGNATURE_LEN
    } else {
        0
    };
    Some(HEADER_LEN + usize::from(frame[1]) + 2 + sig)
}

/// `frame` (a complete unsigned MAVLink 2 frame) signed on `link_id` at `timestamp`: the
/// signed flag set, the CRC recomputed over the new header, the 13-byte block appended.
///
/// # Errors
/// [`SigningError::NotUnsignedV2`] for anything else.
pub fn sign(
    frame: &[u8],
    key: &SecretKey,
    link_id: u8,
    timestamp: u64,
) -> Result<Vec<u8>, SigningError> {
    if v2_len(frame) != Some(frame.len()) || frame[2] & IFLAG_SIGNED != 0 {
        return Err(SigningError::NotUnsignedV2);
    }
    let crc_at = frame.len() - 2;
    let mut out = Vec::with_capacity(frame.len() + SIGNATURE_LEN);
    out.extend_from_slice(frame);
    out[2] |= IFLAG_SIGNED;
    let msg_id = u32::from(out[7]) | (u32::from(out[8]) << 8) | (u32::from(out[9]) << 16);
    let crc = calculate_crc(&out[1..crc_at], MavMessage::extra_crc(msg_id));
    out[crc_at..].copy_from_slice(&crc.to_le_bytes());
    out.push(link_id);
    out.extend_from_slice(&timestamp.to_le_bytes()[..6]);
    let sig = sha256_48(key, &out);
    out.extend_from_slice(&sig);
    Ok(out)
}

/// What a received frame's signature says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// MAVLink 2 without a signature.
    Unsigned,
    /// MAVLink 1: it cannot carry a signature.
    MavlinkV1,
    /// Signed with the key, newer than anything from its stream.
    Valid {
        /// The sender's link id.
        link_id: u8,
        /// Its timestamp.
        timestamp: u64,
    },
    /// Signed, but not with the key (or altered on the way).
    BadSignature,
    /// Signed with the key, but not newer than the last frame of its stream: a replay.
    Replayed,
    /// The first frame of a stream, more than [`NEW_STREAM_WINDOW`] older than our clock.
    Stale,
}

/// Replay state: the last timestamp of each stream and our own clock.
#[derive(Debug, Clone, Default)]
pub struct Verifier {
    /// (link id, system, component) → (last timestamp, when last heard in `heard` order).
    streams: HashMap<(u8, u8, u8), (u64, u64)>,
    heard: u64,
    clock: u64,
}

impl Verifier {
    /// Our signing clock: the newest of the wall clock passed to [`Verifier::advance`] and every
    /// valid timestamp seen.
    #[must_use]
    pub fn clock(&self) -> u64 {
        self.clock
    }

    /// Moves the clock to at least `timestamp` (it never goes back).
    pub fn advance(&mut self, timestamp: u64) {
        self.clock = self.clock.max(timestamp);
    }

    /// Forgets every stream (a new key).
    pub fn reset_streams(&mut self) {
        self.streams.clear();
    }

    /// Checks the frame `bytes` (exactly one frame, as received) against `key`; a valid frame
    /// advances its stream and the clock.
    pub fn check(&mut self, key: &SecretKey, bytes: &[u8]) -> Check {
        let Some(len) = v2_len(bytes) else {
            return Check::MavlinkV1;
        };
        if bytes[2] & IFLAG_SIGNED == 0 {
            return Check::Unsigned;
        }
        if bytes.len() != len {
            return Check::BadSignature;
        }
        let block = len - SIGNATURE_LEN;
        let link_id = bytes[block];
        let mut ts = [0u8; 8];
        ts[..6].copy_from_slice(&bytes[block + 1..block + 7]);
        let timestamp = u64::from_le_bytes(ts);
        if sha256_48(key, &bytes[..block + 7]) != bytes[block + 7..] {
            return Check::BadSignature;
        }
        let stream = (link_id, bytes[5], bytes[6]);
        match self.streams.get(&stream) {
            Some(&(last, _)) if timestamp <= last => return Check::Replayed,
            None if timestamp.saturating_add(NEW_STREAM_WINDOW) < self.clock => {
                return Check::Stale
            }
            _ => {}
        }
        if !self.streams.contains_key(&stream) && self.streams.len() >= MAX_STREAMS {
            if let Some(oldest) = self
                .streams
                .iter()
                .min_by_key(|(_, (_, heard))| *heard)
                .map(|(k, _)| *k)
            {
                self.streams.remove(&oldest);
            }
        }
        self.heard += 1;
        self.streams.insert(stream, (timestamp, self.heard));
        self.advance(timestamp);
        Check::Valid { link_id, timestamp }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcs::frame::{self, Outbound};
    use mav_dialect::saucer::HEARTBEAT_DATA;

    fn key(b: u8) -> SecretKey {
        SecretKey::new([b; 32]).expect("non-zero key")
    }

    fn heartbeat(sys: u8, seq: u8) -> Vec<u8> {
        frame::encode(
            &Outbound::Message(MavMessage::HEARTBEAT(HEARTBEAT_DATA::default())),
            sys,
            1,
            seq,
        )
    }

    #[test]
    fn signed_frame_decodes_and_verifies_once() {
        let k = key(7);
        let signed = sign(&heartbeat(1, 0), &k, 3, 1000).expect("signable");
        assert_eq!(signed.len(), heartbeat(1, 0).len() + SIGNATURE_LEN);
        let mut stats = frame::DecodeStats::default();
        let frames = frame::decode_datagram(&signed, &mut stats);
        assert_eq!(frames.len(), 1, "the signed frame still has a good CRC");
        let mut v = Verifier::default();
        assert_eq!(
            v.check(&k, &frames[0].bytes),
            Check::Valid {
                link_id: 3,
                timestamp: 1000
            }
        );
        assert_eq!(
            v.check(&k, &signed),
            Check::Replayed,
            "same timestamp again"
        );
        assert_eq!(v.clock(), 1000);
    }

    #[test]
    fn wrong_key_altered_byte_and_unsigned_are_told_apart() {
        let k = key(7);
        let signed = sign(&heartbeat(1, 0), &k, 0, 50).expect("signable");
        let mut v = Verifier::default();
        assert_eq!(v.check(&key(8), &signed), Check::BadSignature);
        let mut altered = signed.clone();
        altered[HEADER_LEN] ^= 1;
        assert_eq!(v.check(&k, &altered), Check::BadSignature);
        assert_eq!(v.check(&k, &heartbeat(1, 0)), Check::Unsigned);
        assert_eq!(v.check(&k, &[0xFE, 9, 0, 1, 1, 0]), Check::MavlinkV1);
        assert_eq!(
            sign(&signed, &k, 0, 51),
            Err(SigningError::NotUnsignedV2),
            "a signed frame is not signed twice"
        );
    }

    #[test]
    fn new_stream_older_than_a_minute_is_stale_and_streams_are_separate() {
        let k = key(1);
        let mut v = Verifier::default();
        v.advance(10 * NEW_STREAM_WINDOW);
        let old = sign(&heartbeat(2, 0), &k, 0, 8 * NEW_STREAM_WINDOW).expect("signable");
        assert_eq!(v.check(&k, &old), Check::Stale);
        let recent = sign(&heartbeat(2, 1), &k, 0, 9 * NEW_STREAM_WINDOW + 1).expect("signable");
        assert!(matches!(v.check(&k, &recent), Check::Valid { .. }));
        // Another link id of the same sender is its own stream: an older timestamp passes.
        let other = sign(&heartbeat(2, 2), &k, 1, 9 * NEW_STREAM_WINDOW).expect("signable");
        assert!(matches!(v.check(&k, &other), Check::Valid { .. }));
        // Back on link 0 with an older timestamp than its last: a replay.
        assert_eq!(v.check(&k, &other_link(&k, 0)), Check::Replayed);
    }

    fn other_link(k: &SecretKey, link: u8) -> Vec<u8> {
        sign(&heartbeat(2, 3), k, link, 9 * NEW_STREAM_WINDOW).expect("signable")
    }

    #[test]
    fn streams_are_bounded() {
        let k = key(3);
        let mut v = Verifier::default();
        for sys in 1..=200u8 {
            let f = sign(&heartbeat(sys, 0), &k, 0, 100 + u64::from(sys)).expect("signable");
            assert!(matches!(v.check(&k, &f), Check::Valid { .. }));
        }
        assert_eq!(v.streams.len(), MAX_STREAMS);
    }

    #[test]
    fn keys_parse_from_hex_and_errors_say_why() {
        let k = key(0xAB);
        assert_eq!(SecretKey::from_hex(&k.to_hex()), Ok(k.clone()));
        assert_eq!(SecretKey::from_hex("ab"), Err(SigningError::KeyLength(2)));
        let bad = format!("{}g", "a".repeat(63));
        assert_eq!(SecretKey::from_hex(&bad), Err(SigningError::KeyDigit('g')));
        assert_eq!(
            SecretKey::from_hex(&"0".repeat(64)),
            Err(SigningError::ZeroKey)
        );
        assert_eq!(
            format!("{k:?}"),
            "SecretKey(..)",
            "Debug never prints the key"
        );
    }

    #[test]
    fn timestamp_epoch_is_2015() {
        assert_eq!(timestamp_from_unix_us(0), 0);
        assert_eq!(timestamp_from_unix_us(1_420_070_400_000_000), 0);
        assert_eq!(timestamp_from_unix_us(1_420_070_401_000_000), 100_000);
    }
}
