//! A known chart as the map: every cell observed, straight from a [`TerrainGrid`] (the
//! benchmark and CLI set-up, and a prior for a mapped harbour).

use super::layers::{LayerError, LidarState, MapParams, OccupancyMap};
use crate::world::{Terrain, TerrainGrid};

impl OccupancyMap {
    /// A fully known map of `grid`: free water free, occupied cells occupied in the lidar
    /// layer, low obstacles (below the lidar plane) in the proximity layer over free water.
    ///
    /// # Errors
    /// As [`OccupancyMap::new`].
    pub fn from_terrain(grid: &TerrainGrid, params: MapParams) -> Result<Self, LayerError> {
        let mut m = Self::new(*grid.geometry(), params)?;
        for (i, t) in grid.cells().iter().enumerate() {
            let state = if *t == Terrain::Occupied {
                LidarState::Occupied
            } else {
                LidarState::Free
            };
            m.set_lidar(i, state);
            if *t == Terrain::Low {
                m.set_proximity_cell(i, true);
            }
        }
        Ok(m)
    }
}
