//! Build script: generates the dialect.
fn main() {}
