//! The setpoint on the path (Ueland's Path2SetPoint and Scan2SetPointDist, thesis sec. 5.2.1):
//! the point a look-ahead distance beyond the closest point of the path, the look-ahead
//! shrinking as the nearest obstacle in the latest scan comes closer. The LOS heading of
//! eq. 5.2 aims at this point.

use super::path::PointNed;
use crate::map::CostMap;
use crate::sensors::Scan;
use serde::{Deserialize, Serialize};

/// Look-ahead parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SetpointParams {
    /// Look-ahead in open water [m].
    pub lookahead_max_m: f64,
    /// Look-ahead with an obstacle at (or inside) `near_m` [m].
    pub lookahead_min_m: f64,
    /// Obstacle distance at or below which the look-ahead is at its minimum [m].
    pub near_m: f64,
    /// Obstacle distance at or above which the look-ahead is at its maximum [m].
    pub far_m: f64,
}

impl Default for SetpointParams {
    fn default() -> Self {
        Self {
            lookahead_max_m: 1.0,
            lookahead_min_m: 0.3,
            near_m: 0.5,
            far_m: 2.0,
        }
    }
}

impl SetpointParams {
    /// Look-ahead for a nearest obstacle at `nearest_m` (`None`: nothing seen), linear
    /// between `near_m` and `far_m` (Scan2SetPointDist).
    #[must_use]
    pub fn lookahead_m(&self, nearest_m: Option<f64>) -> f64 {
        let Some(d) = nearest_m.filter(|d| d.is_finite()) else {
            return self.lookahead_max_m;
        };
        let span = (self.far_m - self.near_m).max(1e-9);
        let t = ((d - self.near_m) / span).clamp(0.0, 1.0);
        self.lookahead_min_m + t * (self.lookahead_max_m - self.lookahead_min_m)
    }
}

/// Shortest valid return of a scan [m] (`None` when no beam returned).
#[must_use]
pub fn nearest_obstacle_m(scan: &Scan) -> Option<f64> {
    scan.beams
        .iter()
        .filter_map(|b| b.range_m)
        .filter(|r| r.is_finite() && *r >= scan.range_min_m && *r < scan.range_max_m)
        .min_by(f64::total_cmp)
}

/// Where to steer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Setpoint {
    /// The setpoint P_d (NED, m).
    pub point: PointNed,
    /// The closest point of the path to the vessel.
    pub closest: PointNed,
    /// Index of the path segment holding the closest point (pass back as `from_segment`).
    pub segment: usize,
    /// Distance from the vessel to the path [m].
    pub cross_track_m: f64,
    /// Path length left after the closest point [m].
    pub remaining_m: f64,
}

/// The setpoint on `path` for a vessel at `position`: the point `lookahead_m` along the path
/// beyond the closest point (the end point when the path is shorter). Segments before
/// `from_segment` are ignored, so a vessel does not jump back to an earlier pass of a path
/// that loops near itself. `None` for an empty path or non-finite input.
#[must_use]
pub fn setpoint(
    path: &[PointNed],
    position: PointNed,
    lookahead_m: f64,
    from_segment: usize,
) -> Option<Setpoint> {
    let first = *path.first()?;
    if !(position.is_finite() && lookahead_m.is_finite()) {
        return None;
    }
    if path.len() == 1 {
        return Some(Setpoint {
            point: first,
            closest: first,
            segment: 0,
            cross_track_m: position.distance_m(first),
            remaining_m: 0.0,
        });
    }
    let start = from_segment.min(path.len() - 2);
    let mut best = (f64::INFINITY, start, 0.0, first);
    for (i, w) in path.windows(2).enumerate().skip(start) {
        let (a, b) = (w[0], w[1]);
        let (dx, dy) = (b.x_m - a.x_m, b.y_m - a.y_m);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((position.x_m - a.x_m) * dx + (position.y_m - a.y_m) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let p = PointNed::new(a.x_m + t * dx, a.y_m + t * dy);
        let d = p.distance_m(position);
        if d < best.0 {
            best = (d, i, t, p);
        }
    }
    let (cross, seg, _, closest) = best;
    // Walk the look-ahead forward from the closest point.
    let mut left = lookahead_m.max(0.0);
    let mut from = closest;
    let mut point = *path.last()?;
    for &to in &path[seg + 1..] {
        let l = from.distance_m(to);
        if l >= left && l > 0.0 {
            let t = left / l;
            point = PointNed::new(
                from.x_m + t * (to.x_m - from.x_m),
                from.y_m + t * (to.y_m - from.y_m),
            );
            break;
        }
        left -= l;
        from = to;
    }
    let remaining_m =
        closest.distance_m(path[seg + 1]) + super::path::Path::polyline_length_m(&path[seg + 1..]);
    Some(Setpoint {
        point,
        closest,
        segment: seg,
        cross_track_m: cross,
        remaining_m,
    })
}

/// Shortest look-ahead [`clear_setpoint`] falls back to [m].
const MIN_LOOKAHEAD_M: f64 = 0.4;
/// How much nearer an obstacle than both its ends the line to the setpoint may pass [m]: the
/// cost map's distances are to cell centres, so a straight run beside a wall varies by up to
/// half a cell.
const CUT_TOLERANCE_M: f64 = 0.05;

/// The look-ahead point on `path` ([`setpoint`]), shortened (halved, down to
/// [`MIN_LOOKAHEAD_M`]) while the straight line to it passes nearer an obstacle than both the
/// boat and the setpoint are: the controller steers along that line, so a look-ahead round a
/// wall's end would cut its corner (the harbour breakwater's end was touched that way while
/// exploring). `None` for an empty path.
#[must_use]
pub fn clear_setpoint(
    cost: &CostMap,
    path: &[PointNed],
    here: PointNed,
    lookahead_m: f64,
) -> Option<PointNed> {
    let clearance = |p: PointNed| {
        cost.cell_at(p.x_m, p.y_m)
            .map_or(0.0, |i| cost.distance_m(i))
    };
    let step_m = 0.5 * cost.geometry().resolution_m;
    let mut lookahead = lookahead_m;
    loop {
        let target = setpoint(path, here, lookahead, 0)?.point;
        if lookahead <= MIN_LOOKAHEAD_M {
            return Some(target);
        }
        let ends = clearance(here).min(clearance(target));
        let length = here.distance_m(target);
        let samples = (length / step_m).ceil().clamp(1.0, 1000.0) as usize;
        let cuts = (1..samples).any(|k| {
            let t = k as f64 / samples as f64;
            let p = PointNed::new(
                here.x_m + t * (target.x_m - here.x_m),
                here.y_m + t * (target.y_m - here.y_m),
            );
            clearance(p) < ends - CUT_TOLERANCE_M
        });
        if !cuts {
            return Some(target);
        }
        lookahead = (lookahead * 0.5).max(MIN_LOOKAHEAD_M);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::Beam;
    use crate::time::Instant;

    fn l_path() -> Vec<PointNed> {
        vec![
            PointNed::new(0.0, 0.0),
            PointNed::new(2.0, 0.0),
            PointNed::new(2.0, 2.0),
        ]
    }

    #[test]
    fn lookahead_beyond_the_closest_point() {
        // Vessel 0.3 m east of the first leg at x = 1: closest (1, 0), 0.5 m ahead → (1.5, 0).
        let s = setpoint(&l_path(), PointNed::new(1.0, 0.3), 0.5, 0).unwrap();
        assert_eq!(s.closest, PointNed::new(1.0, 0.0));
        assert!(
            s.point.distance_m(PointNed::new(1.5, 0.0)) < 1e-12,
            "{:?}",
            s.point
        );
        assert!((s.cross_track_m - 0.3).abs() < 1e-12);
        assert!((s.remaining_m - 3.0).abs() < 1e-12);
        // Around the corner: 1.5 m ahead of (1, 0) is (2, 0.5).
        let s = setpoint(&l_path(), PointNed::new(1.0, 0.3), 1.5, 0).unwrap();
        assert!(
            s.point.distance_m(PointNed::new(2.0, 0.5)) < 1e-12,
            "{:?}",
            s.point
        );
        // Past the end: the end point.
        let s = setpoint(&l_path(), PointNed::new(2.1, 1.9), 1.0, 0).unwrap();
        assert_eq!(s.point, PointNed::new(2.0, 2.0));
        assert!(setpoint(&[], PointNed::new(0.0, 0.0), 1.0, 0).is_none());
    }

    #[test]
    fn lookahead_shrinks_near_obstacles() {
        let p = SetpointParams::default();
        assert_eq!(p.lookahead_m(None), 1.0);
        assert_eq!(p.lookahead_m(Some(5.0)), 1.0);
        assert_eq!(p.lookahead_m(Some(0.2)), 0.3);
        // Half-way between near (0.5) and far (2.0): 0.65 m; tolerance 1e-12 m.
        assert!((p.lookahead_m(Some(1.25)) - 0.65).abs() < 1e-12);
        let scan = Scan {
            stamp: Instant::ZERO,
            beams: vec![
                Beam {
                    angle_body_rad: 0.0,
                    range_m: Some(3.0),
                },
                Beam {
                    angle_body_rad: 1.0,
                    range_m: Some(0.9),
                },
                Beam {
                    angle_body_rad: 2.0,
                    range_m: None,
                },
                Beam {
                    angle_body_rad: 3.0,
                    range_m: Some(0.05),
                }, // below range_min: ignored
            ],
            range_min_m: 0.15,
            range_max_m: 6.0,
        };
        assert_eq!(nearest_obstacle_m(&scan), Some(0.9));
    }

    #[test]
    fn the_look_ahead_shortens_rather_than_cut_a_wall_s_corner() {
        use crate::map::{CostMap, CostParams, LidarState, MapParams, OccupancyMap};
        // 40 × 40 cells of 0.1 m, free, with a wall from (2.0, 2.0) m north to the top edge
        // (x ≥ 2.0 m, y 2.0-2.2 m); the path rounds its end 0.4 m off.
        let g = crate::world::GridGeometry::new(40, 40, 0.1, [0.0, 0.0]);
        let mut map = OccupancyMap::new(g, MapParams::default()).unwrap();
        for i in 0..g.len() {
            let c = g.cell_of_index(i).unwrap();
            let [x, y] = g.cell_center_ned(c);
            let wall = x >= 2.0 && (2.0..2.2).contains(&y);
            map.set_lidar(
                i,
                if wall {
                    LidarState::Occupied
                } else {
                    LidarState::Free
                },
            );
        }
        let mut cost = CostMap::new(g, CostParams::default());
        cost.rebuild(&map);
        let path = [
            PointNed::new(3.0, 1.6),
            PointNed::new(1.6, 1.6),
            PointNed::new(1.6, 2.6),
            PointNed::new(3.0, 2.6),
        ];
        let here = PointNed::new(2.0, 1.6);
        let near = |p: PointNed| cost.cell_at(p.x_m, p.y_m).map(|i| cost.distance_m(i));
        // The plain 1.2 m look-ahead lands past the corner; the line to it passes the wall's
        // end closer than the boat and that point are.
        let plain = setpoint(&path, here, 1.2, 0).unwrap().point;
        let chosen = clear_setpoint(&cost, &path, here, 1.2).unwrap();
        assert!(
            chosen.distance_m(here) < plain.distance_m(here),
            "{chosen:?} vs {plain:?}"
        );
        // Its line keeps at least the ends' clearance less the tolerance (sampled every 1 cm).
        let ends = near(here).unwrap().min(near(chosen).unwrap());
        for k in 1..100 {
            let t = f64::from(k) / 100.0;
            let p = PointNed::new(
                here.x_m + t * (chosen.x_m - here.x_m),
                here.y_m + t * (chosen.y_m - here.y_m),
            );
            assert!(near(p).unwrap() >= ends - CUT_TOLERANCE_M - 1e-9, "{p:?}");
        }
        // In open water the look-ahead is not shortened.
        let open = [PointNed::new(0.5, 0.5), PointNed::new(0.5, 1.9)];
        let here = PointNed::new(0.5, 0.5);
        assert_eq!(
            clear_setpoint(&cost, &open, here, 1.0),
            setpoint(&open, here, 1.0, 0).map(|s| s.point)
        );
    }
}
