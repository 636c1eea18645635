//! `sim serve`: SITL in real time with the firmware in the loop. The boat link (the
//! firmware's serial port) is served on a pseudo-terminal at a stable path, or on UDP; an
//! emulated RPLidar on a second pseudo-terminal. Prints where, then runs until the duration
//! ends (or forever).

use crate::map_args::MapArgs;
use anyhow::Context;
use autopilot::boatlink::{Link, Received, UdpLink};
use autopilot::time::Instant;
use autopilot::vessel::VesselParams;
use firmware::boat::Params;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::boatlink::{Electrics, FirmwareInLoop, PtyPort};
use sim::lidar::{self, LidarConfig};
use sim::lidar_emu::Emulator;
use sim::ultrasonic::UltrasonicConfig;
use sim::Boat;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Flags of `sim serve`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    map: MapArgs,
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
    /// Stop after this many seconds (0: run until killed).
    #[arg(long, default_value_t = 0.0)]
    duration_s: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

enum BoatPort {
    Pty(PtyPort),
    Udp(UdpLink),
}

impl BoatPort {
    fn read(&mut self, buf: &mut [u8]) -> anyhow::Result<(usize, bool)> {
        match self {
            Self::Pty(p) => Ok((p.read(buf, Duration::from_micros(200))?, false)),
            Self::Udp(u) => match u.recv(buf, Duration::from_micros(200))? {
                Received::Datagram(n) | Received::Stream(n) => Ok((n, true)),
                Received::Nothing => Ok((0, true)),
            },
        }
    }

    fn write(&mut self, bytes: &[u8]) -> anyhow::Result<()> {
        match self {
            Self::Pty(p) => Ok(p.write_all(bytes)?),
            Self::Udp(u) => {
                // One frame per datagram; before any peer spoke there is nobody to send to.
                let mut i = 0;
                while i + 2 < bytes.len() {
                    let n = (12 + usize::from(bytes[i + 1])).min(bytes.len() - i);
                    if u.is_connected() {
                        u.send(&bytes[i..i + n])?;
                    }
                    i += n;
                }
                Ok(())
            }
        }
    }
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
    let start = info.map(|i| i.start).unwrap_or_default();
    let boat = Boat::new(world, VesselParams::default(), start).context("placing the boat")?;
    let mut fil = FirmwareInLoop::new(
        boat,
        Params::default(),
        UltrasonicConfig::default(),
        Electrics::default(),
        args.seed,
    )
    .map_err(|e| anyhow::anyhow!("firmware parameters: {e:?}"))?;

    let mut port = match args.boatlink_udp {
        Some(addr) => {
            let u = UdpLink::bind(addr, None).with_context(|| format!("--boatlink-udp {addr}"))?;
            println!("boat link: udp {}", u.local_addr()?);
            BoatPort::Udp(u)
        }
        None => {
            let path = args
                .boatlink_pty
                .clone()
                .unwrap_or_else(|| PathBuf::from("/tmp/saucer-boatlink"));
            let p = PtyPort::open(&path)
                .with_context(|| format!("--boatlink-pty {}", path.display()))?;
            println!(
                "boat link: pty {} -> {} (115200 8N1)",
                path.display(),
                p.slave_name()
            );
            BoatPort::Pty(p)
        }
    };
    let mut lidar_port = PtyPort::open(&args.lidar_pty)
        .with_context(|| format!("--lidar-pty {}", args.lidar_pty.display()))?;
    println!(
        "lidar: pty {} -> {} (RPLidar A1 protocol, 115200)",
        args.lidar_pty.display(),
        lidar_port.slave_name()
    );

    let lidar_cfg = LidarConfig::default();
    let mut emulator = Emulator::new(lidar_cfg.sample_rate_hz);
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed ^ 0x11DA);
    let wall0 = std::time::Instant::now();
    let mut buf = [0u8; 2048];
    let mut out = Vec::new();
    loop {
        let sim_s = fil.time().as_secs_f64();
        if args.duration_s > 0.0 && sim_s >= args.duration_s {
            break;
        }
        let (n, datagram) = port.read(&mut buf)?;
        if n > 0 {
            fil.receive(&buf[..n]);
        }
        let _ = datagram;
        fil.step();
        out.clear();
        fil.transmit(&mut out);
        port.write(&out)?;

        let n = lidar_port.read(&mut buf, Duration::ZERO)?;
        let now = fil.time();
        emulator.receive(&buf[..n], now);
        let (world, pose) = (fil.boat().world(), fil.boat().pose());
        let mut source = |t: Instant| lidar::scan(world, pose, &lidar_cfg, t, &mut rng);
        emulator.poll(now, &mut source);
        out.clear();
        emulator.transmit(&mut out);
        lidar_port.write_all(&out)?;

        // Real time: sleep until the wall clock catches up with the simulation.
        let ahead =
            Duration::from_secs_f64(fil.time().as_secs_f64()).saturating_sub(wall0.elapsed());
        std::thread::sleep(ahead);
    }
    let c = fil.firmware().counters();
    eprintln!(
        "sim serve: {:.1} s, {} commands applied, {} watchdog trips, {} lidar nodes",
        fil.time().as_secs_f64(),
        c.gate.applied,
        c.gate.trips,
        emulator.stats().nodes
    );
    Ok(ExitCode::SUCCESS)
}
