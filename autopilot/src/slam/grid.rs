//! The log-odds occupancy grid a scan is matched against (Kohlbrecher et al. 2011, sec. IV.A).
//!
//! Cells are placed by a [`GridGeometry`] (the one cell ⇄ world conversion) and stored in its
//! row-major order. For the bilinear interpolation the grid is read as a lattice of samples at
//! the cell centres: sample (i, j) is the centre of lattice cell (i, j) of
//! [`GridGeometry::cell_of_lattice`], whose world position comes from
//! [`GridGeometry::cell_center_ned`]; nothing else converts.
//!
//! The value interpolated is the occupancy probability M = 1 − 1/(1 + e^l) of the log-odds l;
//! unknown cells and everything outside the grid read 0.5.

use crate::world::GridGeometry;

/// How one revolution changes the log-odds of the cells it sees.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LogOddsParams {
    /// Added to a cell a beam ends in (> 0; Hector's default p = 0.9 ⇒ 2.2).
    pub hit: f64,
    /// Added to a cell a beam passes through (< 0; Hector's default p = 0.4 ⇒ −0.405).
    pub miss: f64,
    /// Log-odds are clamped to ±this (> 0), so that a moved obstacle can be forgotten.
    pub clamp: f64,
}

impl Default for LogOddsParams {
    fn default() -> Self {
        Self {
            hit: (0.9f64 / 0.1).ln(),
            miss: (0.4f64 / 0.6).ln(),
            clamp: 8.0,
        }
    }
}

/// One resolution level of the map.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    geometry: GridGeometry,
    log_odds: Vec<f32>,
    /// Which update last touched the cell: 2·id (free) or 2·id + 1 (hit), so that one
    /// revolution changes a cell once and a hit wins over a pass.
    stamp: Vec<u32>,
    update_id: u32,
    /// World position of lattice sample (0, 0) [m].
    sample00_ned: [f64; 2],
}

impl OccupancyGrid {
    /// An all-unknown grid (log-odds 0 everywhere). The caller checks the geometry.
    #[must_use]
    pub fn unknown(geometry: GridGeometry) -> Self {
        let sw = crate::world::Cell::new(geometry.rows.saturating_sub(1), 0);
        Self {
            geometry,
            log_odds: vec![0.0; geometry.len()],
            stamp: vec![0; geometry.len()],
            update_id: 0,
            sample00_ned: geometry.cell_center_ned(sw),
        }
    }

    /// The placement of this level.
    #[must_use]
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// Log-odds of every cell in the geometry's row-major order.
    #[must_use]
    pub fn log_odds(&self) -> &[f32] {
        &self.log_odds
    }

    fn index_lattice(&self, i: i64, j: i64) -> Option<usize> {
        self.geometry
            .cell_of_lattice(i, j)
            .and_then(|c| self.geometry.index(c))
    }

    /// Occupancy probability of lattice sample (i, j); 0.5 outside the grid.
    fn probability_lattice(&self, i: i64, j: i64) -> f64 {
        self.index_lattice(i, j)
            .and_then(|k| self.log_odds.get(k))
            .map_or(0.5, |&l| 1.0 - 1.0 / (1.0 + f64::from(l).exp()))
    }

    /// Occupancy probability of the cell containing a world position (no interpolation);
    /// 0.5 outside the grid. Used by the correlative baseline.
    #[must_use]
    pub fn probability_at_ned(&self, x_ned_m: f64, y_ned_m: f64) -> f64 {
        match self.geometry.lattice_at_ned(x_ned_m, y_ned_m) {
            Some((i, j)) => self.probability_lattice(i, j),
            None => 0.5,
        }
    }

    /// Bilinearly interpolated occupancy M and its gradient [∂M/∂x, ∂M/∂y] [1/m] at a world
    /// position (Hector eq. 3-5); `None` for non-finite or absurdly distant input.
    #[must_use]
    pub fn interpolate(&self, x_ned_m: f64, y_ned_m: f64) -> Option<(f64, [f64; 2])> {
        self.interpolate_with(x_ned_m, y_ned_m, |p| p)
    }

    /// As [`Self::interpolate`], with every sample read as at least 0.5: free cells look like
    /// unknown ones, only surfaces stand out. What the scan matcher matches against: a wall's
    /// face has free water in front of it and unknown cells behind it, and read as they are, the
    /// free side's slope (from ≈ 0 up to the wall) is twice the unknown side's (from 0.5), so
    /// the endpoints, spread by range noise on both sides of the face, are pulled into the wall
    /// more than out of it and the match settles 1-4 cm into walls (2-4 cm at the harbour
    /// start's breakwater); read this way both sides pull alike.
    #[must_use]
    pub fn interpolate_occupied(&self, x_ned_m: f64, y_ned_m: f64) -> Option<(f64, [f64; 2])> {
        self.interpolate_with(x_ned_m, y_ned_m, |p| p.max(0.5))
    }

    fn interpolate_with(
        &self,
        x_ned_m: f64,
        y_ned_m: f64,
        read: impl Fn(f64) -> f64,
    ) -> Option<(f64, [f64; 2])> {
        let res = self.geometry.resolution_m;
        let u = (x_ned_m - self.sample00_ned[0]) / res;
        let v = (y_ned_m - self.sample00_ned[1]) / res;
        if !(u.abs() < 1e9 && v.abs() < 1e9) {
            return None;
        }
        let (u0, v0) = (u.floor(), v.floor());
        let (fu, fv) = (u - u0, v - v0);
        let (i, j) = (u0 as i64, v0 as i64);
        let m00 = read(self.probability_lattice(i, j));
        let m10 = read(self.probability_lattice(i + 1, j));
        let m01 = read(self.probability_lattice(i, j + 1));
        let m11 = read(self.probability_lattice(i + 1, j + 1));
        let m = (1.0 - fu) * ((1.0 - fv) * m00 + fv * m01) + fu * ((1.0 - fv) * m10 + fv * m11);
        let dm_du = (1.0 - fv) * (m10 - m00) + fv * (m11 - m01);
        let dm_dv = (1.0 - fu) * (m01 - m00) + fu * (m11 - m10);
        Some((m, [dm_du / res, dm_dv / res]))
    }

    /// Integrates one revolution: every endpoint's cell gets a hit, every cell on the straight
    /// line from `sensor_ned` to an endpoint (exclusive) a miss; each cell changes at most once.
    /// Non-finite points are skipped.
    pub fn integrate(
        &mut self,
        sensor_ned: [f64; 2],
        endpoints_ned: &[[f64; 2]],
        p: LogOddsParams,
    ) {
        self.update_id = self.update_id.wrapping_add(1);
        if self.update_id >= u32::MAX / 2 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.update_id = 1;
        }
        let (hit_tag, free_tag) = (2 * self.update_id + 1, 2 * self.update_id);
        let clamp = p.clamp as f32;
        for e in endpoints_ned {
            let Some((i, j)) = self.geometry.lattice_at_ned(e[0], e[1]) else {
                continue;
            };
            if let Some(k) = self.index_lattice(i, j) {
                if self.stamp[k] != hit_tag {
                    self.stamp[k] = hit_tag;
                    self.log_odds[k] = (self.log_odds[k] + p.hit as f32).clamp(-clamp, clamp);
                }
            }
        }
        let Some(start) = self.geometry.lattice_at_ned(sensor_ned[0], sensor_ned[1]) else {
            return;
        };
        let limit = (self.geometry.rows + self.geometry.cols) as i64;
        for e in endpoints_ned {
            let Some(end) = self.geometry.lattice_at_ned(e[0], e[1]) else {
                continue;
            };
            // Bresenham from start to end, excluding end.
            let (di, dj) = ((end.0 - start.0).abs(), -(end.1 - start.1).abs());
            if di > limit || -dj > limit {
                continue;
            }
            let (si, sj) = ((end.0 - start.0).signum(), (end.1 - start.1).signum());
            let (mut i, mut j, mut err) = (start.0, start.1, di + dj);
            while (i, j) != end {
                if let Some(k) = self.index_lattice(i, j) {
                    let s = self.stamp[k];
                    if s != hit_tag && s != free_tag {
                        self.stamp[k] = free_tag;
                        self.log_odds[k] = (self.log_odds[k] + p.miss as f32).clamp(-clamp, clamp);
                    }
                }
                let e2 = 2 * err;
                if e2 >= dj {
                    err += dj;
                    i += si;
                }
                if e2 <= di {
                    err += di;
                    j += sj;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Cell;

    #[test]
    fn hits_raise_and_passes_lower_the_occupancy() {
        let g = GridGeometry::new(20, 20, 0.1, [0.0, 0.0]);
        let mut grid = OccupancyGrid::unknown(g);
        // Sensor at (0.55, 0.55), one beam north to (1.55, 0.55).
        grid.integrate([0.55, 0.55], &[[1.55, 0.55]], LogOddsParams::default());
        let at = |x: f64, y: f64| grid.probability_at_ned(x, y);
        // p = 0.9 after one hit, 0.4 after one pass (1e-6).
        assert!((at(1.55, 0.55) - 0.9).abs() < 1e-6);
        assert!((at(1.05, 0.55) - 0.4).abs() < 1e-6);
        assert!((at(0.55, 0.55) - 0.4).abs() < 1e-6);
        assert!(
            (at(0.55, 1.55) - 0.5).abs() < 1e-12,
            "untouched cell is unknown"
        );
        assert!(
            (at(-5.0, 0.55) - 0.5).abs() < 1e-12,
            "outside reads unknown"
        );
        let k = g.index(g.cell_at_ned(1.55, 0.55).unwrap()).unwrap();
        assert!(grid.log_odds()[k] > 2.0);
        assert_eq!(g.cell_at_ned(1.55, 0.55), Some(Cell::new(4, 5)));
    }

    #[test]
    fn interpolation_hits_the_sample_at_a_cell_centre() {
        let g = GridGeometry::new(10, 10, 0.1, [1.0, -1.0]);
        let mut grid = OccupancyGrid::unknown(g);
        grid.integrate([1.55, -0.45], &[[1.55, -0.45]], LogOddsParams::default());
        let (m, _) = grid.interpolate(1.55, -0.45).unwrap();
        // At the centre the interpolation equals the cell's probability (1e-6: f32 log-odds).
        assert!((m - 0.9).abs() < 1e-6, "{m}");
        assert!(grid.interpolate(f64::NAN, 0.0).is_none());
        assert!(grid.interpolate_occupied(f64::NAN, 0.0).is_none());
        assert!(grid.interpolate(1e300, 0.0).is_none());
    }

    #[test]
    fn the_matcher_reads_free_cells_as_unknown() {
        let g = GridGeometry::new(20, 20, 0.1, [0.0, 0.0]);
        let mut grid = OccupancyGrid::unknown(g);
        // Sensor at (0.55, 0.55), one beam north to (1.55, 0.55): a hit with free cells before.
        grid.integrate([0.55, 0.55], &[[1.55, 0.55]], LogOddsParams::default());
        // At a free cell's centre: 0.4 as it is, 0.5 for the matcher, flat there (1e-6).
        let (m, _) = grid.interpolate(1.05, 0.55).unwrap();
        let (mo, [gx, gy]) = grid.interpolate_occupied(1.05, 0.55).unwrap();
        assert!(
            (m - 0.4).abs() < 1e-6 && (mo - 0.5).abs() < 1e-6,
            "{m} {mo}"
        );
        assert!(gx.abs() < 1e-9 && gy.abs() < 1e-9, "{gx} {gy}");
        // Halfway between the free cell in front of the hit and the hit, and halfway between
        // the hit and the unknown cell behind it: the same slope on both sides of the surface
        // for the matcher ((0.9 − 0.5) / 0.1 m = 4 /m, 1e-6), not as it is (5 /m in front).
        let (_, [front, _]) = grid.interpolate_occupied(1.50, 0.55).unwrap();
        let (_, [behind, _]) = grid.interpolate_occupied(1.60, 0.55).unwrap();
        assert!(
            (front - 4.0).abs() < 1e-4 && (behind + 4.0).abs() < 1e-4,
            "{front} {behind}"
        );
        let (_, [raw_front, _]) = grid.interpolate(1.50, 0.55).unwrap();
        assert!((raw_front - 5.0).abs() < 1e-4, "{raw_front}");
    }
}
