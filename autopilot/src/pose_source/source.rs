//! [`PoseSource`]: the `POSE_SOURCE` parameter.

/// Where the pilot's pose comes from (parameter `POSE_SOURCE`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PoseSource {
    /// External positioning over MAVLink (ODOMETRY, VISION_POSITION_ESTIMATE, ATT_POS_MOCAP:
    /// a lab's motion capture, or the simulator's ground truth): `POSE_SOURCE = 0`.
    #[default]
    External,
    /// Lidar SLAM on the boat ([`super::SlamTracker`]); external pose messages are ignored:
    /// `POSE_SOURCE = 1`.
    Slam,
}

impl PoseSource {
    /// The parameter's name.
    pub const PARAM: &'static str = "POSE_SOURCE";

    /// The source a `POSE_SOURCE` value selects (values are 0 or 1; the registry keeps them in
    /// range, anything from 0.5 up is SLAM).
    #[must_use]
    pub fn from_param(value: f64) -> Self {
        if value >= 0.5 {
            Self::Slam
        } else {
            Self::External
        }
    }

    /// The parameter value of this source.
    #[must_use]
    pub const fn param_value(self) -> f64 {
        match self {
            Self::External => 0.0,
            Self::Slam => 1.0,
        }
    }

    /// The name in words (`external`, `slam`), as the daemon's `--pose-source` takes it.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::External => "external",
            Self::Slam => "slam",
        }
    }
}

impl std::str::FromStr for PoseSource {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "external" | "mavlink" | "0" => Ok(Self::External),
            "slam" | "1" => Ok(Self::Slam),
            _ => Err(format!(
                "pose source {s:?}: expected external (MAVLink positioning) or slam"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_values_and_names_round_trip() {
        for s in [PoseSource::External, PoseSource::Slam] {
            assert_eq!(PoseSource::from_param(s.param_value()), s);
            assert_eq!(s.name().parse::<PoseSource>(), Ok(s));
        }
        assert!("gps".parse::<PoseSource>().unwrap_err().contains("slam"));
    }
}
