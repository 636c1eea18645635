//! Properties of the ground-station frame reader (`autopilot::gcs::frame`), seeded: arbitrary
//! bytes never panic it, random valid messages of every id of the dialect round-trip through
//! encode → decode, and good frames are found between arbitrary junk by both decoders.
//! (`fuzz/fuzz_targets/gcs_frame.rs` checks the same reader for hours instead of seconds.)

use autopilot::gcs::frame::{decode_datagram, encode, DecodeStats, Frame, Outbound, StreamDecoder};
use mav_dialect::mavlink_core::{MavlinkVersion, Message};
use mav_dialect::saucer::MavMessage;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// The longest MAVLink frame: 10 header bytes, 255 payload bytes, 2 CRC bytes, 13 signature
/// bytes.
const MAX_FRAME: usize = 10 + 255 + 2 + 13;

/// Every message id of the dialect (common.xml and ours).
fn ids() -> &'static [u32] {
    MavMessage::all_ids()
}

/// A valid message of every id: its fields parsed from random payload bytes, or the default
/// message of that id when the bytes hold a value an enum field does not have.
fn message() -> impl Strategy<Value = MavMessage> {
    (
        prop::sample::select(ids()),
        prop::collection::vec(any::<u8>(), 0..=255),
    )
        .prop_map(|(id, bytes)| {
            MavMessage::parse(MavlinkVersion::V2, id, &bytes).unwrap_or_else(|_| {
                MavMessage::default_message_from_id(id).expect("every listed id has a default")
            })
        })
}

fn stream(bytes: &[u8], chunk: usize) -> (Vec<Frame>, DecodeStats) {
    let mut d = StreamDecoder::default();
    let mut out = Vec::new();
    for c in bytes.chunks(chunk.max(1)) {
        out.extend(d.push(c));
    }
    (out, d.stats)
}

/// True when every frame of `want` is in `got`, in order (other frames may lie between).
fn in_order(want: &[Vec<u8>], got: &[Frame]) -> bool {
    let mut got = got.iter().map(|f| &f.bytes);
    want.iter().all(|w| got.any(|g| g == w))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 512,
        rng_seed: RngSeed::Fixed(9),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Arbitrary bytes (start bytes made common): no panic, the counters agree with the frames,
    /// and every frame re-decodes from its own bytes.
    #[test]
    fn arbitrary_bytes_never_panic(
        bytes in prop::collection::vec(prop_oneof![4 => any::<u8>(), 1 => Just(0xFDu8), 1 => Just(0xFEu8)], 0..700),
        chunk in 1usize..64,
    ) {
        let mut stats = DecodeStats::default();
        let frames = decode_datagram(&bytes, &mut stats);
        prop_assert_eq!(stats.frames, frames.len() as u64);
        let (whole, _) = stream(&bytes, bytes.len());
        let (split, _) = stream(&bytes, chunk);
        prop_assert_eq!(whole.len(), split.len());
        for f in &frames {
            prop_assert_eq!(f.payload.len(), 255);
            let again = decode_datagram(&f.bytes, &mut DecodeStats::default());
            prop_assert_eq!(again.len(), 1);
            prop_assert_eq!(&again[0].bytes, &f.bytes);
        }
    }

    /// encode → decode gives back the message (compared by its Debug form, which is NaN-safe)
    /// with the sender, sequence and id, and encoding it again gives the same bytes.
    #[test]
    fn random_valid_messages_round_trip(m in message(), sys in any::<u8>(), comp in any::<u8>(), seq in any::<u8>()) {
        let bytes = encode(&Outbound::Message(m.clone()), sys, comp, seq);
        let mut stats = DecodeStats::default();
        let frames = decode_datagram(&bytes, &mut stats);
        prop_assert_eq!(frames.len(), 1, "{:?}", stats);
        let f = &frames[0];
        prop_assert_eq!(f.msg_id, m.message_id());
        prop_assert_eq!((f.header.system_id, f.header.component_id, f.header.sequence), (u32::from(sys), comp, seq));
        prop_assert_eq!(f.version, MavlinkVersion::V2);
        let back = f.message.clone().expect("a valid message parses");
        prop_assert_eq!(format!("{back:?}"), format!("{m:?}"));
        prop_assert_eq!(encode(&Outbound::Message(back), sys, comp, seq), bytes);
    }

    /// Good frames with arbitrary junk before each, in one datagram or a split stream: both
    /// decoders find every one of them, in order. The stream decoder may hold a good frame back
    /// behind a junk start byte until the frame that byte announces would be complete (at most
    /// [`MAX_FRAME`] bytes later: it cannot tell junk from a frame still arriving), so the stream
    /// gets that many bytes of silence (zeros) after the last frame.
    #[test]
    fn good_frames_are_found_between_junk(
        parts in prop::collection::vec((prop::collection::vec(any::<u8>(), 0..40), message()), 1..6),
        chunk in 1usize..300,
    ) {
        let mut bytes = Vec::new();
        let mut want = Vec::new();
        for (i, (junk, m)) in parts.iter().enumerate() {
            bytes.extend_from_slice(junk);
            let f = encode(&Outbound::Message(m.clone()), 1, 1, i as u8);
            bytes.extend_from_slice(&f);
            want.push(f);
        }
        let frames = decode_datagram(&bytes, &mut DecodeStats::default());
        prop_assert!(in_order(&want, &frames), "datagram decoder lost a frame");
        bytes.extend_from_slice(&[0; MAX_FRAME]);
        let (split, _) = stream(&bytes, chunk);
        prop_assert!(in_order(&want, &split), "stream decoder lost a frame");
    }
}

#[test]
fn every_id_has_a_default_message_that_round_trips() {
    assert!(ids().len() > 200, "{} ids", ids().len());
    for &id in ids() {
        let m = MavMessage::default_message_from_id(id).expect("default message");
        let bytes = encode(&Outbound::Message(m), 7, 1, 0);
        let frames = decode_datagram(&bytes, &mut DecodeStats::default());
        assert_eq!(frames.len(), 1, "id {id}");
        assert_eq!(frames[0].msg_id, id);
    }
}
