//! Benchmark: bytes of a full map-tile sync of the bundled harbour and its time on a 57 600-baud
//! telemetry radio. Goal (issue 5): ≤ 4 s using ≤ 50 % of the link. The baseline printed beside
//! it is the same map sent uncompressed (4 bits per cell in 16×16 tiles), measured in this run.
#![allow(clippy::unwrap_used)]

use autopilot::gcs::tiles::{self, TerrainTiles, TileSource, FRAME_OVERHEAD, TILE_SIZE};
use std::time::Instant;

fn main() {
    let map = autopilot::world::bundled("harbour").unwrap();
    let src = TerrainTiles(&map.grid);
    let t = Instant::now();
    let (tr, tc) = tiles::tile_grid(&src);
    let mut bytes = tiles::wire_len(&tiles::info(&src));
    let mut packed_baseline = bytes;
    for r in 0..tr {
        for c in 0..tc {
            let m = tiles::tile_message(&src, r, c).unwrap();
            bytes += tiles::wire_len(&m);
            packed_baseline += FRAME_OVERHEAD + 10 + TILE_SIZE * TILE_SIZE / 2;
        }
    }
    let encode_s = t.elapsed().as_secs_f64();
    let link_bps = 57_600.0 / 10.0; // 8N1: 10 bits per byte
    let (rows, cols, _, _) = src.geometry();
    println!(
        "harbour {rows}x{cols}: {} tiles, full sync {bytes} bytes (encoded in {:.1} ms)",
        tr * tc,
        encode_s * 1e3
    );
    println!(
        "  at 100 % of 57 600 baud: {:.2} s; at the 50 % budget: {:.2} s (goal <= 4 s)",
        bytes as f64 / link_bps,
        bytes as f64 / (0.5 * link_bps)
    );
    println!(
        "  baseline (packed 4-bit cells, no run-length): {packed_baseline} bytes, {:.2} s at 50 %; ratio {:.3}",
        packed_baseline as f64 / (0.5 * link_bps),
        bytes as f64 / packed_baseline as f64
    );
}
