//! Map tiles for the ground station (MAP_INFO / MAP_TILE of our dialect): a full sync on
//! request and periodically, the changed tiles when the revision moves, all within a byte
//! budget per second (parameter MAP_TILE_BPS, default half a 57 600-baud radio). The receiving
//! side, [`Mirror`], rebuilds the map from tiles alone.

use super::frame::Outbound;
use crate::map::{LidarState, OccupancyMap, TileId};
use crate::world::{Cell, Terrain, TerrainGrid};
use mav_dialect::saucer::{MavMessage, MAP_INFO_DATA, MAP_TILE_DATA};
use mav_dialect::tile;
use std::collections::VecDeque;
use std::time::Duration;

/// Tile edge [cells]: 16×16 = 256 cells, ≤ 128 bytes packed, fits one MAP_TILE.
pub const TILE_SIZE: usize = 16;
/// MAVLink 2 framing around a payload [bytes]: 10 header + 2 CRC.
pub const FRAME_OVERHEAD: usize = 12;
/// MAP_TILE payload bytes before `data`.
const TILE_HEADER: usize = 10;

/// A map the link can send (the daemon's occupancy layers; the static terrain until the map
/// module is wired in).
pub trait TileSource {
    /// Rows, columns, resolution [m], south-west corner [m NED].
    fn geometry(&self) -> (usize, usize, f64, [f64; 2]);
    /// Map revision; increases on every change.
    fn revision(&self) -> u32;
    /// 4-bit cell value (`tile::cell_value(lidar, proximity)`) of row, col.
    fn cell(&self, row: usize, col: usize) -> u8;
    /// Revision at which the tile last changed.
    fn tile_revision(&self, tile_row: usize, tile_col: usize) -> u32;
}

/// The static terrain as a tile source: red = occupied in both layers, green (low) = free for the
/// lidar, occupied for the ultrasonic layer, blue = free in both. Revision 1, never changes.
#[derive(Debug, Clone)]
pub struct TerrainTiles<'a>(pub &'a TerrainGrid);

impl TileSource for TerrainTiles<'_> {
    fn geometry(&self) -> (usize, usize, f64, [f64; 2]) {
        let g = self.0.geometry();
        (g.rows, g.cols, g.resolution_m, g.origin_ned)
    }
    fn revision(&self) -> u32 {
        1
    }
    fn cell(&self, row: usize, col: usize) -> u8 {
        const FREE: u8 = 1;
        const OCC: u8 = 2;
        match self.0.get(Cell::new(row, col)) {
            Some(Terrain::Free) => tile::cell_value(FREE, FREE),
            Some(Terrain::Occupied) => tile::cell_value(OCC, OCC),
            Some(Terrain::Low) => tile::cell_value(FREE, OCC),
            None => 0,
        }
    }
    fn tile_revision(&self, _: usize, _: usize) -> u32 {
        1
    }
}

/// The autopilot's live occupancy map as a tile source (a snapshot the daemon refreshes when
/// the map revision changes). Lidar layer: unknown / free / occupied; proximity layer:
/// occupied where marked, unknown elsewhere.
#[derive(Debug, Clone)]
pub struct OccupancyTiles<'a>(pub &'a OccupancyMap);

impl TileSource for OccupancyTiles<'_> {
    fn geometry(&self) -> (usize, usize, f64, [f64; 2]) {
        let g = self.0.geometry();
        (g.rows, g.cols, g.resolution_m, g.origin_ned)
    }
    fn revision(&self) -> u32 {
        // The link's revision is 32-bit; a map changes at most at the scan rate, so this
        // wraps after years.
        (self.0.revision() & u64::from(u32::MAX)) as u32
    }
    fn cell(&self, row: usize, col: usize) -> u8 {
        let g = self.0.geometry();
        if row >= g.rows || col >= g.cols {
            return 0;
        }
        let idx = row * g.cols + col;
        let lidar = match self.0.lidar(idx) {
            LidarState::Unknown => 0,
            LidarState::Free => 1,
            LidarState::Occupied => 2,
        };
        tile::cell_value(lidar, if self.0.proximity(idx) { 2 } else { 0 })
    }
    fn tile_revision(&self, tile_row: usize, tile_col: usize) -> u32 {
        let (tr, tc) = self.0.tile_grid();
        let (rows, cols, _, _) = self.geometry();
        let same_tiling = tr == rows.div_ceil(TILE_SIZE) && tc == cols.div_ceil(TILE_SIZE);
        let rev = if same_tiling {
            self.0
                .tile_revision(TileId {
                    row: tile_row,
                    col: tile_col,
                })
                .unwrap_or(0)
        } else {
            // Another tiling inside the map: every tile counts as changed with the map.
            self.0.revision()
        };
        (rev & u64::from(u32::MAX)) as u32
    }
}

/// The MAP_INFO of a source.
#[must_use]
pub fn info(src: &dyn TileSource) -> MavMessage {
    let (rows, cols, res, origin) = src.geometry();
    MavMessage::MAP_INFO(MAP_INFO_DATA {
        origin_x: origin[0] as f32,
        origin_y: origin[1] as f32,
        resolution: res as f32,
        revision: src.revision(),
        rows: u16::try_from(rows).unwrap_or(u16::MAX),
        cols: u16::try_from(cols).unwrap_or(u16::MAX),
        tile_size: TILE_SIZE as u8,
    })
}

/// Number of tile rows and columns.
#[must_use]
pub fn tile_grid(src: &dyn TileSource) -> (usize, usize) {
    let (rows, cols, _, _) = src.geometry();
    (rows.div_ceil(TILE_SIZE), cols.div_ceil(TILE_SIZE))
}

/// The cells of one tile, row-major, cut at the map edge.
fn tile_cells(src: &dyn TileSource, tr: usize, tc: usize) -> Vec<u8> {
    let (rows, cols, _, _) = src.geometry();
    let r0 = tr * TILE_SIZE;
    let c0 = tc * TILE_SIZE;
    let mut cells = Vec::with_capacity(TILE_SIZE * TILE_SIZE);
    for r in r0..(r0 + TILE_SIZE).min(rows) {
        for c in c0..(c0 + TILE_SIZE).min(cols) {
            cells.push(src.cell(r, c) & 0x0F);
        }
    }
    cells
}

/// The MAP_TILE of tile (tr, tc); `None` only if the tile is larger than a message can carry
/// (impossible with [`TILE_SIZE`] 16).
#[must_use]
pub fn tile_message(src: &dyn TileSource, tr: usize, tc: usize) -> Option<MavMessage> {
    let e = tile::encode(&tile_cells(src, tr, tc)).ok()?;
    Some(MavMessage::MAP_TILE(MAP_TILE_DATA {
        revision: src.tile_revision(tr, tc),
        tile_row: u16::try_from(tr).ok()?,
        tile_col: u16::try_from(tc).ok()?,
        encoding: e.encoding,
        len: e.len,
        data: e.data,
    }))
}

/// Bytes a message takes on the wire (MAVLink 2, truncated payload).
#[must_use]
pub fn wire_len(msg: &MavMessage) -> usize {
    match msg {
        MavMessage::MAP_TILE(t) => FRAME_OVERHEAD + TILE_HEADER + usize::from(t.len).max(1),
        other => super::frame::encode(&Outbound::Message(other.clone()), 0, 0, 0).len(),
    }
}

/// The tile sender: a queue of tiles drained within a byte budget (token bucket).
#[derive(Debug, Clone)]
pub struct TileSync {
    queue: VecDeque<(usize, usize)>,
    /// Revision of the last complete send of every tile (changed tiles are those above it).
    sent_revision: u32,
    tokens: f64,
    last: Duration,
    next_full: Duration,
    /// Bytes sent in tiles (for reporting).
    pub bytes_sent: u64,
}

impl Default for TileSync {
    fn default() -> Self {
        Self {
            queue: VecDeque::new(),
            sent_revision: 0,
            tokens: 0.0,
            last: Duration::ZERO,
            next_full: Duration::ZERO,
            bytes_sent: 0,
        }
    }
}

impl TileSync {
    /// Queues every tile (a full sync). `since` > 0 queues only tiles changed after `since`.
    pub fn request(&mut self, src: &dyn TileSource, since: u32) {
        let (tr, tc) = tile_grid(src);
        for r in 0..tr {
            for c in 0..tc {
                if (since == 0 || src.tile_revision(r, c) > since) && !self.queue.contains(&(r, c))
                {
                    self.queue.push_back((r, c));
                }
            }
        }
    }

    /// True while tiles wait.
    #[must_use]
    pub fn busy(&self) -> bool {
        !self.queue.is_empty()
    }

    /// What to send at `now` with `budget_bps` bytes per second; a full sync every `period`
    /// (zero = never), changed tiles whenever the revision moved.
    pub fn poll(
        &mut self,
        src: &dyn TileSource,
        now: Duration,
        budget_bps: f64,
        period: Duration,
    ) -> Vec<MavMessage> {
        let dt = now.saturating_sub(self.last).as_secs_f64();
        self.last = now;
        // At most one second of credit: after a pause the link is not flooded.
        self.tokens = (self.tokens + dt * budget_bps).min(budget_bps.max(300.0));
        let mut out = Vec::new();
        if !period.is_zero() && now >= self.next_full && self.queue.is_empty() {
            self.next_full = now + period;
            self.request(src, 0);
            out.push(info(src));
        } else if src.revision() > self.sent_revision && self.queue.is_empty() {
            let since = self.sent_revision;
            self.request(src, since);
            out.push(info(src));
        }
        while let Some(&(r, c)) = self.queue.front() {
            let Some(msg) = tile_message(src, r, c) else {
                self.queue.pop_front();
                continue;
            };
            let n = wire_len(&msg) as f64;
            if self.tokens < n {
                break;
            }
            self.tokens -= n;
            self.bytes_sent += n as u64;
            self.queue.pop_front();
            out.push(msg);
        }
        if self.queue.is_empty() {
            self.sent_revision = src.revision();
        }
        out
    }
}

/// Why a tile could not be applied to a [`Mirror`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MirrorError {
    /// A tile arrived before any MAP_INFO.
    #[error("MAP_TILE before MAP_INFO")]
    NoInfo,
    /// Tile index outside the map.
    #[error("tile ({0}, {1}) outside the map")]
    OutOfMap(u16, u16),
    /// The cells did not decode.
    #[error("tile data: {0}")]
    Data(#[from] tile::TileError),
}

/// A ground station's copy of the map, built from MAP_INFO and MAP_TILE only.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mirror {
    /// Rows, cols.
    pub size: (usize, usize),
    /// Tile edge.
    pub tile_size: usize,
    /// Last MAP_INFO revision.
    pub revision: u32,
    /// Row-major 4-bit cells.
    pub cells: Vec<u8>,
    /// Tiles applied so far.
    pub tiles_applied: u64,
}

impl Mirror {
    /// Applies MAP_INFO (resizes, keeping nothing if the size changed).
    pub fn apply_info(&mut self, i: &MAP_INFO_DATA) {
        let size = (usize::from(i.rows), usize::from(i.cols));
        if size != self.size || usize::from(i.tile_size) != self.tile_size {
            self.size = size;
            self.tile_size = usize::from(i.tile_size);
            self.cells = vec![0; size.0 * size.1];
        }
        self.revision = i.revision;
    }

    /// Applies one MAP_TILE.
    ///
    /// # Errors
    /// [`MirrorError`] for a tile outside the map, before MAP_INFO, or with bad data.
    pub fn apply_tile(&mut self, t: &MAP_TILE_DATA) -> Result<(), MirrorError> {
        if self.tile_size == 0 {
            return Err(MirrorError::NoInfo);
        }
        let (rows, cols) = self.size;
        let ts = self.tile_size;
        let r0 = usize::from(t.tile_row) * ts;
        let c0 = usize::from(t.tile_col) * ts;
        if r0 >= rows || c0 >= cols {
            return Err(MirrorError::OutOfMap(t.tile_row, t.tile_col));
        }
        let h = ts.min(rows - r0);
        let w = ts.min(cols - c0);
        let mut cells = vec![0u8; h * w];
        tile::decode(t.encoding, &t.data, usize::from(t.len), &mut cells)?;
        for (i, row) in cells.chunks(w).enumerate() {
            let at = (r0 + i) * cols + c0;
            self.cells[at..at + w].copy_from_slice(row);
        }
        self.tiles_applied += 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_harbour_rebuilds_from_tiles_within_budget() {
        let map = crate::world::bundled("harbour").unwrap();
        let src = TerrainTiles(&map.grid);
        let mut sync = TileSync::default();
        let mut mirror = Mirror::default();
        let budget = 2880.0; // bytes/s: 50 % of 57 600 baud (10 bits per byte)
        let mut t = Duration::ZERO;
        let mut bytes = 0usize;
        loop {
            for m in sync.poll(&src, t, budget, Duration::from_secs(3600)) {
                bytes += wire_len(&m);
                match m {
                    MavMessage::MAP_INFO(i) => mirror.apply_info(&i),
                    MavMessage::MAP_TILE(tl) => mirror.apply_tile(&tl).unwrap(),
                    _ => unreachable!(),
                }
            }
            if !sync.busy() && mirror.tiles_applied > 0 {
                break;
            }
            t += Duration::from_millis(20);
            assert!(t < Duration::from_secs(60), "sync never finished");
        }
        let (rows, cols, _, _) = src.geometry();
        for r in 0..rows {
            for c in 0..cols {
                assert_eq!(mirror.cells[r * cols + c], src.cell(r, c), "cell {r},{c}");
            }
        }
        // Paced at 50 % of the link, the sync time is bytes / budget; the goal is ≤ 4 s.
        assert!(
            t.as_secs_f64() <= 4.0,
            "full sync took {t:?} for {bytes} bytes"
        );
    }

    /// Drives `sync` until idle, applying everything to `mirror`; returns the tiles sent.
    fn pump(
        sync: &mut TileSync,
        src: &dyn TileSource,
        mirror: &mut Mirror,
        t: &mut Duration,
    ) -> usize {
        let mut tiles = 0;
        loop {
            for m in sync.poll(src, *t, 1e6, Duration::ZERO) {
                match m {
                    MavMessage::MAP_INFO(i) => mirror.apply_info(&i),
                    MavMessage::MAP_TILE(tl) => {
                        tiles += 1;
                        mirror.apply_tile(&tl).unwrap();
                    }
                    _ => unreachable!(),
                }
            }
            *t += Duration::from_millis(20);
            if !sync.busy() {
                return tiles;
            }
        }
    }

    #[test]
    fn live_map_mirrors_cell_by_cell_and_resends_only_changed_tiles() {
        use crate::frames::PoseNed;
        use crate::map::MapParams;
        use crate::sensors::{Beam, Scan};
        let g = crate::world::GridGeometry::new(100, 100, 0.1, [0.0, 0.0]);
        let mut map = OccupancyMap::new(g, MapParams::default()).unwrap();
        let scan = |n: usize, r: f64| Scan {
            stamp: crate::time::Instant::ZERO,
            beams: (0..n)
                .map(|i| Beam {
                    angle_body_rad: i as f64 * std::f64::consts::TAU / n as f64,
                    range_m: Some(r),
                })
                .collect(),
            range_min_m: 0.15,
            range_max_m: 6.0,
        };
        for _ in 0..3 {
            map.update_scan(PoseNed::new(5.0, 5.0, 0.0), &scan(360, 2.0));
        }
        let mut sync = TileSync::default();
        let mut mirror = Mirror::default();
        let mut t = Duration::ZERO;
        let src = OccupancyTiles(&map);
        // The revision moved past what was sent (nothing yet): MAP_INFO and every changed tile.
        assert_eq!(
            pump(&mut sync, &src, &mut mirror, &mut t),
            49,
            "7 × 7 tiles"
        );
        let same = |mirror: &Mirror, src: &OccupancyTiles<'_>| {
            (0..100).all(|r| (0..100).all(|c| mirror.cells[r * 100 + c] == src.cell(r, c)))
        };
        assert!(same(&mirror, &src), "full sync: cell by cell");
        let known = mirror.cells.iter().filter(|&&c| c != 0).count();
        assert!(known > 1000, "the scans mapped cells: {known}");
        // A small change in one corner: only its tiles go out, and the mirror follows.
        let mut map2 = map.clone();
        for _ in 0..3 {
            map2.update_scan(PoseNed::new(1.0, 1.0, 0.0), &scan(36, 0.5));
        }
        let src2 = OccupancyTiles(&map2);
        let resent = pump(&mut sync, &src2, &mut mirror, &mut t);
        assert!(
            (1..=6).contains(&resent),
            "only the changed tiles: {resent}"
        );
        assert!(same(&mirror, &src2), "incremental sync: cell by cell");
    }

    #[test]
    fn mirror_rejects_bad_tiles() {
        let mut m = Mirror::default();
        let t = MAP_TILE_DATA::default();
        assert_eq!(m.apply_tile(&t), Err(MirrorError::NoInfo));
        m.apply_info(&MAP_INFO_DATA {
            rows: 20,
            cols: 20,
            tile_size: 16,
            ..MAP_INFO_DATA::default()
        });
        let far = MAP_TILE_DATA {
            tile_row: 2,
            ..MAP_TILE_DATA::default()
        };
        assert_eq!(m.apply_tile(&far), Err(MirrorError::OutOfMap(2, 0)));
        // len 0 RLE decodes to 0 cells, the tile has 256.
        assert!(matches!(m.apply_tile(&t), Err(MirrorError::Data(_))));
    }
}
