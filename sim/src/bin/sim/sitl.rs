//! `sim sitl`: interactive SITL for QGroundControl. The simulator (this process) and the
//! `autopilot` daemon (and the map view) run as separate processes over the real links: the
//! boat link on UDP, the emulated RPLidar on a pseudo-terminal, and with `--pose truth` the
//! ground-truth pose as ODOMETRY on a daemon endpoint of its own; with `--pose slam` no ground
//! truth leaves the simulator and the daemon localises with lidar SLAM (`--pose-source slam`,
//! its frame placed at the start pose). With no `--gcs`, QGroundControl connects on UDP
//! 14550 with no set-up; each `--gcs` is passed to the daemon instead. Ctrl-C (SIGINT) or
//! SIGTERM stops all of them.

use crate::map_args::{parse_triple, MapArgs};
use anyhow::{bail, Context};
use autopilot::frames::PoseNed;
use sim::sitl::{BoatPortSpec, Sitl, SitlConfig};
use std::net::{SocketAddr, UdpSocket};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitCode};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Flags of `sim sitl`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    map: MapArgs,
    #[command(flatten)]
    battery: crate::battery_args::BatteryArgs,
    /// Start pose: north m, east m, heading deg (default: the bundled map's start).
    #[arg(long, value_name = "X,Y,PSI_DEG", value_parser = parse_triple, allow_hyphen_values = true)]
    start: Option<[f64; 3]>,
    /// Pose source of the daemon: `truth` (the simulator sends ground-truth ODOMETRY, as a
    /// lab's motion capture would) or `slam` (no ground truth is sent; the daemon runs lidar
    /// SLAM). Default truth: with SLAM the harbour berths along parallel walls dock less often
    /// (issue 10).
    #[arg(long, value_name = "truth|slam", default_value = "truth")]
    pose: String,
    /// Thrust allocation mode: fixed, 1, 2, 3 or 4.
    #[arg(long, default_value = "fixed")]
    mode: String,
    /// Ground-station endpoint for the daemon (repeatable); default udpout:127.0.0.1:14550.
    #[arg(long = "gcs", value_name = "CONN")]
    gcs: Vec<String>,
    /// Do not start the map view.
    #[arg(long)]
    no_view: bool,
    /// Address of the map view's page.
    #[arg(long, default_value = "127.0.0.1:8080")]
    view_listen: SocketAddr,
    /// The daemon executable (default: `autopilot` next to this `sim`, then on PATH).
    #[arg(long, value_name = "PATH")]
    autopilot: Option<PathBuf>,
    /// Directory for the daemon's parameters and plans (default: a fresh temporary one).
    #[arg(long, value_name = "DIR")]
    state_dir: Option<PathBuf>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Stop after this many seconds (0: until Ctrl-C).
    #[arg(long, default_value_t = 0.0)]
    duration_s: f64,
    /// Run K times faster than real time (the daemon's control clock follows; as fast as the
    /// CPU allows, so the pilot's planning time counts K times more).
    #[arg(long, value_name = "K", default_value_t = 1.0)]
    speedup: f64,
}

fn free_udp_port() -> anyhow::Result<u16> {
    Ok(UdpSocket::bind(("127.0.0.1", 0))?.local_addr()?.port())
}

fn find_autopilot(given: Option<&Path>) -> anyhow::Result<PathBuf> {
    if let Some(p) = given {
        if p.is_file() {
            return Ok(p.to_owned());
        }
        bail!("--autopilot {}: no such file", p.display());
    }
    let exe = std::env::current_exe()?;
    if let Some(dir) = exe.parent() {
        let p = dir.join("autopilot");
        if p.is_file() {
            return Ok(p);
        }
    }
    if let Some(path) = std::env::var_os("PATH") {
        for d in std::env::split_paths(&path) {
            let p = d.join("autopilot");
            if p.is_file() {
                return Ok(p);
            }
        }
    }
    bail!(
        "the autopilot daemon was not found next to {} or on PATH; build it with \
         `cargo build --release -p autopilot` (or pass --autopilot PATH)",
        exe.display()
    )
}

/// Children that are stopped (SIGINT, then killed after 3 s) when dropped.
struct Children(Vec<(&'static str, Child)>);

impl Drop for Children {
    fn drop(&mut self) {
        for (_, c) in &mut self.0 {
            let _ = Command::new("kill")
                .args(["-INT", &c.id().to_string()])
                .status();
        }
        let end = std::time::Instant::now() + std::time::Duration::from_secs(3);
        for (name, c) in &mut self.0 {
            loop {
                match c.try_wait() {
                    Ok(Some(_)) => break,
                    Ok(None) if std::time::Instant::now() < end => {
                        std::thread::sleep(std::time::Duration::from_millis(50));
                    }
                    _ => {
                        eprintln!("sim sitl: {name} did not stop; killing it");
                        let _ = c.kill();
                        let _ = c.wait();
                        break;
                    }
                }
            }
        }
    }
}

/// Runs `sim sitl`.
///
/// # Errors
/// Bad flags, map, ports, or a daemon that cannot be started.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(args.duration_s.is_finite() && args.duration_s >= 0.0) {
        bail!("--duration-s {}: must be zero or positive", args.duration_s);
    }
    if !(args.speedup.is_finite() && (0.1..=50.0).contains(&args.speedup)) {
        bail!("--speedup {}: must be between 0.1 and 50", args.speedup);
    }
    let slam = match args.pose.as_str() {
        "truth" => false,
        "slam" => true,
        p => bail!("--pose {p:?}: expected truth or slam"),
    };
    let _: autopilot::allocation::Mode = args
        .mode
        .parse()
        .with_context(|| format!("--mode {:?}", args.mode))?;
    let daemon_exe = find_autopilot(args.autopilot.as_deref())?;
    let (world, info) = args.map.load()?;
    let start = match args.start {
        Some([x, y, psi_deg]) => PoseNed::new(x, y, psi_deg.to_radians()),
        None => info.as_ref().map(|i| i.start).unwrap_or_default(),
    };
    let run_dir = std::env::temp_dir().join(format!("saucer-sitl-{}", std::process::id()));
    std::fs::create_dir_all(&run_dir).with_context(|| run_dir.display().to_string())?;
    let state_dir = args
        .state_dir
        .clone()
        .unwrap_or_else(|| run_dir.join("state"));
    let boat_addr = SocketAddr::from(([127, 0, 0, 1], free_udp_port()?));
    let pose_addr = SocketAddr::from(([127, 0, 0, 1], free_udp_port()?));
    let lidar_pty = run_dir.join("lidar");
    let sitl = Sitl::open(SitlConfig {
        world,
        start,
        seed: args.seed,
        boat_port: BoatPortSpec::Udp(boat_addr),
        lidar_pty: lidar_pty.clone(),
        pose_to: (!slam).then_some(pose_addr),
        pose_rate_hz: 20.0,
        duration_s: args.duration_s,
        speedup: args.speedup,
        electrics: args.battery.electrics()?,
        lidar_blind: None,
        pose_paused: None,
    })?;
    for e in &sitl.endpoints {
        println!("sim sitl: {e}");
    }

    let mut daemon = Command::new(&daemon_exe);
    daemon
        .arg("run")
        .args(["--map", &args.map.map])
        .args(["--mode", &args.mode])
        .args(["--boat", &format!("udpout:{boat_addr}")])
        .arg("--lidar")
        .arg(&lidar_pty)
        .arg("--state-dir")
        .arg(&state_dir)
        .args(["--speedup", &args.speedup.to_string()])
        .args([
            "--start",
            &format!("{},{},{}", start.x_m, start.y_m, start.psi_rad.to_degrees()),
        ]);
    if slam {
        daemon.args(["--pose-source", "slam"]);
    } else {
        daemon
            .args(["--pose-source", "external"])
            .args(["--gcs", &format!("udpin:{pose_addr}")]);
    }
    let gcs = if args.gcs.is_empty() {
        vec!["udpout:127.0.0.1:14550".to_owned()]
    } else {
        args.gcs.clone()
    };
    for g in &gcs {
        daemon.args(["--gcs", g]);
    }
    let view_port = free_udp_port()?;
    if !args.no_view {
        daemon.args(["--gcs", &format!("udpout:127.0.0.1:{view_port}")]);
    }
    let mut children = Children(Vec::new());
    children.0.push((
        "autopilot",
        daemon
            .spawn()
            .with_context(|| format!("starting {}", daemon_exe.display()))?,
    ));
    println!(
        "sim sitl: daemon {} (GCS: {})",
        daemon_exe.display(),
        gcs.join(", ")
    );
    if !args.no_view {
        let view = Command::new(&daemon_exe)
            .arg("view")
            .args(["--gcs", &format!("udpin:127.0.0.1:{view_port}")])
            .args(["--listen", &args.view_listen.to_string()])
            .args(["--map", &args.map.map])
            .spawn()
            .with_context(|| format!("starting {} view", daemon_exe.display()))?;
        children.0.push(("autopilot view", view));
        println!("sim sitl: map view http://{}/", args.view_listen);
    }
    println!("sim sitl: running; Ctrl-C stops the simulator, the daemon and the view");
    let stop = Arc::new(AtomicBool::new(false));
    crate::signals::stop_on_signal(stop.clone())?;
    let s = sitl.run(&stop);
    drop(children);
    // The ptys and the temporary state (unless --state-dir was given) go with the run.
    let _ = std::fs::remove_dir_all(&run_dir);
    let s = s?;
    eprintln!(
        "sim sitl: {:.1} s simulated, {} commands applied, {} watchdog trips, {} contacts",
        s.sim_s, s.commands_applied, s.watchdog_trips, s.contacts
    );
    Ok(ExitCode::SUCCESS)
}
