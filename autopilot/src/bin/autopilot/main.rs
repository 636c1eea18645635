//! `autopilot`: the daemon and its command-line tools.

mod lidar;
mod plan;

use clap::Parser;
use std::process::ExitCode;

/// The boat's autopilot companion.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Talk to an RPLidar A1/A2 (real or emulated) and print its revolutions.
    Lidar(lidar::Args),
    /// Plan a path on a map, or run a Moving AI scenario file.
    Plan(plan::Args),
}

fn main() -> anyhow::Result<ExitCode> {
    match Cli::parse().command {
        Command::Lidar(args) => lidar::run(args),
        Command::Plan(args) => plan::run(args),
    }
}
