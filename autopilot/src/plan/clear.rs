//! Whether a planned path is still traversable, checked on the occupancy map itself (no cost
//! map rebuild): the replanning policy asks this after every map change and replans at once
//! only when the answer is no (see `pilot::navigation::ReplanPolicy`).
//!
//! The rules are the grid planner's ([`super::Planner::plan`]) for each cell the path ahead
//! crosses: an obstacle blocks; a cell whose centre is nearer than the inflation radius to an
//! obstacle centre blocks unless it is at least the path's allowed clearance away (a berth
//! inside the inflation); an unknown cell blocks unless the path was planned into unknown water
//! and its goal is still unknown. The vessel's own cell is always allowed. Distances are
//! between cell centres, as the cost map's distance transform measures them.

use super::path::{Path, PointNed};
use crate::frames::PoseNed;
use crate::map::{CostParams, LidarState, OccupancyMap};

/// Whether `path`, from its point nearest to the vessel at `from` to its end, still crosses only
/// cells the planner would traverse on `map` with the cost map's inflation radius and
/// proximity margin (`params`).
#[must_use]
pub fn still_clear(map: &OccupancyMap, params: &CostParams, from: PoseNed, path: &Path) -> bool {
    let here = PointNed::new(from.x_m, from.y_m);
    let (Some((first, _)), Some(&goal)) = (path.nearest(here), path.points.last()) else {
        return false;
    };
    let Some(goal_cell) = map.cell_at(goal.x_m, goal.y_m) else {
        return false;
    };
    let start_cell = map.cell_at(from.x_m, from.y_m);
    let res = map.geometry().resolution_m;
    let r_cells = params.inflation_radius_m / res;
    let margin_cells = params.proximity_margin_m.max(0.0) / res;
    let r2 = r_cells * r_cells - 1e-9;
    // A detection up to the margin farther than the radius still counts.
    let reach = (r_cells + margin_cells).max(0.0).ceil() as isize;
    let (rows, cols) = map.size();
    // Squared effective centre distance [cells²] to the nearest obstacle within the inflation
    // radius (a detection counted `margin_cells` nearer, as the cost map counts it).
    let nearest_d2 = |idx: usize| -> Option<f64> {
        let (r, c) = ((idx / cols) as isize, (idx % cols) as isize);
        let mut best: Option<f64> = None;
        for dr in -reach..=reach {
            for dc in -reach..=reach {
                let d2 = (dr * dr + dc * dc) as f64;
                // A detection's distance, the smallest this neighbour can give: skip it
                // before reading the map when even that cannot count (the test is monotone).
                let nearer = if margin_cells > 0.0 {
                    let d = (d2.sqrt() - margin_cells).max(0.0);
                    d * d
                } else {
                    d2
                };
                let out = |x: f64| (x >= r2 && x > 0.0) || best.is_some_and(|b| b <= x);
                let (nr, nc) = (r + dr, c + dc);
                if out(nearer) || nr < 0 || nc < 0 || nr >= rows as isize || nc >= cols as isize {
                    continue;
                }
                let n = nr as usize * cols + nc as usize;
                // The cost map's arithmetic exactly (a detection wins over a lidar hit).
                let d2 = if margin_cells > 0.0 && map.unexplained_detection(n) {
                    nearer
                } else if map.is_obstacle(n) {
                    d2
                } else {
                    continue;
                };
                if !out(d2) {
                    best = Some(d2);
                }
            }
        }
        best
    };
    let unknown = |idx: usize| map.lidar(idx) == LidarState::Unknown && !map.proximity(idx);
    // The planner allows unknown cells when its goal is of the unknown class (outside the
    // inflation), or as its fallback to a known goal known water did not reach.
    let allow_unknown = path.through_unknown
        && (path.unknown_fallback || (unknown(goal_cell) && nearest_d2(goal_cell).is_none()));
    path.points[first..].iter().all(|p| {
        let Some(idx) = map.cell_at(p.x_m, p.y_m) else {
            return false;
        };
        if Some(idx) == start_cell {
            return true;
        }
        match nearest_d2(idx) {
            Some(_) if map.is_obstacle(idx) => false,
            Some(d2) => d2.sqrt() * res >= path.allowed_clearance_m,
            None => allow_unknown || !unknown(idx),
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{CellClass, CostMap, CostParams, MapParams};
    use crate::plan::resample;
    use crate::world::GridGeometry;
    use rand::{Rng, SeedableRng};

    /// The planner's rules read off a freshly built cost map (the oracle).
    fn clear_on_cost_map(cost: &CostMap, from: PoseNed, path: &Path) -> bool {
        let here = PointNed::new(from.x_m, from.y_m);
        let (Some((first, _)), Some(goal)) = (path.nearest(here), path.points.last()) else {
            return false;
        };
        let Some(g) = cost.cell_at(goal.x_m, goal.y_m) else {
            return false;
        };
        let allow_unknown =
            path.through_unknown && (path.unknown_fallback || cost.class(g) == CellClass::Unknown);
        let start = cost.cell_at(from.x_m, from.y_m);
        path.points[first..].iter().all(|p| {
            let Some(i) = cost.cell_at(p.x_m, p.y_m) else {
                return false;
            };
            Some(i) == start
                || match cost.class(i) {
                    CellClass::Obstacle => false,
                    CellClass::Inflated => cost.distance_m(i) >= path.allowed_clearance_m,
                    CellClass::Unknown => allow_unknown,
                    CellClass::Free => true,
                }
        })
    }

    #[test]
    fn agrees_with_the_cost_map_on_random_maps_and_paths() {
        for margin_m in [0.0, 0.15, 0.23] {
            agrees_on_random_maps(CostParams {
                proximity_margin_m: margin_m,
                ..CostParams::default()
            });
        }
    }

    fn agrees_on_random_maps(params: CostParams) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let g = GridGeometry::new(40, 40, 0.1, [0.0, 0.0]);
        let (mut blocked, mut clear) = (0, 0);
        for _ in 0..300 {
            let mut map = OccupancyMap::new(g, MapParams::default()).unwrap();
            for i in 0..40 * 40 {
                let state = match rng.random_range(0..1000) {
                    0..=2 => LidarState::Occupied,
                    3..=12 => LidarState::Unknown,
                    _ => LidarState::Free,
                };
                map.set_lidar(i, state);
                // Ultrasonic detections (on any lidar state), with their wider keep-out.
                map.set_proximity(i, rng.random_range(0..1000) < 2);
            }
            let cost = CostMap::from_map(&map, params);
            let pts: Vec<PointNed> = (0..3)
                .map(|_| PointNed::new(rng.random_range(0.0..4.0), rng.random_range(0.0..4.0)))
                .collect();
            let mut points = Vec::new();
            resample(&pts, 0.1, &mut points);
            let path = Path {
                points,
                through_unknown: rng.random_bool(0.5),
                unknown_fallback: rng.random_bool(0.3),
                allowed_clearance_m: rng.random_range(0.0..0.4),
                ..Path::default()
            };
            let from = PoseNed::new(pts[0].x_m, pts[0].y_m, 0.0);
            let want = clear_on_cost_map(&cost, from, &path);
            assert_eq!(still_clear(&map, &params, from, &path), want, "{path:?}");
            if want {
                clear += 1;
            } else {
                blocked += 1;
            }
        }
        // Both answers occur (the test would be empty otherwise).
        assert!(
            blocked > 20 && clear > 20,
            "{blocked} blocked, {clear} clear"
        );
    }
}
