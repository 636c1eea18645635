//! The navigation map (thesis sec. 5.3): a layered occupancy grid (lidar/SLAM layer with
//! log-odds, proximity layer, path layer; sec. 5.3.6), per-tile revisions for streaming, and the
//! planning view built from it: exact Euclidean distance transform, inflation, the eq. 5.6
//! weights, the heading cost of appendix A.2 and the reachable region.
//!
//! Pure core: updates take the pose and the reading as values and allocate nothing.
//!
//! ```
//! use autopilot::map::{CostMap, CostParams, MapParams, OccupancyMap, LidarState};
//! # use autopilot::map::GridGeometry;
//! # let geometry = GridGeometry::new(32, 32, 0.1, [0.0, 0.0]);
//! let mut map = OccupancyMap::new(geometry, MapParams::default()).unwrap();
//! for i in 0..32 * 32 { map.set_lidar(i, LidarState::Free); }
//! map.set_lidar(16 * 32 + 16, LidarState::Occupied);
//! let cost = CostMap::from_map(&map, CostParams::default());
//! assert!(cost.distance_m(16 * 32 + 19) > 0.29);
//! ```

mod cost;
mod edt;
mod keep_out;
mod layers;
mod path_layer;
mod prior;
mod proximity;
pub mod raycast;
mod reach;
mod tile;

pub use crate::world::GridGeometry;
pub use cost::{CellClass, CostMap, CostParams, HeadingCost, HULL_RADIUS_M};
pub use edt::DistanceTransform;
pub use layers::{LayerError, LidarState, MapParams, OccupancyMap, ScanOutcome};
pub use proximity::RangeOutcome;
pub use reach::Reachable;
pub use tile::{CellState, TileId};

/// NED metres to continuous grid coordinates (row_f, col_f), cell (r, c) covering
/// [r, r+1) × [c, c+1); derived from the geometry's own cell centres (no second convention).
pub(crate) fn grid_frac(geometry: &GridGeometry, x_m: f64, y_m: f64) -> (f64, f64) {
    let res = geometry.resolution_m;
    let [x0, y0] = geometry.cell_center_ned(crate::world::Cell::new(0, 0));
    ((x0 - x_m) / res + 0.5, (y_m - y0) / res + 0.5)
}

#[cfg(test)]
mod tests;
