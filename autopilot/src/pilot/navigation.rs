//! The pilot's navigation stage: map update from scans and ranges → cost map → planner, with
//! the replanning policy of DESIGN.md (on map change, on a new goal, and at ≥ 2 Hz).
//!
//! Everything here is composition of [`crate::map`] and [`crate::plan`]; the only decisions
//! made here are *when* to rebuild and replan.

use crate::frames::PoseNed;
use crate::map::{CostMap, CostParams, LidarState, MapParams, OccupancyMap};
use crate::plan::{still_clear, Path, PlanError, Planner, PlannerParams, PointNed};
use crate::sensors::{Range, Scan};
use crate::time::Instant;
use crate::world::GridGeometry;
use std::time::Duration;

/// When to replan.
///
/// DESIGN.md asked for a replan on every map change and at ≥ 2 Hz. During exploration the map
/// changes with every revolution, so that was a cost-map rebuild and a full A* twice a second
/// whatever the change, most of them giving the same path again: together 70 % of the
/// lock-step loop's time, which ran at 44× real time. The policy now (as nav2's periodic
/// replanning with a validity check) is: after every map change, check the path ahead on the
/// map itself ([`still_clear`], no rebuild) and replan at once when it is blocked; replan at once
/// when the goal changes, the vessel is off the path or the ultrasonic sensors marked a new
/// detection (a low obstacle only partly seen: the new path keeps away from it by the eq. 5.6
/// weights before it blocks the old one; a bench run hit one without this); otherwise replan at
/// most every
/// [`ReplanPolicy::max_interval`] while the map changes (a better route through newly seen
/// water). While the map does not change, the rest of an optimal path stays optimal, so
/// nothing is replanned. The cost map is rebuilt when a plan needs it, and for the frontier
/// choice. The loop now runs at about 100× real time (README, `sim bench`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplanPolicy {
    /// Replan at least this often while the map changes under a path that stays clear.
    pub max_interval: Duration,
    /// Retry a failed plan, replan for a vessel off its path, and rebuild the cost map for
    /// the frontier choice, not more often than this.
    pub min_interval: Duration,
    /// Replan when the vessel is farther than this from its path [m].
    pub max_off_path_m: f64,
}

impl Default for ReplanPolicy {
    fn default() -> Self {
        Self {
            max_interval: Duration::from_secs(2),
            min_interval: Duration::from_millis(500),
            max_off_path_m: 0.5,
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
    /// Map revision the path was planned on.
    path_planned_on: Option<u64>,
    /// Map revision the path was last checked against ([`still_clear`]).
    path_checked_on: Option<u64>,
    /// Proximity detections the path was planned with.
    path_proximity_marks: u64,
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
            path_checked_on: None,
            path_proximity_marks: 0,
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
    /// whether it did (the frontier choice reads the cost map; plans rebuild it themselves).
    pub fn refresh_cost(&mut self, now: Instant) -> bool {
        let due = self
            .last_rebuild
            .is_none_or(|t| now.saturating_since(t) >= self.policy.min_interval);
        due && self.rebuild_cost(now)
    }

    /// Rebuilds the cost map if the map changed since the last rebuild; returns whether it did.
    fn rebuild_cost(&mut self, now: Instant) -> bool {
        let rev = self.map.revision();
        if self.cost_built_from == Some(rev) {
            return false;
        }
        self.cost.rebuild(&self.map);
        self.last_rebuild = Some(now);
        self.cost_built_from = Some(rev);
        true
    }

    /// The path to `goal`, replanned as [`ReplanPolicy`] says (on a cost map rebuilt first if
    /// the map changed).
    ///
    /// # Errors
    /// The planner's [`PlanError`] when no path exists now (the previous path is dropped).
    pub fn path_to(
        &mut self,
        now: Instant,
        pose: PoseNed,
        goal: PointNed,
    ) -> Result<&Path, PlanError> {
        if self.replan_due(now, pose, goal) {
            self.rebuild_cost(now);
            let rev = self.map.revision();
            self.goal = Some(goal);
            self.last_plan = Some(now);
            self.path_planned_on = Some(rev);
            self.path_checked_on = Some(rev);
            self.path_proximity_marks = self.map.proximity_marks();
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

    /// Whether [`ReplanPolicy`] asks for a plan now (checks the path against the map once per
    /// map revision).
    fn replan_due(&mut self, now: Instant, pose: PoseNed, goal: PointNed) -> bool {
        let since = self.last_plan.map(|t| now.saturating_since(t));
        let may = since.is_none_or(|s| s >= self.policy.min_interval);
        let stale = since.is_none_or(|s| s >= self.policy.max_interval);
        let rev = self.map.revision();
        let map_changed = self.path_planned_on != Some(rev);
        if self.goal.is_none_or(|g| g.distance_m(goal) > 1e-6) {
            return true;
        }
        let Some(path) = &self.path else {
            // A failed plan is retried after the minimum interval (the vessel may have moved).
            return may;
        };
        let off = path
            .nearest(PointNed::new(pose.x_m, pose.y_m))
            .is_none_or(|(_, d)| d > self.policy.max_off_path_m);
        // A new proximity detection is a low obstacle only partly seen: replan (away from it,
        // by the eq. 5.6 weights) even when the path is not blocked yet.
        let detection = self.map.proximity_marks() != self.path_proximity_marks;
        if ((off || detection) && may) || (map_changed && stale) {
            return true;
        }
        if self.path_checked_on == Some(rev) {
            return false;
        }
        self.path_checked_on = Some(rev);
        !still_clear(&self.map, self.cost.params(), pose, path)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::LidarState;

    /// 60 × 60 cells of 0.1 m, all free water; the path runs from (1, 1) to (5, 5) m.
    fn open_water() -> Navigation {
        let g = GridGeometry::new(60, 60, 0.1, [0.0, 0.0]);
        let mut nav = Navigation::new(
            g,
            MapParams::default(),
            CostParams::default(),
            PlannerParams::default(),
            ReplanPolicy::default(),
        )
        .unwrap();
        for i in 0..60 * 60 {
            nav.map.set_lidar(i, LidarState::Free);
        }
        nav
    }

    fn at(s: f64) -> Instant {
        Instant::from_secs_f64(s)
    }

    const START: PoseNed = PoseNed {
        x_m: 1.0,
        y_m: 1.0,
        psi_rad: 0.0,
    };
    const GOAL: PointNed = PointNed { x_m: 5.0, y_m: 5.0 };

    fn mark(nav: &mut Navigation, x: f64, y: f64) {
        let i = nav.map.cell_at(x, y).unwrap();
        nav.map.set_lidar(i, LidarState::Occupied);
    }

    #[test]
    fn an_unchanged_map_is_not_replanned() {
        let mut nav = open_water();
        nav.path_to(at(0.0), START, GOAL).unwrap();
        for k in 1..=50 {
            nav.path_to(at(0.1 * f64::from(k)), START, GOAL).unwrap();
        }
        assert_eq!(nav.plan_counts(), (1, 0), "5 s on an unchanged map");
    }

    #[test]
    fn a_change_beside_the_path_waits_for_the_periodic_replan() {
        let mut nav = open_water();
        nav.path_to(at(0.0), START, GOAL).unwrap();
        let period = ReplanPolicy::default().max_interval.as_secs_f64();
        // Far off the diagonal: the path stays clear.
        mark(&mut nav, 5.5, 0.5);
        nav.path_to(at(0.6), START, GOAL).unwrap();
        nav.path_to(at(period - 0.1), START, GOAL).unwrap();
        assert_eq!(
            nav.plan_counts().0,
            1,
            "the path is clear: no replan before {period} s"
        );
        nav.path_to(at(period), START, GOAL).unwrap();
        assert_eq!(nav.plan_counts().0, 2, "{period} s: the periodic replan");
    }

    #[test]
    fn a_change_that_blocks_the_path_replans_at_once() {
        let mut nav = open_water();
        nav.path_to(at(0.0), START, GOAL).unwrap();
        mark(&mut nav, 3.05, 3.05);
        let path = nav.path_to(at(0.5), START, GOAL).unwrap().clone();
        assert_eq!(nav.plan_counts().0, 2, "blocked at 0.5 s: replanned");
        let blocked = nav.cost().cell_at(3.05, 3.05).unwrap();
        assert!(
            path.points
                .iter()
                .all(|p| nav.cost().cell_at(p.x_m, p.y_m) != Some(blocked)),
            "the new path avoids the obstacle cell"
        );
        assert!(still_clear(nav.map(), nav.cost().params(), START, &path));
    }

    #[test]
    fn a_vessel_off_its_path_replans() {
        let mut nav = open_water();
        nav.path_to(at(0.0), START, GOAL).unwrap();
        // 0.6 m off the diagonal (more than the 0.5 m allowed).
        let off = PoseNed::new(3.42, 2.58, 0.0);
        nav.path_to(at(0.5), off, GOAL).unwrap();
        assert_eq!(nav.plan_counts().0, 2);
    }
}
