//! `sim scan`: one lidar revolution and one reading of each ultrasonic sensor from a pose;
//! prints `{"lidar":[[angle,range|null],…],"ultrasonic":{"bow":r|null,…}}` (body-frame angles,
//! lidar ranges from the hull centre, ultrasonic ranges from each sensor on the hull).

use crate::map_args::{parse_triple, MapArgs};
use anyhow::bail;
use autopilot::frames::PoseNed;
use autopilot::time::Instant;
use autopilot::vessel::VesselParams;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::lidar::{self, LidarConfig};
use sim::ultrasonic::{self, UltrasonicConfig};
use std::process::ExitCode;

/// Noise switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum Noise {
    /// Seeded range noise, dropouts and spurious ultrasonic readings.
    On,
    /// Exact geometry.
    Off,
}

/// Flags of `sim scan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    map: MapArgs,
    /// Pose: north [m], east [m], heading [deg]; default: the bundled map's start.
    #[arg(long, value_name = "X,Y,PSI_DEG", value_parser = parse_triple, allow_hyphen_values = true)]
    pose: Option<[f64; 3]>,
    /// Seed of the noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Sensor noise.
    #[arg(long, value_enum, default_value = "on")]
    noise: Noise,
    /// Lidar rotation rate [Hz] (RPLidar A1: 2-10).
    #[arg(long, default_value_t = 5.5)]
    lidar_hz: f64,
    /// Print JSON (the only output format; accepted for explicitness).
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(2.0..=10.0).contains(&args.lidar_hz) {
        bail!(
            "--lidar-hz {}: the RPLidar A1 turns at 2-10 Hz",
            args.lidar_hz
        );
    }
    let (world, info) = args.map.load()?;
    let pose = match (args.pose, info) {
        (Some([x, y, psi_deg]), _) => PoseNed::new(x, y, mav_dialect::units::deg_to_rad(psi_deg)),
        (None, Some(info)) => info.start,
        (None, None) => bail!("--pose X,Y,PSI_DEG is required for a map file"),
    };
    let mut lidar_cfg = LidarConfig {
        rotation_hz: args.lidar_hz,
        ..LidarConfig::default()
    };
    let mut us_cfg = UltrasonicConfig::default();
    if args.noise == Noise::Off {
        lidar_cfg = lidar_cfg.ideal();
        us_cfg = us_cfg.ideal();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    let scan = lidar::scan(&world, pose, &lidar_cfg, Instant::ZERO, &mut rng);
    let mounts = ultrasonic::thesis_mounts(VesselParams::default().hull_radius_m);
    let ranges = ultrasonic::measure_all(&world, pose, &mounts, &us_cfg, Instant::ZERO, &mut rng);
    let lidar: Vec<serde_json::Value> = scan
        .beams
        .iter()
        .map(|b| serde_json::json!([b.angle_body_rad, b.range_m]))
        .collect();
    let mut us = serde_json::Map::new();
    for r in &ranges {
        us.insert(
            r.mount.position.name().to_owned(),
            serde_json::json!(r.distance_m),
        );
    }
    println!(
        "{}",
        serde_json::json!({ "lidar": lidar, "ultrasonic": us })
    );
    Ok(ExitCode::SUCCESS)
}
