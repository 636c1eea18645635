//! Fuzzes the RPLidar stream decoder (`autopilot::lidar::decoder`): it must never panic, every
//! node it emits must be a valid node (re-encodes to bytes that parse to the same node), and
//! the events must not depend on how the bytes were split into reads.
//!
//! The decoder and protocol sources are compiled in directly (`#[path]`) instead of depending
//! on the `autopilot` crate, whose heavy dependencies (nalgebra, clarabel, tokio) would all be
//! rebuilt with the sanitizer for a few hundred lines under test.
#![no_main]

// At the crate root so that the decoder's `super::protocol` resolves.
#[allow(dead_code, missing_docs)]
#[path = "../../autopilot/src/lidar/decoder.rs"]
mod decoder;
#[allow(dead_code, missing_docs)]
#[path = "../../autopilot/src/lidar/protocol.rs"]
mod protocol;

use decoder::{Decoder, Event};
use libfuzzer_sys::fuzz_target;
use protocol::Node;

fuzz_target!(|data: &[u8]| {
    let Some((&chunk, bytes)) = data.split_first() else { return };
    let chunk = usize::from(chunk).max(1);

    let mut whole = Decoder::new();
    let mut all_at_once = Vec::new();
    whole.push(bytes, &mut all_at_once);

    let mut split = Decoder::new();
    let mut in_chunks = Vec::new();
    for c in bytes.chunks(chunk) {
        split.push(c, &mut in_chunks);
    }
    assert_eq!(all_at_once, in_chunks, "events depend on read boundaries");
    assert_eq!(whole.stats(), split.stats());

    for e in &all_at_once {
        if let Event::Node(n) = e {
            assert!(n.angle_q6 < Node::ANGLE_Q6_LIMIT);
            assert!(n.quality < 64);
            assert_eq!(Node::parse(&n.encode()), Some(*n));
        }
    }
});
