//! `sim run --scenario FILE.toml --report DIR`: one scenario, lock-step, report folder.

use anyhow::Context;
use sim::runner;
use sim::scenario::Scenario;
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `sim run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (TOML).
    #[arg(long)]
    scenario: PathBuf,
    /// Folder for report.json, map.png, pose.png and thrust.png.
    #[arg(long, default_value = "report")]
    report: PathBuf,
    /// Override the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Print the report JSON on stdout too.
    #[arg(long)]
    json: bool,
}

/// Runs the scenario; exit code 0 when it docked or completed, 1 otherwise.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let mut s = Scenario::load(&args.scenario).map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some(seed) = args.seed {
        s.seed = seed;
    }
    let out = runner::run(&s, &mut |_| {}).map_err(|e| anyhow::anyhow!("{e}"))?;
    let files = out
        .write(&args.report)
        .with_context(|| format!("writing the report into {}", args.report.display()))?;
    let r = &out.report;
    for n in &r.notes {
        eprintln!("warning: {n}");
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(r)?);
    }
    eprintln!(
        "{}: {:?} ({}) after {:.1} s simulated in {:.2} s wall; contacts {}, min clearance {:.3} m",
        r.scenario, r.outcome, r.reason, r.sim_time_s, r.wall_time_s, r.contacts, r.min_clearance_m
    );
    if let Some(sl) = &r.slam {
        eprintln!(
            "SLAM: ATE RMSE {:.1} mm (max {:.1} mm), heading RMSE {:.2}° (max {:.2}°) over {} revolutions, {} untrusted, diverged: {}",
            1000.0 * sl.ate_rmse_m,
            1000.0 * sl.max_position_error_m,
            sl.heading_rmse_deg,
            sl.max_heading_error_deg,
            sl.revolutions,
            sl.untrusted.values().sum::<u64>(),
            sl.diverged_reason.as_deref().unwrap_or("no")
        );
    }
    for f in files {
        eprintln!("wrote {}", f.display());
    }
    Ok(match r.outcome {
        sim::report::Outcome::Docked | sim::report::Outcome::Completed => ExitCode::SUCCESS,
        _ => ExitCode::from(1),
    })
}
