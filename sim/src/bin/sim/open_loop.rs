//! `sim open-loop`: a constant body force τ on the hull from rest (no thruster model), with
//! collisions, for `--seconds`; prints `{"eta":[x,y,psi],"nu":[u,v,r],"contacts":n}`.

use crate::map_args::{parse_triple, MapArgs};
use anyhow::{bail, Context};
use autopilot::frames::{ForceBody, PoseNed};
use autopilot::vessel::{VesselConfig, VesselParams};
use sim::Boat;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `sim open-loop`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    map: MapArgs,
    /// Start pose: north [m], east [m], heading [deg]; default: the bundled map's start.
    #[arg(long, value_name = "X,Y,PSI_DEG", value_parser = parse_triple, allow_hyphen_values = true)]
    start: Option<[f64; 3]>,
    /// Body force: surge X [N], sway Y [N], yaw moment N [N·m].
    #[arg(long, value_name = "X,Y,N", value_parser = parse_triple, allow_hyphen_values = true)]
    tau: [f64; 3],
    /// Duration [s] (0 < T ≤ 86400).
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    seconds: f64,
    /// Vessel from the parameter file (module1 = m_e 5 kg, module2 = 3.5 kg).
    #[arg(long, default_value = "module1")]
    vessel: String,
    /// Vessel parameter file instead of the bundled config/vessel.toml.
    #[arg(long, value_name = "FILE")]
    vessel_config: Option<PathBuf>,
    /// Print JSON (the only output format; accepted for explicitness).
    #[arg(long)]
    json: bool,
    /// Physics rate [Hz].
    #[arg(long, default_value_t = sim::hull::DEFAULT_RATE_HZ)]
    rate_hz: f64,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(args.seconds.is_finite() && args.seconds > 0.0 && args.seconds <= 86_400.0) {
        bail!("--seconds {}: must be in (0, 86400]", args.seconds);
    }
    let config = match &args.vessel_config {
        Some(path) => VesselConfig::load(path)?,
        None => VesselConfig::bundled(),
    };
    let vessel: VesselParams = *config.vessel(&args.vessel)?;
    let (world, info) = args.map.load()?;
    let start = match (args.start, info) {
        (Some([x, y, psi_deg]), _) => PoseNed::new(x, y, mav_dialect::units::deg_to_rad(psi_deg)),
        (None, Some(info)) => info.start,
        (None, None) => bail!("--start X,Y,PSI_DEG is required for a map file"),
    };
    if !(args.rate_hz.is_finite() && args.rate_hz > 0.0) {
        bail!("--rate-hz {}: must be positive", args.rate_hz);
    }
    let mut boat = Boat::new(world, vessel, start)
        .context("--start")?
        .with_time_step(1.0 / args.rate_hz)
        .context("--rate-hz")?;
    let [x, y, n] = args.tau;
    boat.run_force(ForceBody::new(x, y, n), args.seconds);
    let (p, v) = (boat.pose(), boat.velocity());
    let out = serde_json::json!({
        "eta": [p.x_m, p.y_m, p.psi_rad],
        "nu": [v.u_mps, v.v_mps, v.r_radps],
        "contacts": boat.contacts(),
    });
    println!("{out}");
    Ok(ExitCode::SUCCESS)
}
