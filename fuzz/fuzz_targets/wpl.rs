//! Fuzzes the `QGC WPL 110` reader (`mission::file::wpl::parse`), with and without a home line
//! (first byte): it never panics, and a file it accepts is written back by `emit` and read
//! again to the same items and home, and writing is a fixed point.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mission::file::wpl::{emit, parse, HomeLine};

fuzz_target!(|data: &[u8]| {
    let Some((&mode, bytes)) = data.split_first() else {
        return;
    };
    let Ok(text) = std::str::from_utf8(bytes) else {
        return;
    };
    let mode = if mode & 1 == 0 {
        HomeLine::Absent
    } else {
        HomeLine::First
    };
    let Ok(file) = parse(text, mode) else {
        return;
    };
    let written = emit(&file.items, file.home.as_ref());
    let again = if file.home.is_some() {
        HomeLine::First
    } else {
        HomeLine::Absent
    };
    let back =
        parse(&written, again).unwrap_or_else(|e| panic!("own output refused: {e}\n{written}"));
    // Debug: NaN-safe structural equality.
    assert_eq!(format!("{back:?}"), format!("{file:?}"), "{written}");
    assert_eq!(emit(&back.items, back.home.as_ref()), written);
});
