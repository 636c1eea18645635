//! Fuzzes the RPLidar stream decoder (`autopilot::lidar::decoder`): it must never panic, every
//! node it emits must be a valid node (re-encodes to bytes that parse to the same node), and
//! the events must not depend on how the bytes were split into reads.
#![no_main]

use autopilot::lidar::decoder::{Decoder, Event};
use autopilot::lidar::protocol::Node;
use libfuzzer_sys::fuzz_target;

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
