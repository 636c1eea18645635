//! Where the pilot's pose comes from ([`PoseSource`], parameter `POSE_SOURCE`), SLAM as the
//! daemon's pose source with its lost / regained tracking state ([`SlamTracker`]), and what the
//! SLAM pose source shares between the daemon and the simulator's lock-step runner: the SLAM
//! map set-up for a chart ([`slam_map`]), the observer's prediction as SLAM's odometry hint
//! ([`hint`]) and the names of SLAM's outcomes. Pure: no IO, no clock.

pub mod fusion;
pub mod hint;
pub mod slam_map;
pub mod source;
pub mod tracker;

pub use fusion::slam_measurement;
pub use hint::observer_hint;
pub use slam_map::{map_geometry, MAP_MARGIN_M, SLAM_RESOLUTION_M};
pub use source::PoseSource;
pub use tracker::{Revolution, SlamTracker, TrackEvent};

use crate::slam::Status;

/// The snake-case name of a SLAM status, as in the runner's report and the daemon's texts.
#[must_use]
pub fn status_name(s: Status) -> &'static str {
    match s {
        Status::Initialised => "initialised",
        Status::Tracked => "tracked",
        Status::TooFewBeams => "too_few_beams",
        Status::PoorMatch => "poor_match",
        Status::Jump => "jump",
        Status::Degenerate => "degenerate",
    }
}

#[cfg(test)]
pub(crate) mod tests;
