//! The terrain grid: one [`Terrain`] per cell of a [`GridGeometry`].

use super::error::check_geometry;
use super::{Cell, GridGeometry, MapError, MapFormat, Terrain};
use std::path::Path;

/// How many cells of each kind a grid holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct TerrainCounts {
    /// Free water.
    pub free: usize,
    /// Occupied for every sensor.
    pub occupied: usize,
    /// Occupied below the lidar plane.
    pub low: usize,
}

/// A map of the world: terrain per cell, placed by a [`GridGeometry`].
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainGrid {
    geometry: GridGeometry,
    cells: Vec<Terrain>,
}

impl TerrainGrid {
    /// A grid from its geometry and cells in row-major order (row 0 = north).
    ///
    /// # Errors
    /// [`MapError::Size`] when `cells` does not hold rows × cols entries or the size is 0 or
    /// absurd; [`MapError::BadResolution`] / [`MapError::BadOrigin`].
    pub fn new(geometry: GridGeometry, cells: Vec<Terrain>) -> Result<Self, MapError> {
        check_geometry(
            geometry.rows,
            geometry.cols,
            geometry.resolution_m,
            geometry.origin_ned,
        )?;
        if cells.len() != geometry.len() {
            return Err(MapError::Size {
                rows: geometry.rows,
                cols: geometry.cols,
                reason: "cell count does not match rows × cols",
            });
        }
        Ok(Self { geometry, cells })
    }

    /// A grid of free water.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn free(geometry: GridGeometry) -> Result<Self, MapError> {
        Self::new(geometry, vec![Terrain::Free; geometry.len()])
    }

    /// Loads a map file by extension: `.png` (thesis colours), `.map` (Moving AI), `.txt`
    /// (see [`MapFormat`]); the bytes go through [`Self::from_bytes`].
    ///
    /// # Errors
    /// [`MapError::Io`], [`MapError::UnknownFormat`], or the format's own errors.
    pub fn load(path: &Path, resolution_m: f64, origin_ned: [f64; 2]) -> Result<Self, MapError> {
        let format = MapFormat::of_path(path).ok_or_else(|| MapError::UnknownFormat {
            path: path.to_path_buf(),
        })?;
        let bytes = std::fs::read(path).map_err(|source| MapError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_bytes(format, &bytes, resolution_m, origin_ned)
    }

    /// The same cells with another resolution and origin.
    ///
    /// # Errors
    /// [`MapError::BadResolution`] / [`MapError::BadOrigin`].
    pub fn with_placement(
        mut self,
        resolution_m: f64,
        origin_ned: [f64; 2],
    ) -> Result<Self, MapError> {
        check_geometry(
            self.geometry.rows,
            self.geometry.cols,
            resolution_m,
            origin_ned,
        )?;
        self.geometry.resolution_m = resolution_m;
        self.geometry.origin_ned = origin_ned;
        Ok(self)
    }

    /// Size and placement.
    #[must_use]
    pub const fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// All cells in row-major order (row 0 = north).
    #[must_use]
    pub fn cells(&self) -> &[Terrain] {
        &self.cells
    }

    /// Terrain of a cell, `None` outside the grid.
    #[must_use]
    pub fn get(&self, cell: Cell) -> Option<Terrain> {
        self.geometry
            .index(cell)
            .and_then(|i| self.cells.get(i).copied())
    }

    /// Terrain at lattice coordinates (see [`GridGeometry::lattice_at_ned`]), `None` outside.
    #[must_use]
    pub fn get_lattice(&self, i: i64, j: i64) -> Option<Terrain> {
        self.geometry
            .cell_of_lattice(i, j)
            .and_then(|c| self.get(c))
    }

    /// Terrain at a world position, `None` outside the grid.
    #[must_use]
    pub fn terrain_at_ned(&self, x_ned_m: f64, y_ned_m: f64) -> Option<Terrain> {
        self.geometry
            .cell_at_ned(x_ned_m, y_ned_m)
            .and_then(|c| self.get(c))
    }

    /// Sets a cell; returns false (and changes nothing) outside the grid.
    pub fn set(&mut self, cell: Cell, terrain: Terrain) -> bool {
        match self
            .geometry
            .index(cell)
            .and_then(|i| self.cells.get_mut(i))
        {
            Some(t) => {
                *t = terrain;
                true
            }
            None => false,
        }
    }

    /// How many cells of each kind.
    #[must_use]
    pub fn counts(&self) -> TerrainCounts {
        let mut c = TerrainCounts::default();
        for t in &self.cells {
            match t {
                Terrain::Free => c.free += 1,
                Terrain::Occupied => c.occupied += 1,
                Terrain::Low => c.low += 1,
            }
        }
        c
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_get_and_counts() {
        let mut g = TerrainGrid::free(GridGeometry::new(2, 3, 0.1, [0.0, 0.0])).unwrap();
        assert!(g.set(Cell::new(0, 2), Terrain::Occupied));
        assert!(g.set(Cell::new(1, 0), Terrain::Low));
        assert!(!g.set(Cell::new(2, 0), Terrain::Low));
        assert_eq!(g.get(Cell::new(0, 2)), Some(Terrain::Occupied));
        assert_eq!(g.get(Cell::new(0, 3)), None);
        assert_eq!(g.terrain_at_ned(0.05, 0.05), Some(Terrain::Low));
        assert_eq!(
            g.counts(),
            TerrainCounts {
                free: 4,
                occupied: 1,
                low: 1
            }
        );
    }

    #[test]
    fn mismatched_cells_and_bad_placement_are_rejected() {
        let geo = GridGeometry::new(2, 2, 0.1, [0.0, 0.0]);
        assert!(matches!(
            TerrainGrid::new(geo, vec![Terrain::Free; 3]),
            Err(MapError::Size { .. })
        ));
        let g = TerrainGrid::free(geo).unwrap();
        assert!(matches!(
            g.clone().with_placement(0.0, [0.0, 0.0]),
            Err(MapError::BadResolution(_))
        ));
        assert!(matches!(
            g.with_placement(0.1, [f64::NAN, 0.0]),
            Err(MapError::BadOrigin(..))
        ));
    }

    #[test]
    fn load_dispatches_by_extension_and_reports_missing_files() {
        let e = TerrainGrid::load(Path::new("/nonexistent/x.png"), 0.1, [0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/x.png"), "{e}");
        let e = TerrainGrid::load(Path::new("/nonexistent/x.bmp"), 0.1, [0.0, 0.0]).unwrap_err();
        assert!(matches!(e, MapError::UnknownFormat { .. }));
    }
}
