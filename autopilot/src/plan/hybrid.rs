//! Heading-aware planner (Hybrid A*, Dolgov et al. 2010) for the manoeuvring modes that cannot
//! move sideways: search over (x, y, ψ) with forward arcs at the minimum turning radius and
//! straight steps, cells × heading bins for duplicate detection, the same cost map and
//! traversability as the grid planner, and an analytic Dubins shot to the goal pose that makes
//! the path end exactly at the goal heading (the dock heading).
//!
//! Every sample of the output is on a straight line or an arc of the minimum radius, so the path
//! never curves tighter than the turning radius.

use super::astar::CellWeight;
use super::dubins::{advance, Dubins, Segment};
use super::grid::{endpoints, PlanError, Weights};
use super::heap::{self, QuadHeap};
use crate::frames::{wrap_pi, PoseNed};
use crate::map::{CellClass, CostMap};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// Hybrid-A* parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct HybridParams {
    /// Minimum turning radius [m].
    pub turning_radius_m: f64,
    /// Arc length of one expansion step [m].
    pub step_m: f64,
    /// Heading bins for duplicate detection.
    pub heading_bins: usize,
    /// Accepted final heading error [rad].
    pub heading_tolerance_rad: f64,
    /// Try the Dubins shot every this many expansions.
    pub shot_every: usize,
    /// Give up after this many expansions.
    pub max_expansions: usize,
    /// Spacing of the output samples [m].
    pub spacing_m: f64,
}

impl Default for HybridParams {
    fn default() -> Self {
        Self {
            turning_radius_m: 0.5,
            step_m: 0.15,
            heading_bins: 72,
            heading_tolerance_rad: 5f64.to_radians(),
            shot_every: 5,
            max_expansions: 200_000,
            spacing_m: 0.05,
        }
    }
}

/// A heading-aware path: poses (NED, heading along the motion) at most `spacing_m` apart.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PosePath {
    /// The poses, start first, the last one at the goal pose.
    pub poses: Vec<PoseNed>,
    /// Length [m].
    pub length_m: f64,
    /// Expansions used.
    pub expanded: usize,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    pose: PoseNed,
    g: f64,
    parent: u32,
    /// The primitive that led here (curvature sign: -1, 0, +1).
    steer: i8,
    closed: bool,
}

/// The heading-aware planner with reusable buffers.
#[derive(Debug, Clone, Default)]
pub struct HybridPlanner {
    params: HybridParams,
    nodes: Vec<Node>,
    index: HashMap<u64, u32>,
    heap: QuadHeap,
}

impl HybridPlanner {
    /// A planner with `params`.
    #[must_use]
    pub fn new(params: HybridParams) -> Self {
        Self {
            params,
            ..Self::default()
        }
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &HybridParams {
        &self.params
    }

    /// Plans from pose `from` to pose `to` (position and heading) over `cost`.
    ///
    /// # Errors
    /// [`PlanError`]: non-finite input, start/goal outside or in an obstacle, or no path
    /// within the expansion budget (`Unreachable`).
    pub fn plan(
        &mut self,
        cost: &CostMap,
        from: PoseNed,
        to: PoseNed,
    ) -> Result<PosePath, PlanError> {
        let p = self.params;
        if !(from.x_m.is_finite()
            && from.y_m.is_finite()
            && from.psi_rad.is_finite()
            && to.x_m.is_finite()
            && to.y_m.is_finite()
            && to.psi_rad.is_finite())
            || !(p.turning_radius_m > 0.0 && p.step_m > 0.0 && p.heading_bins > 0)
        {
            return Err(PlanError::NonFinite);
        }
        let (s, g, d_allow) = endpoints(cost, (from.x_m, from.y_m), (to.x_m, to.y_m))?;
        let weights = Weights {
            cost,
            d_allow_m: d_allow,
            unknown: (cost.class(g) == CellClass::Unknown).then_some(3.0),
            heading: None,
        };
        let w_min = weights.min_weight();
        let r = p.turning_radius_m;
        let res = cost.geometry().resolution_m;
        let free = |q: PoseNed| {
            cost.cell_at(q.x_m, q.y_m)
                .is_some_and(|i| i == s || weights.weight(i).is_finite())
        };
        let h = |q: PoseNed| {
            Dubins::shortest(q, to, r).map_or(q.distance_m(to), |d| d.length_m()) * w_min
        };
        let bin = |q: PoseNed| -> Option<u64> {
            let cell = cost.cell_at(q.x_m, q.y_m)? as u64;
            let b = ((wrap_pi(q.psi_rad) + std::f64::consts::PI) / std::f64::consts::TAU
                * p.heading_bins as f64) as u64
                % p.heading_bins as u64;
            Some(cell * p.heading_bins as u64 + b)
        };
        self.nodes.clear();
        self.index.clear();
        self.heap.clear();
        self.nodes.push(Node {
            pose: from,
            g: 0.0,
            parent: 0,
            steer: 0,
            closed: false,
        });
        if let Some(k) = bin(from) {
            self.index.insert(k, 0);
        }
        self.heap.push(heap::key(h(from), 0.0, 0));
        let mut expanded = 0usize;
        while let Some(k) = self.heap.pop() {
            let id = heap::index(k) as usize;
            if self.nodes[id].closed {
                continue;
            }
            self.nodes[id].closed = true;
            expanded += 1;
            if expanded > p.max_expansions {
                break;
            }
            let cur = self.nodes[id];
            // Close enough in position and heading: done without a shot.
            if cur.pose.distance_m(to) <= 0.5 * res
                && wrap_pi(cur.pose.psi_rad - to.psi_rad).abs() <= p.heading_tolerance_rad
            {
                return Ok(self.build(id, None, expanded));
            }
            if expanded % p.shot_every.max(1) == 1 || cur.pose.distance_m(to) < 4.0 * r {
                if let Some(d) = Dubins::shortest(cur.pose, to, r) {
                    let n = (d.length_m() / (0.5 * res)).ceil() as usize + 1;
                    if (0..=n).all(|k| free(d.sample(d.length_m() * k as f64 / n as f64))) {
                        return Ok(self.build(id, Some(d), expanded));
                    }
                }
            }
            for (steer, seg) in [
                (-1i8, Segment::Minus),
                (0, Segment::Straight),
                (1, Segment::Plus),
            ] {
                let n = (p.step_m / (0.5 * res)).ceil().max(1.0) as usize;
                let mut ok = true;
                let mut wsum = 0.0;
                for k in 1..=n {
                    let q = advance(cur.pose, seg, p.step_m * k as f64 / n as f64, r);
                    match cost.cell_at(q.x_m, q.y_m) {
                        Some(i) if i == s || weights.weight(i).is_finite() => {
                            wsum += if i == s { 1.0 } else { weights.weight(i) }
                        }
                        _ => {
                            ok = false;
                            break;
                        }
                    }
                }
                if !ok {
                    continue;
                }
                let q = advance(cur.pose, seg, p.step_m, r);
                let gq = cur.g + p.step_m * wsum / n as f64;
                let Some(key) = bin(q) else { continue };
                let slot = self.index.get(&key).copied();
                match slot {
                    Some(j) if self.nodes[j as usize].closed || self.nodes[j as usize].g <= gq => {
                        continue
                    }
                    Some(j) => {
                        self.nodes[j as usize] = Node {
                            pose: q,
                            g: gq,
                            parent: id as u32,
                            steer,
                            closed: false,
                        };
                        self.heap.push(heap::key(gq + h(q), gq, j));
                    }
                    None => {
                        let j = self.nodes.len() as u32;
                        self.nodes.push(Node {
                            pose: q,
                            g: gq,
                            parent: id as u32,
                            steer,
                            closed: false,
                        });
                        self.index.insert(key, j);
                        self.heap.push(heap::key(gq + h(q), gq, j));
                    }
                }
            }
        }
        Err(PlanError::Unreachable)
    }

    fn build(&self, last: usize, shot: Option<Dubins>, expanded: usize) -> PosePath {
        let p = self.params;
        let r = p.turning_radius_m;
        // Chain of node ids, start first.
        let mut chain = vec![last];
        let mut cur = last;
        while cur != 0 {
            cur = self.nodes[cur].parent as usize;
            chain.push(cur);
        }
        chain.reverse();
        let mut poses = vec![self.nodes[0].pose];
        let mut length = 0.0;
        let n = (p.step_m / p.spacing_m.max(1e-3)).ceil().max(1.0) as usize;
        for w in chain.windows(2) {
            let (a, b) = (self.nodes[w[0]], self.nodes[w[1]]);
            let seg = match b.steer {
                -1 => Segment::Minus,
                0 => Segment::Straight,
                _ => Segment::Plus,
            };
            for k in 1..=n {
                poses.push(advance(a.pose, seg, p.step_m * k as f64 / n as f64, r));
            }
            length += p.step_m;
        }
        if let Some(d) = shot {
            let m = (d.length_m() / p.spacing_m.max(1e-3)).ceil().max(1.0) as usize;
            for k in 1..=m {
                poses.push(d.sample(d.length_m() * k as f64 / m as f64));
            }
            length += d.length_m();
        }
        PosePath {
            poses,
            length_m: length,
            expanded,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::{CostParams, GridGeometry, LidarState, MapParams, OccupancyMap};

    const N: usize = 80;

    fn cost() -> CostMap {
        let mut m = OccupancyMap::new(
            GridGeometry::new(N, N, 0.1, [0.0, 0.0]),
            MapParams::default(),
        )
        .unwrap();
        for i in 0..N * N {
            m.set_lidar(i, LidarState::Free);
        }
        // A wall across the middle (row 40, columns 0..55): the path must go around its east end.
        for c in 0..55 {
            m.set_lidar(40 * N + c, LidarState::Occupied);
        }
        CostMap::from_map(&m, CostParams::default())
    }

    /// Largest curvature between consecutive samples [1/m]: heading change over distance.
    fn max_curvature(poses: &[PoseNed]) -> f64 {
        poses
            .windows(2)
            .filter(|w| w[0].distance_m(w[1]) > 1e-9)
            .map(|w| wrap_pi(w[1].psi_rad - w[0].psi_rad).abs() / w[0].distance_m(w[1]))
            .fold(0.0, f64::max)
    }

    #[test]
    fn meets_goal_heading_and_respects_the_turning_radius() {
        let c = cost();
        for (radius, goal_psi) in [
            (0.5, 0.0),
            (0.8, std::f64::consts::FRAC_PI_2),
            (0.5, std::f64::consts::PI),
        ] {
            let mut p = HybridPlanner::new(HybridParams {
                turning_radius_m: radius,
                ..HybridParams::default()
            });
            let from = PoseNed::new(1.5, 2.0, std::f64::consts::PI); // south part, pointing south
            let to = PoseNed::new(6.5, 2.0, goal_psi); // north part
            let path = p.plan(&c, from, to).unwrap();
            let last = *path.poses.last().unwrap();
            assert!(last.distance_m(to) <= 0.05 + 1e-9, "end {last:?}");
            let err = wrap_pi(last.psi_rad - goal_psi).abs();
            assert!(
                err <= p.params().heading_tolerance_rad,
                "heading error {err} rad"
            );
            // Sampled arcs: chord/arc rounding allows 0.1 % over 1/R.
            let k = max_curvature(&path.poses);
            assert!(k <= 1.001 / radius, "curvature {k} > 1/{radius}");
            // Never through an obstacle or the inflation.
            for q in &path.poses {
                let i = c.cell_at(q.x_m, q.y_m).unwrap();
                assert!(
                    matches!(c.class(i), CellClass::Free),
                    "{q:?} in {:?}",
                    c.class(i)
                );
            }
        }
    }

    #[test]
    fn typed_errors() {
        let c = cost();
        let mut p = HybridPlanner::new(HybridParams::default());
        let from = PoseNed::new(1.5, 2.0, 0.0);
        assert!(matches!(
            p.plan(&c, from, PoseNed::new(9.0, 2.0, 0.0)),
            Err(PlanError::GoalOutside(..))
        ));
        assert!(matches!(
            p.plan(&c, from, PoseNed::new(3.95, 2.0, 0.0)),
            Err(PlanError::GoalInObstacle(..))
        ));
        assert!(matches!(
            p.plan(&c, from, PoseNed::new(f64::NAN, 2.0, 0.0)),
            Err(PlanError::NonFinite)
        ));
    }
}
