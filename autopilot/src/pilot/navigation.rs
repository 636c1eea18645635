//! The pilot's navigation stage: map update from scans and ranges → cost map → planner, with
//! the replanning policy of DESIGN.md (on map change, on a new goal, and at ≥ 2 Hz).
//!
//! Everything here is composition of [`crate::map`] and [`crate::plan`]; the only decisions
//! made here are *when* to rebuild and replan.

use crate::frames::PoseNed;
use crate::map::{CostMap, CostParams, LidarState, MapParams, OccupancyMap};
use crate::plan::{Path, PlanError, Planner, PlannerParams, PointNed};
use crate::sensors::{Range, Scan};
use crate::time::Instant;
use crate::world::GridGeometry;
use std::time::Duration;

/// When to replan.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplanPolicy {
    /// Replan at least this often while following a path (DESIGN.md: ≥ 2 Hz).
    pub max_interval: Duration,
    /// Rebuild the cost map and replan on a map change, but not more often than this (a
    /// rebuild of 256×256 costs about a millisecond; scans come at 5.5 Hz).
    pub min_interval: Duration,
}

impl Default for ReplanPolicy {
    fn default() -> Self {
        Self {
            max_interval: Duration::from_millis(500),
            min_interval: Duration::from_millis(500),
        }
    }
}

/// Map, cost map, planner and the current path.
#[derive(Debug, Clone)]
pub struct Navigation {
    map: OccupancyMap,
    cost: CostMap,
    planner: Planner,
    policy: ReplanPolicy,
    /// Map revision the cost map was built from.
    cost_built_from: Option<u64>,
    /// Cost-map revision the path was planned on.
    path_planned_on: Option<u64>,
    path: Option<Path>,
    goal: Option<PointNed>,
    last_plan: Option<Instant>,
    last_rebuild: Option<Instant>,
    last_error: Option<PlanError>,
    plans: u64,
    failures: u64,
    scan_beams_dropped: u64,
}

impl Navigation {
    /// An all-unknown map over `geometry`.
    ///
    /// # Errors
    /// [`crate::map::LayerError`] for an empty geometry or bad map parameters.
    pub fn new(
        geometry: GridGeometry,
        map_params: MapParams,
        cost_params: CostParams,
        planner_params: PlannerParams,
        policy: ReplanPolicy,
    ) -> Result<Self, crate::map::LayerError> {
        let map = OccupancyMap::new(geometry, map_params)?;
        let cost = CostMap::new(geometry, cost_params);
        Ok(Self {
            map,
            cost,
            planner: Planner::new(planner_params),
            policy,
            cost_built_from: None,
            path_planned_on: None,
            path: None,
            goal: None,
            last_plan: None,
            last_rebuild: None,
            last_error: None,
            plans: 0,
            failures: 0,
            scan_beams_dropped: 0,
        })
    }

    /// Integrates a lidar revolution and ultrasonic readings taken at `pose`.
    pub fn sense(&mut self, pose: PoseNed, scan: Option<&Scan>, ranges: &[Range]) {
        if let Some(s) = scan {
            let o = self.map.update_scan(pose, s);
            self.scan_beams_dropped += o.beams_dropped as u64;
        }
        for r in ranges {
            self.map.update_range(pose, r);
        }
    }

    /// Rebuilds the cost map if the map changed and the minimum interval has passed; returns
    /// whether it did.
    pub fn refresh_cost(&mut self, now: Instant) -> bool {
        let rev = self.map.revision();
        if self.cost_built_from == Some(rev) {
            return false;
        }
        let due = self
            .last_rebuild
            .is_none_or(|t| now.saturating_since(t) >= self.policy.min_interval);
        if !due {
            return false;
        }
        self.cost.rebuild(&self.map);
        self.last_rebuild = Some(now);
        self.cost_built_from = Some(rev);
        true
    }

    /// The path to `goal`, replanned when the goal changed, the cost map changed since the last
    /// plan (subject to the minimum interval), or the maximum interval has passed.
    ///
    /// # Errors
    /// The planner's [`PlanError`] when no path exists now (the previous path is dropped).
    pub fn path_to(
        &mut self,
        now: Instant,
        pose: PoseNed,
        goal: PointNed,
    ) -> Result<&Path, PlanError> {
        self.refresh_cost(now);
        let goal_changed = self.goal.is_none_or(|g| g.distance_m(goal) > 1e-6);
        let map_changed = self.path_planned_on != self.cost_built_from;
        let stale = self
            .last_plan
            .is_none_or(|t| now.saturating_since(t) >= self.policy.max_interval);
        let may = self
            .last_plan
            .is_none_or(|t| now.saturating_since(t) >= self.policy.min_interval);
        if goal_changed || stale || (map_changed && may) || self.path.is_none() {
            self.goal = Some(goal);
            self.last_plan = Some(now);
            self.path_planned_on = self.cost_built_from;
            self.plans += 1;
            match self.planner.plan(&self.cost, pose, goal) {
                Ok(p) => {
                    self.path = Some(p);
                    self.last_error = None;
                }
                Err(e) => {
                    self.failures += 1;
                    self.path = None;
                    self.last_error = Some(e);
                }
            }
        }
        match (&self.path, self.last_error) {
            (Some(p), _) => Ok(p),
            (None, Some(e)) => Err(e),
            (None, None) => Err(PlanError::Unreachable),
        }
    }

    /// Forgets the current path and goal (a new task starts).
    pub fn clear_path(&mut self) {
        self.path = None;
        self.goal = None;
        self.last_error = None;
    }

    /// The current path, if any.
    #[must_use]
    pub fn path(&self) -> Option<&Path> {
        self.path.as_ref()
    }

    /// The occupancy map.
    #[must_use]
    pub fn map(&self) -> &OccupancyMap {
        &self.map
    }

    /// The cost map (as last rebuilt).
    #[must_use]
    pub fn cost(&self) -> &CostMap {
        &self.cost
    }

    /// Share of the map's cells that are no longer unknown (lidar or proximity), 0..1.
    #[must_use]
    pub fn known_fraction(&self) -> f64 {
        let (r, c) = self.map.size();
        let n = r * c;
        if n == 0 {
            return 0.0;
        }
        let known = (0..n)
            .filter(|&i| self.map.lidar(i) != LidarState::Unknown || self.map.proximity(i))
            .count();
        known as f64 / n as f64
    }

    /// Plans computed and planner failures so far.
    #[must_use]
    pub fn plan_counts(&self) -> (u64, u64) {
        (self.plans, self.failures)
    }
}
