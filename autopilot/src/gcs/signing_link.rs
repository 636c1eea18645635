//! Signing on the ground-station link: which received frames are admitted, SETUP_SIGNING, the
//! signing of everything sent, and the key's state file.
//!
//! Policy (ArduPilot's, stated here because the MAVLink spec leaves it to the system):
//! - Without a key every frame is admitted (signed ones too, unchecked) and nothing is signed.
//! - With a key, only frames signed with it, newer than their stream's last, are admitted; the
//!   one exception is RADIO_STATUS, which a telemetry radio injects unsigned. Everything else
//!   unsigned, wrongly signed, replayed or stale is refused before it is looked at: commands,
//!   parameter sets, mission uploads, external poses and heartbeats alike (an unsigned peer's
//!   heartbeat does not keep the ground-station failsafe quiet). Refusals are counted by kind
//!   and reported in a STATUSTEXT at most every [`REFUSAL_TEXT_PERIOD`].
//! - SETUP_SIGNING is accepted from anyone while no key is set (set it up over a link you
//!   trust, as the spec says), and afterwards only when signed with the current key. An
//!   all-zero key switches signing off. There is no acknowledgement message for it in MAVLink;
//!   a STATUSTEXT says what happened.
//! - With a key every frame sent is signed (link id 0, a timestamp that only grows). Whether
//!   telemetry also goes to peers that never sent a signed frame is the parameter
//!   SIGN_TLM_OPEN (the daemon's shell applies it per peer).

use super::frame::Frame;
use super::signing::{timestamp_from_unix_us, Check, SecretKey, SigningError, Verifier};
use super::Gcs;
use mav_dialect::saucer::MavMessage;
use std::time::Duration;

/// RADIO_STATUS: admitted unsigned (radios inject it).
const RADIO_STATUS_ID: u32 = 109;
/// SETUP_SIGNING.
pub const SETUP_SIGNING_ID: u32 = 256;
/// At most one STATUSTEXT about refused frames per this period.
pub const REFUSAL_TEXT_PERIOD: Duration = Duration::from_secs(5);
/// The link id of our own signed frames.
const OUR_LINK_ID: u8 = 0;

/// Why a frame was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refusal {
    /// Not signed (MAVLink 2) while a key is set.
    Unsigned,
    /// MAVLink 1 while a key is set.
    MavlinkV1,
    /// Signed, but not with our key.
    BadSignature,
    /// Signed with our key but not newer than its stream's last frame.
    Replayed,
    /// The first frame of a stream, older than a minute.
    Stale,
}

impl Refusal {
    fn words(self) -> &'static str {
        match self {
            Self::Unsigned => "unsigned",
            Self::MavlinkV1 => "MAVLink 1 (cannot be signed)",
            Self::BadSignature => "wrongly signed",
            Self::Replayed => "replayed",
            Self::Stale => "stale (over a minute old)",
        }
    }
}

/// What the link does with a received frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Admission {
    /// No key set: admitted unchecked.
    Open,
    /// Signed with the key: admitted.
    Signed,
    /// Unsigned but of a kind admitted anyway (RADIO_STATUS).
    AllowedUnsigned,
    /// Refused, and why.
    Refused(Refusal),
}

impl Admission {
    /// True when the frame goes on to the protocol handlers.
    #[must_use]
    pub fn admitted(self) -> bool {
        !matches!(self, Self::Refused(_))
    }
}

/// Counters of the signing layer.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SigningStats {
    /// Frames admitted with a valid signature.
    pub signed: u64,
    /// Refused: unsigned MAVLink 2.
    pub unsigned: u64,
    /// Refused: MAVLink 1.
    pub mavlink_v1: u64,
    /// Refused: bad signature.
    pub bad_signature: u64,
    /// Refused: replayed.
    pub replayed: u64,
    /// Refused: stale new stream.
    pub stale: u64,
}

impl SigningStats {
    /// All refused frames.
    #[must_use]
    pub fn refused(&self) -> u64 {
        self.unsigned + self.mavlink_v1 + self.bad_signature + self.replayed + self.stale
    }

    fn count(&mut self, r: Refusal) {
        let c = match r {
            Refusal::Unsigned => &mut self.unsigned,
            Refusal::MavlinkV1 => &mut self.mavlink_v1,
            Refusal::BadSignature => &mut self.bad_signature,
            Refusal::Replayed => &mut self.replayed,
            Refusal::Stale => &mut self.stale,
        };
        *c += 1;
    }
}

/// Errors of the signing state file.
#[derive(Debug, thiserror::Error)]
pub enum SigningFileError {
    /// Not the JSON we write.
    #[error("signing state is not valid JSON of the expected shape: {0}")]
    Json(#[from] serde_json::Error),
    /// The key in it does not parse.
    #[error("signing state: {0}")]
    Key(#[from] SigningError),
}

#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SigningFile {
    /// The key as 64 hex digits, or null when signing is off.
    key: Option<String>,
    /// Our signing clock when written (so it never goes back over a restart).
    timestamp: u64,
}

/// The signing state of one link core.
#[derive(Debug, Default)]
pub struct LinkSigning {
    key: Option<SecretKey>,
    verifier: Verifier,
    /// Timestamp of the last frame we signed.
    sent: u64,
    /// Refusals since the last STATUSTEXT about them, and the first one's kind and message id.
    unreported: u64,
    first_unreported: Option<(Refusal, u32, u8, u8)>,
    next_text: Duration,
    /// Counters.
    pub stats: SigningStats,
}

impl LinkSigning {
    /// True when a key is set.
    #[must_use]
    pub fn enabled(&self) -> bool {
        self.key.is_some()
    }

    /// Moves the signing clock to at least the wall clock `unix_us` (call before each batch).
    pub fn set_wall_clock(&mut self, unix_us: u64) {
        self.verifier.advance(timestamp_from_unix_us(unix_us));
    }

    /// Whether `f` is admitted; counts it.
    pub fn admit(&mut self, f: &Frame) -> Admission {
        let Some(key) = &self.key else {
            return Admission::Open;
        };
        let refusal = match self.verifier.check(key, &f.bytes) {
            Check::Valid { .. } => {
                self.stats.signed += 1;
                return Admission::Signed;
            }
            Check::Unsigned if f.msg_id == RADIO_STATUS_ID => return Admission::AllowedUnsigned,
            Check::Unsigned => Refusal::Unsigned,
            Check::MavlinkV1 => Refusal::MavlinkV1,
            Check::BadSignature => Refusal::BadSignature,
            Check::Replayed => Refusal::Replayed,
            Check::Stale => Refusal::Stale,
        };
        self.stats.count(refusal);
        self.unreported += 1;
        if self.first_unreported.is_none() {
            self.first_unreported = Some((
                refusal,
                f.msg_id,
                u8::try_from(f.header.system_id).unwrap_or(u8::MAX),
                f.header.component_id,
            ));
        }
        Admission::Refused(refusal)
    }

    /// `frame` signed if a key is set, else unchanged.
    #[must_use]
    pub fn sign_outgoing(&mut self, frame: Vec<u8>) -> Vec<u8> {
        let Some(key) = &self.key else {
            return frame;
        };
        let ts = (self.sent + 1).max(self.verifier.clock());
        match super::signing::sign(&frame, key, OUR_LINK_ID, ts) {
            Ok(signed) => {
                self.sent = ts;
                self.verifier.advance(ts);
                signed
            }
            // Our encoder only writes unsigned MAVLink 2; sent as is if that ever changes.
            Err(_) => frame,
        }
    }

    /// The state file's text.
    #[must_use]
    pub fn to_json(&self) -> String {
        let file = SigningFile {
            key: self.key.as_ref().map(SecretKey::to_hex),
            timestamp: self.verifier.clock().max(self.sent),
        };
        serde_json::to_string_pretty(&file).unwrap_or_default()
    }

    /// Restores the state file's text.
    ///
    /// # Errors
    /// Text that is not a signing state file, or a bad key in it.
    pub fn load_json(&mut self, text: &str) -> Result<(), SigningFileError> {
        let file: SigningFile = serde_json::from_str(text)?;
        self.key = file.key.as_deref().map(SecretKey::from_hex).transpose()?;
        self.verifier.advance(file.timestamp);
        self.sent = self.sent.max(file.timestamp);
        Ok(())
    }

    /// The text about refusals to send now, if any are unreported and the period has passed.
    fn refusal_text(&mut self, now: Duration) -> Option<String> {
        if self.unreported == 0 || now < self.next_text {
            return None;
        }
        let (r, id, sys, comp) = self.first_unreported.take()?;
        let n = self.unreported;
        self.unreported = 0;
        self.next_text = now + REFUSAL_TEXT_PERIOD;
        Some(format!(
            "Signing: refused {n} frame(s), first {} msg {id} from {sys}/{comp}",
            r.words()
        ))
    }
}

impl Gcs {
    /// Signing: admission of `f` at `now` (a refused frame must not be looked at further), and
    /// SETUP_SIGNING.
    pub(super) fn admit(&mut self, f: &Frame, now: Duration) -> Admission {
        let a = self.signing.admit(f);
        if let Some(text) = self.signing.refusal_text(now) {
            self.text(4, &text);
        }
        if a.admitted() && f.msg_id == SETUP_SIGNING_ID {
            self.setup_signing(f, a);
        }
        a
    }

    fn setup_signing(&mut self, f: &Frame, a: Admission) {
        let Some(MavMessage::SETUP_SIGNING(s)) = &f.message else {
            return;
        };
        if !self.for_us(s.target_system, s.target_component) {
            self.stats.not_for_us += 1;
            return;
        }
        if self.signing.enabled() && a != Admission::Signed {
            self.text(
                3,
                "Signing: SETUP_SIGNING refused: it must be signed with the current key",
            );
            return;
        }
        match SecretKey::new(s.secret_key) {
            Ok(key) => {
                self.signing.key = Some(key);
                self.signing.verifier.reset_streams();
                self.signing.verifier.advance(s.initial_timestamp);
                self.text(
                    5,
                    "Signing: key set; unsigned commands, parameters and missions are refused",
                );
            }
            Err(_) => {
                self.signing.key = None;
                self.text(4, "Signing: disabled (all-zero key); the link is open");
            }
        }
        self.persist.signing = Some(self.signing.to_json());
    }

    /// Signs `frame` (from [`super::frame::encode`]) when a key is set; the shell calls this
    /// for every frame it sends.
    #[must_use]
    pub fn sign_outgoing(&mut self, frame: Vec<u8>) -> Vec<u8> {
        self.signing.sign_outgoing(frame)
    }

    /// Moves the signing clock to at least the wall clock (Unix µs); the shell calls this before
    /// handling a batch.
    pub fn set_wall_clock(&mut self, unix_us: u64) {
        self.signing.set_wall_clock(unix_us);
    }

    /// Restores signing from its state file's text.
    ///
    /// # Errors
    /// See [`LinkSigning::load_json`].
    pub fn load_signing(&mut self, text: &str) -> Result<(), SigningFileError> {
        self.signing.load_json(text)
    }

    /// The signing state (key set or not, counters).
    #[must_use]
    pub fn signing(&self) -> &LinkSigning {
        &self.signing
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcs::frame::{self, DecodeStats, Outbound};
    use crate::gcs::signing::{sign, timestamp_from_unix_us};
    use crate::gcs::{Context, HoldVehicle, Params, PARAMS};
    use mav_dialect::saucer::{MavParamType, PARAM_SET_DATA, SETUP_SIGNING_DATA};

    /// 2026-12-16 in Unix µs.
    const NOW_US: u64 = 1_797_379_200_000_000;

    fn gcs() -> Gcs {
        let mut params = Params::new();
        params.register_all(PARAMS).expect("link parameters");
        let mut g = Gcs::new(params, Default::default(), Default::default()).expect("gcs");
        g.set_wall_clock(NOW_US);
        g
    }

    fn key(b: u8) -> SecretKey {
        SecretKey::new([b; 32]).expect("non-zero")
    }

    fn frame_of(m: MavMessage, signed: Option<(&SecretKey, u64)>) -> Frame {
        let bytes = frame::encode(&Outbound::Message(m), 255, 190, 0);
        let bytes = match signed {
            Some((k, ts)) => sign(&bytes, k, 1, ts).expect("signable"),
            None => bytes,
        };
        frame::decode_datagram(&bytes, &mut DecodeStats::default()).remove(0)
    }

    fn setup(secret_key: [u8; 32]) -> MavMessage {
        MavMessage::SETUP_SIGNING(SETUP_SIGNING_DATA {
            initial_timestamp: timestamp_from_unix_us(NOW_US),
            target_system: 1,
            target_component: 1,
            secret_key,
        })
    }

    fn param_set(value: f32) -> MavMessage {
        MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: value,
            target_system: 1,
            target_component: 1,
            param_id: "DOCK_MARGIN".into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        })
    }

    fn handle(g: &mut Gcs, f: &Frame, t_s: u64) -> (Admission, Vec<Outbound>) {
        let mut boat = HoldVehicle::new(Default::default(), Default::default());
        let mut ctx = Context {
            vehicle: &mut boat,
            map: None,
            tiles: None,
        };
        g.handle_frame(f, Duration::from_secs(t_s), &mut ctx)
    }

    /// Every STATUSTEXT chunk in `out`, joined (long texts go out in 50-byte chunks).
    fn text(out: &[Outbound]) -> String {
        out.iter()
            .filter_map(|o| match o {
                Outbound::Message(MavMessage::STATUSTEXT(t)) => {
                    Some(t.text.to_str().unwrap_or("").to_owned())
                }
                _ => None,
            })
            .collect()
    }

    #[test]
    fn with_a_key_only_signed_frames_change_anything() {
        let mut g = gcs();
        let k = key(9);
        let ts = timestamp_from_unix_us(NOW_US);
        let (a, out) = handle(&mut g, &frame_of(setup(*k.bytes()), None), 0);
        assert_eq!(
            a,
            Admission::Open,
            "no key yet: SETUP_SIGNING over the open link"
        );
        assert!(g.signing().enabled());
        assert!(text(&out).starts_with("Signing: key set"));
        let stored = g.take_persist().signing.expect("the key is persisted");
        assert!(stored.contains(&k.to_hex()));

        // Unsigned and wrongly signed PARAM_SETs: refused, value unchanged, counted.
        let before = g.params().get("DOCK_MARGIN");
        let (a, out) = handle(&mut g, &frame_of(param_set(0.3), None), 1);
        assert_eq!(a, Admission::Refused(Refusal::Unsigned));
        assert!(
            text(&out).contains("refused 1 frame(s), first unsigned msg 23 from 255/190"),
            "{}",
            text(&out)
        );
        let wrong = frame_of(param_set(0.3), Some((&key(8), ts + 10)));
        assert_eq!(
            handle(&mut g, &wrong, 2).0,
            Admission::Refused(Refusal::BadSignature)
        );
        assert_eq!(g.params().get("DOCK_MARGIN"), before);

        // Signed with the key: applied. The same frame again: a replay.
        let good = frame_of(param_set(0.3), Some((&k, ts + 20)));
        assert_eq!(handle(&mut g, &good, 3).0, Admission::Signed);
        let got = g.params().get("DOCK_MARGIN").expect("registered");
        assert!(
            (got - 0.3).abs() < 1e-6,
            "DOCK_MARGIN {got} m, want 0.3 m ± 1e-6"
        );
        assert_eq!(
            handle(&mut g, &good, 4).0,
            Admission::Refused(Refusal::Replayed)
        );
        let s = g.signing().stats;
        assert_eq!(
            (s.signed, s.unsigned, s.bad_signature, s.replayed),
            (1, 1, 1, 1)
        );
    }

    #[test]
    fn setup_signing_needs_the_current_key_and_a_zero_key_switches_off() {
        let mut g = gcs();
        let k = key(1);
        let ts = timestamp_from_unix_us(NOW_US);
        handle(&mut g, &frame_of(setup(*k.bytes()), None), 0);
        // An unsigned attempt to replace the key is refused at the door.
        let (a, _) = handle(&mut g, &frame_of(setup([2; 32]), None), 1);
        assert_eq!(a, Admission::Refused(Refusal::Unsigned));
        // Signed with the current key: switches signing off.
        let off = frame_of(setup([0; 32]), Some((&k, ts + 5)));
        let (a, out) = handle(&mut g, &off, 2);
        assert_eq!(a, Admission::Signed);
        assert!(!g.signing().enabled());
        assert!(text(&out).starts_with("Signing: disabled"));
        assert_eq!(
            handle(&mut g, &frame_of(param_set(0.2), None), 3).0,
            Admission::Open
        );
    }

    #[test]
    fn outgoing_frames_are_signed_with_growing_timestamps_and_the_state_reloads() {
        let mut g = gcs();
        let k = key(4);
        handle(&mut g, &frame_of(setup(*k.bytes()), None), 0);
        let hb = frame::encode(
            &Outbound::Message(MavMessage::HEARTBEAT(Default::default())),
            1,
            1,
            0,
        );
        let mut peer = super::super::signing::Verifier::default();
        let mut last = 0;
        for _ in 0..3 {
            let signed = g.sign_outgoing(hb.clone());
            match peer.check(&k, &signed) {
                Check::Valid { timestamp, .. } => {
                    assert!(timestamp > last, "{timestamp} after {last}");
                    last = timestamp;
                }
                other => panic!("our frame checks as {other:?}"),
            }
        }
        let text = g.signing.to_json();
        let mut h = gcs();
        h.load_signing(&text).expect("reloads");
        assert!(h.signing().enabled());
        assert!(
            h.signing.verifier.clock() >= last,
            "the clock never goes back"
        );
        assert!(h
            .load_signing("{\"key\": \"zz\", \"timestamp\": 0}")
            .is_err());
        assert!(h.load_signing("not json").is_err());
    }

    #[test]
    fn radio_status_passes_unsigned() {
        let mut g = gcs();
        handle(&mut g, &frame_of(setup([3; 32]), None), 0);
        let radio = MavMessage::RADIO_STATUS(Default::default());
        assert_eq!(
            handle(&mut g, &frame_of(radio, None), 1).0,
            Admission::AllowedUnsigned
        );
    }
}
