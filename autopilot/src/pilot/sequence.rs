//! Mission sequencing: which setpoint the controller gets, task by task — explore, transit,
//! approach (align at the staging pose), final (glide in along the dock heading), docked,
//! take-off (reverse of the approach), hold — with the events of each step.
//!
//! Docking follows DESIGN.md: the planner takes the boat to a staging pose outside the
//! inflation, the heading turns to the dock heading over the last metre (a blend, not the
//! thesis's step), the final approach moves the setpoint along the heading at a slow speed,
//! and "docked" means settled within tolerance for a while, not merely arrived. A final
//! approach that drifts backs out to the staging pose and tries again (3 times), then aborts.
//! (Stands in for `crate::sequencer` of issue 4 until it lands.)

use super::approach::{choose_staging, ApproachParams};
use super::explore::Frontiers;
use super::io::{Activity, Event};
use super::navigation::Navigation;
use super::task::{DockAttitude, Task};
use super::turn_first::{TurnFirst, TurnFirstParams};
use crate::frames::{wrap_pi, PoseNed, VelocityBody};
use crate::guidance::los_heading;
use crate::plan::setpoint::{clear_setpoint, setpoint};
use crate::plan::PointNed;
use crate::sensors::UltrasonicPosition;
use crate::time::Instant;

/// Docking and path-following parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DockParams {
    /// Preferred distance of the staging pose behind the berth, along the dock heading [m]
    /// (shorter or longer when the hull does not fit there, see `approach`).
    pub staging_m: f64,
    /// How the staging distance is chosen and checked for hull clearance.
    pub approach: ApproachParams,
    /// Speed of the setpoint on the final approach [m/s].
    pub final_speed_mps: f64,
    /// Speed of the setpoint on take-off [m/s].
    pub takeoff_speed_mps: f64,
    /// Settled: position error below this [m]…
    pub settle_position_m: f64,
    /// …heading error below this [rad]…
    pub settle_heading_rad: f64,
    /// …speed below this [m/s]…
    pub settle_speed_mps: f64,
    /// …for this long [s].
    pub settle_time_s: f64,
    /// Drift across the final-approach line that backs out [m].
    pub max_drift_m: f64,
    /// Final approaches tried before aborting.
    pub max_tries: u32,
    /// Look-ahead of the setpoint on the path [m] (near obstacles and near the goal).
    pub lookahead_m: f64,
    /// Extra look-ahead in open water [m]: the PD law's speed grows with the look-ahead, so
    /// the boat crosses open water faster and slows to [`DockParams::lookahead_m`] where an
    /// obstacle is within 0.6 m, or the goal within 1.5 m (guidance: speed reduced near obstacles
    /// and near the goal). Only for modes that can sway. Off (0) by default: at the higher
    /// speed a low obstacle seen at the ultrasonic sensors' 1 m is not avoided in time
    /// (sim/tests/low_obstacle.rs touches it with 0.4 m); with 0.8 m the bench's far harbour
    /// berths dock ~40 s sooner.
    pub open_water_lookahead_m: f64,
    /// A transit goal counts as reached within this [m].
    pub reached_m: f64,
    /// Give up a task when no path could be planned for this long [s].
    pub no_path_timeout_s: f64,
    /// Look before you go: a boat that can turn on the spot turns to the direction of travel
    /// before it moves outside its bow sensor's cone (open-water path following only).
    pub turn_first: TurnFirstParams,
}

impl Default for DockParams {
    fn default() -> Self {
        Self {
            staging_m: 1.2,
            approach: ApproachParams::default(),
            final_speed_mps: 0.1,
            takeoff_speed_mps: 0.15,
            settle_position_m: 0.03,
            settle_heading_rad: 1.5f64.to_radians(),
            settle_speed_mps: 0.04,
            settle_time_s: 2.0,
            max_drift_m: 0.2,
            max_tries: 3,
            lookahead_m: 0.8,
            open_water_lookahead_m: 0.0,
            reached_m: 0.25,
            no_path_timeout_s: 30.0,
            turn_first: TurnFirstParams::default(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Start,
    Explore {
        goal: Option<PointNed>,
        picked: Instant,
        best_m: f64,
        improved: Instant,
    },
    Return {
        to: PoseNed,
    },
    Transit {
        to: PointNed,
        heading: Option<f64>,
        dock: Option<(PoseNed, PoseNed)>,
    },
    Approach {
        berth: PoseNed,
        staging: PoseNed,
        since: Instant,
    },
    Final {
        berth: PoseNed,
        staging: PoseNed,
        started: Instant,
        settled: Option<Instant>,
    },
    TakeOff {
        berth: PoseNed,
        staging: PoseNed,
        started: Instant,
    },
    Hold {
        at: PoseNed,
        until: Instant,
    },
    Done {
        at: PoseNed,
    },
}

/// The sequencer's state.
#[derive(Debug, Clone)]
pub struct Sequencer {
    tasks: Vec<Task>,
    index: usize,
    phase: Phase,
    params: DockParams,
    frontiers: Frontiers,
    explore_origin: Option<PoseNed>,
    last_dock: Option<(PoseNed, PoseNed)>,
    tries: u32,
    no_path_since: Option<Instant>,
    hold_at: Option<PoseNed>,
    /// The last staging pose chosen: (map revision, berth, staging pose).
    staging_cache: Option<(u64, PoseNed, PoseNed)>,
    /// Whether the allocation mode can sway (false: no open-water look-ahead).
    can_sway: bool,
    /// Whether the allocation mode can turn on the spot (false: no turn-first).
    can_yaw_in_place: bool,
    turn_first: TurnFirst,
    /// The boat's speed over water this cycle [m/s] (the turn-first rule starts turns at rest).
    speed_mps: f64,
}

/// What the sequencer asks of the controller this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Demand {
    /// What it is doing.
    pub activity: Activity,
    /// The setpoint η_d.
    pub setpoint: PoseNed,
}

impl Sequencer {
    /// A sequencer at the start of `tasks`.
    #[must_use]
    pub fn new(tasks: Vec<Task>, params: DockParams) -> Self {
        Self {
            tasks,
            index: 0,
            phase: Phase::Start,
            params,
            frontiers: Frontiers::default(),
            explore_origin: None,
            last_dock: None,
            tries: 0,
            no_path_since: None,
            hold_at: None,
            staging_cache: None,
            can_sway: true,
            can_yaw_in_place: true,
            turn_first: TurnFirst::new(params.turn_first),
            speed_mps: 0.0,
        }
    }

    /// Tells the sequencer whether the allocation mode can produce a pure sway force. A boat
    /// that cannot (modes 2-4) turns in wide arcs and keeps the slow look-ahead in open water.
    pub fn set_can_sway(&mut self, can_sway: bool) {
        self.can_sway = can_sway;
    }

    /// Tells the sequencer whether the allocation mode can produce a pure yaw moment. A boat
    /// that cannot (modes 3 and 4) does not stop to turn before it goes (see `turn_first`).
    pub fn set_can_yaw_in_place(&mut self, can: bool) {
        self.can_yaw_in_place = can;
    }

    /// Turns on the spot before going (`turn_first`) so far.
    #[must_use]
    pub fn turns_first(&self) -> u64 {
        self.turn_first.turns()
    }

    /// Replaces the mission with `tasks`, started on the next cycle. The map, the frontier
    /// blacklist and the last berth (for a take-off) are kept. An empty list holds where the
    /// boat is, without a "mission complete" event.
    pub fn replace_tasks(&mut self, tasks: Vec<Task>) {
        self.tasks = tasks;
        self.index = 0;
        self.phase = Phase::Start;
        self.tries = 0;
        self.no_path_since = None;
        self.hold_at = None;
        self.turn_first.reset();
    }

    /// Index of the current task (`None` when done).
    #[must_use]
    pub fn item(&self) -> Option<usize> {
        (self.index < self.tasks.len()).then_some(self.index)
    }

    /// One cycle: the setpoint for the controller, events appended to `events`.
    pub fn step(
        &mut self,
        now: Instant,
        pose: PoseNed,
        velocity: VelocityBody,
        nav: &mut Navigation,
        events: &mut Vec<Event>,
    ) -> Demand {
        if self.phase == Phase::Start {
            self.begin(now, pose, nav, events);
        }
        let p = self.params;
        let speed = velocity.u_mps.hypot(velocity.v_mps);
        self.speed_mps = speed;
        match self.phase {
            Phase::Start => self.hold(pose),
            Phase::Done { at } => Demand {
                activity: Activity::Done,
                setpoint: at,
            },
            Phase::Hold { at, until } => {
                if now >= until {
                    self.finish(now, pose, nav, events);
                }
                Demand {
                    activity: Activity::Hold,
                    setpoint: at,
                }
            }
            Phase::Explore {
                goal,
                picked,
                best_m,
                improved,
            } => {
                let repick = goal.is_none()
                    || now.saturating_since(picked).as_secs_f64() > 2.0
                    || goal.is_some_and(|g| {
                        g.distance_m(PointNed::new(pose.x_m, pose.y_m)) < p.reached_m
                    });
                let mut goal = goal;
                let (mut picked, mut best_m, mut improved) = (picked, best_m, improved);
                if let Some(g) = goal {
                    let d = g.distance_m(PointNed::new(pose.x_m, pose.y_m));
                    if d < best_m - 0.1 {
                        best_m = d;
                        improved = now;
                    } else if now.saturating_since(improved).as_secs_f64() > 20.0 {
                        // No progress toward this frontier: never pick it again.
                        self.frontiers.blacklist(g);
                        goal = None;
                    }
                }
                if repick || goal.is_none() {
                    nav.refresh_cost(now);
                    let next = self.frontiers.next_goal(nav.map(), nav.cost(), pose);
                    if next != goal {
                        best_m = f64::INFINITY;
                        improved = now;
                    }
                    goal = next;
                    picked = now;
                }
                let Some(g) = goal else {
                    events.push(Event::ExplorationDone {
                        known_fraction: nav.known_fraction(),
                    });
                    let to = self.explore_origin.unwrap_or(pose);
                    self.phase = Phase::Return { to };
                    return self.hold(pose);
                };
                self.phase = Phase::Explore {
                    goal: Some(g),
                    picked,
                    best_m,
                    improved,
                };
                match self.follow(now, pose, nav, g, None, events) {
                    Some(sp) => Demand {
                        activity: Activity::Explore,
                        setpoint: sp,
                    },
                    None => {
                        self.frontiers.blacklist(g);
                        self.phase = Phase::Explore {
                            goal: None,
                            picked,
                            best_m,
                            improved,
                        };
                        self.hold(pose)
                    }
                }
            }
            Phase::Return { to } => {
                let target = PointNed::new(to.x_m, to.y_m);
                if target.distance_m(PointNed::new(pose.x_m, pose.y_m)) < p.reached_m {
                    self.finish(now, pose, nav, events);
                    return self.hold(pose);
                }
                match self.follow(now, pose, nav, target, None, events) {
                    Some(sp) => Demand {
                        activity: Activity::Return,
                        setpoint: sp,
                    },
                    None => self.stuck(now, pose, nav, events),
                }
            }
            Phase::Transit { to, heading, dock } => {
                // A side dock resolves its heading once the quay is in the map; the staging
                // pose follows the map as it fills (checked for hull clearance).
                let (to, heading, dock) = match (dock, self.tasks.get(self.index).copied()) {
                    (Some((b, _)), Some(Task::Dock { .. })) => {
                        let s = self.staging(nav, b);
                        (PointNed::new(s.x_m, s.y_m), Some(b.psi_rad), Some((b, s)))
                    }
                    (None, Some(Task::Dock { x_m, y_m, attitude })) => {
                        match self.berth_pose(nav, x_m, y_m, attitude) {
                            Some(b) => {
                                let s = self.staging(nav, b);
                                (PointNed::new(s.x_m, s.y_m), Some(b.psi_rad), Some((b, s)))
                            }
                            None => (to, heading, None),
                        }
                    }
                    _ => (to, heading, dock),
                };
                self.phase = Phase::Transit { to, heading, dock };
                let here = PointNed::new(pose.x_m, pose.y_m);
                let d = to.distance_m(here);
                if d < p.reached_m {
                    if let Some((berth, staging)) = dock {
                        self.phase = Phase::Approach {
                            berth,
                            staging,
                            since: now,
                        };
                        return Demand {
                            activity: Activity::Approach,
                            setpoint: staging,
                        };
                    }
                    if dock.is_none()
                        && matches!(self.tasks.get(self.index), Some(Task::Dock { .. }))
                    {
                        // Arrived near a side berth whose quay is still not in the map.
                        return self.abort(
                            now,
                            pose,
                            nav,
                            events,
                            "no quay edge found near the berth for a side dock",
                        );
                    }
                    let want = heading.unwrap_or(pose.psi_rad);
                    let sp = PoseNed::new(to.x_m, to.y_m, want);
                    if d < 0.15 && wrap_pi(want - pose.psi_rad).abs() < 5f64.to_radians() {
                        self.finish(now, pose, nav, events);
                    }
                    return Demand {
                        activity: Activity::Transit,
                        setpoint: sp,
                    };
                }
                match self.follow(now, pose, nav, to, heading, events) {
                    Some(sp) => Demand {
                        activity: Activity::Transit,
                        setpoint: sp,
                    },
                    None => self.stuck(now, pose, nav, events),
                }
            }
            Phase::Approach {
                berth,
                staging,
                since,
            } => {
                let e = pose.distance_m(staging);
                let eh = wrap_pi(staging.psi_rad - pose.psi_rad).abs();
                let waited = now.saturating_since(since).as_secs_f64();
                let settled = e < 0.08
                    && eh < 4f64.to_radians()
                    && speed < 0.05
                    && velocity.r_radps.abs() < 0.05;
                if settled || (waited > 20.0 && e < 0.2 && eh < 10f64.to_radians()) {
                    self.phase = Phase::Final {
                        berth,
                        staging,
                        started: now,
                        settled: None,
                    };
                }
                Demand {
                    activity: Activity::Approach,
                    setpoint: staging,
                }
            }
            Phase::Final {
                berth,
                staging,
                started,
                settled,
            } => {
                let t = now.saturating_since(started).as_secs_f64();
                let sp = along(staging, berth, p.final_speed_mps * t);
                // Drift is measured across the approach line (lagging behind the moving setpoint
                // is expected with a PD law) and in heading.
                let drifted = cross_track_m(staging, berth, pose) > p.max_drift_m
                    || wrap_pi(berth.psi_rad - pose.psi_rad).abs() > 20f64.to_radians();
                if drifted || t > 120.0 {
                    self.tries += 1;
                    if self.tries >= p.max_tries {
                        let why = format!(
                            "final approach failed {} times (drift or timeout)",
                            self.tries
                        );
                        return self.abort(now, pose, nav, events, &why);
                    }
                    events.push(Event::Warning {
                        message: "final approach drifted: backing out to the staging pose".into(),
                    });
                    self.phase = Phase::Approach {
                        berth,
                        staging,
                        since: now,
                    };
                    return Demand {
                        activity: Activity::Approach,
                        setpoint: staging,
                    };
                }
                let at_berth = sp == berth;
                let ok = at_berth
                    && pose.distance_m(berth) < p.settle_position_m
                    && wrap_pi(berth.psi_rad - pose.psi_rad).abs() < p.settle_heading_rad
                    && speed < p.settle_speed_mps
                    && velocity.r_radps.abs() < 0.04;
                let settled = if ok { settled.or(Some(now)) } else { None };
                if settled.is_some_and(|s| now.saturating_since(s).as_secs_f64() >= p.settle_time_s)
                {
                    events.push(Event::DockComplete {
                        index: self.index,
                        berth,
                    });
                    self.last_dock = Some((berth, staging));
                    self.hold_at = Some(berth);
                    self.finish(now, pose, nav, events);
                    return Demand {
                        activity: Activity::Docked,
                        setpoint: berth,
                    };
                }
                self.phase = Phase::Final {
                    berth,
                    staging,
                    started,
                    settled,
                };
                Demand {
                    activity: Activity::Final,
                    setpoint: sp,
                }
            }
            Phase::TakeOff {
                berth,
                staging,
                started,
            } => {
                let t = now.saturating_since(started).as_secs_f64();
                let sp = along(berth, staging, p.takeoff_speed_mps * t);
                if sp == staging && pose.distance_m(staging) < 0.15 {
                    self.hold_at = Some(staging);
                    self.finish(now, pose, nav, events);
                }
                Demand {
                    activity: Activity::TakeOff,
                    setpoint: sp,
                }
            }
        }
    }

    /// The setpoint on the path to `goal`: look-ahead point, LOS heading, blended into the
    /// goal heading over the last metre. `None` when no path exists now.
    fn follow(
        &mut self,
        now: Instant,
        pose: PoseNed,
        nav: &mut Navigation,
        goal: PointNed,
        heading: Option<f64>,
        events: &mut Vec<Event>,
    ) -> Option<PoseNed> {
        let p = self.params;
        let speed_mps = self.speed_mps;
        // Distance from the boat to the nearest obstacle [m] (cell centres).
        let clearance = nav
            .cost()
            .cell_at(pose.x_m, pose.y_m)
            .map_or(0.0, |i| nav.cost().distance_m(i));
        match nav.path_to(now, pose, goal) {
            Ok(path) => {
                self.no_path_since = None;
                let here = PointNed::new(pose.x_m, pose.y_m);
                let d_goal = goal.distance_m(here);
                let open = ((clearance - 0.6) / 0.4).clamp(0.0, 1.0)
                    * ((d_goal - 1.5) / 1.5).clamp(0.0, 1.0);
                // A boat that cannot sway turns in wide arcs: it keeps the slow look-ahead.
                let extra = if self.can_sway {
                    p.open_water_lookahead_m
                } else {
                    0.0
                };
                let lookahead = p.lookahead_m + open * extra;
                // The whole path each cycle (segment 0): it is replanned at ≥ 2 Hz, so a
                // segment index would not outlive it.
                // A boat that can sway follows the line to the setpoint, so that line must not
                // cut a corner; one that cannot turns in arcs anyway (measured: shortening its
                // look-ahead cost mode 2 two harbour berths, touched in transit).
                let target = if self.can_sway {
                    // The path is borrowed from `nav`, whose cost map the check reads.
                    let points = path.points.clone();
                    clear_setpoint(nav.cost(), &points, here, lookahead)
                } else {
                    setpoint(&path.points, here, lookahead, 0).map(|s| s.point)
                }
                .unwrap_or(goal);
                let d_target = target.distance_m(here);
                let los = if d_target > 0.2 {
                    los_heading(pose, target.x_m, target.y_m).unwrap_or(pose.psi_rad)
                } else {
                    pose.psi_rad
                };
                let blend = heading.map_or(0.0, |_| ((1.2 - d_goal) / 0.9).clamp(0.0, 1.0));
                let psi = match heading {
                    Some(h) => wrap_pi(los + blend * wrap_pi(h - los)),
                    None => los,
                };
                let wanted = PoseNed::new(target.x_m, target.y_m, psi);
                // Look before you go, while the heading is the direction of travel (not in the
                // blend to a goal heading, nor for a target too near to give a direction).
                if self.can_yaw_in_place && blend == 0.0 && d_target > 0.2 {
                    Some(self.turn_first.setpoint(now, pose, speed_mps, wanted))
                } else {
                    self.turn_first.reset();
                    Some(wanted)
                }
            }
            Err(e) => {
                if self.no_path_since.is_none() {
                    events.push(Event::Warning {
                        message: format!("no path: {e}"),
                    });
                    self.no_path_since = Some(now);
                }
                None
            }
        }
    }

    /// Holds while no path exists; gives the task up after the timeout.
    fn stuck(
        &mut self,
        now: Instant,
        pose: PoseNed,
        nav: &mut Navigation,
        events: &mut Vec<Event>,
    ) -> Demand {
        let since = *self.no_path_since.get_or_insert(now);
        if now.saturating_since(since).as_secs_f64() > self.params.no_path_timeout_s {
            return self.abort(now, pose, nav, events, "no path to the goal");
        }
        self.hold(pose)
    }

    fn hold(&mut self, pose: PoseNed) -> Demand {
        let at = *self.hold_at.get_or_insert(pose);
        Demand {
            activity: Activity::Hold,
            setpoint: at,
        }
    }

    fn abort(
        &mut self,
        now: Instant,
        pose: PoseNed,
        nav: &mut Navigation,
        events: &mut Vec<Event>,
        why: &str,
    ) -> Demand {
        events.push(Event::Aborted {
            index: self.index,
            reason: why.to_string(),
        });
        self.hold_at = Some(pose);
        self.finish(now, pose, nav, events);
        self.hold(pose)
    }

    /// Ends the current task and starts the next.
    fn finish(
        &mut self,
        now: Instant,
        pose: PoseNed,
        nav: &mut Navigation,
        events: &mut Vec<Event>,
    ) {
        if self.index < self.tasks.len() {
            events.push(Event::ItemReached { index: self.index });
        }
        self.index += 1;
        self.begin(now, pose, nav, events);
    }

    /// Starts task `self.index`.
    fn begin(
        &mut self,
        now: Instant,
        pose: PoseNed,
        nav: &mut Navigation,
        events: &mut Vec<Event>,
    ) {
        nav.clear_path();
        self.tries = 0;
        self.no_path_since = None;
        let Some(task) = self.tasks.get(self.index).copied() else {
            if !matches!(self.phase, Phase::Done { .. }) && !self.tasks.is_empty() {
                events.push(Event::MissionComplete);
            }
            self.phase = Phase::Done {
                at: self.hold_at.unwrap_or(pose),
            };
            return;
        };
        events.push(Event::ItemStarted { index: self.index });
        self.phase = match task {
            Task::Explore => {
                self.explore_origin = Some(pose);
                Phase::Explore {
                    goal: None,
                    picked: now,
                    best_m: f64::INFINITY,
                    improved: now,
                }
            }
            Task::Goto {
                x_m,
                y_m,
                heading_rad,
            } => Phase::Transit {
                to: PointNed::new(x_m, y_m),
                heading: heading_rad,
                dock: None,
            },
            Task::Dock { x_m, y_m, attitude } => match self.berth_pose(nav, x_m, y_m, attitude) {
                Some(b) => {
                    let s = self.staging(nav, b);
                    Phase::Transit {
                        to: PointNed::new(s.x_m, s.y_m),
                        heading: Some(b.psi_rad),
                        dock: Some((b, s)),
                    }
                }
                // Side dock with the quay not mapped yet: head for the berth itself first.
                None => Phase::Transit {
                    to: PointNed::new(x_m, y_m),
                    heading: None,
                    dock: None,
                },
            },
            Task::TakeOff => match self.last_dock.take() {
                Some((berth, staging)) => Phase::TakeOff {
                    berth,
                    staging,
                    started: now,
                },
                None => {
                    // Not at a berth: nothing to leave; the task is done at once.
                    events.push(Event::ItemReached { index: self.index });
                    self.index += 1;
                    return self.begin(now, pose, nav, events);
                }
            },
            Task::Hold { seconds } => {
                let at = self.hold_at.unwrap_or(pose);
                Phase::Hold {
                    at,
                    until: now + std::time::Duration::from_secs_f64(seconds.clamp(0.0, 1e6)),
                }
            }
        };
        if !matches!(task, Task::Hold { .. }) {
            self.hold_at = None;
        }
    }

    /// The staging pose of `berth` on the current map (recomputed when the map changed).
    fn staging(&mut self, nav: &Navigation, berth: PoseNed) -> PoseNed {
        let rev = nav.map().revision();
        if let Some((r, b, s)) = self.staging_cache {
            if r == rev && b == berth {
                return s;
            }
        }
        let s = choose_staging(
            nav.map(),
            berth,
            self.params.staging_m,
            &self.params.approach,
        )
        .pose;
        self.staging_cache = Some((rev, berth, s));
        s
    }

    /// The berth pose of a dock: its heading, or for a side the heading that puts that side
    /// against the nearest quay edge in the map (`None` while no obstacle is mapped near it).
    fn berth_pose(
        &self,
        nav: &Navigation,
        x_m: f64,
        y_m: f64,
        attitude: DockAttitude,
    ) -> Option<PoseNed> {
        match attitude {
            DockAttitude::Heading(h) => Some(PoseNed::new(x_m, y_m, h)),
            DockAttitude::Side(side) => {
                let normal = quay_normal(nav, x_m, y_m, 1.5)?;
                let h = match side {
                    UltrasonicPosition::Bow => normal,
                    UltrasonicPosition::Stern => normal + std::f64::consts::PI,
                    // Port faces body −90°: the bow is 90° clockwise of the normal.
                    UltrasonicPosition::Port => normal + std::f64::consts::FRAC_PI_2,
                    UltrasonicPosition::Starboard => normal - std::f64::consts::FRAC_PI_2,
                };
                Some(PoseNed::new(x_m, y_m, h))
            }
        }
    }
}

/// Bearing from (x, y) to the nearest mapped obstacle cell within `radius_m` [rad].
fn quay_normal(nav: &Navigation, x_m: f64, y_m: f64, radius_m: f64) -> Option<f64> {
    let map = nav.map();
    let cost = nav.cost();
    let g = map.geometry();
    let res = g.resolution_m;
    let k = (radius_m / res).ceil() as i64;
    let mut best: Option<(f64, f64)> = None;
    for di in -k..=k {
        for dj in -k..=k {
            let (px, py) = (x_m + di as f64 * res, y_m + dj as f64 * res);
            let Some(i) = map.cell_at(px, py) else {
                continue;
            };
            if !map.is_obstacle(i) {
                continue;
            }
            let (cx, cy) = cost.centre(i);
            let d = (cx - x_m).hypot(cy - y_m);
            if d <= radius_m && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, (cy - y_m).atan2(cx - x_m)));
            }
        }
    }
    best.map(|(_, a)| a)
}

/// Distance of `p` from the line through `a` and `b` [m] (from `a` when they coincide).
fn cross_track_m(a: PoseNed, b: PoseNed, p: PoseNed) -> f64 {
    let (dx, dy) = (b.x_m - a.x_m, b.y_m - a.y_m);
    let len = dx.hypot(dy);
    if len <= 1e-9 {
        return a.distance_m(p);
    }
    ((p.x_m - a.x_m) * dy - (p.y_m - a.y_m) * dx).abs() / len
}

/// The pose `s` metres from `a` toward `b` (b's heading), `b` itself once past it.
fn along(a: PoseNed, b: PoseNed, s: f64) -> PoseNed {
    let len = a.distance_m(b);
    if s >= len || len <= 0.0 {
        return b;
    }
    let t = s / len;
    PoseNed::new(
        a.x_m + t * (b.x_m - a.x_m),
        a.y_m + t * (b.y_m - a.y_m),
        b.psi_rad,
    )
}
