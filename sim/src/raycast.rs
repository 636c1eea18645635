//! Ray casting through the grid, exact against cell edges: the Amanatides–Woo traversal
//! ("A Fast Voxel Traversal Algorithm for Ray Tracing", 1987), plus the naive fixed-step
//! marcher it is benchmarked against.

use crate::world::World;
use autopilot::world::Terrain;

impl World {
    /// Distance [m] from (x, y) along the NED direction `bearing_rad` (clockwise from north) to
    /// the first cell for which `stops` is true, if it is within `max_range_m`. Exact: the
    /// distance to where the ray enters that cell. A ray starting inside a stopping cell
    /// returns 0.
    #[must_use]
    pub fn cast_ray(
        &self,
        x_ned_m: f64,
        y_ned_m: f64,
        bearing_rad: f64,
        max_range_m: f64,
        stops: impl Fn(Terrain) -> bool,
    ) -> Option<f64> {
        let g = self.grid().geometry();
        let res = g.resolution_m;
        let (dy, dx) = bearing_rad.sin_cos();
        let (mut i, mut j) = g.lattice_at_ned(x_ned_m, y_ned_m)?;
        let (rows, cols) = (g.rows as i64, g.cols as i64);
        // Position in cell units relative to the south-west corner.
        let fx = (x_ned_m - g.origin_ned[0]) / res;
        let fy = (y_ned_m - g.origin_ned[1]) / res;
        let step_i: i64 = if dx > 0.0 { 1 } else { -1 };
        let step_j: i64 = if dy > 0.0 { 1 } else { -1 };
        // Distance along the ray to the first i / j boundary, and between boundaries [m].
        let first = |f: f64, cell: i64, d: f64, step: i64| {
            if d == 0.0 {
                f64::INFINITY
            } else {
                let boundary = if step > 0 {
                    cell as f64 + 1.0
                } else {
                    cell as f64
                };
                ((boundary - f) * res / d).max(0.0)
            }
        };
        let mut t_max_i = first(fx, i, dx, step_i);
        let mut t_max_j = first(fy, j, dy, step_j);
        let t_delta_i = if dx == 0.0 {
            f64::INFINITY
        } else {
            res / dx.abs()
        };
        let t_delta_j = if dy == 0.0 {
            f64::INFINITY
        } else {
            res / dy.abs()
        };
        let mut t = 0.0;
        loop {
            if stops(self.terrain_lattice(i, j)) {
                return Some(t);
            }
            // Leaving the grid: nothing further can stop the ray (the grid is convex).
            let outside = |i: i64, j: i64| i < 0 || j < 0 || i >= rows || j >= cols;
            if t_max_i < t_max_j {
                t = t_max_i;
                t_max_i += t_delta_i;
                i += step_i;
            } else {
                t = t_max_j;
                t_max_j += t_delta_j;
                j += step_j;
            }
            if t > max_range_m {
                return None;
            }
            if outside(i, j) && moving_away(i, j, step_i, step_j, rows, cols) {
                return None;
            }
        }
    }

    /// The naive baseline: march along the ray in fixed steps of `step_m` and report the first
    /// sample inside a stopping cell (error up to one step). Only for benchmarks and tests.
    #[must_use]
    pub fn march_ray(
        &self,
        x_ned_m: f64,
        y_ned_m: f64,
        bearing_rad: f64,
        max_range_m: f64,
        step_m: f64,
        stops: impl Fn(Terrain) -> bool,
    ) -> Option<f64> {
        let g = self.grid().geometry();
        let (dy, dx) = bearing_rad.sin_cos();
        let n = (max_range_m / step_m).ceil() as u64;
        (0..=n).map(|k| k as f64 * step_m).find(|t| {
            g.lattice_at_ned(x_ned_m + dx * t, y_ned_m + dy * t)
                .is_some_and(|(i, j)| stops(self.terrain_lattice(i, j)))
        })
    }
}

/// True when lattice (i, j) is outside the grid and the ray's steps only lead further out.
fn moving_away(i: i64, j: i64, step_i: i64, step_j: i64, rows: i64, cols: i64) -> bool {
    (i < 0 && step_i < 0)
        || (i >= rows && step_i > 0)
        || (j < 0 && step_j < 0)
        || (j >= cols && step_j > 0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::world::TerrainGrid;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn world(text: &str) -> World {
        World::new(TerrainGrid::from_text(text, 0.1, [0.0, 0.0]).unwrap())
    }

    #[test]
    fn hits_wall_at_exact_distance_in_all_axis_directions() {
        // 5×5 with a ring wall; interior free: the free cells span [0.1, 0.4] in x and y.
        let w = world("#####\n#...#\n#...#\n#...#\n#####\n");
        let lidar = Terrain::seen_by_lidar;
        // From (0.23, 0.31): north wall at x = 0.4, south at 0.1, east at y = 0.4, west 0.1.
        let cases = [
            (0.0, 0.17),
            (PI, 0.13),
            (FRAC_PI_2, 0.09),
            (-FRAC_PI_2, 0.21),
        ];
        for (bearing, want) in cases {
            let got = w.cast_ray(0.23, 0.31, bearing, 6.0, lidar).unwrap();
            assert!(
                (got - want).abs() < 1e-9,
                "bearing {bearing}: {got} vs {want} m"
            );
        }
    }

    #[test]
    fn diagonal_ray_matches_analytic_and_marcher() {
        let w = world("#####\n#...#\n#...#\n#...#\n#####\n");
        // 45° from (0.15, 0.15) hits the corner region; the north wall x = 0.4 and east wall
        // y = 0.4 are both 0.25 away per axis ⇒ 0.25·√2.
        let got = w
            .cast_ray(0.15, 0.15, PI / 4.0, 6.0, Terrain::seen_by_lidar)
            .unwrap();
        assert!((got - 0.25 * 2f64.sqrt()).abs() < 1e-9, "{got}");
        let marched = w
            .march_ray(0.15, 0.15, PI / 4.0, 6.0, 0.001, Terrain::seen_by_lidar)
            .unwrap();
        assert!((marched - got).abs() <= 0.001 + 1e-9, "{marched} vs {got}");
    }

    #[test]
    fn misses_beyond_range_and_outside_grid() {
        let w = world("....\n....\n...#\n");
        assert_eq!(
            w.cast_ray(0.05, 0.05, PI, 6.0, Terrain::seen_by_lidar),
            None
        );
        assert_eq!(
            w.cast_ray(0.15, 0.05, FRAC_PI_2, 0.2, Terrain::seen_by_lidar),
            None
        );
        // The only wall is row 2 (x ∈ [0, 0.1]), col 3 (y ∈ [0.3, 0.4]): a ray east along
        // x = 0.15 passes north of it.
        let hit = w.cast_ray(0.15, 0.05, FRAC_PI_2, 6.0, Terrain::seen_by_lidar);
        assert_eq!(hit, None);
        let hit = w
            .cast_ray(0.05, 0.05, FRAC_PI_2, 6.0, Terrain::seen_by_lidar)
            .unwrap();
        assert!((hit - 0.25).abs() < 1e-9, "{hit}");
        // Starting outside the grid and pointing in still works.
        let hit = w
            .cast_ray(0.05, -1.0, FRAC_PI_2, 6.0, Terrain::seen_by_lidar)
            .unwrap();
        assert!((hit - 1.3).abs() < 1e-9, "{hit}");
    }
}
