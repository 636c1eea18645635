//! Fuzzes the daemon's ground-station frame reader (`autopilot::gcs::frame`): `decode_datagram`
//! (UDP) and `StreamDecoder` (TCP) must never panic, and
//! - every frame re-decodes from its own bytes to itself, with a 255-byte payload;
//! - the stream decoder's frames and counters do not depend on how the bytes were split;
//! - the stream decoder's frames are a prefix of the datagram decoder's (they differ only in
//!   what they do with an incomplete frame);
//! - a decoded message re-encodes (MAVLink 2) to a frame that decodes to the same id, header and
//!   bytes, and a raw re-encoding of the payload keeps the payload.
#![no_main]

use autopilot::gcs::frame::{decode_datagram, encode, DecodeStats, Frame, Outbound, StreamDecoder};
use libfuzzer_sys::fuzz_target;

/// What identifies a frame: its bytes and what was read from them (`Frame`'s own `==` compares
/// the parsed message, whose NaN fields are never equal).
fn key(f: &Frame) -> (&[u8], u32, u8, u8, &[u8], bool) {
    let h = &f.header;
    let sys = u8::try_from(h.system_id).expect("system id is one byte on the wire");
    (
        &f.bytes,
        f.msg_id,
        sys,
        h.sequence,
        &f.payload,
        f.message.is_some(),
    )
}

fn keys(frames: &[Frame]) -> Vec<(&[u8], u32, u8, u8, &[u8], bool)> {
    frames.iter().map(key).collect()
}

fn only_frame(bytes: &[u8]) -> Frame {
    let mut stats = DecodeStats::default();
    let mut frames = decode_datagram(bytes, &mut stats);
    assert_eq!(frames.len(), 1, "one frame expected in {bytes:02x?}");
    assert_eq!((stats.frames, stats.dropped, stats.junk_bytes), (1, 0, 0));
    frames.remove(0)
}

fn stream(bytes: &[u8], chunk: usize) -> (Vec<Frame>, DecodeStats) {
    let mut d = StreamDecoder::default();
    let mut out = Vec::new();
    for c in bytes.chunks(chunk) {
        out.extend(d.push(c));
    }
    (out, d.stats)
}

fuzz_target!(|data: &[u8]| {
    let Some((&chunk, bytes)) = data.split_first() else {
        return;
    };
    let mut stats = DecodeStats::default();
    let frames = decode_datagram(bytes, &mut stats);
    assert_eq!(stats.frames, frames.len() as u64);
    assert!(frames.iter().map(|f| f.bytes.len()).sum::<usize>() <= bytes.len());

    let (whole, whole_stats) = stream(bytes, bytes.len().max(1));
    let (split, split_stats) = stream(bytes, usize::from(chunk).max(1));
    assert_eq!(
        keys(&whole),
        keys(&split),
        "stream frames depend on read boundaries"
    );
    assert_eq!(whole_stats, split_stats);
    assert!(whole.len() <= frames.len());
    assert_eq!(keys(&frames[..whole.len()]), keys(&whole));

    for f in &frames {
        assert_eq!(f.payload.len(), 255);
        let again = only_frame(&f.bytes);
        assert_eq!(key(&again), key(f));
        assert_eq!(
            (again.version, again.header.component_id),
            (f.version, f.header.component_id)
        );
        let sys = u8::try_from(f.header.system_id).expect("system id is one byte on the wire");
        let (comp, seq) = (f.header.component_id, f.header.sequence);

        let raw = Outbound::Raw {
            msg_id: f.msg_id,
            payload: f.payload.clone(),
        };
        let again = only_frame(&encode(&raw, sys, comp, seq));
        assert_eq!(
            (again.msg_id, again.header, &again.payload),
            (f.msg_id, f.header, &f.payload)
        );

        if let Some(m) = &f.message {
            let bytes = encode(&Outbound::Message(m.clone()), sys, comp, seq);
            let again = only_frame(&bytes);
            assert_eq!((again.msg_id, again.header), (f.msg_id, f.header));
            let m2 = again.message.expect("a re-encoded message parses");
            assert_eq!(encode(&Outbound::Message(m2), sys, comp, seq), bytes);
        }
    }
});
