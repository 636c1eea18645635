//! The mission as the pilot works through it: a list of tasks in NED metres and radians.
//! The daemon builds it from `mission` items, the simulator from a scenario.

use crate::frames::PoseNed;
use crate::sensors::UltrasonicPosition;
use serde::{Deserialize, Serialize};

/// How the boat is to lie at a berth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum DockAttitude {
    /// A heading [rad], NED, clockwise from north.
    Heading(f64),
    /// This side of the hull against the nearest quay edge in the map.
    Side(UltrasonicPosition),
}

/// One task of the mission.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Task {
    /// Explore until no reachable frontier is left, then return to where exploring began.
    Explore,
    /// Go to a point, optionally holding a heading there [rad].
    Goto {
        /// North [m].
        x_m: f64,
        /// East [m].
        y_m: f64,
        /// Heading at the point [rad], if any.
        heading_rad: Option<f64>,
    },
    /// Dock at a berth.
    Dock {
        /// North [m].
        x_m: f64,
        /// East [m].
        y_m: f64,
        /// Heading or side.
        attitude: DockAttitude,
    },
    /// Leave the current berth along the reverse of the approach.
    TakeOff,
    /// Hold the current pose for a while [s].
    Hold {
        /// How long [s].
        seconds: f64,
    },
}

impl Task {
    /// Short lower-case name for logs.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Task::Explore => "explore",
            Task::Goto { .. } => "goto",
            Task::Dock { .. } => "dock",
            Task::TakeOff => "takeoff",
            Task::Hold { .. } => "hold",
        }
    }

    /// A dock at a pose with a heading.
    #[must_use]
    pub fn dock_at(berth: PoseNed) -> Self {
        Task::Dock {
            x_m: berth.x_m,
            y_m: berth.y_m,
            attitude: DockAttitude::Heading(berth.psi_rad),
        }
    }
}
