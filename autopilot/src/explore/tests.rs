//! Perfect-sensor exploration of the bundled `basin`: the vessel is moved kinematically along
//! each planned path and scans with a perfect 360-beam lidar written here (the `sim` crate's lidar
//! depends on this crate, so it cannot be used).

use super::*;
use crate::map::{CostParams, MapParams};
use crate::plan::{Planner, PlannerParams};
use crate::sensors::{Beam, Scan};
use crate::time::Instant;
use crate::world::{bundled, TerrainGrid};

/// 360 beams, 6 m range, marching at a quarter cell until a lidar-visible cell.
fn perfect_scan(grid: &TerrainGrid, pose: PoseNed) -> Scan {
    let res = grid.geometry().resolution_m;
    let max = 6.0;
    let beams = (0..360)
        .map(|k| {
            let a = f64::from(k).to_radians();
            let (s, c) = (pose.psi_rad + a).sin_cos();
            let mut d = 0.0;
            let mut hit = None;
            while d < max {
                if grid
                    .terrain_at_ned(pose.x_m + c * d, pose.y_m + s * d)
                    .is_none_or(|t| t.seen_by_lidar())
                {
                    hit = Some(d);
                    break;
                }
                d += 0.25 * res;
            }
            Beam {
                angle_body_rad: a,
                range_m: hit,
            }
        })
        .collect();
    Scan {
        stamp: Instant::ZERO,
        beams,
        range_min_m: 0.15,
        range_max_m: max,
    }
}

#[test]
fn basin_is_explored_and_the_vessel_returns() {
    let b = bundled("basin").unwrap();
    let grid = b.grid;
    let start = b.info.start;
    let mut map = OccupancyMap::new(*grid.geometry(), MapParams::default()).unwrap();
    let mut cost = CostMap::new(*grid.geometry(), CostParams::default());
    let mut planner = Planner::new(PlannerParams {
        spacing_m: 0.1,
        ..PlannerParams::default()
    });
    let start_pt = PointNed::new(start.x_m, start.y_m);
    let mut explorer = Explorer::new(ExploreParams::default(), start_pt);
    let mut pose = start;
    let mut done = false;
    let mut plan_failures = 0;
    for _ in 0..400 {
        map.update_scan(pose, &perfect_scan(&grid, pose));
        cost.rebuild(&map);
        let goal = match explorer.next(&map, &cost, pose) {
            Step::Done => {
                done = true;
                break;
            }
            Step::Explore { target, .. } => target,
            Step::Return(p) => p,
        };
        match planner.plan(&cost, pose, goal) {
            Ok(path) => {
                // Drive along the path, scanning every 0.5 m, stop after 3 m to replan on the
                // fresher map (as the daemon replans on map change).
                let mut travelled = 0.0;
                for w in path.points.windows(2) {
                    let psi = (w[1].y_m - w[0].y_m).atan2(w[1].x_m - w[0].x_m);
                    pose = PoseNed::new(w[1].x_m, w[1].y_m, psi);
                    travelled += w[0].distance_m(w[1]);
                    if (travelled / 0.5).fract() < 0.1 / 0.5 {
                        map.update_scan(pose, &perfect_scan(&grid, pose));
                    }
                    if travelled > 3.0 {
                        break;
                    }
                }
            }
            Err(_) => plan_failures += 1, // counted; the explorer blacklists a stuck target
        }
    }
    assert!(
        done,
        "exploration did not finish ({plan_failures} plan failures)"
    );
    assert!(
        pose.distance_m(start) <= 0.3 + 1e-9,
        "back at the start: {pose:?}"
    );
    // Coverage: the water the hull can reach in the true map (outside the inflation), seen free.
    let truth_map = OccupancyMap::from_terrain(&grid, MapParams::default()).unwrap();
    let truth = CostMap::from_map(&truth_map, CostParams::default());
    let mut reach = Reachable::new();
    let s = truth.cell_at(start.x_m, start.y_m).unwrap();
    let n = reach.fill(&truth, s, false);
    let seen = (0..truth.size().0 * truth.size().1)
        .filter(|&i| reach.contains(i) && map.lidar(i) == LidarState::Free)
        .count();
    let coverage = seen as f64 / n as f64;
    assert!(
        coverage >= 0.95,
        "coverage {coverage:.3} of {n} reachable cells"
    );
}
