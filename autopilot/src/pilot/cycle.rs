//! [`Pilot`]: one control cycle of the autopilot.

use super::io::{Activity, Event, Inputs, Outputs, Telemetry};
use super::navigation::{Navigation, ReplanPolicy};
use super::proximity_stop::{ProximityStop, ProximityStopParams, StopDecision};
use super::sequence::{DockParams, Sequencer};
use super::task::Task;
use crate::actuation::ThrusterCommand;
use crate::allocation::{self, Allocator, Mode, Outcome, Previous};
use crate::control::{Gains, Pd};
use crate::frames::{ForceBody, PoseNed, VelocityBody};
use crate::map::{CostParams, MapParams};
use crate::observer::{Observer, ObserverError, ObserverParams, UpdateOutcome};
use crate::plan::PlannerParams;
use crate::time::Instant;
use crate::vessel::VesselParams;
use crate::world::GridGeometry;

/// The longest time a cycle's rate limits count since the last one [s]: two periods of the
/// 50 Hz cycle. A cycle after a stall changes the thrust no more than two on-time cycles would.
pub const MAX_RATE_DT_S: f64 = 0.04;

/// Everything a [`Pilot`] is built from.
#[derive(Debug, Clone)]
pub struct PilotConfig {
    /// Extent and resolution of the map the pilot keeps.
    pub geometry: GridGeometry,
    /// The vessel.
    pub vessel: VesselParams,
    /// Allocation mode.
    pub mode: Mode,
    /// The mission.
    pub tasks: Vec<Task>,
    /// Map-layer parameters.
    pub map: MapParams,
    /// Cost-map parameters.
    pub cost: CostParams,
    /// Planner parameters.
    pub planner: PlannerParams,
    /// When to replan.
    pub replan: ReplanPolicy,
    /// Allocation parameters (layout and limits are taken from `vessel` by [`PilotConfig::new`]).
    pub allocation: allocation::Config,
    /// PD gains (eq. 5.5: K_p = 1.5 I, K_d = 4 I) and output limits.
    pub gains: Gains,
    /// Observer noise model, gate and latency history.
    pub observer: ObserverParams,
    /// Docking and path-following parameters.
    pub dock: DockParams,
    /// The ultrasonic stop.
    pub proximity_stop: ProximityStopParams,
}

impl PilotConfig {
    /// Defaults for everything but the map, vessel, mode and mission.
    #[must_use]
    pub fn new(geometry: GridGeometry, vessel: VesselParams, mode: Mode, tasks: Vec<Task>) -> Self {
        let mut alloc = allocation::Config {
            layout: vessel.layout,
            ..Default::default()
        };
        alloc.limits.thrust_max_n = vessel
            .limits
            .max_forward_thrust_n
            .min(vessel.limits.max_reverse_thrust_n);
        alloc.limits.angle_rate_rad_per_s = vessel.limits.servo_rate_radps;
        Self {
            geometry,
            vessel,
            mode,
            tasks,
            map: MapParams::default(),
            cost: CostParams::default(),
            planner: PlannerParams::default(),
            replan: ReplanPolicy::default(),
            allocation: alloc,
            gains: Gains::default(),
            observer: ObserverParams::default(),
            dock: DockParams::default(),
            proximity_stop: ProximityStopParams::default(),
        }
    }
}

/// Why a pilot could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PilotError {
    /// The map could not be set up.
    #[error("map: {0}")]
    Map(#[from] crate::map::LayerError),
    /// The allocator could not be set up.
    #[error("allocation: {0}")]
    Allocation(#[from] allocation::Error),
    /// The observer could not be set up.
    #[error("observer: {0}")]
    Observer(#[from] ObserverError),
}

/// The autopilot core: call [`Pilot::step`] once per control cycle.
pub struct Pilot {
    nav: Navigation,
    allocator: Box<dyn Allocator>,
    sequencer: Sequencer,
    observer: Observer,
    pd: Pd,
    stop: ProximityStop,
    /// What the sequencer did last cycle (the ultrasonic stop watches travelling activities).
    last_activity: Activity,
    vessel: VesselParams,
    /// τ of the applied thrust reported last cycle (start of the interval being predicted).
    last_applied: Option<ForceBody>,
    last_step: Option<Instant>,
    last_command: ThrusterCommand,
    fallbacks: u64,
}

impl Pilot {
    /// A pilot with an all-unknown map, at the first task.
    ///
    /// # Errors
    /// [`PilotError`] for a bad map geometry or allocation parameters.
    pub fn new(cfg: PilotConfig) -> Result<Self, PilotError> {
        let nav = Navigation::new(cfg.geometry, cfg.map, cfg.cost, cfg.planner, cfg.replan)?;
        let allocator = allocation::allocator_for(cfg.mode, cfg.allocation)?;
        let mut sequencer = Sequencer::new(cfg.tasks, cfg.dock);
        sequencer.set_can_sway(allocator.capabilities().can_sway);
        sequencer.set_can_yaw_in_place(allocator.capabilities().can_yaw_in_place);
        Ok(Self {
            nav,
            allocator,
            sequencer,
            observer: Observer::new(cfg.vessel, cfg.observer)?,
            pd: Pd::new(cfg.gains),
            stop: ProximityStop::new(cfg.proximity_stop),
            last_activity: Activity::WaitingForPose,
            vessel: cfg.vessel,
            last_applied: None,
            last_step: None,
            last_command: ThrusterCommand::default(),
            fallbacks: 0,
        })
    }

    /// The command that actually went out this cycle when it was not the one [`Pilot::step`]
    /// returned (neutral: disarmed, no fresh pose, or a cycle that overran): the next cycle's
    /// rate limits start from it, so thrust comes back at the allocator's rates rather than
    /// jumping to where the pilot's own command had got to.
    pub fn command_sent(&mut self, sent: ThrusterCommand) {
        self.last_command = sent;
    }

    /// Sets the ultrasonic stop distance [m] (see [`ProximityStop::set_stop_distance`]).
    pub fn set_proximity_stop_distance(&mut self, distance_m: f64) {
        self.stop.set_stop_distance(distance_m);
    }

    /// The ultrasonic stop (its parameters and trip count).
    #[must_use]
    pub fn proximity_stop(&self) -> &ProximityStop {
        &self.stop
    }

    /// The navigation stage (map, cost map, path).
    #[must_use]
    pub fn navigation(&self) -> &Navigation {
        &self.nav
    }

    /// Replaces the mission (see [`Sequencer::replace_tasks`]): the daemon calls this when the
    /// operator changes mode, uploads a mission or sends a go-to or dock command.
    pub fn replace_tasks(&mut self, tasks: Vec<Task>) {
        self.sequencer.replace_tasks(tasks);
    }

    /// The vessel the pilot was set up for (its thruster layout turns a command into τ).
    #[must_use]
    pub fn vessel(&self) -> &VesselParams {
        &self.vessel
    }

    /// Changes the observer's parameters, keeping its estimate ([`Observer::retune`]).
    ///
    /// # Errors
    /// [`ObserverError::InvalidParameter`] for a bad parameter; nothing changes then.
    pub fn retune_observer(&mut self, params: ObserverParams) -> Result<(), ObserverError> {
        self.observer.retune(params)
    }

    /// The observer (its estimate and counters of rejected inputs).
    #[must_use]
    pub fn observer(&self) -> &Observer {
        &self.observer
    }

    /// One control cycle at time `now`.
    pub fn step(&mut self, now: Instant, inputs: &Inputs<'_>) -> Outputs {
        let mut events = Vec::new();
        self.observe(now, inputs, &mut events);
        // Rate limits allow `rate · dt` of change: after a stall (a cycle that overran, ticks
        // skipped) at most what two on-time cycles would allow, so a late cycle cannot burst.
        let dt_s = self
            .last_step
            .map_or(0.0, |t| now.saturating_since(t).as_secs_f64())
            .min(MAX_RATE_DT_S);
        self.last_step = Some(now);
        let Some(estimate) = self.observer.estimate() else {
            self.last_command = ThrusterCommand::default();
            return self.outputs(
                Activity::WaitingForPose,
                None,
                None,
                ForceBody::default(),
                ForceBody::default(),
                events,
            );
        };
        let (pose, velocity) = (estimate.pose, estimate.velocity);
        // The ultrasonic stop judges this cycle's readings against the path followed so far
        // (before they are mapped and the path is replanned around them).
        let stop = self.stop.check(
            now,
            pose,
            velocity,
            inputs.ranges,
            self.last_activity,
            self.nav.path().map(|p| p.points.as_slice()),
        );
        // Map update → sequencer (plans on demand, on a cost map rebuilt then) → PD → allocation.
        self.nav.sense(pose, inputs.scan, inputs.ranges);
        let mut demand = self
            .sequencer
            .step(now, pose, velocity, &mut self.nav, &mut events);
        match stop {
            StopDecision::Clear => {}
            StopDecision::Tripped { at, message } => {
                // The detection is in the proximity layer already: the next plan avoids it.
                self.nav.clear_path();
                events.push(Event::Warning { message });
                demand.setpoint = at;
            }
            StopDecision::Holding { at } => demand.setpoint = at,
        }
        self.last_activity = demand.activity;
        let tau = self.pd.tau(demand.setpoint, pose, velocity);
        // Rate limits act on the command sent last cycle, not on the thrusters' lagged state
        // (`inputs.applied`, which is for the observer): limiting against the lagged state
        // would slow every change by the motor's time constant and stall below its minimum
        // thrust.
        let previous = Previous {
            command: self.last_command,
            dt_s,
        };
        let a = self
            .allocator
            .allocate(tau, (dt_s > 0.0).then_some(&previous));
        if !matches!(a.outcome, Outcome::Solved | Outcome::Clamped) {
            self.fallbacks += 1;
        }
        self.last_command = a.command;
        let mut out = self.outputs(
            demand.activity,
            Some((pose, velocity)),
            Some(demand.setpoint),
            tau,
            a.tau_achieved,
            events,
        );
        out.telemetry.item = self.sequencer.item();
        out
    }

    /// Observer: predicts to `now` with the applied thrust, then fuses the pose measurement.
    /// The applied thrust reported now ends the interval since the last cycle; the interval
    /// is predicted with the mean of the τ at its two ends (the thrusters move between them).
    /// Rejections are counted by the observer; a re-initialisation is reported as a warning.
    fn observe(&mut self, now: Instant, inputs: &Inputs<'_>, events: &mut Vec<Event>) {
        let applied = self.vessel.layout.force_of(&inputs.applied);
        let tau = match self.last_applied {
            Some(a) if a.is_finite() => ForceBody::new(
                0.5 * (a.x_n + applied.x_n),
                0.5 * (a.y_n + applied.y_n),
                0.5 * (a.n_nm + applied.n_nm),
            ),
            _ => applied,
        };
        self.last_applied = Some(applied);
        // A non-finite τ is counted and replaced by the previous one inside the observer.
        let _ = self.observer.predict(now, tau);
        if let Some(m) = inputs.pose {
            // Rejections leave the estimate unchanged and are counted in `observer()`.
            if let Ok(UpdateOutcome::Reset { .. }) = self.observer.update(m) {
                events.push(Event::Warning {
                    message: "observer re-initialised after consecutive rejected pose measurements"
                        .into(),
                });
            }
        }
    }

    fn outputs(
        &self,
        activity: Activity,
        state: Option<(PoseNed, VelocityBody)>,
        setpoint: Option<PoseNed>,
        tau_desired: ForceBody,
        tau_achieved: ForceBody,
        events: Vec<Event>,
    ) -> Outputs {
        let (plans, failures) = self.nav.plan_counts();
        let (pose, velocity) = state.unwrap_or_default();
        Outputs {
            command: self.last_command,
            events,
            telemetry: Telemetry {
                activity,
                item: self.sequencer.item(),
                pose,
                velocity,
                setpoint,
                tau_desired,
                tau_achieved,
                map_revision: self.nav.map().revision(),
                plans,
                plan_failures: failures,
                allocation_fallbacks: self.fallbacks,
                path_length_m: self.nav.path().map_or(0.0, |p| p.length_m),
            },
        }
    }
}
