//! The SLAM pose source of a run (`pose = "slam"`): each lidar revolution goes to
//! [`autopilot::slam::Slam`] with the observer's predicted pose at the scan as the odometry hint
//! ([`observer_hint`]; along directions the scan does not constrain, SLAM keeps it); a trusted outcome ([`autopilot::slam::Status::is_ok`]) becomes the autopilot's pose
//! measurement, an untrusted one gives none (the runner's pose watchdog then stops the boat after
//! `PilotVehicle::POSE_TIMEOUT_S`). Every revolution's SLAM pose is compared with the true
//! pose at the scan for the report's `"slam"` section ([`SlamSummary`]), and kept per revolution
//! ([`Revolution`], written as `slam.csv` beside the report: where and when the error grew).
//!
//! The SLAM frame is placed at the true start pose (thesis 3.1.1: SLAM initialises the
//! Basin-relative frame where it starts; the scenario's start is that frame's placement in the
//! world), so mission coordinates need no transformation and the errors need no alignment.
//! The SLAM map covers the world's extent plus [`MAP_MARGIN_M`] at [`SLAM_RESOLUTION_M`]; the
//! set-up and the hint are the daemon's too (`autopilot::pose_source`).

use crate::report::{CycleCpu, SlamSummary};
use autopilot::frames::{wrap_pi, PoseNed};
use autopilot::pilot::PoseMeasurement;
use autopilot::pose_source::status_name;
pub use autopilot::pose_source::{map_geometry, observer_hint, MAP_MARGIN_M, SLAM_RESOLUTION_M};
use autopilot::sensors::Scan;
use autopilot::slam::{Slam, SlamConfig, SlamError};
use autopilot::time::Instant;
use autopilot::world::GridGeometry;
use std::collections::BTreeMap;

/// One revolution of a run, for finding out where the pose error grew.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Revolution {
    /// The scan's stamp [s].
    pub t_s: f64,
    /// The true pose at the scan.
    pub truth: PoseNed,
    /// SLAM's pose (the prediction when the revolution was not trusted).
    pub slam: PoseNed,
    /// The odometry hint (the observer's prediction), if there was one.
    pub hint: Option<PoseNed>,
    /// [`autopilot::slam::Status`] in words.
    pub status: &'static str,
    /// Match score, 0-1.
    pub score: f64,
    /// Pose directions the scan did not constrain (0-3).
    pub free_directions: usize,
    /// Integrated into the map.
    pub map_updated: bool,
}

impl Revolution {
    /// The header of [`Self::csv_row`].
    pub const CSV_HEADER: &'static str = "t_s,truth_x_m,truth_y_m,truth_psi_deg,slam_x_m,slam_y_m,\
        slam_psi_deg,hint_x_m,hint_y_m,hint_psi_deg,error_m,heading_error_deg,status,score,\
        free_directions,map_updated";

    /// One CSV line (no newline); the hint's columns are empty without one. Angles in degrees.
    #[must_use]
    pub fn csv_row(&self) -> String {
        let pose = |p: PoseNed| format!("{:.4},{:.4},{:.3}", p.x_m, p.y_m, p.psi_rad.to_degrees());
        format!(
            "{:.2},{},{},{},{:.4},{:.3},{},{:.3},{},{}",
            self.t_s,
            pose(self.truth),
            pose(self.slam),
            self.hint.map_or_else(|| ",,".to_string(), pose),
            self.slam.distance_m(self.truth),
            wrap_pi(self.slam.psi_rad - self.truth.psi_rad).to_degrees(),
            self.status,
            self.score,
            self.free_directions,
            u8::from(self.map_updated)
        )
    }
}

/// SLAM with the error bookkeeping of one run.
#[derive(Debug, Clone)]
pub struct SlamSource {
    slam: Slam,
    sum_sq_m2: f64,
    sum_sq_rad2: f64,
    samples: u64,
    max_m: f64,
    max_rad: f64,
    untrusted: BTreeMap<String, u64>,
    last_trusted: Option<Instant>,
    longest_untrusted_s: f64,
    diverged_reason: Option<String>,
    cpu_us: Vec<f64>,
    revolutions: Vec<Revolution>,
}

impl SlamSource {
    /// SLAM over `world`'s extent with cells of `resolution_m`, started at `start`.
    ///
    /// # Errors
    /// [`SlamError`] for a bad configuration or resolution, or a map too large.
    pub fn new(
        world: &GridGeometry,
        start: PoseNed,
        config: SlamConfig,
        resolution_m: f64,
    ) -> Result<Self, SlamError> {
        let slam = Slam::new(config, map_geometry(world, resolution_m))?.with_initial_pose(start);
        Ok(Self {
            slam,
            sum_sq_m2: 0.0,
            sum_sq_rad2: 0.0,
            samples: 0,
            max_m: 0.0,
            max_rad: 0.0,
            untrusted: BTreeMap::new(),
            last_trusted: None,
            longest_untrusted_s: 0.0,
            diverged_reason: None,
            cpu_us: Vec::new(),
            revolutions: Vec::new(),
        })
    }
}

impl SlamSource {
    /// Every revolution so far.
    #[must_use]
    pub fn revolutions(&self) -> &[Revolution] {
        &self.revolutions
    }

    /// Every revolution of the run, taken out at its end.
    #[must_use]
    pub fn into_revolutions(self) -> Vec<Revolution> {
        self.revolutions
    }

    /// The SLAM state (its map levels, pose and counters).
    #[must_use]
    pub fn slam(&self) -> &Slam {
        &self.slam
    }

    /// One revolution taken at the true pose `truth`: the pose measurement for the autopilot,
    /// `None` when SLAM does not trust the revolution. `hint`: the autopilot's predicted pose
    /// at the scan's stamp ([`observer_hint`]), the match's start and, along directions the
    /// scan does not constrain (one straight quay in range), its result; without it SLAM
    /// repeats its last motion.
    pub fn revolution(
        &mut self,
        scan: &Scan,
        truth: PoseNed,
        hint: Option<PoseNed>,
    ) -> Option<PoseMeasurement> {
        let t0 = std::time::Instant::now();
        let out = self.slam.update(scan, hint);
        self.cpu_us.push(t0.elapsed().as_secs_f64() * 1e6);
        let t = scan.stamp;
        self.revolutions.push(Revolution {
            t_s: t.as_secs_f64(),
            truth,
            slam: out.pose,
            hint,
            status: status_name(out.status),
            score: out.score,
            free_directions: out.free_directions,
            map_updated: out.map_updated,
        });
        let e_m = out.pose.distance_m(truth);
        let e_rad = wrap_pi(out.pose.psi_rad - truth.psi_rad).abs();
        let (e_m, e_rad) = (
            if e_m.is_finite() { e_m } else { f64::INFINITY },
            if e_rad.is_finite() {
                e_rad
            } else {
                f64::INFINITY
            },
        );
        self.sum_sq_m2 += e_m * e_m;
        self.sum_sq_rad2 += e_rad * e_rad;
        self.samples += 1;
        self.max_m = self.max_m.max(e_m);
        self.max_rad = self.max_rad.max(e_rad);
        let at = t.as_secs_f64();
        if e_m > SlamSummary::DIVERGED_POSITION_M {
            self.diverge(format!(
                "t={at:.2} position error {e_m:.3} m > {} m",
                SlamSummary::DIVERGED_POSITION_M
            ));
        }
        if e_rad.to_degrees() > SlamSummary::DIVERGED_HEADING_DEG {
            self.diverge(format!(
                "t={at:.2} heading error {:.2}° > {}°",
                e_rad.to_degrees(),
                SlamSummary::DIVERGED_HEADING_DEG
            ));
        }
        if out.status.is_ok() {
            self.last_trusted = Some(t);
            return Some(autopilot::pose_source::slam_measurement(t, &out));
        }
        *self
            .untrusted
            .entry(status_name(out.status).to_string())
            .or_default() += 1;
        // Before the first trusted revolution the streak runs from the start of the run.
        let since = self.last_trusted.unwrap_or(Instant::ZERO);
        let streak_s = t.saturating_since(since).as_secs_f64();
        self.longest_untrusted_s = self.longest_untrusted_s.max(streak_s);
        if streak_s > SlamSummary::DIVERGED_UNTRUSTED_S {
            self.diverge(format!(
                "t={at:.2} no trusted revolution for {streak_s:.2} s > {} s (last: {})",
                SlamSummary::DIVERGED_UNTRUSTED_S,
                status_name(out.status)
            ));
        }
        None
    }

    fn diverge(&mut self, reason: String) {
        if self.diverged_reason.is_none() {
            self.diverged_reason = Some(reason);
        }
    }

    /// The report's `"slam"` section so far.
    #[must_use]
    pub fn summary(&self) -> SlamSummary {
        let n = self.samples.max(1) as f64;
        let mut cpu = self.cpu_us.clone();
        SlamSummary {
            ate_rmse_m: (self.sum_sq_m2 / n).sqrt(),
            heading_rmse_deg: (self.sum_sq_rad2 / n).sqrt().to_degrees(),
            max_position_error_m: self.max_m,
            max_heading_error_deg: self.max_rad.to_degrees(),
            diverged: self.diverged_reason.is_some(),
            diverged_reason: self.diverged_reason.clone(),
            revolutions: self.samples,
            untrusted: self.untrusted.clone(),
            longest_untrusted_s: self.longest_untrusted_s,
            map_updates: self.slam.counters().map_updates,
            revolution_cpu_us: CycleCpu::from_samples(&mut cpu),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::World;
    use rand::SeedableRng;

    #[test]
    fn a_standing_boat_is_tracked_and_blind_revolutions_diverge_after_the_timeout() {
        let (world, info) = World::bundled("basin").unwrap();
        let start = info.start;
        let mut src = SlamSource::new(
            world.grid().geometry(),
            start,
            SlamConfig::default(),
            SLAM_RESOLUTION_M,
        )
        .unwrap();
        let cfg = crate::lidar::LidarConfig::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut t = Instant::ZERO;
        let dt = std::time::Duration::from_secs_f64(cfg.period_s());
        for _ in 0..20 {
            let scan = crate::lidar::scan(&world, start, &cfg, t, &mut rng);
            let m = src
                .revolution(&scan, start, None)
                .expect("a trusted revolution");
            assert_eq!(m.stamp, t);
            t = t + dt;
        }
        let s = src.summary();
        // Standing still with lidar noise: within 1 cm and 0.3° of the truth.
        assert!(s.ate_rmse_m < 0.01, "{s:?}");
        assert!(s.heading_rmse_deg < 0.3, "{s:?}");
        assert!(!s.diverged && s.untrusted.is_empty() && s.revolutions == 20);
        // Each revolution is kept: the truth, the pose and its status, one CSV line each.
        let revs = src.revolutions();
        assert_eq!(revs.len(), 20);
        assert_eq!(revs[0].status, "initialised");
        assert!(revs[1..].iter().all(|r| r.status == "tracked"));
        let cols = Revolution::CSV_HEADER.split(',').count();
        assert_eq!(cols, 16);
        assert!(revs.iter().all(|r| r.csv_row().split(',').count() == cols));
        // Blind revolutions (every beam lost): no pose; diverged once they last over 1 s.
        let mut blind = crate::lidar::scan(&world, start, &cfg, t, &mut rng);
        blind.beams.iter_mut().for_each(|b| b.range_m = None);
        let mut given = 0;
        for _ in 0..8 {
            blind.stamp = t;
            given += usize::from(src.revolution(&blind, start, None).is_some());
            t = t + dt;
        }
        assert_eq!(given, 0, "an untrusted revolution is no pose");
        let s = src.summary();
        assert_eq!(s.untrusted.get("too_few_beams"), Some(&8));
        assert!(s.diverged, "{s:?}");
        assert!(
            s.diverged_reason
                .as_deref()
                .is_some_and(|r| r.contains("no trusted revolution")),
            "{s:?}"
        );
        // 8 revolutions of 0.18 s after the last trusted one: 1.45 s (±0.01 s).
        assert!(
            (s.longest_untrusted_s - 8.0 * cfg.period_s()).abs() < 0.01,
            "{s:?}"
        );
    }
}
