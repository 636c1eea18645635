//! What the pilot takes in and gives out each control cycle.

use crate::actuation::ThrusterCommand;
use crate::frames::{ForceBody, PoseNed, VelocityBody};
use crate::sensors::{Range, Scan};
use crate::time::Instant;
use serde::{Deserialize, Serialize};

/// A pose measurement (SLAM or external positioning) with the time it was taken.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseMeasurement {
    /// When the pose was measured (may be earlier than the cycle: latency).
    pub stamp: Instant,
    /// The measured pose.
    pub pose: PoseNed,
    /// Its noise covariance over [x, y, ψ] [m², m·rad, rad²], when the source knows it (SLAM
    /// along directions its scan barely constrains); `None`: the observer's configured noise
    /// ([`crate::observer::ObserverParams::pose_sigma_m`], `heading_sigma_rad`). One that is not
    /// finite, symmetric and positive definite is not used (the configured noise is).
    #[serde(default)]
    pub covariance: Option<[[f64; 3]; 3]>,
}

impl PoseMeasurement {
    /// A measurement with the observer's configured noise.
    #[must_use]
    pub const fn new(stamp: Instant, pose: PoseNed) -> Self {
        Self {
            stamp,
            pose,
            covariance: None,
        }
    }
}

/// Inputs of one control cycle: whatever arrived since the previous cycle.
#[derive(Debug, Clone, Copy, Default)]
pub struct Inputs<'a> {
    /// The latest complete lidar revolution, if a new one arrived.
    pub scan: Option<&'a Scan>,
    /// Ultrasonic readings that arrived (any number, in arrival order).
    pub ranges: &'a [Range],
    /// A new pose measurement, if one arrived.
    pub pose: Option<PoseMeasurement>,
    /// The thrust actually applied since the previous cycle (after the boat's limits), for the
    /// observer's prediction.
    pub applied: ThrusterCommand,
}

/// What the pilot is doing, for telemetry and reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Activity {
    /// No pose yet: thrusters neutral.
    WaitingForPose,
    /// Station keeping at the current pose.
    Hold,
    /// Frontier exploration.
    Explore,
    /// Returning to the start after exploring (thesis Fig. 6.1b).
    Return,
    /// Following the planned path to a mission goal.
    Transit,
    /// Aligning to the dock heading at the staging pose.
    Approach,
    /// Gliding in along the dock heading.
    Final,
    /// Docked and holding at the berth.
    Docked,
    /// Leaving a berth along the reverse approach.
    TakeOff,
    /// Every mission item is done.
    Done,
}

/// Something that happened this cycle, for the mission layer and the logs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Event {
    /// Mission item `index` started.
    ItemStarted {
        /// Item index.
        index: usize,
    },
    /// Mission item `index` was reached / completed.
    ItemReached {
        /// Item index.
        index: usize,
    },
    /// The boat settled at a berth within tolerance.
    DockComplete {
        /// Item index.
        index: usize,
        /// The berth pose.
        berth: PoseNed,
    },
    /// Exploration finished (no reachable frontier left).
    ExplorationDone {
        /// Share of the map known at that point, 0..1.
        known_fraction: f64,
    },
    /// An item was given up, with the reason in words.
    Aborted {
        /// Item index.
        index: usize,
        /// Why.
        reason: String,
    },
    /// The whole mission is done.
    MissionComplete,
    /// Something went wrong that the pilot coped with (planner failure, allocation fallback),
    /// in words; also counted in the telemetry.
    Warning {
        /// What.
        message: String,
    },
}

/// A snapshot of the pilot's state after the cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Telemetry {
    /// What the pilot is doing.
    pub activity: Activity,
    /// Mission item being worked on.
    pub item: Option<usize>,
    /// Estimated pose η̂.
    pub pose: PoseNed,
    /// Estimated velocity ν̂.
    pub velocity: VelocityBody,
    /// Setpoint η_d given to the controller this cycle.
    pub setpoint: Option<PoseNed>,
    /// Desired generalised force τ_d from the controller.
    pub tau_desired: ForceBody,
    /// τ the allocated command produces.
    pub tau_achieved: ForceBody,
    /// Map revision (changes whenever a cell changes).
    pub map_revision: u64,
    /// Plans computed so far.
    pub plans: u64,
    /// Planner failures so far.
    pub plan_failures: u64,
    /// Allocation fallbacks or rejections so far.
    pub allocation_fallbacks: u64,
    /// Length of the current path [m].
    pub path_length_m: f64,
}

/// Outputs of one control cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct Outputs {
    /// The thruster command to send.
    pub command: ThrusterCommand,
    /// What happened this cycle.
    pub events: Vec<Event>,
    /// State after the cycle.
    pub telemetry: Telemetry,
}
