//! Mission validation against the static terrain: `mission::MapQuery` over a [`TerrainGrid`]
//! with a circular hull (thesis sec. 2.1: radius 0.274 m). A stand-in until the planner's own
//! inflated cost map implements the trait; reachability is a flood fill over cells the hull fits
//! in, from the start pose.

use crate::world::{Cell, TerrainGrid};
use mission::{MapQuery, PointNed, QuayEdge, Reachability};
use std::collections::VecDeque;

/// The terrain, the hull radius and the cells reachable from the start.
#[derive(Debug, Clone)]
pub struct TerrainQuery<'a> {
    grid: &'a TerrainGrid,
    hull_radius_m: f64,
    reachable: Vec<bool>,
}

impl<'a> TerrainQuery<'a> {
    /// Queries over `grid` for a hull of `hull_radius_m` starting at `start`.
    #[must_use]
    pub fn new(grid: &'a TerrainGrid, hull_radius_m: f64, start: PointNed) -> Self {
        let mut q = Self {
            grid,
            hull_radius_m,
            reachable: vec![false; grid.geometry().len()],
        };
        q.flood(start);
        q
    }

    /// Distance [m] from `p` to the nearest blocked cell's edge (capped at `limit`).
    fn obstacle_distance(&self, p: PointNed, limit: f64) -> f64 {
        let g = self.grid.geometry();
        let res = g.resolution_m;
        let reach = (limit / res).ceil() as isize + 1;
        let Some(c) = g.cell_at_ned(p.north_m, p.east_m) else {
            return 0.0;
        };
        let mut best = limit;
        for dr in -reach..=reach {
            for dc in -reach..=reach {
                let Some(n) = g.offset(c, dr, dc) else {
                    continue;
                };
                if self.grid.get(n).is_some_and(|t| t.blocks_hull()) {
                    let [x, y] = g.cell_center_ned(n);
                    let d = ((x - p.north_m).hypot(y - p.east_m) - res * 0.5).max(0.0);
                    best = best.min(d);
                }
            }
        }
        best
    }

    fn fits(&self, c: Cell) -> bool {
        let [x, y] = self.grid.geometry().cell_center_ned(c);
        self.obstacle_distance(PointNed::new(x, y), self.hull_radius_m + 0.01) > self.hull_radius_m
    }

    fn flood(&mut self, start: PointNed) {
        let g = *self.grid.geometry();
        let Some(s) = g.cell_at_ned(start.north_m, start.east_m) else {
            return;
        };
        let mut queue = VecDeque::from([s]);
        while let Some(c) = queue.pop_front() {
            let Some(i) = g.index(c) else { continue };
            if self.reachable[i] || !self.fits(c) {
                continue;
            }
            self.reachable[i] = true;
            for (dr, dc) in [(-1, 0), (1, 0), (0, -1), (0, 1)] {
                if let Some(n) = g.offset(c, dr, dc) {
                    queue.push_back(n);
                }
            }
        }
    }
}

impl MapQuery for TerrainQuery<'_> {
    fn contains(&self, p: PointNed) -> bool {
        self.grid
            .geometry()
            .cell_at_ned(p.north_m, p.east_m)
            .is_some()
    }

    fn traversable(&self, p: PointNed) -> bool {
        self.contains(p)
            && self.obstacle_distance(p, self.hull_radius_m + 0.01) > self.hull_radius_m
    }

    fn hull_clearance_m(&self, p: PointNed, _heading_rad: f64) -> f64 {
        if !self.contains(p) {
            return -self.hull_radius_m;
        }
        self.obstacle_distance(p, 5.0) - self.hull_radius_m
    }

    fn reachability(&self, p: PointNed, berth: bool) -> Reachability {
        let g = self.grid.geometry();
        let Some(c) = g.cell_at_ned(p.north_m, p.east_m) else {
            return Reachability::Unreachable;
        };
        // A berth may lie in the inflation: reachable when a reachable cell is near it.
        let reach = if berth {
            (2.0 * self.hull_radius_m / g.resolution_m).ceil() as isize
        } else {
            0
        };
        for dr in -reach..=reach {
            for dc in -reach..=reach {
                if let Some(i) = g.offset(c, dr, dc).and_then(|n| g.index(n)) {
                    if self.reachable[i] {
                        return Reachability::Reachable;
                    }
                }
            }
        }
        Reachability::Unreachable
    }

    fn nearest_quay(&self, p: PointNed, max_distance_m: f64) -> Option<QuayEdge> {
        let g = self.grid.geometry();
        let c = g.cell_at_ned(p.north_m, p.east_m)?;
        let reach = (max_distance_m / g.resolution_m).ceil() as isize;
        let mut best: Option<(f64, [f64; 2])> = None;
        for dr in -reach..=reach {
            for dc in -reach..=reach {
                let Some(n) = g.offset(c, dr, dc) else {
                    continue;
                };
                if self.grid.get(n).is_some_and(|t| t.blocks_hull()) {
                    let [x, y] = g.cell_center_ned(n);
                    let d = (x - p.north_m).hypot(y - p.east_m);
                    if d <= max_distance_m && best.is_none_or(|(b, _)| d < b) {
                        best = Some((d, [x, y]));
                    }
                }
            }
        }
        best.map(|(_, [x, y])| QuayEdge {
            point: PointNed::new(x, y),
            normal_rad: (y - p.east_m).atan2(x - p.north_m),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn queries_on_a_small_basin() {
        // 10 × 10 cells of 0.1 m; a wall along the east column, an enclosed pocket in the west.
        let text = "\
.........#
.........#
.........#
.........#
.........#
.........#
.........#
.........#
.........#
.........#
";
        let grid = TerrainGrid::from_text(text, 0.1, [0.0, 0.0]).unwrap();
        let q = TerrainQuery::new(&grid, 0.2, PointNed::new(0.5, 0.4));
        assert!(q.contains(PointNed::new(0.5, 0.5)));
        assert!(!q.contains(PointNed::new(1.5, 0.5)));
        assert!(q.traversable(PointNed::new(0.5, 0.4)));
        assert!(
            !q.traversable(PointNed::new(0.5, 0.85)),
            "inside the inflation of the wall"
        );
        // Clearance at (0.45, 0.55), a cell centre row: wall edge at y = 0.9 → 0.35 m − 0.2 m hull = 0.15 m (± 1 mm).
        assert!((q.hull_clearance_m(PointNed::new(0.45, 0.55), 0.0) - 0.15).abs() < 1e-3);
        assert_eq!(
            q.reachability(PointNed::new(0.3, 0.3), false),
            Reachability::Reachable
        );
        let quay = q.nearest_quay(PointNed::new(0.55, 0.65), 1.0).unwrap();
        assert!(
            (quay.normal_rad - std::f64::consts::FRAC_PI_2).abs() < 0.3,
            "quay to the east"
        );
    }
}
