//! Tests of the grid planner on small cost maps.

use super::*;
use crate::frames::PoseNed;
use crate::map::{
    CellClass, CostMap, CostParams, GridGeometry, LidarState, MapParams, OccupancyMap,
};

const N: usize = 60;

fn geometry() -> GridGeometry {
    GridGeometry::new(N, N, 0.1, [0.0, 0.0])
}

/// A free 6 m × 6 m map with a wall along column 30 from row 10 to the bottom.
fn walled() -> OccupancyMap {
    let mut m = OccupancyMap::new(geometry(), MapParams::default()).unwrap();
    for i in 0..N * N {
        m.set_lidar(i, LidarState::Free);
    }
    for r in 10..N {
        m.set_lidar(r * N + 30, LidarState::Occupied);
    }
    m
}

/// Points along the path, 11 per segment (every 1 cm at the 0.1 m spacing), NED [m].
fn samples(path: &Path) -> impl Iterator<Item = (f64, f64)> + '_ {
    path.points.windows(2).flat_map(|w| {
        (0..=10).map(move |k| {
            let t = f64::from(k) / 10.0;
            (
                w[0].x_m + t * (w[1].x_m - w[0].x_m),
                w[0].y_m + t * (w[1].y_m - w[0].y_m),
            )
        })
    })
}

/// Samples the path every 1 cm and returns the smallest obstacle distance met [m].
fn min_clearance(cost: &CostMap, path: &Path) -> f64 {
    samples(path)
        .map(|(x, y)| cost.distance_m(cost.cell_at(x, y).unwrap()))
        .fold(f64::INFINITY, f64::min)
}

/// The same wall seen only by the ultrasonic sensors: the path keeps the proximity margin
/// beyond the inflation radius from every detection (`map::keep_out`).
#[test]
fn keeps_the_proximity_margin_from_a_wall_only_the_ultrasonic_sensors_saw() {
    let mut m = walled();
    let mut wall = Vec::new();
    for r in 10..N {
        m.set_lidar(r * N + 30, LidarState::Free);
        m.set_proximity(r * N + 30, true);
        wall.push(m.geometry().cell_center_ned(crate::world::Cell::new(r, 30)));
    }
    let params = CostParams::default();
    let cost = CostMap::from_map(&m, params);
    let path = Planner::new(PlannerParams::default())
        .plan(&cost, PoseNed::new(0.5, 1.0, 0.0), PointNed::new(0.5, 5.0))
        .unwrap();
    let min_m = samples(&path)
        .flat_map(|(x, y)| wall.iter().map(move |[wx, wy]| (x - wx).hypot(y - wy)))
        .fold(f64::INFINITY, f64::min);
    // Within the inflation radius plus the margin, less a cell's half-diagonal (the search
    // keeps cell centres out, the path runs between them) [m].
    let want_m = params.inflation_radius_m + params.proximity_margin_m - 0.5 * 0.1 * 2f64.sqrt();
    assert!(
        min_m >= want_m,
        "{min_m:.3} m from the wall's detections, want ≥ {want_m:.3} m"
    );
    assert!(
        params.proximity_margin_m >= 0.05,
        "the default margin is on"
    );
}

#[test]
fn plans_around_the_wall_outside_the_inflation() {
    let m = walled();
    let cost = CostMap::from_map(&m, CostParams::default());
    let mut p = Planner::new(PlannerParams::default());
    // From the south-west to the south-east: around the wall's north end (row 10, x ≈ 4.95 m).
    let from = PoseNed::new(0.5, 1.0, 0.0);
    let to = PointNed::new(0.5, 5.0);
    let path = p.plan(&cost, from, to).unwrap();
    assert_eq!(path.points[0], PointNed::new(0.5, 1.0));
    assert_eq!(*path.points.last().unwrap(), to);
    for w in path.points.windows(2) {
        assert!(
            w[0].distance_m(w[1]) <= 0.1 + 1e-9,
            "spacing ≤ 0.1 m (1e-9 m tolerance)"
        );
    }
    let clearance = min_clearance(&cost, &path);
    assert!(
        clearance >= cost.params().inflation_radius_m - 1e-9,
        "clearance {clearance} m"
    );
    // It must go north past the wall's end at x ≈ 5.0 m.
    assert!(path.points.iter().any(|q| q.x_m > 4.9));
    assert!(
        path.length_m > 9.0 && path.length_m < 14.0,
        "{}",
        path.length_m
    );
    assert!(!path.through_unknown);
}

#[test]
fn typed_errors() {
    let m = walled();
    let cost = CostMap::from_map(&m, CostParams::default());
    let mut p = Planner::new(PlannerParams::default());
    let pose = PoseNed::new(0.5, 1.0, 0.0);
    assert_eq!(
        p.plan(&cost, pose, PointNed::new(-1.0, 1.0)),
        Err(PlanError::GoalOutside(-1.0, 1.0))
    );
    assert_eq!(
        p.plan(&cost, PoseNed::new(7.0, 1.0, 0.0), PointNed::new(1.0, 1.0)),
        Err(PlanError::StartOutside(7.0, 1.0))
    );
    // Column 30 covers y ∈ [3.0, 3.1).
    assert!(matches!(
        p.plan(&cost, pose, PointNed::new(0.5, 3.05)),
        Err(PlanError::GoalInObstacle(..))
    ));
    assert!(matches!(
        p.plan(&cost, PoseNed::new(0.5, 3.05, 0.0), PointNed::new(0.5, 1.0)),
        Err(PlanError::StartInObstacle(..))
    ));
    assert_eq!(
        p.plan(&cost, pose, PointNed::new(f64::NAN, 1.0)),
        Err(PlanError::NonFinite)
    );
    // Close the gap at the top: unreachable.
    let mut m = walled();
    for r in 0..10 {
        m.set_lidar(r * N + 30, LidarState::Occupied);
    }
    let cost = CostMap::from_map(&m, CostParams::default());
    assert_eq!(
        p.plan(&cost, pose, PointNed::new(0.5, 5.0)),
        Err(PlanError::Unreachable)
    );
}

#[test]
fn unknown_water_for_unknown_goals_and_as_the_fallback_to_known_ones() {
    let mut m = walled();
    // Make the east half unknown except a known free strip at the bottom right.
    for r in 0..N {
        for c in 31..N {
            m.set_lidar(r * N + c, LidarState::Unknown);
        }
    }
    let cost = CostMap::from_map(&m, CostParams::default());
    let mut p = Planner::new(PlannerParams::default());
    let pose = PoseNed::new(0.5, 1.0, 0.0);
    let goal = PointNed::new(0.5, 5.0);
    assert_eq!(
        cost.class(cost.cell_at(goal.x_m, goal.y_m).unwrap()),
        CellClass::Unknown
    );
    let path = p.plan(&cost, pose, goal).unwrap();
    assert!(path.through_unknown);
    assert!(!path.unknown_fallback, "an unknown goal: not a fallback");
    // A known goal beyond unknown water is unreachable through known cells only ...
    m.set_lidar(cost.cell_at(goal.x_m, goal.y_m).unwrap(), LidarState::Free);
    let cost = CostMap::from_map(&m, CostParams::default());
    let mut known_only = Planner::new(PlannerParams {
        unknown_when_unreachable: false,
        ..PlannerParams::default()
    });
    assert_eq!(
        known_only.plan(&cost, pose, goal),
        Err(PlanError::Unreachable)
    );
    // ... so by default the planner goes through the unknown water and says so.
    let path = p.plan(&cost, pose, goal).unwrap();
    assert!(path.through_unknown && path.unknown_fallback);
    assert!(path
        .points
        .iter()
        .any(|q| cost.class(cost.cell_at(q.x_m, q.y_m).unwrap()) == CellClass::Unknown));
    assert!(crate::plan::still_clear(
        &m,
        &CostParams::default(),
        pose,
        &path
    ));
    // A goal walled in on every side stays unreachable.
    let g = cost.cell_at(goal.x_m, goal.y_m).unwrap();
    for d in [1, N - 1, N, N + 1] {
        m.set_lidar(g + d, LidarState::Occupied);
        m.set_lidar(g - d, LidarState::Occupied);
    }
    let cost = CostMap::from_map(&m, CostParams::default());
    assert!(p.plan(&cost, pose, goal).is_err());
}

#[test]
fn start_inside_the_inflation_can_leave_it() {
    let m = walled();
    let cost = CostMap::from_map(&m, CostParams::default());
    // 0.15 m west of the wall face: inside the 0.324 m inflation.
    let from = PoseNed::new(2.0, 2.85, 0.0);
    assert_eq!(
        cost.class(cost.cell_at(from.x_m, from.y_m).unwrap()),
        CellClass::Inflated
    );
    let mut p = Planner::new(PlannerParams::default());
    let path = p.plan(&cost, from, PointNed::new(2.0, 1.0)).unwrap();
    assert!((path.length_m - 1.85).abs() < 0.05, "{}", path.length_m);
}

#[test]
fn search_cost_is_optimal_for_the_weights() {
    // Unshortcut, unresampled: path cost equals the A* optimum; a brute-force Dijkstra on the
    // same weights gives the same value (tolerance 1e-9 m).
    let m = walled();
    let cost = CostMap::from_map(&m, CostParams::default());
    let mut p = Planner::new(PlannerParams {
        shortcut: false,
        ..PlannerParams::default()
    });
    let path = p
        .plan(&cost, PoseNed::new(0.5, 1.0, 0.0), PointNed::new(0.5, 5.0))
        .unwrap();
    let want = dijkstra(
        &cost,
        cost.cell_at(0.5, 1.0).unwrap(),
        cost.cell_at(0.5, 5.0).unwrap(),
    );
    assert!((path.cost - want).abs() < 1e-9, "{} vs {}", path.cost, want);
}

fn dijkstra(cost: &CostMap, s: usize, g: usize) -> f64 {
    let w = |i: usize| match cost.class(i) {
        CellClass::Free => cost.weight(i),
        _ => f64::INFINITY,
    };
    let mut d = vec![f64::INFINITY; N * N];
    let mut done = vec![false; N * N];
    d[s] = 0.0;
    while let Some(u) = (0..N * N)
        .filter(|&i| !done[i] && d[i].is_finite())
        .min_by(|&a, &b| d[a].total_cmp(&d[b]))
    {
        done[u] = true;
        let (r, c) = ((u / N) as isize, (u % N) as isize);
        for (dr, dc) in [
            (-1, -1),
            (-1, 0),
            (-1, 1),
            (0, -1),
            (0, 1),
            (1, -1),
            (1, 0),
            (1, 1),
        ] {
            let (nr, nc) = (r + dr, c + dc);
            if nr < 0 || nc < 0 || nr >= N as isize || nc >= N as isize {
                continue;
            }
            let v = nr as usize * N + nc as usize;
            if !w(v).is_finite() {
                continue;
            }
            if dr != 0
                && dc != 0
                && (!w((r + dr) as usize * N + c as usize).is_finite()
                    || !w(r as usize * N + (c + dc) as usize).is_finite())
            {
                continue;
            }
            let step = if dr != 0 && dc != 0 {
                std::f64::consts::SQRT_2
            } else {
                1.0
            };
            let nd = d[u] + step * 0.5 * (w(u) + w(v)) * 0.1;
            if nd < d[v] {
                d[v] = nd;
            }
        }
    }
    d[g]
}
