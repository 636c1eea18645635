//! Fuzzes the QGroundControl `.plan` reader (`mission::file::qgc_plan::parse`): it never panics,
//! and a file it accepts is written back by `emit` (its fence and rally items are global, the
//! only kind the format holds) and read again to the same plan, and writing is a fixed point.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mission::file::qgc_plan::{emit, parse};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(plan) = parse(text) else {
        return;
    };
    let written = emit(&plan).expect("a parsed plan can be written");
    let back = parse(&written).unwrap_or_else(|e| panic!("own output refused: {e}\n{written}"));
    // Debug: NaN-safe structural equality.
    assert_eq!(format!("{back:?}"), format!("{plan:?}"), "{written}");
    assert_eq!(emit(&back).expect("written again"), written);
});
