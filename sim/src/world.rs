//! The simulated world: a [`TerrainGrid`] plus the geometric queries the hull and the sensors
//! need (collision in `collision.rs`, ray casting in `raycast.rs`, cones in `ultrasonic.rs`).

use autopilot::world::{bundled, BundledMap, MapError, MapInfo, Terrain, TerrainGrid};

/// What the boat floats in. Cells outside the grid are open water: nothing to hit, nothing
/// returns an echo.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    grid: TerrainGrid,
    /// Chebyshev distance in cells to the nearest lidar-visible cell, lattice order
    /// (see `lidar_ray.rs`).
    lidar_dist: Vec<u16>,
}

impl World {
    /// A world from a terrain grid (precomputes the lidar's distance field, O(cells)).
    #[must_use]
    pub fn new(grid: TerrainGrid) -> Self {
        let g = *grid.geometry();
        let lidar_dist = crate::lidar_ray::chebyshev_distance(g.rows, g.cols, |k| {
            let (i, j) = ((k / g.cols) as i64, (k % g.cols) as i64);
            grid.get_lattice(i, j).is_some_and(Terrain::seen_by_lidar)
        });
        Self { grid, lidar_dist }
    }

    /// Exact distance [m] from (x, y) along NED bearing `bearing_rad` to the first cell the
    /// lidar sees (occupied), within `max_range_m`: the same answer as [`Self::cast_ray`] with
    /// [`Terrain::seen_by_lidar`], but jumping through open water (see `lidar_ray.rs`).
    #[must_use]
    pub fn cast_lidar_ray(
        &self,
        x_ned_m: f64,
        y_ned_m: f64,
        bearing_rad: f64,
        max_range_m: f64,
    ) -> Option<f64> {
        let g = self.grid.geometry();
        let res = g.resolution_m;
        let (dy, dx) = bearing_rad.sin_cos();
        let start = (
            (x_ned_m - g.origin_ned[0]) / res,
            (y_ned_m - g.origin_ned[1]) / res,
        );
        if !(start.0.is_finite() && start.1.is_finite() && dx.is_finite()) {
            return None;
        }
        crate::lidar_ray::cast(
            &self.lidar_dist,
            g.rows as i64,
            g.cols as i64,
            start,
            (dx, dy),
            max_range_m / res,
        )
        .map(|t| t * res)
    }

    /// A bundled map (`harbour`, `basin`, `open`) and its metadata (start pose, berths).
    ///
    /// # Errors
    /// [`MapError::UnknownMap`] for an unknown name.
    pub fn bundled(name: &str) -> Result<(Self, MapInfo), MapError> {
        let BundledMap { grid, info } = bundled(name)?;
        Ok((Self::new(grid), info))
    }

    /// The cells.
    #[must_use]
    pub fn grid(&self) -> &TerrainGrid {
        &self.grid
    }

    /// Terrain at lattice coordinates (i north from the south edge, j east); outside is free.
    #[inline]
    pub(crate) fn terrain_lattice(&self, i: i64, j: i64) -> Terrain {
        self.grid.get_lattice(i, j).unwrap_or(Terrain::Free)
    }

    /// World bounds [x_min, x_max, y_min, y_max] of the cell at lattice (i, j) [m].
    #[inline]
    pub(crate) fn lattice_bounds(&self, i: i64, j: i64) -> [f64; 4] {
        let g = self.grid.geometry();
        let res = g.resolution_m;
        let x0 = g.origin_ned[0] + i as f64 * res;
        let y0 = g.origin_ned[1] + j as f64 * res;
        [x0, x0 + res, y0, y0 + res]
    }

    /// Lattice range (i_min, i_max, j_min, j_max), clipped to the grid, of the cells touching the
    /// box [x_min, x_max] × [y_min, y_max]; `None` when the box misses the grid.
    pub(crate) fn lattice_box(
        &self,
        x_min: f64,
        x_max: f64,
        y_min: f64,
        y_max: f64,
    ) -> Option<(i64, i64, i64, i64)> {
        let g = self.grid.geometry();
        let (i0, j0) = g.lattice_at_ned(x_min, y_min)?;
        let (i1, j1) = g.lattice_at_ned(x_max, y_max)?;
        let (rows, cols) = (g.rows as i64, g.cols as i64);
        let (i0, i1) = (i0.max(0), i1.min(rows - 1));
        let (j0, j1) = (j0.max(0), j1.min(cols - 1));
        (i0 <= i1 && j0 <= j1).then_some((i0, i1, j0, j1))
    }
}
