//! The `"slam"` section of `report.json` (runs with `pose = "slam"`): how far the SLAM pose was
//! from the ground truth, revolution by revolution, and whether it diverged.

use super::summary::CycleCpu;
use serde::{Deserialize, Serialize};

/// SLAM accuracy over one run. Errors are SLAM's pose after each lidar revolution (the match,
/// or its prediction when the revolution was not trusted) against the true pose at the scan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlamSummary {
    /// Root mean square of the position error over the revolutions (absolute trajectory
    /// error; the SLAM frame is placed at the true start pose, so no alignment) [m].
    pub ate_rmse_m: f64,
    /// Root mean square of the wrapped heading error [deg].
    pub heading_rmse_deg: f64,
    /// Largest position error [m].
    pub max_position_error_m: f64,
    /// Largest heading error [deg].
    pub max_heading_error_deg: f64,
    /// True when the estimate was lost: a position error beyond
    /// [`SlamSummary::DIVERGED_POSITION_M`], a heading error beyond
    /// [`SlamSummary::DIVERGED_HEADING_DEG`], or revolutions not trusted for longer than
    /// [`SlamSummary::DIVERGED_UNTRUSTED_S`] in a row.
    pub diverged: bool,
    /// What made it diverge first, in words (null when it did not).
    pub diverged_reason: Option<String>,
    /// Revolutions given to SLAM.
    pub revolutions: u64,
    /// Revolutions SLAM did not trust (no pose given to the autopilot), status → count.
    pub untrusted: std::collections::BTreeMap<String, u64>,
    /// Longest run of untrusted revolutions [s].
    pub longest_untrusted_s: f64,
    /// Map updates (revolutions integrated into the SLAM map).
    pub map_updates: u64,
    /// Measured CPU time of one revolution (match and map update) [µs]. Varies run to run.
    pub revolution_cpu_us: CycleCpu,
}

impl SlamSummary {
    /// A position error beyond this is a divergence [m] (five times the docking tolerance).
    pub const DIVERGED_POSITION_M: f64 = 0.25;
    /// A heading error beyond this is a divergence [deg].
    pub const DIVERGED_HEADING_DEG: f64 = 5.0;
    /// Untrusted revolutions for longer than this in a row are a divergence [s]: the
    /// autopilot's pose timeout (`PilotVehicle::POSE_TIMEOUT_S`), after which it stops.
    pub const DIVERGED_UNTRUSTED_S: f64 = autopilot::onboard::PilotVehicle::POSE_TIMEOUT_S;
}
