//! Where the autopilot's pose measurements come from in a run: `pose = "truth" | "slam"`.
//!
//! - `truth` (the default): the true pose with the scenario's seeded pose noise
//!   (`noise.pose_sigma_m`, `noise.pose_sigma_deg`) at `pose_rate_hz`, like external positioning
//!   (motion capture).
//! - `slam`: the pose of the lidar SLAM ([`autopilot::slam`]) after each lidar revolution (with
//!   the scenario's lidar noise); a revolution SLAM does not trust gives no pose.
//!
//! The default stays `truth` until SLAM docks as well as external positioning does in the
//! docking bench (issue 10's acceptance: within 2 percentage points in the fixed mode and mode
//! 1); see the runner's `slam_source` for what is measured. It does not yet:
//! `sim bench --maps autopilot/maps --n 10 --seed 1 --modes fixed,1` docked 10/10 (fixed) and
//! 9/10 (mode 1) within 5 cm and 3° with `--pose truth`, 7/10 and 7/10 with `--pose slam`. The 7
//! basin berths all dock with SLAM (ATE RMSE 7-33 mm, docks 5-43 mm from the berth); the 3
//! harbour berths all fail: SLAM diverges within seconds of the harbour's start, where the only
//! wall within the lidar's 6 m is one straight quay, which leaves the position along it free.

use super::fields::{bad, string};
use super::ScenarioError;
use serde::{Deserialize, Serialize};

/// The pose source of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PoseSource {
    /// Noisy ground truth at `pose_rate_hz` (external positioning).
    #[default]
    Truth,
    /// Lidar SLAM, one pose per trusted revolution.
    Slam,
}

impl PoseSource {
    /// Both sources, in the order the error message lists them.
    pub const ALL: [Self; 2] = [Self::Truth, Self::Slam];

    /// The name used in scenario files and on the command line.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Truth => "truth",
            Self::Slam => "slam",
        }
    }

    /// The source named `s` (`truth` or `slam`, exact).
    ///
    /// # Errors
    /// [`ScenarioError::Field`] naming `field` for any other text.
    pub fn from_name(field: &str, s: &str) -> Result<Self, ScenarioError> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| bad(field, format!("unknown pose source {s:?} (truth or slam)")))
    }
}

/// Reads the `pose` key of a scenario (absent: [`PoseSource::Truth`]).
pub(crate) fn parse(v: Option<&toml::Value>) -> Result<PoseSource, ScenarioError> {
    match v {
        None => Ok(PoseSource::default()),
        Some(v) => PoseSource::from_name("pose", string("pose", v)?),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_others_are_refused() {
        for p in PoseSource::ALL {
            assert_eq!(PoseSource::from_name("pose", p.name()).unwrap(), p);
        }
        assert_eq!(parse(None).unwrap(), PoseSource::Truth);
        let e = PoseSource::from_name("pose", "SLAM")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "scenario field `pose`: unknown pose source \"SLAM\" (truth or slam)"
        );
        let e = parse(Some(&toml::Value::Integer(1)))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`pose`") && e.contains("expected a string"),
            "{e}"
        );
    }
}
