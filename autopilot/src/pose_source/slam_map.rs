//! The SLAM map's placement and cell size for a chart: the chart's extent grown by
//! [`MAP_MARGIN_M`], with cells of [`SLAM_RESOLUTION_M`] on the finest level. The daemon and the
//! simulator's lock-step runner set SLAM up the same way.

use crate::world::GridGeometry;

/// Cell size of the SLAM map's finest level [m]. Not 5 cm: the simulated worlds' walls lie on a
/// 5 cm (basin) or 10 cm lattice, and a SLAM grid on the same lattice reads every wall face half
/// a cell off the same way (with an ideal lidar, SLAM along a basin exploration settles 25 mm off
/// in x and y); 4 cm cells meet that lattice only every 20 cm, as a real basin's walls meet no
/// lattice at all. Basin exploration, ATE RMSE: 18-57 mm at 5 cm (seeds 1-5), 22-30 mm at 4 cm
/// (seeds 1-10).
pub const SLAM_RESOLUTION_M: f64 = 0.04;
/// The SLAM map reaches this far beyond the world's extent on every side [m].
pub const MAP_MARGIN_M: f64 = 1.0;

/// The SLAM map geometry for a world: its extent grown by [`MAP_MARGIN_M`], with cells of
/// `resolution_m` (finest level).
#[must_use]
pub fn map_geometry(world: &GridGeometry, resolution_m: f64) -> GridGeometry {
    let [x0, x1, y0, y1] = world.extent_ned();
    let cells = |a: f64, b: f64| {
        let n = ((b - a + 2.0 * MAP_MARGIN_M) / resolution_m).ceil();
        // Non-finite or absurd sizes give an empty geometry, which Slam::new refuses.
        if n.is_finite() && n > 0.0 && n < 1e9 {
            n as usize
        } else {
            0
        }
    };
    GridGeometry::new(
        cells(x0, x1),
        cells(y0, y1),
        resolution_m,
        [x0 - MAP_MARGIN_M, y0 - MAP_MARGIN_M],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_covers_the_world_with_its_margin() {
        let w = GridGeometry::new(264, 133, 0.05, [-0.1, -0.1]);
        let g = map_geometry(&w, SLAM_RESOLUTION_M);
        let [a0, a1, b0, b1] = w.extent_ned();
        let [c0, c1, d0, d1] = g.extent_ned();
        // The margin on each side, to within one SLAM cell (rounding up) [m].
        assert!((a0 - c0 - MAP_MARGIN_M).abs() < 1e-9 && (b0 - d0 - MAP_MARGIN_M).abs() < 1e-9);
        assert!(c1 - a1 >= MAP_MARGIN_M - 1e-9 && c1 - a1 < MAP_MARGIN_M + SLAM_RESOLUTION_M);
        assert!(d1 - b1 >= MAP_MARGIN_M - 1e-9 && d1 - b1 < MAP_MARGIN_M + SLAM_RESOLUTION_M);
    }

    #[test]
    fn absurd_sizes_give_an_empty_geometry() {
        let w = GridGeometry::new(10, 10, 0.1, [0.0, 0.0]);
        assert!(map_geometry(&w, 0.0).is_empty());
        assert!(map_geometry(&w, f64::NAN).is_empty());
    }
}
