//! Frontier-based exploration (thesis ch. 6, Fig. 6.1b): frontiers are reachable free cells next
//! to unknown ones, clustered 8-connected; the next target is the cluster with the best trade of
//! path cost against size; a target the vessel makes no progress towards is blacklisted; when no
//! reachable frontier of the minimum size is left the vessel returns to its start.
//!
//! Pure core: [`Explorer::next`] takes the map, the cost map and the vessel pose and returns what
//! to do; the caller plans and drives (with [`crate::plan::Planner`]) and calls again.

use crate::frames::PoseNed;
use crate::map::{CellClass, CostMap, LidarState, OccupancyMap, Reachable};
use crate::plan::heap::{self, QuadHeap};
use crate::plan::PointNed;
use serde::{Deserialize, Serialize};

/// Exploration parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ExploreParams {
    /// Smallest frontier cluster worth visiting [cells].
    pub min_frontier_cells: usize,
    /// Path metres one frontier cell is worth in the score `path_m − size_gain_m · cells`.
    pub size_gain_m: f64,
    /// The vessel must come this much closer to its target [m] …
    pub progress_m: f64,
    /// … within this many calls of [`Explorer::next`], or the target is blacklisted.
    pub patience: u32,
    /// Targets within this distance of a blacklisted one are skipped [m].
    pub blacklist_radius_m: f64,
    /// Distance to the start at which the return counts as arrived [m].
    pub arrive_m: f64,
}

impl Default for ExploreParams {
    fn default() -> Self {
        Self {
            min_frontier_cells: 4,
            size_gain_m: 0.02,
            progress_m: 0.1,
            patience: 5,
            blacklist_radius_m: 0.3,
            arrive_m: 0.3,
        }
    }
}

/// What the vessel should do next.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Step {
    /// Go to this frontier point.
    Explore {
        /// The target (a reachable free cell next to unknown water).
        target: PointNed,
        /// Cells in its frontier cluster.
        frontier_cells: usize,
    },
    /// No frontier left: go back to the start.
    Return(PointNed),
    /// Back at the start: exploration finished.
    Done,
}

/// The exploration state (blacklist, progress, reusable buffers).
#[derive(Debug, Clone)]
pub struct Explorer {
    params: ExploreParams,
    start: PointNed,
    blacklist: Vec<PointNed>,
    current: Option<PointNed>,
    best_dist: f64,
    stalled: u32,
    reach: Reachable,
    dist: Vec<f64>,
    label: Vec<u32>,
    heap: QuadHeap,
    stack: Vec<usize>,
}

impl Explorer {
    /// Starts exploring from `start` (where the vessel returns to).
    #[must_use]
    pub fn new(params: ExploreParams, start: PointNed) -> Self {
        Self {
            params,
            start,
            blacklist: Vec::new(),
            current: None,
            best_dist: f64::INFINITY,
            stalled: 0,
            reach: Reachable::new(),
            dist: Vec::new(),
            label: Vec::new(),
            heap: QuadHeap::default(),
            stack: Vec::new(),
        }
    }

    /// Blacklisted targets so far.
    #[must_use]
    pub fn blacklist(&self) -> &[PointNed] {
        &self.blacklist
    }

    /// Decides the next step for a vessel at `pose` on `map` (with `cost` built from it).
    pub fn next(&mut self, map: &OccupancyMap, cost: &CostMap, pose: PoseNed) -> Step {
        let here = PointNed::new(pose.x_m, pose.y_m);
        self.track_progress(here);
        let Some(s) = cost.cell_at(pose.x_m, pose.y_m) else {
            return self.finish(here);
        };
        self.reach.fill(cost, s, false);
        self.distances(cost, s);
        let (rows, cols) = cost.size();
        let n = rows * cols;
        self.label.clear();
        self.label.resize(n, 0);
        let is_frontier = |i: usize, reach: &Reachable| -> bool {
            if !reach.contains(i) {
                return false;
            }
            let (r, c) = ((i / cols) as isize, (i % cols) as isize);
            [(-1, 0), (1, 0), (0, -1), (0, 1)].iter().any(|&(dr, dc)| {
                let (nr, nc) = (r + dr, c + dc);
                nr >= 0
                    && nc >= 0
                    && nr < rows as isize
                    && nc < cols as isize
                    && map.lidar(nr as usize * cols + nc as usize) == LidarState::Unknown
            })
        };
        let mut best: Option<(f64, PointNed, usize)> = None;
        let mut next_label = 0u32;
        for seed in 0..n {
            if self.label[seed] != 0 || !is_frontier(seed, &self.reach) {
                continue;
            }
            next_label += 1;
            // Flood the cluster, tracking its size and its nearest cell by path distance.
            self.stack.clear();
            self.stack.push(seed);
            self.label[seed] = next_label;
            let (mut size, mut near, mut near_d) = (0usize, seed, f64::INFINITY);
            while let Some(cur) = self.stack.pop() {
                size += 1;
                if self.dist[cur] < near_d {
                    near_d = self.dist[cur];
                    near = cur;
                }
                let (r, c) = ((cur / cols) as isize, (cur % cols) as isize);
                for dr in -1..=1 {
                    for dc in -1..=1 {
                        let (nr, nc) = (r + dr, c + dc);
                        if nr < 0 || nc < 0 || nr >= rows as isize || nc >= cols as isize {
                            continue;
                        }
                        let nb = nr as usize * cols + nc as usize;
                        if self.label[nb] == 0 && is_frontier(nb, &self.reach) {
                            self.label[nb] = next_label;
                            self.stack.push(nb);
                        }
                    }
                }
            }
            if size < self.params.min_frontier_cells || !near_d.is_finite() {
                continue;
            }
            let (x, y) = cost.centre(near);
            let target = PointNed::new(x, y);
            let r_bl = self.params.blacklist_radius_m;
            if self.blacklist.iter().any(|b| b.distance_m(target) < r_bl) {
                continue;
            }
            let score = near_d - self.params.size_gain_m * size as f64;
            if best.is_none_or(|(b, _, _)| score < b) {
                best = Some((score, target, size));
            }
        }
        match best {
            Some((_, target, size)) => {
                if self
                    .current
                    .is_none_or(|c| c.distance_m(target) > self.params.blacklist_radius_m)
                {
                    self.current = Some(target);
                    self.best_dist = here.distance_m(target);
                    self.stalled = 0;
                }
                Step::Explore {
                    target,
                    frontier_cells: size,
                }
            }
            None => self.finish(here),
        }
    }

    fn finish(&mut self, here: PointNed) -> Step {
        self.current = None;
        if here.distance_m(self.start) <= self.params.arrive_m {
            Step::Done
        } else {
            Step::Return(self.start)
        }
    }

    fn track_progress(&mut self, here: PointNed) {
        let Some(t) = self.current else { return };
        let d = here.distance_m(t);
        if d < self.best_dist - self.params.progress_m {
            self.best_dist = d;
            self.stalled = 0;
        } else {
            self.stalled += 1;
            if self.stalled >= self.params.patience {
                self.blacklist.push(t);
                self.current = None;
                self.stalled = 0;
            }
        }
    }

    /// Dijkstra path distance [m] from cell `s` over the reached cells (octile steps, no corner
    /// cutting), into `self.dist`.
    fn distances(&mut self, cost: &CostMap, s: usize) {
        let (rows, cols) = cost.size();
        let res = cost.geometry().resolution_m;
        self.dist.clear();
        self.dist.resize(rows * cols, f64::INFINITY);
        self.heap.clear();
        self.dist[s] = 0.0;
        self.heap.push(heap::key(0.0, 0.0, s as u32));
        let ok = |r: isize, c: isize, reach: &Reachable| {
            r >= 0
                && c >= 0
                && r < rows as isize
                && c < cols as isize
                && reach.contains(r as usize * cols + c as usize)
        };
        while let Some(k) = self.heap.pop() {
            let cur = heap::index(k) as usize;
            let d = f64::from_bits((k >> 64) as u64);
            if d > self.dist[cur] {
                continue;
            }
            let (r, c) = ((cur / cols) as isize, (cur % cols) as isize);
            for dr in -1..=1isize {
                for dc in -1..=1isize {
                    if (dr == 0 && dc == 0) || !ok(r + dr, c + dc, &self.reach) {
                        continue;
                    }
                    if dr != 0
                        && dc != 0
                        && !(ok(r + dr, c, &self.reach) && ok(r, c + dc, &self.reach))
                    {
                        continue;
                    }
                    let step = if dr != 0 && dc != 0 {
                        std::f64::consts::SQRT_2
                    } else {
                        1.0
                    } * res;
                    let nb = (r + dr) as usize * cols + (c + dc) as usize;
                    let nd = d + step;
                    if nd < self.dist[nb] {
                        self.dist[nb] = nd;
                        self.heap.push(heap::key(nd, 0.0, nb as u32));
                    }
                }
            }
        }
        // Cells of class Unknown never appear: `Reachable` was filled through free cells only.
        debug_assert!(cost.class(s) != CellClass::Obstacle || self.dist[s] == 0.0);
    }
}

#[cfg(test)]
mod tests;
