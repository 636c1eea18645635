//! The simulated boat: hull + thrusters + collisions in a [`World`].
//!
//! [`step`] and [`step_force`] are the pure cores (state in, state out). [`Boat`] wraps them
//! for closed-loop tests:
//!
//! ```
//! use autopilot::actuation::ThrusterCommand;
//! use sim::{Boat, World};
//! let (world, info) = World::bundled("open").unwrap();
//! let mut boat = Boat::new(world, Default::default(), info.start).unwrap();
//! let ahead = ThrusterCommand { thrust_n: [0.0, 1.0, 1.0], angle_body_rad: [0.0; 3] };
//! boat.run(&ahead, 2.0); // 2 s at 100 Hz
//! assert!(boat.velocity().u_mps > 0.05 && boat.contacts() == 0);
//! ```
//!
//! Collisions: a move that would make the hull circle touch a blocking cell (occupied or low)
//! is cut at the touching point (less [`SKIN_M`]) and the hull stops dead (ν = 0). A contact
//! is counted when the hull is stopped while not already touching; it stays touching while it
//! is within 1 mm of an obstacle.

use crate::collision::SKIN_M;
use crate::hull::{self, HullState};
use crate::thrusters;
use crate::world::World;
use autopilot::actuation::ThrusterCommand;
use autopilot::frames::{ForceBody, PoseNed, VelocityBody};
use autopilot::time::Instant;
use autopilot::vessel::VesselParams;

/// Distance within which the hull counts as touching an obstacle [m].
const TOUCH_M: f64 = 1e-3;

/// Everything that changes during a simulation.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct BoatState {
    /// Pose and velocity of the hull.
    pub hull: HullState,
    /// What the thrusters actually do (thrust after lag, angle after servo).
    pub thrusters: ThrusterCommand,
    /// Contacts so far.
    pub contacts: u64,
    /// True when the hull touched an obstacle at the end of the last step.
    pub touching: bool,
}

/// What happened in one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    /// The hull moved freely.
    Free,
    /// The hull was stopped by an obstacle; `new_contact` when it was not touching before.
    Stopped {
        /// This stop began a new contact.
        new_contact: bool,
    },
}

/// Why a [`Boat`] could not be set up.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BoatError {
    /// The start pose puts the hull into an obstacle.
    #[error("start ({x_m}, {y_m}) m puts the hull (radius {radius_m} m) into an obstacle")]
    StartBlocked {
        /// North [m].
        x_m: f64,
        /// East [m].
        y_m: f64,
        /// Hull radius [m].
        radius_m: f64,
    },
    /// The start pose is not finite.
    #[error("start pose is not finite: {0:?}")]
    StartNotFinite(PoseNed),
    /// The time step is not in (0, 0.1] s or not a whole number of microseconds.
    #[error("time step {0} s: must be in (0, 0.1] s and a whole number of microseconds")]
    BadTimeStep(f64),
}

/// Thrusters then hull then collision, over `dt_s`, for a thruster command.
#[must_use]
pub fn step(
    world: &World,
    vessel: &VesselParams,
    state: BoatState,
    command: &ThrusterCommand,
    dt_s: f64,
) -> (BoatState, StepOutcome) {
    let thr = thrusters::step(&vessel.limits, state.thrusters, command, dt_s);
    // τ = T(α)f with the thrusters' actual state at the end of the step (eq. 4.1).
    let tau = vessel.layout.force_of(&thr);
    let (mut next, outcome) = step_force(world, vessel, state, tau, dt_s);
    next.thrusters = thr;
    (next, outcome)
}

/// Hull then collision over `dt_s` for a body force applied directly (no thruster model).
#[must_use]
pub fn step_force(
    world: &World,
    vessel: &VesselParams,
    state: BoatState,
    tau: ForceBody,
    dt_s: f64,
) -> (BoatState, StepOutcome) {
    let tau = if tau.is_finite() {
        tau
    } else {
        ForceBody::default()
    };
    let from = state.hull.pose;
    let mut hull = hull::step(vessel, state.hull, tau, dt_s);
    let r = vessel.hull_radius_m;
    let a = [from.x_m, from.y_m];
    let b = [hull.pose.x_m, hull.pose.y_m];
    let mut next = state;
    let outcome = match world.sweep_circle(a, b, r) {
        None => StepOutcome::Free,
        Some(t) => {
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            let t = (t - SKIN_M / len).max(0.0);
            hull.pose.x_m = a[0] + (b[0] - a[0]) * t;
            hull.pose.y_m = a[1] + (b[1] - a[1]) * t;
            hull.velocity = VelocityBody::default();
            StepOutcome::Stopped {
                new_contact: !state.touching,
            }
        }
    };
    next.hull = hull;
    // Touching starts with a stop and lasts while the hull stays within TOUCH_M of an obstacle.
    next.touching = matches!(outcome, StepOutcome::Stopped { .. })
        || (state.touching
            && world
                .clearance_m(hull.pose.x_m, hull.pose.y_m, r + TOUCH_M)
                .is_some());
    if let StepOutcome::Stopped { new_contact: true } = outcome {
        next.contacts += 1;
    }
    (next, outcome)
}

/// A boat in a world, stepped at a fixed rate (default 100 Hz). Owns its world.
#[derive(Debug, Clone)]
pub struct Boat {
    world: World,
    vessel: VesselParams,
    state: BoatState,
    dt_us: u64,
    steps: u64,
    invalid_commands: u64,
}

impl Boat {
    /// A boat at rest at `start`, thrusters off, stepping at 100 Hz.
    ///
    /// # Errors
    /// [`BoatError::StartBlocked`] when the hull would overlap an obstacle,
    /// [`BoatError::StartNotFinite`].
    pub fn new(world: World, vessel: VesselParams, start: PoseNed) -> Result<Self, BoatError> {
        if !(start.x_m.is_finite() && start.y_m.is_finite() && start.psi_rad.is_finite()) {
            return Err(BoatError::StartNotFinite(start));
        }
        let r = vessel.hull_radius_m;
        if world.circle_blocked(start.x_m, start.y_m, r) {
            return Err(BoatError::StartBlocked {
                x_m: start.x_m,
                y_m: start.y_m,
                radius_m: r,
            });
        }
        let state = BoatState {
            hull: HullState {
                pose: start,
                velocity: VelocityBody::default(),
            },
            ..BoatState::default()
        };
        Ok(Self {
            world,
            vessel,
            state,
            dt_us: 10_000,
            steps: 0,
            invalid_commands: 0,
        })
    }

    /// Sets the physics time step [s] (default 0.01 s = 100 Hz).
    ///
    /// # Errors
    /// [`BoatError::BadTimeStep`] outside (0, 0.1] s or not whole microseconds.
    pub fn with_time_step(mut self, dt_s: f64) -> Result<Self, BoatError> {
        let us = (dt_s * 1e6).round();
        if !(dt_s > 0.0 && dt_s <= 0.1) || (us - dt_s * 1e6).abs() > 1e-6 {
            return Err(BoatError::BadTimeStep(dt_s));
        }
        self.dt_us = us as u64;
        Ok(self)
    }

    /// One physics step with a thruster command. A command with a non-finite number is
    /// counted ([`Self::invalid_commands`]) and applied as off / hold (see `thrusters.rs`).
    pub fn step(&mut self, command: &ThrusterCommand) -> StepOutcome {
        if !thrusters::is_finite(command) {
            self.invalid_commands += 1;
        }
        let (s, o) = step(&self.world, &self.vessel, self.state, command, self.dt_s());
        self.state = s;
        self.steps += 1;
        o
    }

    /// One physics step with a body force applied directly to the hull (thrusters idle).
    pub fn step_force(&mut self, tau: ForceBody) -> StepOutcome {
        let (s, o) = step_force(&self.world, &self.vessel, self.state, tau, self.dt_s());
        self.state = s;
        self.steps += 1;
        o
    }

    /// Holds `command` for `duration_s` (rounded to whole steps); returns the steps taken.
    pub fn run(&mut self, command: &ThrusterCommand, duration_s: f64) -> u64 {
        let n = self.steps_for(duration_s);
        for _ in 0..n {
            self.step(command);
        }
        n
    }

    /// Holds the body force `tau` for `duration_s` (rounded to whole steps).
    pub fn run_force(&mut self, tau: ForceBody, duration_s: f64) -> u64 {
        let n = self.steps_for(duration_s);
        for _ in 0..n {
            self.step_force(tau);
        }
        n
    }

    fn steps_for(&self, duration_s: f64) -> u64 {
        if duration_s.is_finite() && duration_s > 0.0 {
            (duration_s / self.dt_s()).round() as u64
        } else {
            0
        }
    }

    /// The time step [s].
    #[must_use]
    pub fn dt_s(&self) -> f64 {
        self.dt_us as f64 * 1e-6
    }

    /// Simulated time since the start (steps × dt, exact in microseconds).
    #[must_use]
    pub fn time(&self) -> Instant {
        Instant::from_micros(self.steps * self.dt_us)
    }

    /// True pose η (NED).
    #[must_use]
    pub fn pose(&self) -> PoseNed {
        self.state.hull.pose
    }

    /// True velocity ν (body).
    #[must_use]
    pub fn velocity(&self) -> VelocityBody {
        self.state.hull.velocity
    }

    /// What the thrusters actually do now (after lag, servo limits, saturation).
    #[must_use]
    pub fn applied_thrust(&self) -> ThrusterCommand {
        self.state.thrusters
    }

    /// τ = T(α)f the thrusters produce now.
    #[must_use]
    pub fn applied_force(&self) -> ForceBody {
        self.vessel.layout.force_of(&self.state.thrusters)
    }

    /// Contacts with obstacles so far.
    #[must_use]
    pub fn contacts(&self) -> u64 {
        self.state.contacts
    }

    /// True when the hull is touching an obstacle.
    #[must_use]
    pub fn touching(&self) -> bool {
        self.state.touching
    }

    /// Commands with non-finite numbers received so far.
    #[must_use]
    pub fn invalid_commands(&self) -> u64 {
        self.invalid_commands
    }

    /// The whole state.
    #[must_use]
    pub fn state(&self) -> &BoatState {
        &self.state
    }

    /// The world.
    #[must_use]
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The vessel parameters.
    #[must_use]
    pub fn vessel(&self) -> &VesselParams {
        &self.vessel
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::world::TerrainGrid;

    fn walled_world() -> World {
        // 40 × 40 cells of 0.1 m, a wall along the north edge (row 0..2 ⇒ x ≥ 3.8 m).
        let mut text = String::new();
        for r in 0..40 {
            text.push_str(&if r < 2 {
                "#".repeat(40)
            } else {
                ".".repeat(40)
            });
            text.push('\n');
        }
        World::new(TerrainGrid::from_text(&text, 0.1, [0.0, 0.0]).unwrap())
    }

    #[test]
    fn pushing_into_a_wall_stops_at_the_face_and_counts_one_contact() {
        let mut boat = Boat::new(
            walled_world(),
            VesselParams::default(),
            PoseNed::new(2.0, 2.0, 0.0),
        )
        .unwrap();
        boat.run_force(ForceBody::new(3.0, 0.0, 0.0), 20.0);
        let r = VesselParams::default().hull_radius_m;
        // Centre stops at the face minus the radius (within 1 µm + skin).
        assert!(
            (boat.pose().x_m - (3.8 - r)).abs() < 1e-5,
            "{:?}",
            boat.pose()
        );
        assert_eq!(boat.contacts(), 1);
        assert!(boat.touching());
        assert_eq!(boat.velocity(), VelocityBody::default());
        // Backing off and hitting again is a second contact.
        boat.run_force(ForceBody::new(-3.0, 0.0, 0.0), 2.0);
        assert!(!boat.touching());
        boat.run_force(ForceBody::new(3.0, 0.0, 0.0), 10.0);
        assert_eq!(boat.contacts(), 2);
    }

    #[test]
    fn blocked_start_is_rejected() {
        let e = Boat::new(
            walled_world(),
            VesselParams::default(),
            PoseNed::new(3.7, 2.0, 0.0),
        );
        assert!(matches!(e, Err(BoatError::StartBlocked { .. })));
        let b = Boat::new(
            walled_world(),
            VesselParams::default(),
            PoseNed::new(1.0, 1.0, 0.0),
        );
        assert!(matches!(
            b.unwrap().with_time_step(0.0),
            Err(BoatError::BadTimeStep(_))
        ));
    }

    #[test]
    fn same_commands_same_result_and_time_is_exact() {
        let cmd = ThrusterCommand {
            thrust_n: [0.3, 0.8, -0.4],
            angle_body_rad: [1.57, -0.5, 2.6],
        };
        let run = || {
            let mut b = Boat::new(
                walled_world(),
                VesselParams::default(),
                PoseNed::new(1.0, 1.0, 0.3),
            )
            .unwrap();
            b.run(&cmd, 3.0);
            (b.pose(), b.velocity(), b.time())
        };
        let (p, v, t) = run();
        assert_eq!(run(), (p, v, t));
        assert_eq!(t.as_micros(), 3_000_000);
    }

    #[test]
    fn invalid_commands_are_counted_not_applied() {
        let mut b = Boat::new(
            walled_world(),
            VesselParams::default(),
            PoseNed::new(1.0, 1.0, 0.0),
        )
        .unwrap();
        let bad = ThrusterCommand {
            thrust_n: [f64::NAN, 0.0, 0.0],
            angle_body_rad: [0.0; 3],
        };
        b.run(&bad, 0.5);
        assert_eq!(b.invalid_commands(), 50);
        assert_eq!(b.pose(), PoseNed::new(1.0, 1.0, 0.0));
    }
}
