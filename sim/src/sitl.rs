//! Real-time SITL with the firmware in the loop, as a library so the `sim serve` / `sim sitl`
//! commands and the end-to-end tests run the same loop: the boat link (the firmware's serial
//! port) on a pseudo-terminal or UDP, the emulated RPLidar on a pseudo-terminal, and, only when
//! asked ([`SitlConfig::pose_to`]), the ground-truth pose as ODOMETRY over UDP to the daemon
//! (what a lab's motion capture would send; without it the daemon localises with SLAM), all
//! paced by the wall clock. A test can blind the lidar ([`SitlConfig::lidar_blind`]).

use crate::boatlink::{Electrics, FirmwareInLoop, PtyPort};
use crate::lidar::{self, LidarConfig};
use crate::lidar_emu::Emulator;
use crate::ultrasonic::UltrasonicConfig;
use crate::{Boat, World};
use autopilot::boatlink::{Link, Received, UdpLink};
use autopilot::frames::PoseNed;
use autopilot::gcs::frame::{self, Outbound};
use autopilot::time::Instant;
use autopilot::vessel::VesselParams;
use firmware::boat::Params;
use mav_dialect::saucer::{MavFrame, MavMessage, ODOMETRY_DATA};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Where the simulated firmware's serial port is served.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BoatPortSpec {
    /// A pseudo-terminal published at this path (the daemon opens it as a serial port).
    Pty(PathBuf),
    /// UDP at this address (one frame per datagram; the peer is whoever sends first).
    Udp(SocketAddr),
}

/// A SITL set-up.
#[derive(Debug, Clone)]
pub struct SitlConfig {
    /// The world.
    pub world: World,
    /// Start pose.
    pub start: PoseNed,
    /// Seed of the sensor noise.
    pub seed: u64,
    /// The boat link.
    pub boat_port: BoatPortSpec,
    /// The emulated RPLidar's pty path.
    pub lidar_pty: PathBuf,
    /// Send ground-truth ODOMETRY to this address (the daemon's `--gcs udpin:` endpoint);
    /// `None`: no ground truth leaves the simulator (the daemon's pose source is SLAM).
    pub pose_to: Option<SocketAddr>,
    /// ODOMETRY rate [Hz].
    pub pose_rate_hz: f64,
    /// Stop after this many simulated seconds (0: until stopped).
    pub duration_s: f64,
    /// Simulated seconds per wall-clock second (1 = real time); the daemon must be started
    /// with the same `--speedup`.
    pub speedup: f64,
    /// The battery (start voltage, sag).
    pub electrics: Electrics,
    /// While set, every lidar beam comes back without a return (a blinded or failed lidar:
    /// the revolutions keep coming, empty). Testing the SLAM failsafe.
    pub lidar_blind: Option<std::sync::Arc<AtomicBool>>,
    /// While set, no ODOMETRY goes out (the external positioning drops out). Testing the
    /// pose-lost failsafe.
    pub pose_paused: Option<std::sync::Arc<AtomicBool>>,
}

/// Why SITL could not start or stopped.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SitlError {
    /// The boat could not be placed at the start.
    #[error("placing the boat: {0}")]
    Boat(#[from] crate::BoatError),
    /// The firmware parameters were refused.
    #[error("firmware parameters: {0}")]
    Firmware(String),
    /// A pty or socket failed.
    #[error("{what}: {source}")]
    Io {
        /// Which port.
        what: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}

fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> SitlError {
    let what = what.into();
    move |source| SitlError::Io { what, source }
}

/// What ran.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SitlSummary {
    /// Simulated time [s].
    pub sim_s: f64,
    /// Thruster commands the firmware applied.
    pub commands_applied: u64,
    /// Firmware watchdog trips.
    pub watchdog_trips: u64,
    /// Lidar nodes sent.
    pub lidar_nodes: u64,
    /// ODOMETRY messages sent.
    pub poses_sent: u64,
    /// Hull contacts.
    pub contacts: u64,
    /// Final true pose.
    pub final_pose: PoseNed,
}

enum BoatPort {
    Pty(PtyPort),
    Udp(UdpLink),
}

impl BoatPort {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self {
            Self::Pty(p) => p.read(buf, Duration::from_micros(200)),
            Self::Udp(u) => match u.recv(buf, Duration::from_micros(200)) {
                Ok(Received::Datagram(n) | Received::Stream(n)) => Ok(n),
                Ok(Received::Nothing) => Ok(0),
                Err(e) => Err(std::io::Error::other(e.to_string())),
            },
        }
    }

    fn write(&mut self, bytes: &[u8]) -> std::io::Result<()> {
        match self {
            Self::Pty(p) => p.write_all(bytes),
            Self::Udp(u) => {
                // One frame per datagram; before any peer spoke there is nobody to send to.
                let mut i = 0;
                while i + 2 < bytes.len() {
                    let n = (12 + usize::from(bytes[i + 1])).min(bytes.len() - i);
                    if u.is_connected() {
                        u.send(&bytes[i..i + n])
                            .map_err(|e| std::io::Error::other(e.to_string()))?;
                    }
                    i += n;
                }
                Ok(())
            }
        }
    }
}

/// A running SITL: ports open, ready to [`Sitl::run`].
pub struct Sitl {
    cfg: SitlConfig,
    fil: FirmwareInLoop,
    port: BoatPort,
    lidar_port: PtyPort,
    pose_socket: Option<UdpSocket>,
    /// Where the ports are, in words (for the operator).
    pub endpoints: Vec<String>,
}

impl Sitl {
    /// Opens the ports.
    ///
    /// # Errors
    /// [`SitlError`] for a bad start pose or a port that cannot be opened.
    pub fn open(cfg: SitlConfig) -> Result<Self, SitlError> {
        let boat = Boat::new(cfg.world.clone(), VesselParams::default(), cfg.start)?;
        let fil = FirmwareInLoop::new(
            boat,
            Params::default(),
            UltrasonicConfig::default(),
            cfg.electrics,
            cfg.seed,
        )
        .map_err(|e| SitlError::Firmware(format!("{e:?}")))?;
        let mut endpoints = Vec::new();
        let port = match &cfg.boat_port {
            BoatPortSpec::Udp(addr) => {
                let u = UdpLink::bind(*addr, None).map_err(io(format!("boat link udp {addr}")))?;
                let local = u.local_addr().map_err(io("boat link udp"))?;
                endpoints.push(format!("boat link: udp {local}"));
                BoatPort::Udp(u)
            }
            BoatPortSpec::Pty(path) => {
                let p =
                    PtyPort::open(path).map_err(io(format!("boat link pty {}", path.display())))?;
                endpoints.push(format!(
                    "boat link: pty {} -> {} (115200 8N1)",
                    path.display(),
                    p.slave_name()
                ));
                BoatPort::Pty(p)
            }
        };
        let lidar_port = PtyPort::open(&cfg.lidar_pty)
            .map_err(io(format!("lidar pty {}", cfg.lidar_pty.display())))?;
        endpoints.push(format!(
            "lidar: pty {} -> {} (RPLidar A1 protocol, 115200)",
            cfg.lidar_pty.display(),
            lidar_port.slave_name()
        ));
        let pose_socket = match cfg.pose_to {
            Some(to) => {
                let s = UdpSocket::bind(("127.0.0.1", 0)).map_err(io("pose socket"))?;
                s.set_nonblocking(true).map_err(io("pose socket"))?;
                endpoints.push(format!("ground-truth ODOMETRY: udp -> {to}"));
                Some(s)
            }
            None => None,
        };
        Ok(Self {
            cfg,
            fil,
            port,
            lidar_port,
            pose_socket,
            endpoints,
        })
    }

    /// Runs in real time until the duration ends or `stop` is set.
    ///
    /// # Errors
    /// A port that fails while running.
    pub fn run(mut self, stop: &AtomicBool) -> Result<SitlSummary, SitlError> {
        let lidar_cfg = LidarConfig::default();
        let mut emulator = Emulator::new(lidar_cfg.sample_rate_hz);
        let mut rng = ChaCha8Rng::seed_from_u64(self.cfg.seed ^ 0x11DA);
        let wall0 = std::time::Instant::now();
        let speedup = if self.cfg.speedup.is_finite() && self.cfg.speedup > 0.0 {
            self.cfg.speedup
        } else {
            1.0
        };
        let mut buf = [0u8; 2048];
        let mut out = Vec::new();
        let pose_period = 1.0 / self.cfg.pose_rate_hz.clamp(0.1, 1000.0);
        let mut next_pose = 0.0;
        let mut poses_sent = 0u64;
        let mut seq = 0u8;
        while !stop.load(Ordering::Relaxed) {
            let sim_s = self.fil.time().as_secs_f64();
            if self.cfg.duration_s > 0.0 && sim_s >= self.cfg.duration_s {
                break;
            }
            let n = self.port.read(&mut buf).map_err(io("boat link read"))?;
            if n > 0 {
                self.fil.receive(&buf[..n]);
            }
            self.fil.step();
            out.clear();
            self.fil.transmit(&mut out);
            self.port.write(&out).map_err(io("boat link write"))?;

            let n = self
                .lidar_port
                .read(&mut buf, Duration::ZERO)
                .map_err(io("lidar read"))?;
            let now = self.fil.time();
            emulator.receive(&buf[..n], now);
            let (world, pose) = (self.fil.boat().world(), self.fil.boat().pose());
            let blind = self
                .cfg
                .lidar_blind
                .as_ref()
                .is_some_and(|b| b.load(Ordering::Relaxed));
            let mut source = |t: Instant| {
                let mut scan = lidar::scan(world, pose, &lidar_cfg, t, &mut rng);
                if blind {
                    scan.beams.iter_mut().for_each(|b| b.range_m = None);
                }
                scan
            };
            emulator.poll(now, &mut source);
            out.clear();
            emulator.transmit(&mut out);
            self.lidar_port.write_all(&out).map_err(io("lidar write"))?;

            let paused = self
                .cfg
                .pose_paused
                .as_ref()
                .is_some_and(|p| p.load(Ordering::Relaxed));
            if let (Some(s), Some(to), false) = (&self.pose_socket, self.cfg.pose_to, paused) {
                if sim_s >= next_pose {
                    next_pose = sim_s + pose_period;
                    let bytes = frame::encode(&odometry(now, pose), 200, 197, seq);
                    seq = seq.wrapping_add(1);
                    // A daemon that is not up yet: keep going (UDP).
                    if s.send_to(&bytes, to).is_ok() {
                        poses_sent += 1;
                    }
                    // Drain whatever the daemon sends back to this "ground station".
                    while s.recv(&mut buf).is_ok() {}
                }
            }

            // Paced by the wall clock (× speedup): sleep until it catches up with the simulation.
            let ahead = Duration::from_secs_f64(self.fil.time().as_secs_f64() / speedup)
                .saturating_sub(wall0.elapsed());
            std::thread::sleep(ahead);
        }
        let c = self.fil.firmware().counters();
        Ok(SitlSummary {
            sim_s: self.fil.time().as_secs_f64(),
            commands_applied: u64::from(c.gate.applied),
            watchdog_trips: u64::from(c.gate.trips),
            lidar_nodes: emulator.stats().nodes,
            poses_sent,
            contacts: self.fil.boat().contacts(),
            final_pose: self.fil.boat().pose(),
        })
    }
}

/// Ground-truth ODOMETRY (local NED, body FRD) of `pose` at `now`.
fn odometry(now: Instant, pose: PoseNed) -> Outbound {
    let h = pose.psi_rad / 2.0;
    Outbound::Message(MavMessage::ODOMETRY(ODOMETRY_DATA {
        time_usec: now.as_micros(),
        x: pose.x_m as f32,
        y: pose.y_m as f32,
        q: [h.cos() as f32, 0.0, 0.0, h.sin() as f32],
        frame_id: MavFrame::MAV_FRAME_LOCAL_NED,
        child_frame_id: MavFrame::MAV_FRAME_BODY_FRD,
        ..ODOMETRY_DATA::DEFAULT
    }))
}
