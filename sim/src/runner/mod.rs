//! The lock-step scenario runner: simulator and autopilot core in one process, stepped in turn
//! as fast as the CPU allows, deterministic for a seed.
//!
//! Each 20 ms control cycle (50 Hz, the thruster PWM rate): the sensors due by now are read at
//! the true pose ([`sensors`]), [`autopilot::pilot::Pilot::step`] runs (its CPU time is
//! measured: the only non-deterministic number of a run), and the command drives two 10 ms
//! physics steps of the boat. The run ends when the mission completes, a task is aborted, or
//! the time limit passes.
//!
//! The pilot's pose measurements are the noisy truth (`pose = "truth"`) or the SLAM pose of
//! each lidar revolution ([`slam_source`], `pose = "slam"`); without one for the daemon's pose
//! timeout the thrust is zero ([`pose_watch`]). [`run`] returns the [`Report`], the [`Trace`] and the final state for
//! the figures ([`RunOutput::write`]).

pub mod bench;
pub mod file_mission;
pub mod metrics;
pub mod pose_watch;
pub mod sensors;
pub mod setup;
pub mod slam_source;

pub use setup::{load_site, tasks, SetupError, Site, TaskList};

use crate::report::{
    self, BerthMark, CellClass, CycleCpu, DockResult, MapFigure, Outcome, Report, Sample, Trace,
    Truth, WriteError,
};
use crate::scenario::{PoseSource, Scenario};
use crate::Boat;
use autopilot::frames::PoseNed;
use autopilot::map::LidarState;
use autopilot::pilot::{Event, Inputs, Pilot, PilotConfig, Task, Telemetry};
use autopilot::time::Instant;
use autopilot::vessel::VesselParams;
use autopilot::world::Terrain;
use metrics::Metrics;
use pose_watch::PoseWatch;
use slam_source::SlamSource;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Control period [s] (50 Hz).
pub const CONTROL_PERIOD_S: f64 = 0.02;
/// Physics steps per control cycle (100 Hz physics).
const PHYSICS_PER_CYCLE: u32 = 2;
/// Trace sampling period, in control cycles (10 Hz).
const TRACE_EVERY: u64 = 5;
/// Clearance sampling period, in control cycles (10 Hz).
const CLEARANCE_EVERY: u64 = 5;

/// What the runner reports while it runs.
#[derive(Debug)]
pub struct Progress<'a> {
    /// Simulated time [s].
    pub t_s: f64,
    /// True pose.
    pub pose: PoseNed,
    /// The pilot's telemetry after this cycle.
    pub telemetry: &'a Telemetry,
    /// Events of this cycle.
    pub events: &'a [Event],
    /// Contacts so far.
    pub contacts: u64,
}

/// Everything a finished run leaves.
pub struct RunOutput {
    /// The report.
    pub report: Report,
    /// Time series for the figures.
    pub trace: Trace,
    /// The pilot at the end (its map).
    pub pilot: Pilot,
    /// The world and its metadata.
    pub site: Site,
    /// Hull radius [m].
    pub hull_radius_m: f64,
    /// Berths of the mission.
    pub berths: Vec<BerthMark>,
    /// Every SLAM revolution (empty unless `pose = "slam"`).
    pub slam_revolutions: Vec<slam_source::Revolution>,
}

impl RunOutput {
    /// Writes report.json, map.png, pose.png and thrust.png into `dir`, and slam.csv (one line
    /// per revolution, [`slam_source::Revolution`]) when the run used SLAM.
    ///
    /// # Errors
    /// [`WriteError`] for a file that cannot be written.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>, WriteError> {
        let map = self.pilot.navigation().map();
        let class_at = |x: f64, y: f64| match map.cell_at(x, y) {
            None => CellClass::Unknown,
            Some(i) => match (map.lidar(i), map.proximity(i)) {
                (LidarState::Occupied, _) => CellClass::LidarOccupied,
                (_, true) => CellClass::ProximityOccupied,
                (LidarState::Free, false) => CellClass::Free,
                (LidarState::Unknown, false) => CellClass::Unknown,
            },
        };
        let grid = self.site.world.grid();
        let truth_at = |x: f64, y: f64| match grid.terrain_at_ned(x, y) {
            Some(Terrain::Occupied) => Truth::Occupied,
            Some(Terrain::Low) => Truth::Low,
            _ => Truth::Water,
        };
        let fig = MapFigure {
            extent_ned: grid.geometry().extent_ned(),
            class_at: &class_at,
            truth_at: Some(&truth_at),
            hull_radius_m: self.hull_radius_m,
            vessel_every_s: 8.0,
            berths: self.berths.clone(),
            title: format!(
                "{}: {} (mode {})",
                self.report.scenario,
                outcome_word(self.report.outcome),
                self.report.mode
            ),
        };
        let mut files = report::write_folder(dir, &self.report, &self.trace, &fig)?;
        if !self.slam_revolutions.is_empty() {
            let path = dir.join("slam.csv");
            let mut text = String::from(slam_source::Revolution::CSV_HEADER);
            for r in &self.slam_revolutions {
                text.push('\n');
                text.push_str(&r.csv_row());
            }
            text.push('\n');
            std::fs::write(&path, text).map_err(|source| WriteError::Io {
                path: path.display().to_string(),
                source,
            })?;
            files.push(path);
        }
        Ok(files)
    }
}

fn outcome_word(o: Outcome) -> &'static str {
    match o {
        Outcome::Docked => "docked",
        Outcome::Failed => "failed",
        Outcome::Timeout => "timeout",
        Outcome::Completed => "completed",
    }
}

/// A dock of the mission being tracked.
struct DockSlot {
    task: usize,
    requested: Option<PoseNed>,
    result: Option<DockResult>,
}

/// Runs a scenario to its end.
///
/// # Errors
/// [`SetupError`] when the map, the start or the mission cannot be set up.
pub fn run(s: &Scenario, progress: &mut dyn FnMut(&Progress<'_>)) -> Result<RunOutput, SetupError> {
    let wall = std::time::Instant::now();
    let site = load_site(s)?;
    let start = s.start.unwrap_or(site.info.start);
    let vessel = VesselParams::default();
    let hull_radius_m = vessel.hull_radius_m;
    let TaskList { tasks, notes } = tasks(s, &site, hull_radius_m)?;
    let mut boat = Boat::new(site.world.clone(), vessel, start)?;
    let mut sensors = sensors::Sensors::new(&s.noise, s.seed, hull_radius_m, s.pose_rate_hz);
    let geometry = *site.world.grid().geometry();
    let mut cfg = PilotConfig::new(geometry, vessel, s.mode, tasks.clone());
    if s.pose == PoseSource::Slam {
        // As the daemon does for POSE_SOURCE = 1 (`PilotVehicle::set_pose_source`).
        cfg.observer = cfg.observer.for_slam();
    }
    let mut pilot = Pilot::new(cfg).map_err(|e| SetupError::Pilot(e.to_string()))?;
    let reachable = metrics::reachable_water(site.world.grid(), start);
    let mut slam = match s.pose {
        PoseSource::Truth => None,
        PoseSource::Slam => Some(SlamSource::new(
            &geometry,
            start,
            autopilot::slam::SlamConfig::default(),
            slam_source::SLAM_RESOLUTION_M,
        )?),
    };
    let mut watch = PoseWatch::default();

    let mut docks: Vec<DockSlot> = tasks
        .iter()
        .enumerate()
        .filter_map(|(i, t)| match t {
            Task::Dock { x_m, y_m, attitude } => Some(DockSlot {
                task: i,
                requested: match attitude {
                    autopilot::pilot::DockAttitude::Heading(h) => {
                        Some(PoseNed::new(*x_m, *y_m, *h))
                    }
                    autopilot::pilot::DockAttitude::Side(_) => None,
                },
                result: None,
            }),
            _ => None,
        })
        .collect();
    let mut berths: Vec<BerthMark> = docks
        .iter()
        .filter_map(|d| {
            d.requested.map(|p| BerthMark {
                position: [p.x_m, p.y_m],
                heading_rad: p.psi_rad,
            })
        })
        .collect();

    let mut m = Metrics::new();
    m.add_pose(start);
    let mut trace = Trace::default();
    let mut events_log = Vec::new();
    let mut counters: BTreeMap<String, u64> = BTreeMap::new();
    let limit_us = (s.time_limit_s * 1e6).round() as u64;
    let mut cycle: u64 = 0;
    let mut end: Option<(Outcome, String)> = None;
    let mut last_telemetry = None;

    while end.is_none() {
        let now: Instant = boat.time();
        if now.as_micros() >= limit_us {
            let what = last_telemetry
                .map(|t: Telemetry| format!("{:?}", t.activity).to_lowercase())
                .unwrap_or_default();
            end = Some((
                Outcome::Timeout,
                format!("time limit {} s reached while {what}", s.time_limit_s),
            ));
            break;
        }
        let pose = boat.pose();
        let r = sensors.poll(boat.world(), pose, now);
        let measured = match &mut slam {
            None => r.pose,
            Some(src) => r.scan.as_ref().and_then(|scan| {
                let tau = vessel.layout.force_of(&boat.applied_thrust());
                let hint = slam_source::observer_hint(pilot.observer(), scan.stamp, tau);
                src.revolution(scan, pose, hint)
            }),
        };
        if let Some(p) = measured {
            watch.fed(p.stamp, now);
        }
        let inputs = Inputs {
            scan: r.scan.as_ref(),
            ranges: &r.ranges,
            pose: measured,
            applied: boat.applied_thrust(),
        };
        let t0 = std::time::Instant::now();
        let mut out = pilot.step(now, &inputs);
        m.cycle_cpu_us.push(t0.elapsed().as_secs_f64() * 1e6);
        let gated = watch.gate(now, out.command);
        if gated.command != out.command {
            // As the daemon does: the rate limits restart from what went out.
            pilot.command_sent(gated.command);
        }
        out.command = gated.command;
        if gated.just_lost {
            events_log.push(format!(
                "t={:.2} pose lost: no measurement for {} s; thrust stopped until it returns",
                now.as_secs_f64(),
                autopilot::onboard::PilotVehicle::POSE_TIMEOUT_S
            ));
        }
        let contacts_before = boat.contacts();
        for _ in 0..PHYSICS_PER_CYCLE {
            boat.step(&out.command);
            m.add_pose(boat.pose());
        }
        let t_s = boat.time().as_secs_f64();
        if boat.contacts() > contacts_before {
            let p = boat.pose();
            events_log.push(format!(
                "t={t_s:.2} contact at ({:.2}, {:.2}) m, {:.1}°, while {}",
                p.x_m,
                p.y_m,
                p.psi_rad.to_degrees(),
                format!("{:?}", out.telemetry.activity).to_lowercase()
            ));
        }
        if cycle % CLEARANCE_EVERY == 0 {
            let p = boat.pose();
            let d =
                boat.world()
                    .clearance_m(p.x_m, p.y_m, hull_radius_m + metrics::CLEARANCE_SEARCH_M);
            m.add_clearance(d.map_or(metrics::CLEARANCE_SEARCH_M, |d| d - hull_radius_m));
        }
        if cycle % TRACE_EVERY == 0 {
            trace.push(Sample {
                t_s,
                eta: boat.pose(),
                eta_d: out.telemetry.setpoint,
                tau_desired: out.telemetry.tau_desired,
                tau_achieved: out.telemetry.tau_achieved,
                command: out.command,
            });
        }
        for e in &out.events {
            events_log.push(format!("t={t_s:.2} {}", describe(e)));
            match e {
                Event::DockComplete { index, berth } => {
                    if let Some(d) = docks
                        .iter_mut()
                        .find(|d| d.task == *index && d.result.is_none())
                    {
                        let (pe, he) = metrics::dock_errors(boat.pose(), *berth);
                        d.result = Some(DockResult {
                            berth: [berth.x_m, berth.y_m],
                            heading_deg: berth.psi_rad.to_degrees(),
                            position_error_m: pe,
                            heading_error_deg: he,
                            time_s: t_s,
                            settled: true,
                        });
                        if d.requested.is_none() {
                            berths.push(BerthMark {
                                position: [berth.x_m, berth.y_m],
                                heading_rad: berth.psi_rad,
                            });
                        }
                    }
                }
                Event::Aborted { index, reason } => {
                    end = Some((
                        Outcome::Failed,
                        format!(
                            "task {index} ({}) aborted: {reason}",
                            tasks.get(*index).map_or("?", Task::name)
                        ),
                    ));
                }
                Event::MissionComplete if end.is_none() => {
                    end = Some(if docks.is_empty() {
                        (Outcome::Completed, "mission complete".into())
                    } else if docks.iter().all(|d| d.result.is_some()) {
                        (
                            Outcome::Docked,
                            format!("all {} docks settled", docks.len()),
                        )
                    } else {
                        (
                            Outcome::Failed,
                            "mission ended with a dock not settled".into(),
                        )
                    });
                }
                Event::Warning { message } => {
                    *counters.entry(format!("warning: {message}")).or_default() += 1;
                }
                _ => {}
            }
        }
        progress(&Progress {
            t_s,
            pose: boat.pose(),
            telemetry: &out.telemetry,
            events: &out.events,
            contacts: boat.contacts(),
        });
        last_telemetry = Some(out.telemetry);
        cycle += 1;
    }

    let (outcome, reason) = end.unwrap_or((Outcome::Failed, "run ended without an outcome".into()));
    let t_end = boat.time().as_secs_f64();
    let final_pose = boat.pose();
    let dock_results: Vec<DockResult> = docks
        .iter()
        .map(|d| {
            d.result.clone().unwrap_or_else(|| {
                let req = d
                    .requested
                    .unwrap_or(PoseNed::new(f64::NAN, f64::NAN, f64::NAN));
                let (pe, he) = metrics::dock_errors(final_pose, req);
                DockResult {
                    berth: [req.x_m, req.y_m],
                    heading_deg: req.psi_rad.to_degrees(),
                    position_error_m: pe,
                    heading_error_deg: he,
                    time_s: t_end,
                    settled: false,
                }
            })
        })
        .collect();
    if let Some(t) = last_telemetry {
        counters.insert("plans".into(), t.plans);
        counters.insert("plan_failures".into(), t.plan_failures);
        counters.insert("allocation_fallbacks".into(), t.allocation_fallbacks);
    }
    counters.insert("invalid_commands".into(), boat.invalid_commands());
    if watch.losses() > 0 {
        counters.insert("pose_lost".into(), watch.losses());
    }
    trace.last_path = pilot
        .navigation()
        .path()
        .map(|p| p.points.iter().map(|q| [q.x_m, q.y_m]).collect())
        .unwrap_or_default();
    let map = pilot.navigation().map();
    let grid = site.world.grid();
    let explored_fraction = metrics::explored_fraction(grid, &reachable, |c| {
        let [x, y] = grid.geometry().cell_center_ned(c);
        map.cell_at(x, y)
            .is_some_and(|i| map.lidar(i) != LidarState::Unknown || map.proximity(i))
    });
    let time_to_dock_s = dock_results
        .iter()
        .filter(|d| d.settled)
        .map(|d| d.time_s)
        .reduce(f64::max);
    let report = Report {
        scenario: s.name.clone(),
        mode: s.mode.name().to_string(),
        seed: s.seed,
        outcome,
        reason,
        docks: dock_results,
        contacts: boat.contacts(),
        min_clearance_m: m.min_clearance_m,
        time_to_dock_s,
        path_length_m: m.path_length_m,
        explored_fraction,
        sim_time_s: t_end,
        cycles: cycle,
        cycle_cpu_us: CycleCpu::from_samples(&mut m.cycle_cpu_us),
        wall_time_s: wall.elapsed().as_secs_f64(),
        events: events_log,
        counters,
        notes,
        slam: slam.as_ref().map(SlamSource::summary),
    };
    let slam_revolutions = slam.map_or_else(Vec::new, SlamSource::into_revolutions);
    Ok(RunOutput {
        report,
        trace,
        pilot,
        site,
        hull_radius_m,
        berths,
        slam_revolutions,
    })
}

/// One event in words, for the report and the live lines.
#[must_use]
pub fn describe(e: &Event) -> String {
    match e {
        Event::ItemStarted { index } => format!("task {index} started"),
        Event::ItemReached { index } => format!("task {index} reached"),
        Event::DockComplete { index, berth } => format!(
            "task {index}: dock complete at ({:.2}, {:.2}) m, {:.1}°",
            berth.x_m,
            berth.y_m,
            berth.psi_rad.to_degrees()
        ),
        Event::ExplorationDone { known_fraction } => {
            format!(
                "exploration done, {:.0} % of the map known",
                100.0 * known_fraction
            )
        }
        Event::Aborted { index, reason } => format!("task {index} aborted: {reason}"),
        Event::MissionComplete => "mission complete".into(),
        Event::Warning { message } => format!("warning: {message}"),
        other => format!("{other:?}"),
    }
}
