//! `sim serve`: SITL in real time with the firmware in the loop (see [`sim::sitl`]). The boat
//! link (the firmware's serial port) is served on a pseudo-terminal at a stable path, or on
//! UDP; an emulated RPLidar on a second pseudo-terminal; optionally the ground-truth pose as
//! ODOMETRY to a daemon. Prints where, then runs until the duration ends (or until Ctrl-C).

use crate::map_args::MapArgs;
use sim::sitl::{BoatPortSpec, Sitl, SitlConfig};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Flags of `sim serve`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    map: MapArgs,
    #[command(flatten)]
    battery: crate::battery_args::BatteryArgs,
    /// Serve the boat link on a pty published at this path (the daemon opens it as a serial
    /// port); default /tmp/saucer-boatlink unless --boatlink-udp is given.
    #[arg(long, value_name = "PATH")]
    boatlink_pty: Option<PathBuf>,
    /// Serve the boat link on UDP at this address instead (one frame per datagram; the peer is
    /// whoever sends first).
    #[arg(long, value_name = "ADDR", conflicts_with = "boatlink_pty")]
    boatlink_udp: Option<SocketAddr>,
    /// Serve the emulated RPLidar on a pty published at this path.
    #[arg(long, value_name = "PATH", default_value = "/tmp/saucer-lidar")]
    lidar_pty: PathBuf,
    /// Send the ground-truth pose as ODOMETRY (20 Hz) to this UDP address (a daemon's
    /// `--gcs udpin:` endpoint), like a lab's motion capture.
    #[arg(long, value_name = "ADDR")]
    pose_to: Option<SocketAddr>,
    /// Stop after this many seconds (0: run until killed).
    #[arg(long, default_value_t = 0.0)]
    duration_s: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// Runs `sim serve`.
///
/// # Errors
/// Bad map, pty or socket.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(args.duration_s.is_finite() && args.duration_s >= 0.0) {
        anyhow::bail!("--duration-s {}: must be zero or positive", args.duration_s);
    }
    let (world, info) = args.map.load()?;
    let boat_port = match args.boatlink_udp {
        Some(a) => BoatPortSpec::Udp(a),
        None => BoatPortSpec::Pty(
            args.boatlink_pty
                .clone()
                .unwrap_or_else(|| PathBuf::from("/tmp/saucer-boatlink")),
        ),
    };
    let sitl = Sitl::open(SitlConfig {
        world,
        start: info.map(|i| i.start).unwrap_or_default(),
        seed: args.seed,
        boat_port,
        lidar_pty: args.lidar_pty.clone(),
        pose_to: args.pose_to,
        pose_rate_hz: 20.0,
        duration_s: args.duration_s,
        speedup: 1.0,
        electrics: args.battery.electrics()?,
        lidar_blind: None,
        pose_paused: None,
    })?;
    for e in &sitl.endpoints {
        println!("{e}");
    }
    let stop = Arc::new(AtomicBool::new(false));
    crate::signals::stop_on_signal(stop.clone())?;
    let s = sitl.run(&stop)?;
    eprintln!(
        "sim serve: {:.1} s, {} commands applied, {} watchdog trips, {} lidar nodes, {} poses sent",
        s.sim_s, s.commands_applied, s.watchdog_trips, s.lidar_nodes, s.poses_sent
    );
    Ok(ExitCode::SUCCESS)
}
