//! The SITL rig the end-to-end SITL tests share: the simulator (firmware in the loop, emulated
//! RPLidar on a pty, ground-truth ODOMETRY unless the daemon localises with SLAM:
//! [`RigOptions::slam`]) on a thread of its own and the daemon in-process
//! (its real shell, [`Daemon`]) over the real links, with the test [`GroundStation`] on the
//! daemon's ground-station endpoint.
//!
//! Real time by default; `SAUCER_SITL_SPEEDUP=K` runs simulator and daemon K times faster (to
//! try `--speedup` by hand; CI runs real time). Test support: set-up failures panic.
#![allow(clippy::unwrap_used, clippy::missing_panics_doc)]

use crate::daemon::{temp_dir, Daemon, Options};
use crate::GroundStation;
use autopilot::frames::PoseNed;
use mav_dialect::saucer::*;
use sim::boatlink::Electrics;
use sim::sitl::{BoatPortSpec, Sitl, SitlConfig, SitlSummary};
use sim::World;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

/// MAV_CMD_NAV_DOCK of the saucer dialect.
pub const DOCK: u16 = 45_100;
/// MAV_FRAME_LOCAL_NED.
pub const FRAME_LOCAL_NED: u8 = 1;

fn free_port() -> SocketAddr {
    UdpSocket::bind(("127.0.0.1", 0))
        .unwrap()
        .local_addr()
        .unwrap()
}

/// How a rig is set up beyond its map and start.
#[derive(Debug, Clone, Default)]
pub struct RigOptions {
    /// The simulated battery.
    pub electrics: Electrics,
    /// The daemon localises with lidar SLAM (`--pose-source slam`, its frame at the start
    /// pose) and the simulator sends no ground truth.
    pub slam: bool,
    /// While set, the simulator's lidar returns no beam (see `SitlConfig::lidar_blind`).
    pub lidar_blind: Option<Arc<AtomicBool>>,
    /// While set, the simulator sends no ODOMETRY (see `SitlConfig::pose_paused`).
    pub pose_paused: Option<Arc<AtomicBool>>,
}

/// A running simulator and daemon with a ground station.
pub struct Rig {
    /// The test ground station (the daemon's `udpout` target).
    pub gs: GroundStation,
    /// The daemon (`None` once stopped).
    pub daemon: Option<Daemon>,
    /// Set to stop the simulator.
    pub stop: Arc<AtomicBool>,
    /// The simulator's thread (`None` once joined).
    pub sim: Option<JoinHandle<SitlSummary>>,
    /// The simulated world.
    pub world: World,
}

impl Rig {
    /// A rig on the bundled `map` (simulator and daemon), the boat at `start`.
    #[must_use]
    pub fn start(name: &str, map: &str, start: PoseNed) -> Rig {
        Self::start_with(name, map, start, Electrics::default())
    }

    /// As [`Rig::start`] with the simulated battery `electrics`.
    #[must_use]
    pub fn start_with(name: &str, map: &str, start: PoseNed, electrics: Electrics) -> Rig {
        let (world, _) = World::bundled(map).unwrap();
        Self::start_in(name, map, world, start, electrics)
    }

    /// A rig whose simulator runs in `world` while the daemon is given `map` (a bundled name or
    /// a map file): the daemon's pilot only takes the map's geometry and starts from unknown
    /// water, and the map is the chart missions are checked against, so `world` may hold what
    /// the chart does not (a low obstacle).
    #[must_use]
    pub fn start_in(
        name: &str,
        map: &str,
        world: World,
        start: PoseNed,
        electrics: Electrics,
    ) -> Rig {
        let opts = RigOptions {
            electrics,
            ..RigOptions::default()
        };
        Self::start_opts(name, map, world, start, &opts)
    }

    /// As [`Rig::start_in`] with `opts`.
    #[must_use]
    pub fn start_opts(
        name: &str,
        map: &str,
        world: World,
        start: PoseNed,
        opts: &RigOptions,
    ) -> Rig {
        let dir = temp_dir(name);
        let speedup = std::env::var("SAUCER_SITL_SPEEDUP")
            .ok()
            .and_then(|s| s.parse::<f64>().ok())
            .unwrap_or(1.0);
        let boat = free_port();
        let pose = free_port();
        let lidar = dir.join("lidar");
        let cfg = SitlConfig {
            world: world.clone(),
            start,
            seed: 5,
            boat_port: BoatPortSpec::Udp(boat),
            lidar_pty: lidar.clone(),
            pose_to: (!opts.slam).then_some(pose),
            pose_rate_hz: 20.0,
            duration_s: 0.0,
            speedup,
            electrics: opts.electrics,
            lidar_blind: opts.lidar_blind.clone(),
            pose_paused: opts.pose_paused.clone(),
        };
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        // The firmware-in-the-loop model is not Send: open it on its own thread.
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let sim = std::thread::spawn(move || {
            let sitl = Sitl::open(cfg).unwrap();
            ready_tx.send(()).unwrap();
            sitl.run(&s).unwrap()
        });
        ready_rx.recv_timeout(Duration::from_secs(5)).unwrap();
        let gs = GroundStation::bind().unwrap();
        let mut gcs = vec![format!("udpout:127.0.0.1:{}", gs.port().unwrap())];
        if !opts.slam {
            gcs.insert(0, format!("udpin:{pose}"));
        }
        let daemon = Daemon::start(&Options {
            gcs,
            pose_source: opts.slam.then(|| "slam".to_owned()),
            start: opts
                .slam
                .then_some([start.x_m, start.y_m, start.psi_rad.to_degrees()]),
            state_dir: dir.join("state"),
            map: Some(map.to_owned()),
            boat: Some(format!("udpout:{boat}")),
            lidar: Some(lidar.to_str().unwrap().to_owned()),
            speedup: Some(speedup),
            ..Options::default()
        });
        Rig {
            gs,
            daemon: Some(daemon),
            stop,
            sim: Some(sim),
            world,
        }
    }

    /// Stops the daemon, then the simulator; what the simulator saw.
    #[must_use]
    pub fn stop(mut self) -> SitlSummary {
        self.daemon.take().unwrap().stop().unwrap();
        self.stop.store(true, Ordering::Relaxed);
        self.sim.take().unwrap().join().unwrap()
    }

    /// Waits for a STATUSTEXT starting with `prefix`; fails early on an abort.
    pub fn wait_text(&mut self, prefix: &str, timeout: Duration) -> String {
        let p = prefix.to_owned();
        self.gs
            .expect(prefix, timeout, |f| match &f.message {
                Some(MavMessage::STATUSTEXT(t)) => {
                    let text = t.text.to_str().unwrap_or("").to_owned();
                    assert!(!text.contains("aborted"), "{text}");
                    text.starts_with(&p).then_some(text)
                }
                _ => None,
            })
            .unwrap_or_else(|e| panic!("{e}; texts so far: {:?}", self.gs.texts()))
    }

    /// Arms and starts a guided go-to (DO_REPOSITION in LOCAL_NED) to (`north_m`, `east_m`),
    /// then lets the boat get under way for `settle`. The ground-station failsafe stays as it
    /// is: it only watches once a ground-station HEARTBEAT was heard.
    pub fn go_to(&mut self, north_m: f64, east_m: f64, settle: Duration) {
        self.gs.arm_when_ready(Duration::from_secs(10)).unwrap();
        let r = self
            .gs
            .command_int(
                192,
                FRAME_LOCAL_NED,
                [-1.0, 0.0, 0.0, f32::NAN],
                [local(north_m), local(east_m)],
                0.0,
            )
            .unwrap();
        assert_eq!(r, 0, "{:?}", self.gs.texts());
        self.gs.pump(settle);
        assert_eq!(last_custom_mode(&self.gs), Some(5), "guided");
    }
}

impl Drop for Rig {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

/// Local NED metres as a mission item's LOCAL_NED x / y (m × 1e4).
#[must_use]
pub fn local(m: f64) -> i32 {
    (m * 1e4).round() as i32
}

/// A waypoint in GLOBAL_RELATIVE_ALT_INT placed through the daemon's default origin.
#[must_use]
pub fn global_wp(seq: u16, north_m: f64, east_m: f64, yaw_deg: f32) -> mission::wire::ItemInt {
    use mission::wire::{cmd, frame, ItemInt};
    let origin = mission::FlatEarth::new(
        mav_dialect::units::deg_to_rad(63.4389),
        mav_dialect::units::deg_to_rad(10.3996),
    );
    let (lat, lon) = origin.to_geodetic(mission::PointNed::new(north_m, east_m));
    ItemInt {
        seq,
        current: u8::from(seq == 0),
        frame: frame::GLOBAL_RELATIVE_ALT_INT,
        command: cmd::NAV_WAYPOINT,
        autocontinue: 1,
        param4: yaw_deg,
        x: mav_dialect::units::rad_to_deg_e7(lat).unwrap(),
        y: mav_dialect::units::rad_to_deg_e7(lon).unwrap(),
        mission_type: 0,
        ..ItemInt::default()
    }
}

/// The custom mode of the last HEARTBEAT heard.
#[must_use]
pub fn last_custom_mode(gs: &GroundStation) -> Option<u32> {
    gs.log.iter().rev().find_map(|r| match &r.frame.message {
        Some(MavMessage::HEARTBEAT(h)) => Some(h.custom_mode),
        _ => None,
    })
}

/// The last NAMED_VALUE_INT `name` heard.
#[must_use]
pub fn last_named_int(gs: &GroundStation, name: &str) -> Option<i32> {
    gs.log.iter().rev().find_map(|r| match &r.frame.message {
        Some(MavMessage::NAMED_VALUE_INT(v)) if v.name.to_str().unwrap_or("") == name => {
            Some(v.value)
        }
        _ => None,
    })
}

/// The VFR_HUD throttles [%] heard from `since` on.
#[must_use]
pub fn throttles_since(gs: &GroundStation, since: std::time::Instant) -> Vec<u16> {
    gs.log
        .iter()
        .filter(|r| r.at >= since)
        .filter_map(|r| match &r.frame.message {
            Some(MavMessage::VFR_HUD(v)) => Some(v.throttle),
            _ => None,
        })
        .collect()
}

/// The last LOCAL_POSITION_NED heard (north, east) [m].
#[must_use]
pub fn last_position(gs: &GroundStation) -> Option<(f64, f64)> {
    gs.log.iter().rev().find_map(|r| match &r.frame.message {
        Some(MavMessage::LOCAL_POSITION_NED(p)) => Some((f64::from(p.x), f64::from(p.y))),
        _ => None,
    })
}

/// With the ground-station failsafe off (the test station sends no heartbeats), arms and starts
/// a guided go-to 6 m north of (10, 10), then lets the boat get under way for 3 s.
pub fn under_way(rig: &mut Rig) {
    under_way_to(rig, 16.0, 10.0);
}

/// As [`under_way`], to (`north_m`, `east_m`).
pub fn under_way_to(rig: &mut Rig, north_m: f64, east_m: f64) {
    rig.gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    assert_eq!(rig.gs.param_set("FS_GCS_ENABLE", 0.0).unwrap(), 0.0);
    rig.go_to(north_m, east_m, Duration::from_secs(3));
}
