//! The world the boat moves in: a grid of terrain cells placed in the NED frame, the map file
//! formats, and the bundled maps.
//!
//! - [`GridGeometry`] is the one cell ⇄ world conversion (row 0 = north, see `geometry.rs`).
//! - [`TerrainGrid`] holds a [`Terrain`] per cell: free water, occupied (red: every sensor sees
//!   it) or low (green: below the lidar plane, only the ultrasonic sensors see it; thesis
//!   appendix A.1). Both occupied kinds block the hull.
//! - Loaders: PNG with the thesis colours ([`TerrainGrid::from_png_bytes`]), Moving AI `.map`
//!   ([`TerrainGrid::from_movingai_str`]), a plain text format for tests
//!   ([`TerrainGrid::from_text`]); any of them from bytes by [`MapFormat`]
//!   ([`TerrainGrid::from_bytes`]) or from a file by its extension ([`TerrainGrid::load`]).
//! - [`bundled`] returns a bundled map (`harbour`, `basin`, `open`) with its start pose and berths.
//!
//! ```
//! use autopilot::world::{Terrain, TerrainGrid};
//! let grid = TerrainGrid::from_text("..#\n.l.\n", 0.1, [0.0, 0.0]).unwrap();
//! // Row 0 is north: the '#' is in the north-east cell.
//! assert_eq!(grid.terrain_at_ned(0.15, 0.25), Some(Terrain::Occupied));
//! ```

mod bundled;
mod error;
mod format;
mod geometry;
mod grid;
mod movingai;
mod png_file;
mod text;

pub use bundled::{bundled, Berth, BundledMap, MapInfo, QuaySide, BUNDLED_NAMES};
pub use error::MapError;
pub use format::MapFormat;
pub use geometry::{Cell, GridGeometry};
pub use grid::{TerrainCounts, TerrainGrid};

use serde::{Deserialize, Serialize};

/// What fills one cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Terrain {
    /// Open water (blue in a PNG).
    #[default]
    Free,
    /// An obstacle every sensor sees: quay, pier, tall boat (red in a PNG).
    Occupied,
    /// An obstacle below the lidar plane: only the ultrasonic sensors see it (green in a PNG).
    Low,
}

impl Terrain {
    /// True when the hull cannot enter the cell (occupied or low).
    #[must_use]
    pub const fn blocks_hull(self) -> bool {
        !matches!(self, Self::Free)
    }

    /// True when the lidar beam stops here (occupied only).
    #[must_use]
    pub const fn seen_by_lidar(self) -> bool {
        matches!(self, Self::Occupied)
    }

    /// True when an ultrasonic echo comes back from here (occupied or low).
    #[must_use]
    pub const fn seen_by_ultrasonic(self) -> bool {
        self.blocks_hull()
    }
}
