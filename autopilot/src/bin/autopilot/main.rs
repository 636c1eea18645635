//! `autopilot`: the daemon and its command-line tools.

mod allocate;
mod daemon;
mod lidar;
mod plan;
mod view;

use clap::Parser;
use std::process::ExitCode;

/// The boat's autopilot companion. Without a subcommand it runs the daemon (`autopilot run`).
#[derive(Debug, Parser)]
#[command(version, about, args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    daemon: daemon::Args,
}

#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Run the daemon: ground-station link, mission, telemetry, map tiles.
    Run(daemon::Args),
    /// Talk to an RPLidar A1/A2 (real or emulated) and print its revolutions.
    Lidar(lidar::Args),
    /// Plan a path on a map, or run a Moving AI scenario file.
    Plan(plan::Args),
    /// Thrust allocation of one τ in a mode, or a benchmark of every mode.
    Allocate(allocate::Args),
    /// Serve the operator's map view (a ground station of its own) on a local web page.
    View(view::Args),
}

/// Every subcommand's error ends here: one line (the error and its causes) and exit status 2.
fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Run(args)) => daemon::run(args),
        None => daemon::run(cli.daemon),
        Some(Command::Lidar(args)) => lidar::run(args),
        Some(Command::Plan(args)) => plan::run(args),
        Some(Command::Allocate(args)) => allocate::run(args),
        Some(Command::View(args)) => view::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("autopilot: error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::from(2)
        }
    }
}
