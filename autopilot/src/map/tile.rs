//! Tiles of the map for streaming changed regions to ground stations: each tile carries the map
//! revision of its last change, and its cells can be read out with their layer states.

use super::layers::{LidarState, OccupancyMap};
use serde::{Deserialize, Serialize};

/// A tile of `tile_cells × tile_cells` cells (edge tiles may be smaller).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct TileId {
    /// Tile row (0 = the northernmost tiles, like cell rows).
    pub row: usize,
    /// Tile column (0 = west).
    pub col: usize,
}

/// The layer states of one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CellState {
    /// Lidar/SLAM layer.
    pub lidar: LidarState,
    /// Marked by a proximity reading.
    pub proximity: bool,
    /// On the current path.
    pub path: bool,
}

impl OccupancyMap {
    /// Number of tiles (rows, cols).
    #[must_use]
    pub fn tile_grid(&self) -> (usize, usize) {
        (self.tiles_r, self.tiles_c)
    }

    /// Revision of the last change inside `tile` (0 = never changed), `None` outside the map.
    /// Compare against [`OccupancyMap::revision`] remembered at the last send.
    #[must_use]
    pub fn tile_revision(&self, tile: TileId) -> Option<u64> {
        if tile.row >= self.tiles_r || tile.col >= self.tiles_c {
            return None;
        }
        self.tile_rev
            .get(tile.row * self.tiles_c + tile.col)
            .copied()
    }

    /// Tiles changed after revision `since`.
    pub fn tiles_changed_since(&self, since: u64) -> impl Iterator<Item = TileId> + '_ {
        let tc = self.tiles_c;
        self.tile_rev
            .iter()
            .enumerate()
            .filter(move |(_, &r)| r > since)
            .map(move |(i, _)| TileId {
                row: i / tc,
                col: i % tc,
            })
    }

    /// The cells of `tile` (row-major inside the tile) as `(row, col, state)`; empty outside.
    pub fn tile_cells(&self, tile: TileId) -> impl Iterator<Item = (usize, usize, CellState)> + '_ {
        let ts = self.params.tile_cells;
        let (rows, cols) = self.size();
        let inside = tile.row < self.tiles_r && tile.col < self.tiles_c;
        let (r0, c0) = (tile.row * ts, tile.col * ts);
        let (r1, c1) = if inside {
            ((r0 + ts).min(rows), (c0 + ts).min(cols))
        } else {
            (r0, c0)
        };
        (r0..r1).flat_map(move |r| {
            (c0..c1).map(move |c| {
                let idx = r * cols + c;
                (
                    r,
                    c,
                    CellState {
                        lidar: self.lidar(idx),
                        proximity: self.proximity(idx),
                        path: self.on_path(idx),
                    },
                )
            })
        })
    }
}
