//! `autopilot allocate`: allocate one τ in a mode and print the command as JSON, or benchmark
//! every mode (`--bench N --seed S`) beside the closed-form fixed mode.

mod bench;

use anyhow::{bail, Context};
use autopilot::actuation::ThrusterCommand;
use autopilot::allocation::{allocator_for, Config, Mode, Previous};
use autopilot::frames::ForceBody;
use mav_dialect::units::{deg_to_rad, rad_to_deg};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `autopilot allocate`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Allocation mode: fixed, 1, 2, 3 or 4.
    #[arg(long, default_value = "fixed")]
    mode: Mode,
    /// Desired τ as X,Y,N [N, N, N·m] in the body frame.
    #[arg(long, allow_hyphen_values = true, required_unless_present = "bench")]
    tau: Option<String>,
    /// Previous command (this tool's own JSON output: "f" and "alpha_deg") for rate limits;
    /// without it the allocation is static, from rest.
    #[arg(long, value_name = "FILE.json")]
    prev: Option<PathBuf>,
    /// Time since the previous command [s].
    #[arg(long, default_value_t = 0.02)]
    dt_s: f64,
    /// Benchmark: number of random τ per mode and scenario.
    #[arg(long, conflicts_with_all = ["tau", "prev"])]
    bench: Option<usize>,
    /// Seed of the benchmark's random τ.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Benchmark: also measure every constrained mode with `clarabel` alone (no fast path).
    #[arg(long, requires = "bench")]
    clarabel_rows: bool,
}

/// The JSON printed for one allocation (the format).
#[derive(Serialize, Deserialize)]
struct Output {
    f: [f64; 3],
    alpha_deg: [f64; 3],
    #[serde(default)]
    tau_achieved: [f64; 3],
    #[serde(default)]
    status: String,
    #[serde(default)]
    solve_us: f64,
}

/// Runs the subcommand.
///
/// # Errors
/// A bad `--tau`, `--prev` or `--dt-s`; the dispatcher prints it in one line and exits 2.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(n) = args.bench {
        if n == 0 {
            bail!("--bench needs at least one sample");
        }
        bench::run(n, args.seed, args.clarabel_rows)?;
        return Ok(ExitCode::SUCCESS);
    }
    let tau = parse_tau(args.tau.as_deref().unwrap_or_default())?;
    let previous = match &args.prev {
        Some(path) => {
            if !(args.dt_s.is_finite() && args.dt_s > 0.0) {
                bail!(
                    "--dt-s must be a positive number of seconds, got {}",
                    args.dt_s
                );
            }
            Some(Previous {
                command: read_prev(path)?,
                dt_s: args.dt_s,
            })
        }
        None => None,
    };
    let mut alloc = allocator_for(args.mode, Config::default())?;
    let start = std::time::Instant::now();
    let out = alloc.allocate(tau, previous.as_ref());
    let solve_us = start.elapsed().as_secs_f64() * 1e6;
    let c = out.command;
    let json = Output {
        f: c.thrust_n,
        alpha_deg: c.angle_body_rad.map(rad_to_deg),
        tau_achieved: [
            out.tau_achieved.x_n,
            out.tau_achieved.y_n,
            out.tau_achieved.n_nm,
        ],
        status: out.outcome.label(),
        solve_us,
    };
    println!("{}", serde_json::to_string(&json)?);
    Ok(ExitCode::SUCCESS)
}

fn parse_tau(s: &str) -> anyhow::Result<ForceBody> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        bail!("--tau needs three comma-separated numbers X,Y,N, got {s:?}");
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        *slot = p
            .parse::<f64>()
            .with_context(|| format!("--tau: {p:?} is not a number"))?;
    }
    Ok(ForceBody::new(v[0], v[1], v[2]))
}

fn read_prev(path: &PathBuf) -> anyhow::Result<ThrusterCommand> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read --prev {}", path.display()))?;
    let p: Output = serde_json::from_str(&text).with_context(|| {
        format!(
            "--prev {}: expected {{\"f\":[..3],\"alpha_deg\":[..3]}}",
            path.display()
        )
    })?;
    if p.f.iter().chain(&p.alpha_deg).any(|x| !x.is_finite()) {
        bail!("--prev {}: non-finite thrust or angle", path.display());
    }
    Ok(ThrusterCommand {
        thrust_n: p.f,
        angle_body_rad: p.alpha_deg.map(deg_to_rad),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tau_parsing_rejects_bad_input() {
        let t = parse_tau("1,-0.5, 0.02").unwrap();
        assert_eq!((t.x_n, t.y_n, t.n_nm), (1.0, -0.5, 0.02));
        assert!(parse_tau("1,2").is_err());
        assert!(parse_tau("1,x,3").is_err());
    }
}
