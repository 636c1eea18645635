//! Fuzzes the boat link's MAVLink 2 framer (`firmware::framing`), which runs on both ends of
//! the link: never panic, only CRC-valid frames come out, and the frames do not depend on how
//! the bytes were split.
#![no_main]

use firmware::framing::Framer;
use libfuzzer_sys::fuzz_target;
use mav_dialect::saucer::MavMessage;

fn frames(bytes: &[u8], chunk: usize) -> Vec<Vec<u8>> {
    let mut f = Framer::new();
    let mut out = Vec::new();
    for c in bytes.chunks(chunk) {
        for &b in c {
            let mut next = f.push::<MavMessage>(b);
            while let Some(raw) = next {
                assert!(raw.has_valid_crc::<MavMessage>());
                out.push(raw.raw_bytes().to_vec());
                next = f.drain::<MavMessage>();
            }
        }
    }
    out
}

fuzz_target!(|data: &[u8]| {
    let Some((&chunk, bytes)) = data.split_first() else { return };
    let a = frames(bytes, bytes.len().max(1));
    let b = frames(bytes, usize::from(chunk).max(1));
    assert_eq!(a, b);
});
