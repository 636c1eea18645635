//! `autopilot run` (also plain `autopilot --gcs ...`): the daemon's thin tokio shell around
//! `autopilot::gcs::Gcs` and the pilot (`autopilot::onboard::PilotVehicle`). It owns the
//! sockets, the clock, the files (parameters, plans, .tlog) and the link threads (boat link,
//! lidar), hands frames, sensor data and the time to the cores, and runs the 50 Hz control
//! cycle. Poses come from external positioning over the GCS link (ODOMETRY,
//! VISION_POSITION_ESTIMATE, ATT_POS_MOCAP; the simulator sends ground truth this way when asked)
//! or, with the parameter `POSE_SOURCE = 1` (or `--pose-source slam`), from lidar SLAM on the
//! revolutions of `--lidar` (`autopilot::onboard::slam_pose`), its frame placed at `--start`.

use anyhow::{bail, Context as _};
use autopilot::gcs::cycle::CycleTiming;
use autopilot::gcs::signing_link::Admission;
use autopilot::gcs::{frame, tiles::OccupancyTiles, tlog, Context, Gcs, Params, PARAMS};
use autopilot::lidar::LidarMount;
use autopilot::map::OccupancyMap;
use autopilot::onboard::links::{self, BoatEndpoint, FromBoat, FromLidar, LinkThread};
use autopilot::onboard::queue;
use autopilot::onboard::PilotVehicle;
use autopilot::pilot::{Pilot, PilotConfig};
use autopilot::sensors::{Range, UltrasonicMount};
use autopilot::vessel::VesselParams;
use autopilot::world::{bundled, TerrainGrid};
use std::collections::HashMap;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::{Duration, SystemTime, UNIX_EPOCH};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, UdpSocket};
use tokio::sync::{mpsc, Notify};

/// Daemon options.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// Daemon configuration (TOML; its `[gcs]` table: `state_dir`, `map`).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Ground-station endpoint: udpout:HOST:PORT, udpin:ADDR:PORT or tcpin:ADDR:PORT (repeatable).
    #[arg(long = "gcs")]
    pub gcs: Vec<String>,
    /// Boat link: a serial port /dev/PORT[:BAUD] (115 200 by default), or udpout:HOST:PORT /
    /// udpin:ADDR:PORT to a simulator. Without it thruster commands go nowhere.
    #[arg(long)]
    pub boat: Option<String>,
    /// RPLidar serial port (115 200 baud). Without it the map is built from the ultrasonic
    /// sensors only.
    #[arg(long)]
    pub lidar: Option<String>,
    /// Thrust allocation mode: fixed, 1, 2, 3 or 4 (thesis chapter 4).
    #[arg(long, default_value = "fixed")]
    pub mode: String,
    /// SITL only: the simulator runs K times faster than real time; the control clock (and the
    /// 50 Hz cycle) follow it, the ground-station link stays on the wall clock.
    #[arg(long, value_name = "K", default_value_t = 1.0)]
    pub speedup: f64,
    /// Record every GCS-link frame, in and out, to this .tlog file.
    #[arg(long)]
    pub tlog: Option<PathBuf>,
    /// Directory for params.json and plans.json (default: the config's `state_dir`, else `.`).
    #[arg(long)]
    pub state_dir: Option<PathBuf>,
    /// Map: a bundled name (harbour, basin, open) or a map file (default: the config's `map`, else harbour).
    #[arg(long)]
    pub map: Option<String>,
    /// Pose source for this run, overriding the stored POSE_SOURCE parameter: external
    /// (positioning over MAVLink: ODOMETRY, VISION_POSITION_ESTIMATE, ATT_POS_MOCAP) or slam
    /// (lidar SLAM on the `--lidar` revolutions; external poses are ignored).
    #[arg(long, value_name = "external|slam")]
    pub pose_source: Option<autopilot::pose_source::PoseSource>,
    /// Where the boat starts, north m, east m, heading deg in the map's frame: home until the
    /// boat is armed, and where SLAM places its frame (the Basin-relative frame) when it starts
    /// without a pose (default: the bundled map's start, else the map's origin).
    #[arg(long, value_name = "X,Y,PSI_DEG", value_parser = parse_start, allow_hyphen_values = true)]
    pub start: Option<[f64; 3]>,
    /// Testing only: make every Nth control cycle MS milliseconds longer (a sleep before the
    /// pilot runs) to exercise the overrun handling, e.g. `10:45`.
    #[arg(long, value_name = "N:MS", value_parser = parse_cycle_delay)]
    pub inject_cycle_delay: Option<CycleDelay>,
}

/// `--inject-cycle-delay`: every `every`-th control cycle sleeps `delay` first.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CycleDelay {
    every: u64,
    delay: Duration,
}

impl CycleDelay {
    /// The sleep for cycle number `n` (counted from 0), if it is one of the slow ones.
    fn for_cycle(self, n: u64) -> Option<Duration> {
        ((n + 1) % self.every == 0).then_some(self.delay)
    }
}

/// Parses `--inject-cycle-delay N:MS`.
///
/// # Errors
/// Not `N:MS` with N ≥ 1 and MS 1-1000, in one line.
pub fn parse_cycle_delay(s: &str) -> Result<CycleDelay, String> {
    let bad = || format!("{s:?}: expected N:MS, N ≥ 1 cycles and MS 1-1000 milliseconds");
    let (n, ms) = s.split_once(':').ok_or_else(bad)?;
    let every: u64 = n.trim().parse().ok().filter(|n| *n >= 1).ok_or_else(bad)?;
    let ms: u64 = ms
        .trim()
        .parse()
        .ok()
        .filter(|m| (1..=1000).contains(m))
        .ok_or_else(bad)?;
    Ok(CycleDelay {
        every,
        delay: Duration::from_millis(ms),
    })
}

/// Parses `--start X,Y,PSI_DEG`.
///
/// # Errors
/// Not three finite numbers separated by commas, in one line.
pub fn parse_start(s: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{s:?}: {e} (expected X,Y,PSI_DEG)"))?;
    match v[..] {
        [x, y, psi] if v.iter().all(|a| a.is_finite()) => Ok([x, y, psi]),
        _ => Err(format!("{s:?}: expected three finite numbers X,Y,PSI_DEG")),
    }
}

#[derive(Debug, Default, serde::Deserialize)]
struct ConfigFile {
    #[serde(default)]
    gcs: GcsSection,
}

#[derive(Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct GcsSection {
    state_dir: Option<PathBuf>,
    map: Option<String>,
    resolution_m: Option<f64>,
}

/// A parsed endpoint string.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Endpoint {
    UdpOut(SocketAddr),
    UdpIn(SocketAddr),
    TcpIn(SocketAddr),
}

fn parse_endpoint(s: &str) -> anyhow::Result<Endpoint> {
    let (kind, addr) = s.split_once(':').with_context(|| {
        format!("--gcs {s:?}: expected udpout:HOST:PORT, udpin:ADDR:PORT or tcpin:ADDR:PORT")
    })?;
    let make = match kind {
        "udpout" => Endpoint::UdpOut,
        "udpin" => Endpoint::UdpIn,
        "tcpin" => Endpoint::TcpIn,
        _ => bail!("--gcs {s:?}: unknown kind {kind:?} (udpout, udpin, tcpin)"),
    };
    let addr: SocketAddr = std::net::ToSocketAddrs::to_socket_addrs(addr)
        .ok()
        .and_then(|mut a| a.next())
        .with_context(|| format!("--gcs {s:?}: {addr:?} is not HOST:PORT"))?;
    Ok(make(addr))
}

/// Bytes from a transport.
enum Input {
    Datagram(usize, SocketAddr, Vec<u8>),
    Stream(SocketAddr, Vec<u8>),
    TcpOpen(SocketAddr, mpsc::Sender<Vec<u8>>),
    TcpClosed(SocketAddr),
}

struct Udp {
    socket: Arc<UdpSocket>,
    /// Every peer that has sent to us, with when it was last heard.
    peers: HashMap<SocketAddr, PeerSeen>,
    fixed: Option<SocketAddr>,
}

/// A peer of a UDP endpoint.
#[derive(Debug, Clone, Copy)]
struct PeerSeen {
    /// When it was last heard.
    at: tokio::time::Instant,
    /// It sent a frame signed with our key (telemetry to the others is SIGN_TLM_OPEN's choice).
    signed: bool,
}

/// A TCP client.
struct TcpPeer {
    decoder: frame::StreamDecoder,
    writer: mpsc::Sender<Vec<u8>>,
    signed: bool,
}

/// The state files in the state directory.
struct StateFiles {
    params: PathBuf,
    plans: PathBuf,
    /// The MAVLink 2 signing key and clock (owner-only permissions).
    signing: PathBuf,
}

/// Peers silent for longer than this stop getting telemetry.
const PEER_TIMEOUT: Duration = Duration::from_secs(60);
/// At most this many peers per UDP endpoint.
const MAX_PEERS: usize = 64;

/// Writes `bytes` to `path` atomically: a temporary file, fsync, rename. A `private` file is
/// readable by its owner only (the signing key).
fn write_atomic(path: &Path, bytes: &[u8], private: bool) -> std::io::Result<()> {
    let tmp = path.with_extension("tmp");
    {
        let mut options = std::fs::OpenOptions::new();
        options.write(true).create(true).truncate(true);
        if private {
            // A left-over temporary file would keep its old permissions.
            let _ = std::fs::remove_file(&tmp);
            std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o600);
        }
        let mut f = options.open(&tmp)?;
        std::io::Write::write_all(&mut f, bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)?;
    if let Some(dir) = path.parent() {
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// The text of a state file, `None` if there is none yet. Any other read error stops the start:
/// starting with defaults would overwrite the stored state at the first change.
fn read_state(path: &Path) -> anyhow::Result<Option<String>> {
    match std::fs::read_to_string(path) {
        Ok(text) => Ok(Some(text)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e).with_context(|| path.display().to_string()),
    }
}

fn load_map(name: &str, resolution_m: f64) -> anyhow::Result<TerrainGrid> {
    if Path::new(name).exists() {
        return TerrainGrid::load(Path::new(name), resolution_m, [0.0, 0.0])
            .with_context(|| format!("map {name}"));
    }
    Ok(bundled(name).with_context(|| format!("map {name:?}"))?.grid)
}

/// Runs the daemon until Ctrl-C.
///
/// # Errors
/// A bad flag, file or socket; the dispatcher prints it in one line and exits 2.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    start(args, Arc::new(Notify::new()))
}

/// Runs the daemon until Ctrl-C or until `stop` is notified (the e2e tests run it in-process
/// this way, so they always test the current shell code).
///
/// # Errors
/// Bad flags, files or sockets.
pub fn start(args: Args, stop: Arc<Notify>) -> anyhow::Result<ExitCode> {
    let config: ConfigFile = match &args.config {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("--config {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("--config {}", p.display()))?
        }
        None => ConfigFile::default(),
    };
    let endpoints = if args.gcs.is_empty() {
        vec![Endpoint::UdpOut(SocketAddr::from(([127, 0, 0, 1], 14550)))]
    } else {
        args.gcs
            .iter()
            .map(|s| parse_endpoint(s))
            .collect::<anyhow::Result<Vec<_>>>()?
    };
    let state_dir = args
        .state_dir
        .clone()
        .or(config.gcs.state_dir.clone())
        .unwrap_or_else(|| PathBuf::from("."));
    std::fs::create_dir_all(&state_dir)
        .with_context(|| format!("state dir {}", state_dir.display()))?;
    let map_name = args
        .map
        .clone()
        .or(config.gcs.map.clone())
        .unwrap_or_else(|| "harbour".to_owned());
    let map = load_map(&map_name, config.gcs.resolution_m.unwrap_or(0.1))?;
    let alloc_mode: autopilot::allocation::Mode = args
        .mode
        .parse()
        .with_context(|| format!("--mode {:?}", args.mode))?;
    if !(args.speedup.is_finite() && (0.1..=50.0).contains(&args.speedup)) {
        bail!("--speedup {}: must be between 0.1 and 50", args.speedup);
    }
    let boat = args
        .boat
        .as_deref()
        .map(str::parse::<BoatEndpoint>)
        .transpose()?;

    let mut params = Params::new();
    params.register_all(PARAMS)?;
    let params_path = state_dir.join("params.json");
    if let Some(text) = read_state(&params_path)? {
        let report = params
            .load_json(&text)
            .with_context(|| params_path.display().to_string())?;
        for n in &report.unknown {
            eprintln!(
                "autopilot: {}: unknown parameter {n} ignored",
                params_path.display()
            );
        }
        for e in &report.rejected {
            eprintln!("autopilot: {}: {e}", params_path.display());
        }
    }
    if let Some(source) = args.pose_source {
        params.set(
            autopilot::pose_source::PoseSource::PARAM,
            source.param_value(),
        )?;
    }
    let plans_path = state_dir.join("plans.json");
    let plans = match read_state(&plans_path)? {
        Some(text) => {
            serde_json::from_str(&text).with_context(|| plans_path.display().to_string())?
        }
        None => mission::Plans::default(),
    };
    let start = match args.start {
        Some([x, y, psi_deg]) => autopilot::frames::PoseNed::new(x, y, psi_deg.to_radians()),
        None => bundled(&map_name).map(|b| b.info.start).unwrap_or_default(),
    };
    let mut gcs = Gcs::new(
        params,
        plans.clone(),
        mission::PointNed::new(start.x_m, start.y_m),
    )?;
    let signing_path = state_dir.join("signing.json");
    if let Some(text) = read_state(&signing_path)? {
        gcs.load_signing(&text)
            .with_context(|| signing_path.display().to_string())?;
    }
    let vessel = VesselParams::default();
    let pilot = Pilot::new(PilotConfig::new(
        *map.geometry(),
        vessel,
        alloc_mode,
        Vec::new(),
    ))
    .context("setting up the pilot")?;
    let thrust_max_n = vessel.limits.max_forward_thrust_n;
    let vehicle = PilotVehicle::new(
        pilot,
        plans,
        mission::PointNed::new(start.x_m, start.y_m),
        thrust_max_n,
    );
    let mut vehicle = vehicle;
    vehicle.set_clock_scale(args.speedup);
    vehicle.set_slam_start(start);
    let io = Io {
        boat,
        lidar: args.lidar.clone(),
        vessel,
        speedup: args.speedup,
        cycle_delay: args.inject_cycle_delay,
    };
    let tlog_file = match &args.tlog {
        Some(p) => {
            Some(std::fs::File::create(p).with_context(|| format!("--tlog {}", p.display()))?)
        }
        None => None,
    };

    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    rt.block_on(serve(
        endpoints,
        gcs,
        vehicle,
        io,
        map,
        tlog_file,
        StateFiles {
            params: params_path,
            plans: plans_path,
            signing: signing_path,
        },
        stop,
    ))?;
    Ok(ExitCode::SUCCESS)
}

/// The boat's links, started by `serve`.
struct Io {
    boat: Option<BoatEndpoint>,
    lidar: Option<String>,
    vessel: VesselParams,
    speedup: f64,
    /// `--inject-cycle-delay` (testing).
    cycle_delay: Option<CycleDelay>,
}

/// The control cycle period (50 Hz, thesis sec. 3.3).
const CONTROL_PERIOD: Duration = Duration::from_millis(20);

/// Tokio's timer fires up to 1 ms late (millisecond wheel) plus the wake-up; the control
/// cycle's timer is set this much early and the rest waited out on the CPU, so the cycle starts
/// within microseconds of its schedule (at most this much spinning per cycle, 1.5 ms of 20).
const CONTROL_EARLY: Duration = Duration::from_micros(1500);

/// The control cycle's schedule: every `period` from the start; a cycle more than a period
/// late skips the ticks it missed (the tracker counts them).
struct Clock {
    period: Duration,
    early: Duration,
    next: tokio::time::Instant,
}

impl Clock {
    fn new(period: Duration) -> Self {
        Self {
            period,
            early: CONTROL_EARLY.min(period / 4),
            // The first cycle a period from now: set-up before the loop is not jitter.
            next: tokio::time::Instant::now() + period,
        }
    }

    /// When to wake the loop for the next cycle.
    fn wake(&self) -> tokio::time::Instant {
        self.next.checked_sub(self.early).unwrap_or(self.next)
    }

    /// Waits out the rest (spinning: a sleep would overshoot by up to a millisecond) and
    /// returns the cycle's scheduled start; the next one is due a period later.
    fn arrive(&mut self) -> tokio::time::Instant {
        let scheduled = self.next;
        while tokio::time::Instant::now() < scheduled {
            std::hint::spin_loop();
        }
        self.next += self.period;
        let now = tokio::time::Instant::now();
        while self.next + self.period <= now {
            self.next += self.period;
        }
        scheduled
    }
}

/// Depth of the one queue between the transports and the loop (datagrams, TCP chunks). A UDP
/// datagram that finds it full is dropped and counted (`RX_QDROP`); a TCP reader waits
/// instead (the stream must not lose bytes; TCP's own flow control slows the peer).
const INPUT_QUEUE: usize = 256;
/// Depth of each TCP peer's write queue; a frame that finds it full is dropped and counted
/// (`TX_DROP`).
const TCP_WRITE_QUEUE: usize = 512;

#[allow(clippy::too_many_arguments)]
async fn serve(
    endpoints: Vec<Endpoint>,
    mut gcs: Gcs,
    mut vehicle: PilotVehicle,
    io: Io,
    map: TerrainGrid,
    tlog_file: Option<std::fs::File>,
    files: StateFiles,
    stop: Arc<Notify>,
) -> anyhow::Result<()> {
    let (tx, mut rx) = mpsc::channel::<Input>(INPUT_QUEUE);
    let rx_queue_drops = Arc::new(AtomicU64::new(0));
    let mut udps = Vec::new();
    for ep in endpoints {
        match ep {
            Endpoint::UdpOut(target) => {
                let bind: SocketAddr = if target.is_ipv4() {
                    ([0, 0, 0, 0], 0).into()
                } else {
                    "[::]:0".parse()?
                };
                let s = Arc::new(
                    UdpSocket::bind(bind)
                        .await
                        .with_context(|| format!("udpout:{target}"))?,
                );
                spawn_udp_reader(udps.len(), s.clone(), tx.clone(), rx_queue_drops.clone());
                udps.push(Udp {
                    socket: s,
                    peers: HashMap::new(),
                    fixed: Some(target),
                });
            }
            Endpoint::UdpIn(addr) => {
                let s = Arc::new(
                    UdpSocket::bind(addr)
                        .await
                        .with_context(|| format!("udpin:{addr}"))?,
                );
                spawn_udp_reader(udps.len(), s.clone(), tx.clone(), rx_queue_drops.clone());
                udps.push(Udp {
                    socket: s,
                    peers: HashMap::new(),
                    fixed: None,
                });
            }
            Endpoint::TcpIn(addr) => {
                let l = TcpListener::bind(addr)
                    .await
                    .with_context(|| format!("tcpin:{addr}"))?;
                tokio::spawn(accept_tcp(l, tx.clone()));
            }
        }
    }
    drop(tx);
    let mut tlog = tlog_file.map(std::io::BufWriter::new);
    let mut tcp: HashMap<SocketAddr, TcpPeer> = HashMap::new();
    let mut udp_stats = frame::DecodeStats::default();
    // Mission items are validated against the chart (the map file): a berth the boat has not
    // mapped yet is still accepted. Tiles are the pilot's live map.
    let start = vehicle.home();
    let query =
        autopilot::gcs::terrain_query::TerrainQuery::new(&map, io.vessel.hull_radius_m, start);
    let t0 = tokio::time::Instant::now();
    let t0_std = std::time::Instant::now();
    // Bounded both ways; what finds a queue full is dropped and counted (BOAT_QDROP,
    // LIDAR_QDRP, CMD_QDROP).
    let (boat_tx, boat_rx) = queue::bounded::<FromBoat>(links::BOAT_QUEUE);
    let (lidar_tx, lidar_rx) = queue::bounded::<FromLidar>(links::LIDAR_QUEUE);
    let (boat_drops, lidar_drops) = (boat_tx.drops(), lidar_tx.drops());
    let mut _threads: Vec<LinkThread> = Vec::new();
    let mut commands: Option<queue::Sender<_>> = None;
    if let Some(ep) = &io.boat {
        let (thread, tx) = links::spawn_boat(ep, &io.vessel.limits, t0_std, boat_tx)
            .with_context(|| format!("--boat {ep:?}"))?;
        _threads.push(thread);
        commands = Some(tx);
    }
    let command_drops = commands.as_ref().map(queue::Sender::drops);
    if let Some(path) = &io.lidar {
        _threads.push(links::spawn_lidar(path, LidarMount::default(), lidar_tx));
    }
    let mut snapshot: OccupancyMap = vehicle.pilot().navigation().map().clone();
    let mut timing = CycleTiming::new(CONTROL_PERIOD.div_f64(io.speedup));
    let mut overruns = OverrunNotes::default();
    let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    // Registered once: `tokio::signal::ctrl_c()` in the select would register a new listener at
    // every iteration, a thousand times a second under load.
    let mut interrupt = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::interrupt())?;
    let mut control = Clock::new(CONTROL_PERIOD.div_f64(io.speedup));
    let mut seq: u8 = 0;
    let mut send_errors: u64 = 0;
    let rx_kernel = spawn_kernel_drops(&udps);
    loop {
        let now = t0.elapsed();
        let deadline = t0 + gcs.poll_at(now);
        let mut received = Vec::new();
        // Who sent `received`: a UDP endpoint's peer or a TCP client.
        let mut sender: Option<(Option<usize>, SocketAddr)> = None;
        let mut cycle = None;
        tokio::select! {
            // The control tick first: under a flood of input it must not wait its turn behind
            // datagrams (an iteration handles one datagram, so it waits at most one).
            biased;
            () = tokio::time::sleep_until(control.wake()) => cycle = Some(control.arrive()),
            input = rx.recv() => match input {
                Some(Input::Datagram(i, peer, data)) => {
                    if let Some(u) = udps.get_mut(i) {
                        let at = tokio::time::Instant::now();
                        if let Some(p) = u.peers.get_mut(&peer) {
                            p.at = at;
                        } else if u.peers.len() < MAX_PEERS {
                            u.peers.insert(peer, PeerSeen { at, signed: false });
                        }
                    }
                    received = frame::decode_datagram(&data, &mut udp_stats);
                    sender = Some((Some(i), peer));
                }
                Some(Input::Stream(peer, data)) => {
                    if let Some(t) = tcp.get_mut(&peer) {
                        received = t.decoder.push(&data);
                    }
                    sender = Some((None, peer));
                }
                Some(Input::TcpOpen(peer, w)) => {
                    tcp.insert(peer, TcpPeer { decoder: frame::StreamDecoder::default(), writer: w, signed: false });
                }
                Some(Input::TcpClosed(peer)) => { tcp.remove(&peer); }
                None => bail!("every transport closed"),
            },
            () = tokio::time::sleep_until(deadline) => {}
            _ = interrupt.recv() => break,
            _ = term.recv() => break,
            () = stop.notified() => break,
        }
        let now = t0.elapsed();
        if let Some(scheduled) = cycle {
            let now_i = autopilot::time::Instant::from_secs_f64(now.as_secs_f64() * io.speedup);
            drain_links(
                &mut vehicle,
                &boat_rx,
                &lidar_rx,
                now_i,
                io.vessel.hull_radius_m,
            );
            vehicle.set_origin(gcs.origin().geo);
            vehicle.set_pose_source(autopilot::pose_source::PoseSource::from_param(
                gcs.params()
                    .get(autopilot::pose_source::PoseSource::PARAM)
                    .unwrap_or(0.0),
            ));
            vehicle
                .set_last_waypoint_dock(gcs.params().get("DOCK_LASTWP").is_none_or(|v| v >= 0.5));
            if let Some(d) = gcs.params().get("PRX_STOP_DIST") {
                vehicle.set_proximity_stop_distance(d);
            }
            let began = t0.elapsed();
            if let Some(d) = io.cycle_delay.and_then(|c| c.for_cycle(timing.cycles())) {
                std::thread::sleep(d);
            }
            let cmd = vehicle.step(now_i);
            // A cycle that overran (finished after the next one was due) computed its command
            // from inputs a period old and would send it late: neutral goes out instead, and
            // the next on-time cycle ramps back up at the rate limits (see `withhold`).
            let late = timing.record(scheduled.saturating_duration_since(t0), began, t0.elapsed());
            let cmd = if late { vehicle.withhold() } else { cmd };
            if let Some(tx) = &commands {
                let _ = tx.send((cmd, vehicle.armed()));
            }
            // Sorts the 500-cycle window, some µs: the counters stay exact at every report.
            gcs.stats.cycle = timing.report();
            overruns.note(&gcs.stats.cycle, now, &mut vehicle);
            let live = vehicle.pilot().navigation().map();
            if live.revision() != snapshot.revision() {
                snapshot.clone_from(live);
            }
        }
        let tiles = OccupancyTiles(&snapshot);
        let mut ctx = Context {
            vehicle: &mut vehicle,
            map: Some(&query),
            tiles: Some(&tiles),
        };
        let mut out = Vec::new();
        gcs.set_wall_clock(unix_us());
        for f in &received {
            if let Some(w) = tlog.as_mut() {
                std::io::Write::write_all(w, &tlog::record(unix_us(), &f.bytes))?;
            }
            let (admission, o) = gcs.handle_frame(f, now, &mut ctx);
            out.extend(o);
            if admission == Admission::Signed {
                match sender {
                    Some((Some(i), peer)) => {
                        if let Some(p) = udps.get_mut(i).and_then(|u| u.peers.get_mut(&peer)) {
                            p.signed = true;
                        }
                    }
                    Some((None, peer)) => {
                        if let Some(t) = tcp.get_mut(&peer) {
                            t.signed = true;
                        }
                    }
                    None => {}
                }
            }
        }
        out.extend(gcs.poll(now, &mut ctx));
        let mut decode = udp_stats;
        for t in tcp.values() {
            decode.frames += t.decoder.stats.frames;
            decode.dropped += t.decoder.stats.dropped;
            decode.junk_bytes += t.decoder.stats.junk_bytes;
        }
        gcs.stats.decode = decode;
        gcs.stats.pose = vehicle.pose_health();
        gcs.stats.queues = autopilot::gcs::health::QueueDrops {
            rx_queue: rx_queue_drops.load(Ordering::Relaxed),
            rx_kernel: rx_kernel.load(Ordering::Relaxed),
            tx: send_errors,
            boat_rx: boat_drops.get(),
            commands: command_drops.as_ref().map_or(0, queue::Drops::get),
            lidar_rx: lidar_drops.get(),
            ranges: vehicle.ranges_dropped(),
        };
        // On disk before anything goes out: a MISSION_ACK or a PARAM_VALUE echo tells the
        // ground station the change is stored, so a crash just after it must not lose it.
        persist(&mut gcs, &files)?;
        let sys = gcs.system_id();
        // With a signing key, peers that never sent a signed frame get telemetry only if
        // SIGN_TLM_OPEN says so (a configured udpout target always does).
        let open =
            !gcs.signing().enabled() || gcs.params().get("SIGN_TLM_OPEN").is_none_or(|v| v >= 0.5);
        for o in &out {
            let bytes = gcs.sign_outgoing(frame::encode(o, sys, autopilot::gcs::COMPONENT_ID, seq));
            seq = seq.wrapping_add(1);
            if let Some(w) = tlog.as_mut() {
                std::io::Write::write_all(w, &tlog::record(unix_us(), &bytes))?;
            }
            for u in &mut udps {
                let cutoff = tokio::time::Instant::now().checked_sub(PEER_TIMEOUT);
                u.peers.retain(|_, p| cutoff.is_none_or(|c| p.at >= c));
                let targets = u.fixed.into_iter().chain(
                    u.peers
                        .iter()
                        .filter(|(a, p)| Some(**a) != u.fixed && (open || p.signed))
                        .map(|(a, _)| *a),
                );
                for peer in targets.collect::<Vec<_>>() {
                    if u.socket.try_send_to(&bytes, peer).is_err() {
                        send_errors += 1;
                    }
                }
            }
            tcp.retain(|_, t| {
                if !(open || t.signed) {
                    return true;
                }
                match t.writer.try_send(bytes.clone()) {
                    Ok(()) => true,
                    Err(mpsc::error::TrySendError::Full(_)) => {
                        send_errors += 1;
                        true
                    }
                    Err(mpsc::error::TrySendError::Closed(_)) => false,
                }
            });
        }
        if let Some(w) = tlog.as_mut() {
            std::io::Write::flush(w)?;
        }
    }
    let c = timing.report();
    let q = gcs.stats.queues;
    eprintln!(
        "autopilot: stopped; frames {} dropped {} junk bytes {} input queue drops {} \
         frames not sent {send_errors}; link queue drops: boat {} commands {} lidar {} \
         ultrasonic {}; control cycles {} overruns {} skipped {} \
         jitter p50 {:.2} ms p99 {:.2} ms max {:.2} ms",
        gcs.stats.decode.frames,
        gcs.stats.decode.dropped,
        gcs.stats.decode.junk_bytes,
        q.rx_queue,
        q.boat_rx,
        q.commands,
        q.lidar_rx,
        q.ranges,
        c.cycles,
        c.overruns,
        c.skipped,
        c.jitter_p50.as_secs_f64() * 1e3,
        c.jitter_p99.as_secs_f64() * 1e3,
        c.jitter_max.as_secs_f64() * 1e3,
    );
    if gcs.signing().enabled() || gcs.signing().stats.signed > 0 {
        let g = gcs.signing().stats;
        eprintln!(
            "autopilot: signing: {} signed frames in; refused {} unsigned, {} MAVLink 1, {} wrongly signed, {} replayed, {} stale",
            g.signed, g.unsigned, g.mavlink_v1, g.bad_signature, g.replayed, g.stale
        );
    }
    Ok(())
}

/// Writes what changed (parameters, plans, signing key) since the last call, each file
/// atomically.
fn persist(gcs: &mut Gcs, files: &StateFiles) -> anyhow::Result<()> {
    let p = gcs.take_persist();
    if let Some(text) = p.params {
        write_atomic(&files.params, text.as_bytes(), false)
            .with_context(|| files.params.display().to_string())?;
    }
    if let Some(plans) = p.plans {
        let text = serde_json::to_string_pretty(&plans)?;
        write_atomic(&files.plans, text.as_bytes(), false)
            .with_context(|| files.plans.display().to_string())?;
    }
    if let Some(text) = p.signing {
        write_atomic(&files.signing, text.as_bytes(), true)
            .with_context(|| files.signing.display().to_string())?;
    }
    Ok(())
}

/// Control-cycle overruns in words: at most every 10 s, a STATUSTEXT with how many cycles
/// finished late since the last one (the numbers go out in SYS_STATUS / NAMED_VALUE_*). Each of
/// those cycles sent neutral thrust instead of its late command.
#[derive(Debug, Default)]
struct OverrunNotes {
    /// Overruns already reported.
    reported: u64,
    /// Skipped ticks already reported.
    skipped: u64,
    last_report: Option<Duration>,
}

impl OverrunNotes {
    fn note(
        &mut self,
        c: &autopilot::gcs::cycle::CycleReport,
        now: Duration,
        vehicle: &mut PilotVehicle,
    ) {
        let new = c.overruns - self.reported;
        let due = self
            .last_report
            .is_none_or(|t| now.saturating_sub(t) >= Duration::from_secs(10));
        if new > 0 && due {
            // A late cycle now and then (a replan on a busy machine) is news, many are a warning.
            vehicle.note(
                if new >= 5 { 4 } else { 6 },
                &format!(
                    "Control: {new} {} over {} ms ({} ticks skipped; longest cycle {:.0} ms, \
                     {} in all); those cycles sent neutral thrust",
                    if new == 1 { "cycle" } else { "cycles" },
                    c.period.as_millis(),
                    c.skipped - self.skipped,
                    c.busy_max.as_secs_f64() * 1e3,
                    c.overruns
                ),
            );
            self.reported = c.overruns;
            self.skipped = c.skipped;
            self.last_report = Some(now);
        }
    }
}

/// How often the kernel's drop counts are read (the 1 Hz reports lag them by at most this).
const KERNEL_READ: Duration = Duration::from_millis(250);

/// What the kernel dropped at our UDP sockets' full receive buffers, summed (Linux; stays 0
/// where `/proc/net/udp` cannot be read): those drops happen before any queue of ours, so the
/// shell cannot count them as they happen. A thread reads the counts every [`KERNEL_READ`]
/// (reading `/proc` walks the kernel's socket table, milliseconds on a busy machine: not on
/// the control loop's thread) and ends when the loop drops the counter.
fn spawn_kernel_drops(udps: &[Udp]) -> Arc<AtomicU64> {
    let total = Arc::new(AtomicU64::new(0));
    let ports: Vec<(u16, bool)> = udps
        .iter()
        .filter_map(|u| u.socket.local_addr().ok())
        .map(|a| (a.port(), a.is_ipv6()))
        .collect();
    let weak = Arc::downgrade(&total);
    std::thread::spawn(move || {
        while let Some(total) = weak.upgrade() {
            let mut sum = 0;
            for (file, v6) in [("/proc/net/udp", false), ("/proc/net/udp6", true)] {
                let Ok(text) = std::fs::read_to_string(file) else {
                    continue;
                };
                for &(port, _) in ports.iter().filter(|(_, is_v6)| *is_v6 == v6) {
                    sum += autopilot::gcs::health::kernel_drops(&text, port).unwrap_or(0);
                }
            }
            total.store(sum, Ordering::Relaxed);
            drop(total);
            std::thread::sleep(KERNEL_READ);
        }
    });
    total
}

/// Hands what the link threads reported since the last cycle to the vehicle.
fn drain_links(
    vehicle: &mut PilotVehicle,
    boat: &std::sync::mpsc::Receiver<FromBoat>,
    lidar: &std::sync::mpsc::Receiver<FromLidar>,
    now: autopilot::time::Instant,
    hull_radius_m: f64,
) {
    while let Ok(m) = boat.try_recv() {
        match m {
            FromBoat::Status(s) => vehicle.battery(s.battery_v),
            FromBoat::Distance(d) => vehicle.range(Range {
                stamp: now,
                mount: UltrasonicMount::on_hull(d.position, hull_radius_m),
                distance_m: d.distance_m,
            }),
            FromBoat::Link { healthy, text } => {
                vehicle.note(if healthy { 6 } else { 4 }, &text);
                // Failsafe: without the boat link nothing we command arrives; stop asking
                // for motion, so the boat does not lurch when the link returns.
                // Said even when already holding (the pose, which comes over the same
                // cable on a boat with external positioning, may have been lost first).
                if !healthy && vehicle.armed() {
                    use autopilot::gcs::{Mode, Vehicle as _, VehicleCommand};
                    if vehicle.state().mode != Mode::Hold {
                        let _ = vehicle.command(VehicleCommand::SetMode(Mode::Hold));
                    }
                    vehicle.note(2, "Failsafe: boat link lost; holding");
                }
            }
        }
    }
    while let Ok(m) = lidar.try_recv() {
        match m {
            FromLidar::Scan(mut s) => {
                s.stamp = now;
                vehicle.scan(s);
            }
            FromLidar::Trouble(t) => vehicle.note(4, &t),
        }
    }
}

fn unix_us() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_micros() as u64)
}

/// Reads datagrams into the input queue; one that finds it full is dropped and counted in
/// `drops` (waiting would only move the drop into the kernel's socket buffer, uncounted).
fn spawn_udp_reader(i: usize, s: Arc<UdpSocket>, tx: mpsc::Sender<Input>, drops: Arc<AtomicU64>) {
    tokio::spawn(async move {
        let mut buf = vec![0u8; 65_536];
        loop {
            match s.recv_from(&mut buf).await {
                Ok((n, peer)) => match tx.try_send(Input::Datagram(i, peer, buf[..n].to_vec())) {
                    Ok(()) => {}
                    Err(mpsc::error::TrySendError::Full(_)) => {
                        drops.fetch_add(1, Ordering::Relaxed);
                    }
                    Err(mpsc::error::TrySendError::Closed(_)) => break,
                },
                // ICMP port unreachable of a udpout peer that is not up yet: keep going.
                Err(_) => tokio::time::sleep(Duration::from_millis(10)).await,
            }
        }
    });
}

async fn accept_tcp(l: TcpListener, tx: mpsc::Sender<Input>) {
    while let Ok((stream, peer)) = l.accept().await {
        let (mut rd, mut wr) = stream.into_split();
        let (wtx, mut wrx) = mpsc::channel::<Vec<u8>>(TCP_WRITE_QUEUE);
        if tx.send(Input::TcpOpen(peer, wtx)).await.is_err() {
            return;
        }
        tokio::spawn(async move {
            while let Some(b) = wrx.recv().await {
                if wr.write_all(&b).await.is_err() {
                    break;
                }
            }
        });
        let tx = tx.clone();
        tokio::spawn(async move {
            let mut buf = vec![0u8; 4096];
            loop {
                match rd.read(&mut buf).await {
                    Ok(0) | Err(_) => break,
                    Ok(n) => {
                        if tx
                            .send(Input::Stream(peer, buf[..n].to_vec()))
                            .await
                            .is_err()
                        {
                            return;
                        }
                    }
                }
            }
            let _ = tx.send(Input::TcpClosed(peer)).await;
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_parse() {
        assert_eq!(
            parse_endpoint("udpin:0.0.0.0:14551").unwrap(),
            Endpoint::UdpIn(SocketAddr::from(([0, 0, 0, 0], 14551)))
        );
        assert!(matches!(
            parse_endpoint("tcpin:127.0.0.1:5760").unwrap(),
            Endpoint::TcpIn(_)
        ));
        assert!(parse_endpoint("serial:/dev/ttyUSB0").is_err());
        assert!(parse_endpoint("udpout:nohost").is_err());
    }

    #[test]
    fn a_full_input_queue_drops_datagrams_and_counts_each() {
        // A queue of 4 nobody reads; 40 datagrams in (the kernel's socket buffer holds them
        // all): 4 queued, 36 dropped and counted, none lost uncounted.
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        rt.block_on(async {
            let s = Arc::new(UdpSocket::bind("127.0.0.1:0").await.unwrap());
            let to = s.local_addr().unwrap();
            let (tx, mut rx) = mpsc::channel::<Input>(4);
            let drops = Arc::new(AtomicU64::new(0));
            spawn_udp_reader(0, s, tx, drops.clone());
            let peer = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
            for i in 0..40u8 {
                peer.send_to(&[i; 8], to).unwrap();
            }
            let end = tokio::time::Instant::now() + Duration::from_secs(5);
            while drops.load(Ordering::Relaxed) < 36 && tokio::time::Instant::now() < end {
                tokio::time::sleep(Duration::from_millis(5)).await;
            }
            assert_eq!(drops.load(Ordering::Relaxed), 36, "drops counted");
            let mut queued = Vec::new();
            while let Ok(Input::Datagram(_, _, d)) = rx.try_recv() {
                queued.push(d[0]);
            }
            assert_eq!(queued, [0, 1, 2, 3], "the first four wait in the queue");
        });
    }

    #[test]
    fn start_poses_parse_with_clear_errors() {
        assert_eq!(parse_start("1,3.2,-90"), Ok([1.0, 3.2, -90.0]));
        assert_eq!(parse_start(" 1 , 2 , 3 "), Ok([1.0, 2.0, 3.0]));
        for bad in ["", "1,2", "1,2,3,4", "1,x,3", "1,inf,3", "nan,0,0"] {
            let e = parse_start(bad).unwrap_err();
            assert!(e.contains("X,Y,PSI_DEG"), "{bad:?}: {e}");
        }
    }

    #[test]
    fn cycle_delays_parse_and_pick_every_nth_cycle() {
        let d = parse_cycle_delay("10:45").unwrap();
        let slow: Vec<u64> = (0..30).filter(|n| d.for_cycle(*n).is_some()).collect();
        assert_eq!(slow, [9, 19, 29]);
        assert_eq!(d.for_cycle(9), Some(Duration::from_millis(45)));
        for bad in ["", "10", "0:45", "10:0", "10:1001", "x:5", "10:-3"] {
            let e = parse_cycle_delay(bad).unwrap_err();
            assert!(e.contains("N:MS"), "{bad:?}: {e}");
        }
    }
}
