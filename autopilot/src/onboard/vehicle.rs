//! [`PilotVehicle`]: the autopilot core ([`Pilot`]) as the ground-station link sees it
//! ([`Vehicle`]): operator requests become task lists, pilot events become STATUSTEXT lines
//! and MISSION_ITEM_REACHED, and the latest estimate is the telemetry.
//!
//! Pure: the daemon passes the time, the sensor data and the pose measurements in and sends the
//! thruster command [`PilotVehicle::step`] returns. Safety rules that live here:
//! - disarmed, or without a fresh pose, the command is neutral (zero thrust, angles kept);
//! - a pose older than [`PilotVehicle::POSE_TIMEOUT_S`] stops the thrusters and says so once,
//!   and an armed boat under way switches to Hold (`Failsafe: pose lost; holding`), so when the
//!   pose returns it holds where it is instead of resuming its task;
//! - with SLAM as the pose source ([`PilotVehicle::set_pose_source`]), external pose messages
//!   are ignored, and SLAM losing track (no trusted revolution for 1 s, diverged or blind) is a
//!   failsafe: an armed boat under way switches to Hold and says so (`Failsafe: SLAM lost
//!   track; holding`); when SLAM has track again it holds where it is (no resumed go-to);
//! - arming needs a pose unless forced;
//! - whenever neutral goes out instead of the pilot's command (the cases above, or a control
//!   cycle that overran: [`PilotVehicle::withhold`]), the pilot's rate limits restart from
//!   neutral, so thrust returns at the allocator's rates and not in a burst.

use super::slam_pose::OnboardSlam;
use super::tasks::{expand, expand_with, Expanded};
use crate::actuation::ThrusterCommand;
use crate::frames::PoseNed;
use crate::gcs::{Mode, Outcome, Vehicle, VehicleCommand, VehicleEvent, VehicleState};
use crate::pilot::{Activity, Event, Inputs, Pilot, PoseMeasurement, Task, Telemetry};
use crate::pose_source::PoseSource;
use crate::sensors::{Range, Scan};
use crate::time::Instant;
use mission::{FlatEarth, Plans, PointNed};

/// MAV_SEVERITY_CRITICAL.
const CRITICAL: u8 = 2;
/// MAV_SEVERITY_WARNING.
const WARNING: u8 = 4;
/// MAV_SEVERITY_INFO.
const INFO: u8 = 6;

/// The pilot behind the GCS link.
pub struct PilotVehicle {
    pilot: Pilot,
    /// The observer's parameters for external positioning (SLAM uses their
    /// [`crate::observer::ObserverParams::for_slam`]).
    observer_params: crate::observer::ObserverParams,
    plans: Plans,
    origin: Option<FlatEarth>,
    home: PointNed,
    mode: Mode,
    armed: bool,
    /// Mission sequence number of each task of the running list (empty: not a mission).
    seqs: Vec<u16>,
    mission_seq: u16,
    docked: bool,
    /// Inputs gathered since the last cycle.
    pending_pose: Option<PoseMeasurement>,
    pending_scan: Option<Scan>,
    pending_ranges: Vec<Range>,
    ranges_dropped: u64,
    last_pose_at: Option<Instant>,
    pose_lost_reported: bool,
    /// The last pose measurement is younger than the timeout.
    pose_fresh: bool,
    latest_scan: Option<Scan>,
    latest_ranges: Vec<Range>,
    battery_v: f64,
    thrust_max_n: f64,
    last_command: ThrusterCommand,
    telemetry: Option<Telemetry>,
    events: Vec<VehicleEvent>,
    /// Pilot seconds per second of the GCS link's clock (SITL `--speedup`; 1 on a boat).
    clock_scale: f64,
    /// DOCK_LASTWP: a final waypoint with a yaw is a dock.
    last_waypoint_dock: bool,
    /// SLAM, when it is the pose source (`POSE_SOURCE = 1`).
    slam: Option<OnboardSlam>,
    /// Where SLAM's frame is placed when it starts without an estimate.
    slam_start: PoseNed,
    /// External pose messages ignored because SLAM is the pose source.
    external_ignored: u64,
}

impl PilotVehicle {
    /// A pose older than this [s] stops the thrusters.
    pub const POSE_TIMEOUT_S: f64 = 1.0;
    /// Ultrasonic readings kept for one cycle (four sensors at tens of Hz send a few).
    pub const MAX_RANGES: usize = 64;

    /// Holding, disarmed, with `plans` stored and home at `home`. `thrust_max_n` scales the
    /// throttle telemetry.
    #[must_use]
    pub fn new(mut pilot: Pilot, plans: Plans, home: PointNed, thrust_max_n: f64) -> Self {
        pilot.replace_tasks(Vec::new());
        Self {
            observer_params: *pilot.observer().params(),
            pilot,
            plans,
            origin: None,
            home,
            mode: Mode::Hold,
            armed: false,
            seqs: Vec::new(),
            mission_seq: 0,
            docked: false,
            pending_pose: None,
            pending_scan: None,
            pending_ranges: Vec::new(),
            ranges_dropped: 0,
            last_pose_at: None,
            pose_lost_reported: false,
            pose_fresh: false,
            latest_scan: None,
            latest_ranges: Vec::new(),
            battery_v: f64::NAN,
            thrust_max_n,
            last_command: ThrusterCommand::default(),
            telemetry: None,
            events: Vec::new(),
            clock_scale: 1.0,
            last_waypoint_dock: true,
            slam: None,
            slam_start: PoseNed::new(home.north_m, home.east_m, 0.0),
            external_ignored: 0,
        }
    }

    /// Where SLAM's frame is placed if SLAM starts before the pilot has an estimate (the
    /// boat's start pose; default: home, heading north). Non-finite poses are ignored.
    pub fn set_slam_start(&mut self, start: PoseNed) {
        if start.to_vector().iter().all(|v| v.is_finite()) {
            self.slam_start = start;
        }
    }

    /// Selects the pose source (`POSE_SOURCE`; the daemon calls this every cycle). Switching to
    /// SLAM starts it at the next lidar revolution, at the current estimate if there is one;
    /// switching away drops SLAM and its map. Each switch is said in words.
    pub fn set_pose_source(&mut self, source: PoseSource) {
        match (source, self.slam.is_some()) {
            (PoseSource::Slam, false) => {
                // The parameters were validated when the pilot was built; scaling keeps them
                // valid, so this cannot fail.
                let _ = self.pilot.retune_observer(self.observer_params.for_slam());
                self.slam = Some(OnboardSlam::new(
                    self.slam_start,
                    crate::slam::SlamConfig::default(),
                ));
                self.text(
                    INFO,
                    "Pose: source is lidar SLAM; external positioning ignored",
                );
            }
            (PoseSource::External, true) => {
                self.slam = None;
                let _ = self.pilot.retune_observer(self.observer_params);
                self.text(INFO, "Pose: source is external positioning over MAVLink");
            }
            _ => {}
        }
    }

    /// The pose source in use.
    #[must_use]
    pub fn pose_source(&self) -> PoseSource {
        if self.slam.is_some() {
            PoseSource::Slam
        } else {
            PoseSource::External
        }
    }

    /// SLAM, when it is the pose source.
    #[must_use]
    pub fn slam(&self) -> Option<&OnboardSlam> {
        self.slam.as_ref()
    }

    /// External pose messages ignored because SLAM is the pose source.
    #[must_use]
    pub fn external_poses_ignored(&self) -> u64 {
        self.external_ignored
    }

    /// The pose source's numbers for telemetry (NAMED_VALUE_INT `POSE_SRC`, `SLAM_STATE`, ...).
    #[must_use]
    pub fn pose_health(&self) -> crate::gcs::pose_health::PoseHealth {
        use crate::gcs::pose_health::{PoseHealth, SlamState};
        let tracker = self.slam.as_ref().and_then(OnboardSlam::tracker);
        let counters = tracker.map(|t| t.slam().counters()).unwrap_or_default();
        PoseHealth {
            source: u8::from(self.slam.is_some()),
            slam_state: match tracker {
                None => SlamState::Off,
                Some(t) if t.is_lost() => SlamState::Lost,
                Some(_) => SlamState::Tracking,
            },
            slam_revolutions: counters.revolutions,
            slam_untrusted: counters.failed,
            external_ignored: self.external_ignored,
        }
    }

    /// Sets PRX_STOP_DIST: an ultrasonic reading nearer than this [m] ahead stops the boat and
    /// replans; 0 off (see [`crate::pilot::proximity_stop`]).
    pub fn set_proximity_stop_distance(&mut self, distance_m: f64) {
        self.pilot.set_proximity_stop_distance(distance_m);
    }

    /// Sets DOCK_LASTWP (a mission's final waypoint with a yaw docks at that heading).
    pub fn set_last_waypoint_dock(&mut self, on: bool) {
        self.last_waypoint_dock = on;
    }

    /// Runs the pilot's clock `scale` times faster than the GCS link's (SITL faster than real
    /// time: poses received at link time t are stamped t × scale). Non-positive or non-finite
    /// values are ignored.
    pub fn set_clock_scale(&mut self, scale: f64) {
        if scale.is_finite() && scale > 0.0 {
            self.clock_scale = scale;
        }
    }

    /// The pilot (map, path) for telemetry and tiles.
    #[must_use]
    pub fn pilot(&self) -> &Pilot {
        &self.pilot
    }

    /// Where Return goes.
    #[must_use]
    pub fn home(&self) -> PointNed {
        self.home
    }

    /// The geodetic origin global mission items are placed with.
    pub fn set_origin(&mut self, origin: FlatEarth) {
        self.origin = Some(origin);
    }

    /// A pose measurement (external positioning or SLAM), used on the next cycle. Non-finite
    /// poses are dropped with a warning.
    pub fn measure_pose(&mut self, m: PoseMeasurement) {
        let p = m.pose;
        if p.x_m.is_finite() && p.y_m.is_finite() && p.psi_rad.is_finite() {
            self.pending_pose = Some(m);
        } else {
            self.text(WARNING, "Pose: non-finite measurement dropped");
        }
    }

    /// A complete lidar revolution, used on the next cycle.
    pub fn scan(&mut self, scan: Scan) {
        self.pending_scan = Some(scan);
    }

    /// An ultrasonic reading, used on the next cycle. At most [`Self::MAX_RANGES`] wait for a
    /// cycle; more are dropped and counted ([`Self::ranges_dropped`]).
    pub fn range(&mut self, r: Range) {
        if self.pending_ranges.len() < Self::MAX_RANGES {
            self.pending_ranges.push(r);
        } else {
            self.ranges_dropped += 1;
        }
    }

    /// Ultrasonic readings dropped because more than [`Self::MAX_RANGES`] arrived between two
    /// cycles.
    #[must_use]
    pub fn ranges_dropped(&self) -> u64 {
        self.ranges_dropped
    }

    /// A STATUSTEXT line from the daemon's links (boat link lost, lidar trouble).
    pub fn note(&mut self, severity: u8, text: &str) {
        self.text(severity, text);
    }

    /// Whether the thrusters may move.
    #[must_use]
    pub fn armed(&self) -> bool {
        self.armed
    }

    /// The battery voltage the boat reported [V].
    pub fn battery(&mut self, volts: f64) {
        self.battery_v = volts;
    }

    /// One control cycle at `now`: the command to send to the boat.
    pub fn step(&mut self, now: Instant) -> ThrusterCommand {
        let scan = self.pending_scan.take();
        if let Some(slam) = self.slam.as_mut() {
            let estimate = self
                .telemetry
                .filter(|t| t.activity != Activity::WaitingForPose)
                .map(|t| t.pose);
            let r = slam.step(
                now,
                scan.as_ref(),
                &self.pilot,
                &self.last_command,
                estimate,
            );
            if r.measurement.is_some() {
                self.pending_pose = r.measurement;
            }
            for (severity, text) in &r.texts {
                self.text(*severity, text);
            }
            if r.lost && self.armed && self.mode != Mode::Hold {
                self.run(Mode::Hold, Vec::new());
                self.text(CRITICAL, "Failsafe: SLAM lost track; holding");
            }
        }
        let pose = self.pending_pose.take();
        if let Some(p) = pose {
            self.last_pose_at = Some(p.stamp.min(now));
            self.pose_lost_reported = false;
        }
        let ranges = std::mem::take(&mut self.pending_ranges);
        let inputs = Inputs {
            scan: scan.as_ref(),
            ranges: &ranges,
            pose,
            applied: self.last_command,
        };
        let out = self.pilot.step(now, &inputs);
        if let Some(s) = scan {
            self.latest_scan = Some(s);
        }
        for r in ranges {
            let i = r.mount.position.index();
            match self
                .latest_ranges
                .iter_mut()
                .find(|q| q.mount.position.index() == i)
            {
                Some(q) => *q = r,
                None => self.latest_ranges.push(r),
            }
        }
        for e in out.events {
            self.event(e);
        }
        self.telemetry = Some(out.telemetry);
        let fresh = self
            .last_pose_at
            .is_some_and(|t| now.saturating_since(t).as_secs_f64() <= Self::POSE_TIMEOUT_S);
        self.pose_fresh = fresh;
        if self.armed && !fresh && !self.pose_lost_reported && self.last_pose_at.is_some() {
            self.pose_lost_reported = true;
            self.text(
                WARNING,
                "Pose: no measurement for 1 s; thrusters stopped until it returns",
            );
            if self.mode != Mode::Hold {
                self.run(Mode::Hold, Vec::new());
                self.text(CRITICAL, "Failsafe: pose lost; holding");
            }
        }
        if self.armed && fresh {
            self.last_command = out.command;
            out.command
        } else {
            self.withhold()
        }
    }

    /// Neutral instead of this cycle's command: zero thrust, the azimuth angles kept (no servo
    /// sweep). The daemon sends it for a control cycle that overran (its command was computed
    /// from inputs a period old and would go out late); [`PilotVehicle::step`] for a disarmed
    /// boat or a stale pose. The pilot is told, so the next command ramps up from neutral at
    /// the allocator's rate limits.
    pub fn withhold(&mut self) -> ThrusterCommand {
        let neutral = ThrusterCommand {
            thrust_n: [0.0; 3],
            angle_body_rad: self.last_command.angle_body_rad,
        };
        self.last_command = neutral;
        self.pilot.command_sent(neutral);
        neutral
    }

    fn text(&mut self, severity: u8, text: &str) {
        self.events.push(VehicleEvent::Text {
            severity,
            text: text.to_owned(),
        });
    }

    fn seq_of(&self, index: usize) -> Option<u16> {
        self.seqs.get(index).copied()
    }

    fn event(&mut self, e: Event) {
        match e {
            Event::ItemStarted { index } => {
                if let Some(s) = self.seq_of(index) {
                    self.mission_seq = s;
                }
            }
            Event::ItemReached { index } => {
                // A waypoint with a hold is two tasks: report the item once, after the hold.
                let next_same = self.seq_of(index + 1) == self.seq_of(index);
                if let (Some(s), false) = (self.seq_of(index), next_same) {
                    self.events.push(VehicleEvent::ItemReached(s));
                }
            }
            Event::DockComplete { berth, .. } => {
                self.docked = true;
                self.text(
                    INFO,
                    &format!(
                        "Dock: complete at {:.2} m N, {:.2} m E, heading {:.0} deg",
                        berth.x_m,
                        berth.y_m,
                        berth.psi_rad.to_degrees().rem_euclid(360.0)
                    ),
                );
            }
            Event::ExplorationDone { known_fraction } => self.text(
                INFO,
                &format!(
                    "Explore: done, {:.0} % of the map known; returning to the start",
                    known_fraction * 100.0
                ),
            ),
            Event::Aborted { index, reason } => {
                let what = match self.seq_of(index) {
                    Some(s) => format!("Mission: item {s} aborted: {reason}"),
                    None => format!("{}: aborted: {reason}", self.mode.name()),
                };
                self.text(WARNING, &what);
            }
            Event::MissionComplete => {
                let what = if self.seqs.is_empty() {
                    format!("{}: done, holding", self.mode.name())
                } else {
                    "Mission: complete, holding".to_owned()
                };
                self.text(INFO, &what);
                self.mode = Mode::Hold;
                self.seqs.clear();
            }
            Event::Warning { message } => self.text(WARNING, &message),
        }
    }

    /// Runs `tasks` (not a mission: no sequence numbers), leaving a berth first if docked.
    fn run(&mut self, mode: Mode, tasks: Vec<Task>) {
        let mut all = Vec::with_capacity(tasks.len() + 1);
        if self.docked && !tasks.is_empty() {
            all.push(Task::TakeOff);
            self.docked = false;
        }
        all.extend(tasks);
        self.seqs.clear();
        self.mode = mode;
        self.pilot.replace_tasks(all);
    }

    fn start_mission(&mut self, first: u16) -> Outcome {
        let items = &self.plans.mission.items;
        if usize::from(first) >= items.len() {
            return Outcome::Denied(if items.is_empty() {
                "Auto: no mission uploaded".to_owned()
            } else {
                format!("Mission: no item {first} (it has {})", items.len())
            });
        }
        let Expanded {
            mut tasks,
            mut seqs,
            notes,
        } = expand_with(
            items,
            first,
            self.home,
            self.origin,
            self.last_waypoint_dock,
        );
        for n in notes {
            self.text(WARNING, &n);
        }
        if tasks.is_empty() {
            return Outcome::Denied("Mission: nothing to do from that item on".to_owned());
        }
        if self.docked && !matches!(tasks.first(), Some(Task::TakeOff)) {
            tasks.insert(0, Task::TakeOff);
            seqs.insert(0, first);
        }
        self.docked = false;
        self.mission_seq = first;
        self.mode = Mode::Auto;
        self.seqs = seqs;
        self.pilot.replace_tasks(tasks);
        Outcome::Accepted
    }

    /// The current path in at most [`crate::gcs::vehicle::PATH_POINTS`] points: from the
    /// point nearest the boat to the goal, evenly spaced along the way.
    fn path_ahead(&self) -> Vec<PointNed> {
        let (Some(path), Some(pose)) = (self.pilot.navigation().path(), self.pose_now()) else {
            return Vec::new();
        };
        let pts = &path.points;
        let here = crate::plan::PointNed::new(pose.x_m, pose.y_m);
        let Some(near) = (0..pts.len())
            .min_by(|&a, &b| pts[a].distance_m(here).total_cmp(&pts[b].distance_m(here)))
        else {
            return Vec::new();
        };
        let ahead = &pts[near..];
        let n = crate::gcs::vehicle::PATH_POINTS.min(ahead.len());
        (0..n)
            .map(|k| {
                let i = if n > 1 {
                    k * (ahead.len() - 1) / (n - 1)
                } else {
                    0
                };
                PointNed::new(ahead[i].x_m, ahead[i].y_m)
            })
            .collect()
    }

    fn pose_now(&self) -> Option<PoseNed> {
        self.telemetry
            .filter(|t| t.activity != Activity::WaitingForPose)
            .map(|t| t.pose)
    }
}

impl Vehicle for PilotVehicle {
    fn state(&self) -> VehicleState {
        let t = self.telemetry;
        let pose = self.pose_now();
        let mean_thrust = self
            .last_command
            .thrust_n
            .iter()
            .map(|f| f.abs())
            .sum::<f64>()
            / 3.0;
        VehicleState {
            pose: pose.unwrap_or_default(),
            velocity_body: t.map(|t| t.velocity).unwrap_or_default(),
            armed: self.armed,
            mode: self.mode,
            battery_voltage_v: self.battery_v,
            throttle: if self.thrust_max_n > 0.0 {
                (mean_thrust / self.thrust_max_n).clamp(0.0, 1.0)
            } else {
                0.0
            },
            ranges: self.latest_ranges.clone(),
            scan: self.latest_scan.clone(),
            mission_seq: self.mission_seq,
            mission_active: self.mode == Mode::Auto && !self.seqs.is_empty(),
            docked: self.docked,
            pose_valid: pose.is_some() && self.pose_fresh,
            path: self.path_ahead(),
        }
    }

    fn command(&mut self, cmd: VehicleCommand) -> Outcome {
        match cmd {
            VehicleCommand::Arm { arm, force } => {
                if arm && !force && !self.pose_fresh {
                    return Outcome::Rejected(
                        "Arm: no pose yet (external positioning or SLAM)".to_owned(),
                    );
                }
                if arm && !self.armed {
                    // Home is where the boat was armed (as ArduPilot does).
                    if let Some(p) = self.pose_now() {
                        self.home = PointNed::new(p.x_m, p.y_m);
                    }
                }
                self.armed = arm;
                Outcome::Accepted
            }
            VehicleCommand::SetMode(m) => match m {
                Mode::Manual => Outcome::Denied(
                    "Manual: this boat takes no manual control input; use Hold or Guided"
                        .to_owned(),
                ),
                Mode::Hold | Mode::Guided => {
                    self.run(m, Vec::new());
                    Outcome::Accepted
                }
                Mode::Explore => {
                    self.run(m, vec![Task::Explore]);
                    Outcome::Accepted
                }
                Mode::Auto => self.start_mission(self.mission_seq),
                Mode::Dock => Outcome::Denied(
                    "Dock: send a dock command with a berth (MAV_CMD_SAUCER_NAV_DOCK) or a \
                     mission that ends in a dock item"
                        .to_owned(),
                ),
                Mode::Return => self.command(VehicleCommand::ReturnHome),
            },
            VehicleCommand::PlansChanged(p) => {
                self.plans = p;
                if self.mode == Mode::Auto {
                    // The running mission was replaced: hold until told to start again.
                    self.run(Mode::Hold, Vec::new());
                    self.text(WARNING, "Mission: replaced while running; holding");
                }
                self.mission_seq = 0;
                Outcome::Accepted
            }
            VehicleCommand::StartMission { first } => self.start_mission(first),
            VehicleCommand::SetMissionCurrent(seq) => {
                if usize::from(seq) >= self.plans.mission.items.len() {
                    return Outcome::Denied(format!("Mission: no item {seq}"));
                }
                if self.mode == Mode::Auto {
                    return self.start_mission(seq);
                }
                self.mission_seq = seq;
                Outcome::Accepted
            }
            VehicleCommand::GoTo { point, heading_rad } => {
                let task = Task::Goto {
                    x_m: point.north_m,
                    y_m: point.east_m,
                    heading_rad: heading_rad.is_finite().then_some(heading_rad),
                };
                self.run(Mode::Guided, vec![task]);
                Outcome::Accepted
            }
            VehicleCommand::Dock(d) => {
                let mut e = expand(&[mission::Item::Dock(d)], 0, self.home, self.origin);
                if let Some(n) = e.notes.pop().filter(|_| e.tasks.is_empty()) {
                    return Outcome::Denied(n);
                }
                self.run(Mode::Dock, e.tasks);
                Outcome::Accepted
            }
            VehicleCommand::ReturnHome => {
                let home = Task::Goto {
                    x_m: self.home.north_m,
                    y_m: self.home.east_m,
                    heading_rad: None,
                };
                self.run(Mode::Return, vec![home]);
                Outcome::Accepted
            }
            VehicleCommand::SetHome(p) => {
                self.home = p;
                Outcome::Accepted
            }
        }
    }

    fn take_events(&mut self) -> Vec<VehicleEvent> {
        std::mem::take(&mut self.events)
    }

    fn measure_pose(&mut self, received: std::time::Duration, pose: PoseNed) {
        if self.slam.is_some() {
            self.external_ignored += 1;
            return;
        }
        let stamp = Instant::from_secs_f64(received.as_secs_f64() * self.clock_scale);
        PilotVehicle::measure_pose(self, PoseMeasurement::new(stamp, pose));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::allocation::Mode as Alloc;
    use crate::pilot::PilotConfig;
    use crate::vessel::VesselParams;
    use crate::world::GridGeometry;

    fn vehicle() -> PilotVehicle {
        let g = GridGeometry::new(100, 100, 0.1, [0.0, 0.0]);
        let pilot = Pilot::new(PilotConfig::new(
            g,
            VesselParams::default(),
            Alloc::Fixed,
            vec![],
        ))
        .unwrap();
        PilotVehicle::new(pilot, Plans::default(), PointNed::new(5.0, 5.0), 1.5)
    }

    fn at(s: f64) -> Instant {
        Instant::from_secs_f64(s)
    }

    fn pose(v: &mut PilotVehicle, t: f64, x: f64) {
        v.measure_pose(PoseMeasurement::new(at(t), PoseNed::new(x, 5.0, 0.0)));
    }

    fn texts(v: &mut PilotVehicle) -> Vec<String> {
        v.take_events()
            .into_iter()
            .filter_map(|e| match e {
                VehicleEvent::Text { text, .. } => Some(text),
                VehicleEvent::ItemReached(_) => None,
            })
            .collect()
    }

    #[test]
    fn arming_needs_a_fresh_pose_and_disarmed_is_neutral() {
        let mut v = vehicle();
        let arm = VehicleCommand::Arm {
            arm: true,
            force: false,
        };
        assert!(matches!(v.command(arm.clone()), Outcome::Rejected(w) if w.contains("pose")));
        assert!(!v.state().pose_valid);
        pose(&mut v, 0.0, 5.0);
        let c = v.step(at(0.02));
        assert_eq!(c.thrust_n, [0.0; 3], "disarmed: no thrust");
        assert!(v.state().pose_valid);
        assert_eq!(v.command(arm), Outcome::Accepted);
        // A go-to 2 m north: armed with a fresh pose, the thrusters push.
        let goto = VehicleCommand::GoTo {
            point: PointNed::new(7.0, 5.0),
            heading_rad: f64::NAN,
        };
        assert_eq!(v.command(goto), Outcome::Accepted);
        assert_eq!(v.state().mode, Mode::Guided);
        let mut pushed = false;
        for k in 2..40 {
            let t = f64::from(k) * 0.02;
            pose(&mut v, t, 5.0);
            pushed |= v.step(at(t)).thrust_n.iter().any(|f| f.abs() > 1e-3);
        }
        assert!(pushed, "armed with a goal: some thrust (> 1 mN)");
    }

    #[test]
    fn a_stale_pose_stops_the_thrusters_and_says_so_once() {
        let mut v = vehicle();
        pose(&mut v, 0.0, 5.0);
        v.step(at(0.02));
        let arm = VehicleCommand::Arm {
            arm: true,
            force: false,
        };
        assert_eq!(v.command(arm), Outcome::Accepted);
        let goto = VehicleCommand::GoTo {
            point: PointNed::new(8.0, 5.0),
            heading_rad: 0.0,
        };
        assert_eq!(v.command(goto), Outcome::Accepted);
        texts(&mut v);
        // No pose after t = 0: past 1 s every command is zero thrust.
        for k in 2..150 {
            let t = f64::from(k) * 0.02;
            let c = v.step(at(t));
            if t > PilotVehicle::POSE_TIMEOUT_S + 0.03 {
                assert_eq!(c.thrust_n, [0.0; 3], "t = {t} s");
            }
        }
        let said = texts(&mut v);
        assert_eq!(
            said.iter()
                .filter(|t| *t == "Failsafe: pose lost; holding")
                .count(),
            1,
            "{said:?}"
        );
        let lost: Vec<_> = said
            .into_iter()
            .filter(|t| t.starts_with("Pose:"))
            .collect();
        assert_eq!(lost.len(), 1, "{lost:?}");
        assert!(!v.state().pose_valid);
        assert_eq!(v.state().mode, Mode::Hold, "the go-to is not resumed");
    }

    #[test]
    fn with_slam_the_pose_comes_from_the_lidar_and_losing_track_holds() {
        use crate::pose_source::tests::scan_at;
        let mut v = vehicle();
        let p = PoseNed::new(2.0, 2.5, 0.0);
        v.set_slam_start(p);
        v.set_pose_source(PoseSource::Slam);
        assert_eq!(v.pose_source(), PoseSource::Slam);
        // External positioning is ignored.
        Vehicle::measure_pose(
            &mut v,
            std::time::Duration::ZERO,
            PoseNed::new(9.0, 9.0, 0.0),
        );
        v.step(at(0.0));
        assert_eq!(v.external_poses_ignored(), 1);
        assert!(!v.state().pose_valid);
        // 50 Hz cycles, a revolution every 9th (0.18 s); the room as seen from p.
        let run = |v: &mut PilotVehicle, from: u32, to: u32, blind: bool| {
            let mut last = ThrusterCommand::default();
            for k in from..to {
                let t = f64::from(k) * 0.02;
                if k % 9 == 0 {
                    let mut s = scan_at(p, t);
                    if blind {
                        s.beams.iter_mut().for_each(|b| b.range_m = None);
                    }
                    v.scan(s);
                }
                last = v.step(at(t));
            }
            last
        };
        run(&mut v, 1, 50, false);
        let s = v.state();
        assert!(s.pose_valid);
        // Exact ranges, standing still: the estimate within 5 cm of the truth [m] (37 mm seen:
        // the match's bias on 4 cm cells, see pose_source::tests).
        assert!(s.pose.distance_m(p) < 0.05, "{:?}", s.pose);
        let started = texts(&mut v);
        assert!(
            started
                .iter()
                .any(|t| t.starts_with("SLAM: started at 2.00 m N, 2.50 m E")),
            "{started:?}"
        );
        let arm = VehicleCommand::Arm {
            arm: true,
            force: false,
        };
        assert_eq!(v.command(arm), Outcome::Accepted);
        let goto = VehicleCommand::GoTo {
            point: PointNed::new(4.0, 2.5),
            heading_rad: f64::NAN,
        };
        assert_eq!(v.command(goto), Outcome::Accepted);
        run(&mut v, 50, 60, false);
        assert_eq!(v.state().mode, Mode::Guided);
        // The lidar goes blind: lost after 1 s, Hold, said in words; no thrust.
        let last = run(&mut v, 60, 140, true);
        let said = texts(&mut v);
        assert!(
            said.iter().any(|t| t.starts_with("SLAM: lost track")),
            "{said:?}"
        );
        assert!(
            said.iter()
                .any(|t| t == "Failsafe: SLAM lost track; holding"),
            "{said:?}"
        );
        assert_eq!(v.state().mode, Mode::Hold);
        assert!(v.slam().is_some_and(OnboardSlam::is_lost));
        assert_eq!(last.thrust_n, [0.0; 3]);
        // Seen again, from where the estimate (dead reckoning since the lidar went blind) puts
        // the boat (this test has no physics; the boat would have coasted there): tracking
        // again, still holding.
        for k in 140..200 {
            let t = f64::from(k) * 0.02;
            if k % 9 == 0 {
                v.scan(scan_at(v.state().pose, t));
            }
            v.step(at(t));
        }
        let said = texts(&mut v);
        assert!(
            said.iter().any(|t| t.starts_with("SLAM: tracking again")),
            "{said:?}"
        );
        assert_eq!(v.state().mode, Mode::Hold);
        assert!(v.state().pose_valid);
        // Back to external positioning: SLAM is dropped, external poses count again.
        v.set_pose_source(PoseSource::External);
        assert!(v.slam().is_none());
    }

    #[test]
    fn refused_modes_say_why() {
        let mut v = vehicle();
        for (m, word) in [
            (Mode::Manual, "manual"),
            (Mode::Auto, "mission"),
            (Mode::Dock, "berth"),
        ] {
            match v.command(VehicleCommand::SetMode(m)) {
                Outcome::Denied(w) => assert!(w.contains(word), "{m:?}: {w}"),
                o => panic!("{m:?}: {o:?}"),
            }
        }
        assert_eq!(v.state().mode, Mode::Hold);
        assert_eq!(
            v.command(VehicleCommand::SetMode(Mode::Explore)),
            Outcome::Accepted
        );
        assert_eq!(v.state().mode, Mode::Explore);
    }
}
