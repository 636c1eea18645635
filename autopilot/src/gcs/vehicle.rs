//! The seam between the GCS link and the rest of the autopilot: the link reads a
//! [`VehicleState`] snapshot and hands [`VehicleCommand`]s to whatever implements [`Vehicle`].
//!
//! The autopilot core loop (map + planner + guidance + control, built elsewhere) implements
//! [`Vehicle`]: `state()` is its latest estimate and status, `command()` applies an operator
//! request and says whether it was taken, `take_events()` returns what happened since the last
//! call (STATUSTEXT lines, mission items reached). Until it exists the daemon runs
//! [`HoldVehicle`], which holds its pose and accepts modes and missions, so a ground station
//! can be exercised end to end.

use super::modes::Mode;
use crate::frames::{PoseNed, VelocityBody};
use crate::sensors::{Range, Scan};
use mission::{Dock, Plans, PointNed};

/// A snapshot of everything telemetry reports.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleState {
    /// Estimated pose in the local NED frame.
    pub pose: PoseNed,
    /// Estimated velocity in the body frame.
    pub velocity_body: VelocityBody,
    /// Armed (thrusters may move).
    pub armed: bool,
    /// Current mode.
    pub mode: Mode,
    /// Battery voltage [V], NaN if unknown.
    pub battery_voltage_v: f64,
    /// Mean thrust as a fraction of full thrust (VFR_HUD.throttle), 0..1.
    pub throttle: f64,
    /// Latest ultrasonic readings, one per sensor.
    pub ranges: Vec<Range>,
    /// Latest lidar revolution.
    pub scan: Option<Scan>,
    /// Mission item being executed.
    pub mission_seq: u16,
    /// True while a mission is being executed.
    pub mission_active: bool,
    /// True while berthed.
    pub docked: bool,
    /// True when the pose estimate is usable.
    pub pose_valid: bool,
    /// The planned path ahead, at most [`PATH_POINTS`] points from the boat to the goal
    /// (empty without a path).
    pub path: Vec<PointNed>,
}

/// Points of the path in telemetry (one MAP_PATH carries 16).
pub const PATH_POINTS: usize = 16;

impl VehicleState {
    /// A disarmed boat in Hold at `pose`.
    #[must_use]
    pub fn at(pose: PoseNed) -> Self {
        Self {
            pose,
            velocity_body: VelocityBody::default(),
            armed: false,
            mode: Mode::Hold,
            battery_voltage_v: f64::NAN,
            throttle: 0.0,
            ranges: Vec::new(),
            scan: None,
            mission_seq: 0,
            mission_active: false,
            docked: false,
            pose_valid: true,
            path: Vec::new(),
        }
    }
}

/// An operator request.
#[derive(Debug, Clone, PartialEq)]
pub enum VehicleCommand {
    /// Arm (true) or disarm; `force` skips pre-arm checks (COMPONENT_ARM_DISARM param2 21196).
    Arm {
        /// Arm or disarm.
        arm: bool,
        /// Skip checks.
        force: bool,
    },
    /// Change mode.
    SetMode(Mode),
    /// The stored plans changed (after a successful upload or clear).
    PlansChanged(Plans),
    /// Start the mission at item `first` (MISSION_START) and switch to Auto.
    StartMission {
        /// First item.
        first: u16,
    },
    /// Continue the mission at `seq` (DO_SET_MISSION_CURRENT).
    SetMissionCurrent(u16),
    /// Go to a point, then hold; heading NaN = free (DO_REPOSITION).
    GoTo {
        /// Target point.
        point: PointNed,
        /// Heading at the target [rad], NaN = free.
        heading_rad: f64,
    },
    /// Dock at a validated berth (guided MAV_CMD_SAUCER_NAV_DOCK).
    Dock(Dock),
    /// Return home (NAV_RETURN_TO_LAUNCH).
    ReturnHome,
    /// A new home point.
    SetHome(PointNed),
}

/// How the vehicle took a command (maps to MAV_RESULT).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Outcome {
    /// Done or started (MAV_RESULT_ACCEPTED).
    Accepted,
    /// Refused in this state, try later (MAV_RESULT_TEMPORARILY_REJECTED), with why.
    Rejected(String),
    /// Refused (MAV_RESULT_DENIED), with why.
    Denied(String),
}

/// Something that happened, for the ground station.
#[derive(Debug, Clone, PartialEq)]
pub enum VehicleEvent {
    /// A STATUSTEXT line (e.g. "Dock: complete").
    Text {
        /// MAV_SEVERITY value (3 error, 4 warning, 6 info).
        severity: u8,
        /// The words.
        text: String,
    },
    /// MISSION_ITEM_REACHED.
    ItemReached(u16),
}

/// The autopilot as seen from the GCS link.
pub trait Vehicle {
    /// The latest state.
    fn state(&self) -> VehicleState;
    /// Applies an operator request.
    fn command(&mut self, cmd: VehicleCommand) -> Outcome;
    /// Events since the last call.
    fn take_events(&mut self) -> Vec<VehicleEvent>;
    /// A pose from external positioning (ODOMETRY, VISION_POSITION_ESTIMATE, ATT_POS_MOCAP),
    /// received at `received` (time since the daemon started). The default ignores it.
    fn measure_pose(&mut self, received: std::time::Duration, pose: PoseNed) {
        let _ = (received, pose);
    }
}

/// A stand-in that holds its pose: modes, arming and missions are accepted and reported, nothing
/// moves. Used by the daemon until the core loop is wired in.
#[derive(Debug, Clone)]
pub struct HoldVehicle {
    state: VehicleState,
    plans: Plans,
    events: Vec<VehicleEvent>,
}

impl HoldVehicle {
    /// Holding at `pose`.
    #[must_use]
    pub fn new(pose: PoseNed, plans: Plans) -> Self {
        Self {
            state: VehicleState::at(pose),
            plans,
            events: Vec::new(),
        }
    }
}

impl Vehicle for HoldVehicle {
    fn state(&self) -> VehicleState {
        self.state.clone()
    }

    fn command(&mut self, cmd: VehicleCommand) -> Outcome {
        match cmd {
            VehicleCommand::Arm { arm, .. } => self.state.armed = arm,
            VehicleCommand::SetMode(m) => {
                if m == Mode::Auto && self.plans.mission.items.is_empty() {
                    return Outcome::Denied("Auto: no mission uploaded".to_owned());
                }
                self.state.mode = m;
                self.state.mission_active = m == Mode::Auto;
            }
            VehicleCommand::PlansChanged(p) => {
                self.plans = p;
                self.state.mission_seq = 0;
            }
            VehicleCommand::StartMission { first } => {
                if usize::from(first) >= self.plans.mission.items.len() {
                    return Outcome::Denied(format!("Mission: no item {first}"));
                }
                self.state.mission_seq = first;
                self.state.mode = Mode::Auto;
                self.state.mission_active = true;
            }
            VehicleCommand::SetMissionCurrent(seq) => {
                if usize::from(seq) >= self.plans.mission.items.len() {
                    return Outcome::Denied(format!("Mission: no item {seq}"));
                }
                self.state.mission_seq = seq;
            }
            VehicleCommand::GoTo { .. } | VehicleCommand::Dock(_) => {
                self.state.mode = if matches!(cmd, VehicleCommand::Dock(_)) {
                    Mode::Dock
                } else {
                    Mode::Guided
                };
                self.events.push(VehicleEvent::Text {
                    severity: 4,
                    text: "Stand-in vehicle: holding, the core loop is not running".to_owned(),
                });
            }
            VehicleCommand::ReturnHome => self.state.mode = Mode::Return,
            VehicleCommand::SetHome(_) => {}
        }
        Outcome::Accepted
    }

    fn take_events(&mut self) -> Vec<VehicleEvent> {
        std::mem::take(&mut self.events)
    }
}
