//! Frontier choice for exploration: free cells next to unknown ones, clustered, reachable from
//! the vessel; the nearest cluster of a minimum size wins; goals that made no progress are
//! blacklisted. (Stands in for `crate::explore` of issue 3 until it lands.)

use crate::frames::PoseNed;
use crate::map::{CellClass, CostMap, LidarState, OccupancyMap, Reachable};
use crate::plan::PointNed;

/// Smallest frontier cluster worth visiting [cells].
pub const MIN_CLUSTER_CELLS: usize = 6;
/// Frontier goals nearer than this to the vessel are skipped [m] (already being seen).
const MIN_GOAL_DISTANCE_M: f64 = 0.8;
/// A blacklisted goal blocks frontier cells within this radius [m].
const BLACKLIST_RADIUS_M: f64 = 1.0;

/// Frontier search state (reusable buffers, blacklist).
#[derive(Debug, Clone, Default)]
pub struct Frontiers {
    reach: Reachable,
    is_frontier: Vec<bool>,
    seen: Vec<bool>,
    stack: Vec<usize>,
    blacklist: Vec<PointNed>,
}

impl Frontiers {
    /// Never pick frontier cells near `p` again.
    pub fn blacklist(&mut self, p: PointNed) {
        self.blacklist.push(p);
    }

    /// The next frontier goal, or `None` when exploration is finished.
    pub fn next_goal(
        &mut self,
        map: &OccupancyMap,
        cost: &CostMap,
        pose: PoseNed,
    ) -> Option<PointNed> {
        let start = cost.cell_at(pose.x_m, pose.y_m)?;
        self.reach.fill(cost, start, false);
        let (rows, cols) = cost.size();
        let n = rows * cols;
        self.is_frontier.clear();
        self.is_frontier.resize(n, false);
        let unknown = |i: usize| map.lidar(i) == LidarState::Unknown && !map.proximity(i);
        for i in 0..n {
            if !self.reach.contains(i) || cost.class(i) != CellClass::Free {
                continue;
            }
            let (r, c) = (i / cols, i % cols);
            let nb = [
                (r > 0).then(|| i - cols),
                (r + 1 < rows).then(|| i + cols),
                (c > 0).then(|| i - 1),
                (c + 1 < cols).then(|| i + 1),
            ];
            if nb.iter().flatten().any(|&j| unknown(j)) {
                let (x, y) = cost.centre(i);
                let p = PointNed::new(x, y);
                if !self
                    .blacklist
                    .iter()
                    .any(|b| b.distance_m(p) < BLACKLIST_RADIUS_M)
                {
                    self.is_frontier[i] = true;
                }
            }
        }
        // Cluster (8-connected) and keep, per cluster of the minimum size, its cell nearest to
        // the vessel; pick the nearest of those.
        self.seen.clear();
        self.seen.resize(n, false);
        let here = PointNed::new(pose.x_m, pose.y_m);
        let mut best: Option<(f64, PointNed)> = None;
        for s in 0..n {
            if !self.is_frontier[s] || self.seen[s] {
                continue;
            }
            self.stack.clear();
            self.stack.push(s);
            self.seen[s] = true;
            let mut size = 0usize;
            let mut nearest: Option<(f64, PointNed)> = None;
            while let Some(i) = self.stack.pop() {
                size += 1;
                let (x, y) = cost.centre(i);
                let p = PointNed::new(x, y);
                let d = p.distance_m(here);
                if d >= MIN_GOAL_DISTANCE_M && nearest.is_none_or(|(bd, _)| d < bd) {
                    nearest = Some((d, p));
                }
                let (r, c) = ((i / cols) as isize, (i % cols) as isize);
                for dr in -1..=1 {
                    for dc in -1..=1 {
                        let (nr, nc) = (r + dr, c + dc);
                        if nr < 0 || nc < 0 || nr >= rows as isize || nc >= cols as isize {
                            continue;
                        }
                        let j = nr as usize * cols + nc as usize;
                        if self.is_frontier[j] && !self.seen[j] {
                            self.seen[j] = true;
                            self.stack.push(j);
                        }
                    }
                }
            }
            if size >= MIN_CLUSTER_CELLS {
                if let Some((d, p)) = nearest {
                    if best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, p));
                    }
                }
            }
        }
        best.map(|(_, p)| p)
    }
}
