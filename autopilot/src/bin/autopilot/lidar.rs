//! `autopilot lidar`: read revolutions from an RPLidar and print them.

use autopilot::lidar::{Device, DeviceError, HealthStatus, Revolution};
use std::io::Write;
use std::process::ExitCode;
use std::time::Duration;

/// Arguments of `autopilot lidar`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Serial port of the lidar (e.g. /dev/ttyUSB0, or the pseudo-terminal the simulator prints).
    #[arg(long)]
    port: String,
    /// Baud rate (A1/A2: 115200).
    #[arg(long, default_value_t = 115_200)]
    baud: u32,
    /// Number of revolutions to print.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    revolutions: u32,
    /// Print one JSON object per revolution: {"points":[[angle_rad, range_m, quality],…]}
    /// (angles clockwise as the RPLidar reports them; range 0 = no valid measurement).
    #[arg(long)]
    json: bool,
    /// How long to wait for each answer or revolution [s].
    #[arg(long, default_value_t = 2.0)]
    timeout_s: f64,
}

/// Runs `autopilot lidar`.
///
/// # Errors
/// Writing to stdout failed.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !(args.timeout_s.is_finite() && args.timeout_s > 0.0 && args.timeout_s <= 60.0) {
        eprintln!(
            "error: --timeout-s must be in (0, 60], got {}",
            args.timeout_s
        );
        return Ok(ExitCode::from(2));
    }
    let timeout = Duration::from_secs_f64(args.timeout_s);
    match talk(&args, timeout) {
        Ok(()) => Ok(ExitCode::SUCCESS),
        Err(e) => {
            eprintln!("error: lidar on {}: {e}", args.port);
            Ok(ExitCode::from(1))
        }
    }
}

fn talk(args: &Args, timeout: Duration) -> Result<(), DeviceError> {
    let mut dev = Device::open(&args.port, args.baud)?;
    dev.stop()?;
    let info = dev.info(timeout)?;
    eprintln!(
        "lidar: model 0x{:02X}, firmware {}.{:02}, hardware {}, serial {}",
        info.model,
        info.firmware_major,
        info.firmware_minor,
        info.hardware,
        info.serial_hex()
    );
    let health = dev.health(timeout)?;
    eprintln!(
        "lidar: health {:?}, error code {}",
        health.status, health.error_code
    );
    if health.status == HealthStatus::Error {
        // A protection stop: the device will not scan until reset.
        eprintln!("lidar: protection stop reported, sending RESET");
        dev.reset()?;
        std::thread::sleep(Duration::from_millis(500));
        dev.stop()?;
    }
    dev.start_scan(timeout)?;
    let stdout = std::io::stdout();
    for k in 0..args.revolutions {
        let rev = dev.next_revolution(timeout)?;
        let mut out = stdout.lock();
        if args.json {
            writeln!(out, "{}", to_json(&rev))?;
        } else {
            let valid = rev.nodes.iter().filter(|n| n.distance_q2 != 0).count();
            writeln!(
                out,
                "revolution {k}: {} points, {valid} with a return",
                rev.nodes.len()
            )?;
        }
        out.flush()?;
    }
    dev.stop()?;
    let s = dev.stats();
    eprintln!(
        "lidar: {} nodes, {} bad node candidates, {} garbage bytes",
        s.nodes, s.bad_nodes, s.garbage_bytes
    );
    Ok(())
}

fn to_json(rev: &Revolution) -> String {
    let points: Vec<serde_json::Value> = rev
        .points()
        .into_iter()
        .map(|(a, r, q)| serde_json::json!([a, r, q]))
        .collect();
    serde_json::json!({ "points": points }).to_string()
}
