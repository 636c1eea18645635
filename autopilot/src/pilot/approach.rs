//! The staging pose of a dock, checked for hull clearance in the pilot's map.
//!
//! A berth lies close to a quay, inside the planner's inflation; the planner takes the boat to
//! a staging pose behind the berth (along the dock heading), and the final approach glides in
//! along that line. A fixed staging distance can put the staging pose next to something — a
//! moored boat beside the approach — where the hull does not fit (the demo's pier1-north: the
//! pose 1.2 m before the berth is 0.20 m from the boat moored west of it, less than the hull
//! radius). So the staging distance is chosen: the preferred one if it fits, else the nearest
//! shorter one, else the nearest longer one, where "fits" means the staging point keeps the
//! hull radius plus a staging margin from every obstacle cell of the map, and every point of the
//! line from it to the berth keeps the hull radius plus the dock margin (issue 4; or as much as
//! the berth itself has, when it lies nearer to the quay than that). Distances are
//! exact, from the point to the nearest edge of an obstacle cell (lidar or proximity layer).
//! Candidates are whole multiples of a step, so the staging pose — the planner's goal — changes
//! only when the map does.

use crate::frames::PoseNed;
use crate::map::OccupancyMap;

/// How the staging distance is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApproachParams {
    /// Hull radius [m].
    pub hull_radius_m: f64,
    /// Clearance beyond the hull every point of the final approach keeps [m].
    pub dock_margin_m: f64,
    /// Clearance beyond the hull the staging point keeps [m] (the boat turns and settles
    /// there).
    pub staging_margin_m: f64,
    /// Shortest staging distance tried [m].
    pub min_staging_m: f64,
    /// Longest staging distance tried [m].
    pub max_staging_m: f64,
    /// Step between the distances tried [m].
    pub step_m: f64,
}

impl Default for ApproachParams {
    fn default() -> Self {
        Self {
            hull_radius_m: crate::map::HULL_RADIUS_M,
            dock_margin_m: 0.05,
            staging_margin_m: 0.12,
            min_staging_m: 0.6,
            max_staging_m: 2.0,
            step_m: 0.1,
        }
    }
}

/// A chosen staging pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Staging {
    /// The staging pose (the berth's heading).
    pub pose: PoseNed,
    /// Its distance behind the berth [m].
    pub distance_m: f64,
    /// Whether it met the clearances (when no candidate does, the one with the most clearance
    /// is returned).
    pub clear: bool,
}

/// Distance from (x, y) to the nearest edge of an obstacle cell of `map` [m], `search_m` when
/// none is nearer than that; 0 inside one.
#[must_use]
pub fn hull_clearance_m(map: &OccupancyMap, x_m: f64, y_m: f64, search_m: f64) -> f64 {
    let g = map.geometry();
    let res = g.resolution_m;
    let (Some((i0, j0)), Some((i1, j1))) = (
        g.lattice_at_ned(x_m - search_m, y_m - search_m),
        g.lattice_at_ned(x_m + search_m, y_m + search_m),
    ) else {
        return 0.0;
    };
    let mut best = search_m;
    for i in i0..=i1 {
        let x0 = g.origin_ned[0] + i as f64 * res;
        let dx = (x_m.clamp(x0, x0 + res) - x_m).abs();
        if dx >= best {
            continue;
        }
        for j in j0..=j1 {
            let y0 = g.origin_ned[1] + j as f64 * res;
            let dy = (y_m.clamp(y0, y0 + res) - y_m).abs();
            let d = dx.hypot(dy);
            if d >= best {
                continue;
            }
            // Outside the map counts as blocked (the boat cannot leave it).
            let blocked = g
                .cell_of_lattice(i, j)
                .and_then(|c| g.index(c))
                .is_none_or(|k| map.is_obstacle(k));
            if blocked {
                best = d;
            }
        }
    }
    best
}

/// The pose `d` metres behind `berth` along its heading.
#[must_use]
pub fn behind(berth: PoseNed, d: f64) -> PoseNed {
    let (s, c) = berth.psi_rad.sin_cos();
    PoseNed::new(berth.x_m - d * c, berth.y_m - d * s, berth.psi_rad)
}

/// The staging pose for `berth` with `preferred_m` as the preferred distance (see the module
/// docs for the order of the candidates).
#[must_use]
pub fn choose_staging(
    map: &OccupancyMap,
    berth: PoseNed,
    preferred_m: f64,
    p: &ApproachParams,
) -> Staging {
    let step = p.step_m.max(0.01);
    let preferred = preferred_m.clamp(p.min_staging_m, p.max_staging_m.max(p.min_staging_m));
    let search0 = p.hull_radius_m + p.dock_margin_m.max(p.staging_margin_m) + 0.01;
    // The line need not keep more than the berth itself has: a berth lies close by design.
    let at_berth = hull_clearance_m(map, berth.x_m, berth.y_m, search0);
    let need_line = (p.hull_radius_m + p.dock_margin_m).min(at_berth - 1e-6);
    let need_staging = p.hull_radius_m + p.staging_margin_m;
    let search = search0;
    // Clearance at points every half step along the longest line, computed once.
    let sample = 0.5 * step;
    let n = (p.max_staging_m.max(preferred) / sample).ceil() as usize;
    let clear: Vec<f64> = (0..=n)
        .map(|k| {
            let q = behind(berth, k as f64 * sample);
            hull_clearance_m(map, q.x_m, q.y_m, search)
        })
        .collect();
    let at = |d: f64| {
        let k = ((d / sample).round() as usize).min(n);
        let q = behind(berth, d);
        let line = clear[..=k].iter().copied().fold(f64::INFINITY, f64::min);
        (hull_clearance_m(map, q.x_m, q.y_m, search), line)
    };
    let shorter = (0..)
        .map(|k| preferred - k as f64 * step)
        .take_while(|d| *d >= p.min_staging_m - 1e-9);
    let longer = (1..)
        .map(|k| preferred + k as f64 * step)
        .take_while(|d| *d <= p.max_staging_m + 1e-9);
    let mut best: Option<(f64, f64)> = None;
    for d in shorter.chain(longer) {
        let (cs, cl) = at(d);
        if cs >= need_staging && cl >= need_line {
            return Staging {
                pose: behind(berth, d),
                distance_m: d,
                clear: true,
            };
        }
        let score = (cs - need_staging).min(cl - need_line);
        if best.is_none_or(|(_, b)| score > b) {
            best = Some((d, score));
        }
    }
    let d = best.map_or(preferred, |(d, _)| d);
    Staging {
        pose: behind(berth, d),
        distance_m: d,
        clear: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{LidarState, MapParams};
    use crate::world::GridGeometry;

    fn map_with(cells: &[(f64, f64)]) -> OccupancyMap {
        let g = GridGeometry::new(100, 100, 0.1, [0.0, 0.0]);
        let mut m = OccupancyMap::new(g, MapParams::default()).unwrap();
        for &(x, y) in cells {
            let i = m.cell_at(x, y).unwrap();
            m.set_lidar(i, LidarState::Occupied);
        }
        m
    }

    #[test]
    fn clearance_is_the_distance_to_the_nearest_cell_edge() {
        // Obstacle cell [5.0, 5.1] × [5.0, 5.1]; the point 0.3 m south of its south edge.
        let m = map_with(&[(5.05, 5.05)]);
        let d = hull_clearance_m(&m, 4.7, 5.05, 1.0);
        assert!((d - 0.3).abs() < 1e-9, "{d} m, want 0.3 m within 1 nm");
        assert!(hull_clearance_m(&m, 5.05, 5.05, 1.0) < 1e-12, "inside: 0 m");
        assert!(
            (hull_clearance_m(&m, 2.0, 2.0, 0.5) - 0.5).abs() < 1e-12,
            "none near"
        );
    }

    #[test]
    fn free_water_keeps_the_preferred_distance() {
        let m = map_with(&[]);
        let berth = PoseNed::new(5.0, 5.0, std::f64::consts::FRAC_PI_2);
        let s = choose_staging(&m, berth, 1.2, &ApproachParams::default());
        assert!(s.clear);
        assert!((s.distance_m - 1.2).abs() < 1e-9, "{s:?}");
        // Heading east: the staging pose lies 1.2 m west (1 nm tolerance).
        assert!((s.pose.y_m - 3.8).abs() < 1e-9 && (s.pose.x_m - 5.0).abs() < 1e-9);
    }

    #[test]
    fn an_obstacle_beside_the_preferred_staging_shortens_the_approach() {
        // Berth (5, 5) heading east; a moored boat's cell 0.2 m beside the line at 1.2 m back.
        let m = map_with(&[(5.25, 3.75)]);
        let berth = PoseNed::new(5.0, 5.0, std::f64::consts::FRAC_PI_2);
        let p = ApproachParams::default();
        let s = choose_staging(&m, berth, 1.2, &p);
        assert!(s.clear, "{s:?}");
        // 1.0 and 0.9 m leave 0.28 and 0.36 m beside the cell; 0.8 m leaves 0.45 m.
        assert!((s.distance_m - 0.8).abs() < 1e-9, "{s:?}");
        let c = hull_clearance_m(&m, s.pose.x_m, s.pose.y_m, 2.0);
        assert!(c >= p.hull_radius_m + p.staging_margin_m, "{c} m");
    }

    #[test]
    fn a_blocked_line_falls_back_to_the_most_clearance() {
        // A cell on the line 0.4 m behind the berth blocks every distance.
        let m = map_with(&[(5.05, 4.6)]);
        let berth = PoseNed::new(5.05, 5.0, std::f64::consts::FRAC_PI_2);
        let s = choose_staging(&m, berth, 1.2, &ApproachParams::default());
        assert!(!s.clear, "{s:?}");
    }
}
