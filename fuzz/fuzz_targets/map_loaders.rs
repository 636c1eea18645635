//! Fuzzes the map loaders (`autopilot::world`): PNG in the thesis colours, Moving AI `.map` and
//! the text format, all through `TerrainGrid::from_bytes` (what `TerrainGrid::load` calls after
//! reading the file). The first byte picks the format and the placement (including invalid
//! resolutions and origins); the rest is the file. Invariants: never panic; a loaded grid has
//! rows × cols cells (at least one), keeps the placement, round-trips through PNG and text, and
//! a Moving AI map holds no "low" cells (the format has none).
#![no_main]

use autopilot::world::{MapFormat, TerrainGrid};
use libfuzzer_sys::fuzz_target;

const RESOLUTIONS_M: [f64; 4] = [0.1, 1.0, 0.0, f64::NAN];
const ORIGINS_NED: [[f64; 2]; 4] = [
    [0.0, 0.0],
    [-3.5, 12.25],
    [f64::INFINITY, 0.0],
    [1e300, -1e300],
];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, bytes)) = data.split_first() else {
        return;
    };
    let format = MapFormat::ALL[usize::from(pick % 3)];
    let resolution_m = RESOLUTIONS_M[usize::from(pick / 3 % 4)];
    let origin_ned = ORIGINS_NED[usize::from(pick / 12 % 4)];
    let Ok(grid) = TerrainGrid::from_bytes(format, bytes, resolution_m, origin_ned) else {
        return;
    };
    let g = grid.geometry();
    assert!(g.rows > 0 && g.cols > 0);
    assert_eq!(grid.cells().len(), g.rows * g.cols);
    assert_eq!((g.resolution_m, g.origin_ned), (resolution_m, origin_ned));
    if format == MapFormat::MovingAi {
        assert_eq!(grid.counts().low, 0, "Moving AI has no low cells");
    }
    let png = grid.to_png_bytes().expect("a loaded grid encodes as PNG");
    let again = TerrainGrid::from_bytes(MapFormat::Png, &png, resolution_m, origin_ned);
    assert_eq!(again.expect("our own PNG loads"), grid);
    let text = grid.to_text();
    let again = TerrainGrid::from_bytes(MapFormat::Text, text.as_bytes(), resolution_m, origin_ned);
    assert_eq!(again.expect("our own text loads"), grid);
    let counts = grid.counts();
    assert_eq!(
        counts.free + counts.occupied + counts.low,
        grid.cells().len()
    );
});
