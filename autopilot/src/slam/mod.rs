//! Lidar SLAM: Hector-style scan matching (Kohlbrecher et al. 2011) against a multi-resolution
//! log-odds occupancy map, so that the boat localises from its lidar alone (thesis sec. 3.1.1:
//! the Basin-relative frame is where SLAM starts).
//!
//! Each revolution is matched coarse-to-fine ([`SlamConfig::levels`] grids, each half the
//! resolution of the previous) by Gauss–Newton on Σ(1 − M(Sᵢ(ξ)))² ([`matcher`]; M reads free
//! cells as unknown, [`OccupancyGrid::interpolate_occupied`], so walls pull alike from both
//! sides); along
//! directions the scan's surfaces do not constrain (one straight wall in range: the position
//! along it), found from the scan's own normals ([`degeneracy`]), the step is zero, so the pose
//! stays at the prediction (the odometry hint, else the last motion repeated); only the points
//! that fall on surfaces the map already knows count there (a wall just come into range has
//! nothing to be matched against yet). The grid match is then finished point-to-line against
//! the endpoint centroids of the finest cells, pooled over 3 × 3 cells ([`surfels`],
//! [`SlamConfig::point_to_line`]), because a grid places a wall only to within a cell and the
//! grid match is biased by up to half of one (noise-free synthetic room: 36 mm RMSE from a
//! perfect prediction, 0.7 mm with the refinement); that final match also weighs the prediction a little
//! ([`SlamConfig::prediction_weight`]). The map is
//! updated only after the pose moved [`SlamConfig::map_update_distance_m`] or turned
//! [`SlamConfig::map_update_angle_rad`]. Every revolution returns an [`Outcome`] with a
//! covariance from the Hessian, how the scan constrained each direction ([`ScanConstraint`],
//! which the pose source turns into the measurement noise the observer fuses the pose with)
//! and a [`Status`]: a poor match score or a jump beyond a bound
//! is reported (and not trusted) rather than silently accepted; the failsafes read it.
//!
//! Pure core: no IO, no clock. The scenario runner's `pose = "slam"` (sim crate,
//! `runner::slam_source`) and the daemon's `POSE_SOURCE = 1` (`crate::pose_source`) feed it
//! each lidar revolution.

mod correlative;
mod degeneracy;
mod grid;
mod matcher;
mod surfels;

pub use correlative::{correlative_match, CorrelativeWindow};
pub use degeneracy::{ScanConstraint, WEAK_SHARE, WEAK_SHARE_WITH_ODOMETRY};
pub use grid::{LogOddsParams, OccupancyGrid};

use crate::frames::{wrap_pi, PoseNed};
use crate::sensors::Scan;
use crate::world::GridGeometry;
use nalgebra::Matrix3;

/// Largest number of cells of the finest level (64 Mi cells ≈ 512 MiB with the stamps).
pub const MAX_CELLS: usize = 1 << 26;

/// SLAM parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SlamConfig {
    /// Number of resolution levels (1-8); level k has cells 2ᵏ times the finest.
    pub levels: usize,
    /// Gauss–Newton iterations per level and revolution.
    pub iterations: usize,
    /// The map is updated once the pose moved this far from the last update [m].
    pub map_update_distance_m: f64,
    /// … or turned this much [rad].
    pub map_update_angle_rad: f64,
    /// Fewer valid beams than this and the revolution is not matched.
    pub min_beams: usize,
    /// Match score (mean of max(0, 2M − 1) over the beams, 0-1) below which the match is a
    /// failure.
    pub min_score: f64,
    /// A match farther than this from the prediction is a jump, not trusted [m].
    pub max_jump_m: f64,
    /// … or turned more than this from it [rad].
    pub max_jump_rad: f64,
    /// Predict the next pose by repeating the last motion (no odometry hint given).
    pub constant_velocity: bool,
    /// Finish each match point-to-line against the endpoint centroids of the finest cells
    /// ([`surfels`]): sub-cell accurate where the grid match is biased by up to half a cell.
    pub point_to_line: bool,
    /// Weight of the prediction in that final match, in points' worth of information along
    /// each direction (≥ 0; 0 ignores it): it keeps a direction that only a few points
    /// constrain near the prediction.
    pub prediction_weight: f64,
    /// Log-odds update of hits and passes.
    pub log_odds: LogOddsParams,
}

impl Default for SlamConfig {
    fn default() -> Self {
        Self {
            levels: 3,
            iterations: 8,
            map_update_distance_m: 0.2,
            map_update_angle_rad: 0.15,
            min_beams: 30,
            min_score: 0.2,
            max_jump_m: 0.5,
            max_jump_rad: 0.5,
            constant_velocity: true,
            point_to_line: true,
            prediction_weight: 3.0,
            log_odds: LogOddsParams::default(),
        }
    }
}

/// Why SLAM cannot be set up.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SlamError {
    /// The map geometry is empty, too large or badly placed.
    #[error("SLAM map geometry {rows}×{cols} at {resolution_m} m: {reason}")]
    Geometry {
        /// Rows of the finest level.
        rows: usize,
        /// Columns of the finest level.
        cols: usize,
        /// Cell size of the finest level [m].
        resolution_m: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// A parameter is out of its range.
    #[error("SLAM parameter {name} = {value}: {expected}")]
    Parameter {
        /// The field of [`SlamConfig`].
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
}

/// What one revolution gave.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Status {
    /// First revolution: the map was started at the initial pose.
    Initialised,
    /// Matched; the pose is the match.
    Tracked,
    /// Too few valid beams (empty, all `None`, non-finite, out of range): pose predicted.
    TooFewBeams,
    /// The match score was below [`SlamConfig::min_score`]: pose predicted, map not updated.
    PoorMatch,
    /// The match moved beyond [`SlamConfig::max_jump_m`] / `max_jump_rad` from the
    /// prediction: pose predicted, map not updated.
    Jump,
    /// The normal equations were singular (nothing to match against): pose predicted.
    Degenerate,
}

impl Status {
    /// True when the pose is a match the map supports (initialised or tracked).
    #[must_use]
    pub const fn is_ok(self) -> bool {
        matches!(self, Self::Initialised | Self::Tracked)
    }
}

/// The result of one revolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Pose estimate in the SLAM (map) frame.
    pub pose: PoseNed,
    /// Covariance of [x, y, ψ] [m², m², rad²]: σ̂²·H⁻¹ at the match on the finest level, σ̂² the
    /// mean squared residual; a large diagonal (1e6) when the match failed.
    pub covariance: Matrix3<f64>,
    /// Match score, 0-1 (see [`SlamConfig::min_score`]).
    pub score: f64,
    /// What happened.
    pub status: Status,
    /// True when this revolution was integrated into the map.
    pub map_updated: bool,
    /// Pose directions the scan did not constrain, 0-3 ([`degeneracy`]): along them the pose
    /// is the prediction. 0 when the revolution was not matched.
    pub free_directions: usize,
    /// How the scan constrained each pose direction (what a filter fusing the pose should
    /// trust it with, [`ScanConstraint::fusion_covariance`]); `None` when the revolution was
    /// not matched or had too few usable normals to say.
    pub constraint: Option<ScanConstraint>,
}

/// Counters since start, for the status report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct SlamCounters {
    /// Revolutions given to [`Slam::update`].
    pub revolutions: u64,
    /// Revolutions matched.
    pub tracked: u64,
    /// Revolutions that failed (any status but initialised / tracked).
    pub failed: u64,
    /// Map updates.
    pub map_updates: u64,
}

/// The SLAM state: the map levels and the current pose.
#[derive(Debug, Clone)]
pub struct Slam {
    config: SlamConfig,
    levels: Vec<OccupancyGrid>,
    surfels: surfels::Surfels,
    pose: PoseNed,
    /// Last accepted motion [dx, dy, dψ] (world frame) for the constant-velocity prediction.
    last_motion: [f64; 3],
    last_map_pose: Option<PoseNed>,
    counters: SlamCounters,
}

fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), SlamError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(SlamError::Parameter {
            name,
            value,
            expected,
        })
    }
}

impl Slam {
    /// SLAM with an unknown map placed by `geometry` (the finest level) and the pose at the
    /// origin with heading 0 (see [`Self::with_initial_pose`]).
    ///
    /// # Errors
    /// [`SlamError::Geometry`] for an empty grid, more than [`MAX_CELLS`] cells or a bad
    /// resolution / origin; [`SlamError::Parameter`] for a parameter out of range.
    pub fn new(config: SlamConfig, geometry: GridGeometry) -> Result<Self, SlamError> {
        let geo_err = |reason| SlamError::Geometry {
            rows: geometry.rows,
            cols: geometry.cols,
            resolution_m: geometry.resolution_m,
            reason,
        };
        if geometry.is_empty() {
            return Err(geo_err("no cells"));
        }
        if geometry
            .rows
            .checked_mul(geometry.cols)
            .is_none_or(|n| n > MAX_CELLS)
        {
            return Err(geo_err("too many cells"));
        }
        if !(geometry.resolution_m.is_finite() && geometry.resolution_m > 0.0) {
            return Err(geo_err("resolution must be finite and positive"));
        }
        if !geometry.origin_ned.iter().all(|v| v.is_finite()) {
            return Err(geo_err("origin must be finite"));
        }
        let c = &config;
        check(
            "levels",
            c.levels as f64,
            (1..=8).contains(&c.levels),
            "1 to 8",
        )?;
        check(
            "iterations",
            c.iterations as f64,
            (1..=100).contains(&c.iterations),
            "1 to 100",
        )?;
        let d = c.map_update_distance_m;
        check("map_update_distance_m", d, d >= 0.0, "≥ 0 m")?;
        let a = c.map_update_angle_rad;
        check("map_update_angle_rad", a, a >= 0.0, "≥ 0 rad")?;
        check("min_beams", c.min_beams as f64, c.min_beams >= 3, "≥ 3")?;
        check(
            "min_score",
            c.min_score,
            (0.0..=1.0).contains(&c.min_score),
            "0 to 1",
        )?;
        let w = c.prediction_weight;
        check("prediction_weight", w, w >= 0.0, "≥ 0")?;
        check("max_jump_m", c.max_jump_m, c.max_jump_m > 0.0, "> 0 m")?;
        check(
            "max_jump_rad",
            c.max_jump_rad,
            c.max_jump_rad > 0.0,
            "> 0 rad",
        )?;
        let l = c.log_odds;
        check("log_odds.hit", l.hit, l.hit > 0.0, "> 0")?;
        check("log_odds.miss", l.miss, l.miss < 0.0, "< 0")?;
        check("log_odds.clamp", l.clamp, l.clamp > 0.0, "> 0")?;
        let levels = (0..config.levels)
            .map(|k| {
                let f = 1usize << k;
                OccupancyGrid::unknown(GridGeometry::new(
                    geometry.rows.div_ceil(f),
                    geometry.cols.div_ceil(f),
                    geometry.resolution_m * f as f64,
                    geometry.origin_ned,
                ))
            })
            .collect();
        Ok(Self {
            config,
            levels,
            surfels: surfels::Surfels::new(geometry),
            pose: PoseNed::default(),
            last_motion: [0.0; 3],
            last_map_pose: None,
            counters: SlamCounters::default(),
        })
    }

    /// Sets the pose the first revolution is taken at (the SLAM frame's placement).
    #[must_use]
    pub fn with_initial_pose(mut self, pose: PoseNed) -> Self {
        self.pose = pose;
        self
    }

    /// The current pose estimate.
    #[must_use]
    pub fn pose(&self) -> PoseNed {
        self.pose
    }

    /// The map levels, finest first.
    #[must_use]
    pub fn levels(&self) -> &[OccupancyGrid] {
        &self.levels
    }

    /// Counters since start.
    #[must_use]
    pub fn counters(&self) -> SlamCounters {
        self.counters
    }

    /// The parameters.
    #[must_use]
    pub fn config(&self) -> &SlamConfig {
        &self.config
    }

    /// Processes one revolution. `odometry_hint` is a predicted pose in the SLAM frame at the
    /// scan's stamp (e.g. dead reckoning); without it the last motion is repeated (or the last
    /// pose kept, see [`SlamConfig::constant_velocity`]). Never panics on odd scans: they give
    /// [`Status::TooFewBeams`].
    pub fn update(&mut self, scan: &Scan, odometry_hint: Option<PoseNed>) -> Outcome {
        self.update_inner(scan, odometry_hint)
    }

    fn update_inner(&mut self, scan: &Scan, odometry_hint: Option<PoseNed>) -> Outcome {
        self.counters.revolutions += 1;
        let points = valid_points(scan);
        let hint = odometry_hint.filter(|p| p.to_vector().iter().all(|v| v.is_finite()));
        let prediction = hint.unwrap_or_else(|| {
            let m = if self.config.constant_velocity {
                self.last_motion
            } else {
                [0.0; 3]
            };
            PoseNed::new(
                self.pose.x_m + m[0],
                self.pose.y_m + m[1],
                self.pose.psi_rad + m[2],
            )
        });
        if points.len() < self.config.min_beams {
            return self.fail(prediction, Status::TooFewBeams, 0.0);
        }
        if self.last_map_pose.is_none() {
            self.integrate(self.pose, &points);
            self.counters.tracked += 1;
            let n = matcher::normal_equations(&self.levels[0], &points, self.pose);
            return Outcome {
                pose: self.pose,
                covariance: covariance(&n),
                score: score(&n, points.len()),
                status: Status::Initialised,
                map_updated: true,
                free_directions: 0,
                constraint: None,
            };
        }
        let known = self.known_weights(&points, prediction);
        let weak_share = if hint.is_some() {
            WEAK_SHARE_WITH_ODOMETRY
        } else {
            WEAK_SHARE
        };
        let normals = degeneracy::body_normals(&points);
        let constraint =
            degeneracy::constraint(&points, &normals, &known, prediction.psi_rad, weak_share);
        let weak = constraint.map_or_else(Vec::new, |c| c.weak());
        let Some((estimate, n)) = self.gauss_newton(&points, &normals, prediction, &weak) else {
            return self.fail(prediction, Status::Degenerate, 0.0);
        };
        let score = score(&n, points.len());
        let jump_m = estimate.distance_m(prediction);
        let jump_rad = wrap_pi(estimate.psi_rad - prediction.psi_rad).abs();
        if jump_m > self.config.max_jump_m || jump_rad > self.config.max_jump_rad {
            return self.fail(prediction, Status::Jump, score);
        }
        if score < self.config.min_score {
            return self.fail(prediction, Status::PoorMatch, score);
        }
        self.last_motion = [
            estimate.x_m - self.pose.x_m,
            estimate.y_m - self.pose.y_m,
            wrap_pi(estimate.psi_rad - self.pose.psi_rad),
        ];
        self.pose = estimate;
        self.counters.tracked += 1;
        let map_updated = self.last_map_pose.is_none_or(|m| {
            m.distance_m(estimate) >= self.config.map_update_distance_m
                || wrap_pi(m.psi_rad - estimate.psi_rad).abs() >= self.config.map_update_angle_rad
        });
        if map_updated {
            self.integrate(estimate, &points);
        }
        Outcome {
            pose: estimate,
            covariance: covariance(&n),
            score,
            status: Status::Tracked,
            map_updated,
            free_directions: weak.len(),
            constraint,
        }
    }

    /// The coarse-to-fine Gauss–Newton match of body-frame points from `start` against the
    /// current map, without changing anything (what [`Self::update`] does before its checks):
    /// the pose and its score (see [`SlamConfig::min_score`]); `None` when the normal equations
    /// are singular. For benchmarks and diagnostics beside [`correlative_match`].
    #[must_use]
    pub fn match_points(&self, points_body: &[[f64; 2]], start: PoseNed) -> Option<(PoseNed, f64)> {
        let known = self.known_weights(points_body, start);
        let normals = degeneracy::body_normals(points_body);
        let weak = degeneracy::weak_directions(points_body, &normals, &known, start.psi_rad);
        self.gauss_newton(points_body, &normals, start, &weak)
            .map(|(p, n)| (p, score(&n, points_body.len())))
    }

    /// How far the map knows a surface where each body point falls from `pose`: 2M − 1
    /// clamped to 0-1 on the second level (cells twice the finest, so a prediction a few
    /// centimetres off still finds the wall it saw), 0 where the map is unknown or free. Only
    /// such points constrain the match ([`degeneracy`]): a wall just come into range is not
    /// in the map yet, and its normals say nothing about where the pose is in it.
    fn known_weights(&self, points_body: &[[f64; 2]], pose: PoseNed) -> Vec<f64> {
        let grid = &self.levels[1.min(self.levels.len() - 1)];
        points_body
            .iter()
            .map(|&[bx, by]| {
                let (x, y) = pose.body_to_ned(bx, by);
                grid.interpolate(x, y)
                    .filter(|(m, _)| m.is_finite())
                    .map_or(0.0, |(m, _)| (2.0 * m - 1.0).clamp(0.0, 1.0))
            })
            .collect()
    }

    fn gauss_newton(
        &self,
        points_body: &[[f64; 2]],
        normals_body: &[Option<[f64; 2]>],
        start: PoseNed,
        weak: &[nalgebra::Vector3<f64>],
    ) -> Option<(PoseNed, matcher::Normal)> {
        let mut estimate = start;
        for grid in self.levels.iter().rev() {
            estimate =
                matcher::gauss_newton(grid, points_body, estimate, self.config.iterations, weak)?;
        }
        if self.config.point_to_line {
            // Without enough centroids yet (the first revolutions) the grid match stands.
            if let Some(refined) = surfels::refine(
                &self.surfels,
                points_body,
                normals_body,
                estimate,
                weak,
                start,
                self.config.prediction_weight,
            ) {
                estimate = refined;
            }
        }
        Some((
            estimate,
            matcher::normal_equations(&self.levels[0], points_body, estimate),
        ))
    }

    fn fail(&mut self, prediction: PoseNed, status: Status, score: f64) -> Outcome {
        self.counters.failed += 1;
        self.pose = prediction;
        Outcome {
            pose: prediction,
            covariance: Matrix3::identity() * 1e6,
            score,
            status,
            map_updated: false,
            free_directions: 0,
            constraint: None,
        }
    }

    fn integrate(&mut self, pose: PoseNed, points_body: &[[f64; 2]]) {
        let ends: Vec<[f64; 2]> = points_body
            .iter()
            .map(|&[bx, by]| {
                let (x, y) = pose.body_to_ned(bx, by);
                [x, y]
            })
            .collect();
        for grid in &mut self.levels {
            grid.integrate([pose.x_m, pose.y_m], &ends, self.config.log_odds);
        }
        self.surfels.add(&ends);
        self.last_map_pose = Some(pose);
        self.counters.map_updates += 1;
    }
}

/// Body-frame endpoints [x forward, y starboard] of the beams with a finite range within the
/// sensor's limits and a finite angle.
#[must_use]
pub fn valid_points(scan: &Scan) -> Vec<[f64; 2]> {
    let (lo, hi) = (scan.range_min_m, scan.range_max_m);
    scan.beams
        .iter()
        .filter_map(|b| {
            let r = b.range_m?;
            let ok = r.is_finite() && b.angle_body_rad.is_finite() && r >= lo && r <= hi;
            ok.then(|| {
                let (s, c) = b.angle_body_rad.sin_cos();
                [r * c, r * s]
            })
        })
        .collect()
}

fn score(n: &matcher::Normal, points: usize) -> f64 {
    if points == 0 {
        0.0
    } else {
        n.occupied_sum / points as f64
    }
}

fn covariance(n: &matcher::Normal) -> Matrix3<f64> {
    let dof = n.count.saturating_sub(3).max(1) as f64;
    let sigma2 = n.residual_sq / dof;
    n.hessian
        .try_inverse()
        .filter(|m| m.iter().all(|v| v.is_finite()))
        .map_or_else(|| Matrix3::identity() * 1e6, |inv| inv * sigma2)
}

#[cfg(test)]
mod tests;
