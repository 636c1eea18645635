//! How much the observer should trust a SLAM pose: a match constrains the pose only as far as
//! the scan's surfaces do ([`ScanConstraint`]). Along a direction they barely constrain (the
//! position along a corridor of parallel quays, seen through a few points across it) a match
//! moves by centimetres, and fused with the noise of a well-constrained match that goes into
//! the observer's velocity and bias, which then carry the pose off while the direction is
//! free. So the measurement's covariance grows along such directions as their information
//! shrinks (inversely with the direction's share of the normals' energy, up to
//! [`FULL_SHARE`]).
//!
//! Along free directions the match kept the observer's own prediction (zero innovation). They
//! are fused with the plain noise, not an infinite one: a covariance left to grow there lets
//! the first constrained match after a free stretch, made against map parts written while
//! free, pull the velocity hard. Measured in the docking bench with SLAM (n = 60, seed 1,
//! fixed / mode 1, 2026-12-22, with the point-to-line finish and the prediction's weight, before
//! the slower bias): 1 m along free directions 73 / 75 %, the plain noise 95 / 92 %.

use crate::pilot::PoseMeasurement;
use crate::slam::{Outcome, ScanConstraint};
use crate::time::Instant;
use nalgebra::{Matrix3, Vector3};

/// Position noise of a well-constrained SLAM pose [m] (the observer's default pose σ).
pub const SLAM_POSE_SIGMA_M: f64 = 0.01;
/// Heading noise of a well-constrained SLAM pose [rad] (the observer's default, 0.5°).
pub const SLAM_HEADING_SIGMA_RAD: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// A direction with at least this share of the scan normals' energy is well constrained (a
/// corner seen from its middle gives each translation about 0.5). Without the growth the bench
/// above docks 87 / 88 % (with everything else of 2026-12-22), with it 95 / 97 %.
pub const FULL_SHARE: f64 = 0.25;

/// The covariance [m², m·rad, rad²] to fuse a pose matched under `constraint` with.
#[must_use]
pub fn slam_covariance(constraint: &ScanConstraint) -> Matrix3<f64> {
    let base = Matrix3::from_diagonal(&Vector3::new(
        SLAM_POSE_SIGMA_M.powi(2),
        SLAM_POSE_SIGMA_M.powi(2),
        SLAM_HEADING_SIGMA_RAD.powi(2),
    ));
    constraint.fusion_covariance(base, SLAM_POSE_SIGMA_M, FULL_SHARE)
}

/// The pose measurement of a trusted SLAM outcome stamped `stamp`: its pose, with
/// [`slam_covariance`] when the outcome says how the scan constrained it (else the observer's
/// configured noise).
#[must_use]
pub fn slam_measurement(stamp: Instant, outcome: &Outcome) -> PoseMeasurement {
    PoseMeasurement {
        stamp,
        pose: outcome.pose,
        covariance: outcome.constraint.map(|c| slam_covariance(&c).into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slam::WEAK_SHARE_WITH_ODOMETRY as WEAK_SHARE;

    fn constraint(shares: [f64; 3]) -> ScanConstraint {
        ScanConstraint {
            directions_world: [Vector3::x(), Vector3::y(), Vector3::z()],
            shares,
            weak_share: WEAK_SHARE,
        }
    }

    #[test]
    fn the_noise_grows_along_weakly_constrained_directions_only() {
        let well = slam_covariance(&constraint([0.5, 0.4, 0.3]));
        // Well constrained: the base noise (1 cm, 0.5°), to 1e-12 m².
        assert!((well[(0, 0)] - 1e-4).abs() < 1e-12, "{well}");
        assert!((well[(1, 1)] - 1e-4).abs() < 1e-12, "{well}");
        let weak = slam_covariance(&constraint([0.5, 0.1, 0.3]));
        // Share 0.1 of 0.25: σ² = 1e-4 · (1 + 0.25 / 0.1 − 1) = 2.5e-4 m² along y, to 1e-12.
        assert!((weak[(1, 1)] - 2.5e-4).abs() < 1e-12, "{weak}");
        assert!((weak[(0, 0)] - 1e-4).abs() < 1e-12, "{weak}");
        // A free direction (below the weak share) keeps the base noise.
        let free = slam_covariance(&constraint([0.5, WEAK_SHARE * 0.5, 0.3]));
        assert!((free[(1, 1)] - 1e-4).abs() < 1e-12, "{free}");
    }

    #[test]
    fn a_matched_outcome_carries_its_covariance_and_an_unmatched_one_none() {
        let mut out = Outcome {
            pose: crate::frames::PoseNed::new(1.0, 2.0, 0.3),
            covariance: Matrix3::identity(),
            score: 0.8,
            status: crate::slam::Status::Tracked,
            map_updated: false,
            free_directions: 0,
            constraint: Some(constraint([0.5, 0.1, 0.3])),
        };
        let m = slam_measurement(Instant::from_secs_f64(2.0), &out);
        assert_eq!(m.pose, out.pose);
        let c = m.covariance.expect("covariance");
        assert!((c[1][1] - 2.5e-4).abs() < 1e-12, "{c:?}");
        out.constraint = None;
        assert_eq!(slam_measurement(Instant::ZERO, &out).covariance, None);
    }
}
