//! `sim`: the simulator's command line. Each subcommand lives in its own file; bad flags or
//! files print one line on stderr and exit with code 2.

mod battery_args;
mod bench;
mod demo;
mod map;
mod map_args;
mod open_loop;
mod run;
mod scan;
mod serve;
mod signals;
mod sitl;

use clap::Parser;
use std::process::ExitCode;

/// The CS Saucer simulator: hull, thrusters, lidar and ultrasonic sensors in a map.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, clap::Subcommand)]
enum Command {
    /// Apply a constant body force to the hull from rest and print the final state.
    OpenLoop(open_loop::Args),
    /// One lidar revolution and one reading of each ultrasonic sensor from a pose.
    Scan(scan::Args),
    /// Describe a map.
    Map(map::Args),
    /// Real-time SITL with the firmware in the loop: boat link and emulated RPLidar served on
    /// pseudo-terminals (or the boat link on UDP).
    Serve(serve::Args),
    /// Interactive SITL for QGroundControl: simulator, daemon and map view as separate
    /// processes over the real links.
    Sitl(sitl::Args),
    /// Run one scenario file lock-step and write its report folder.
    Run(run::Args),
    /// The demo: explore the harbour, dock with a heading, take off, dock by side.
    Demo(demo::Args),
    /// Docking success per allocation mode on random berths, in parallel.
    Bench(bench::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version: clap's own output, exit 0.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // Keep clap's message to its first line ("error: invalid value … for '--tau'").
            let text = e.render().to_string();
            let line = text.lines().next().unwrap_or("invalid arguments");
            eprintln!("sim: error: {}", line.trim_start_matches("error: ").trim());
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::OpenLoop(args) => open_loop::run(args),
        Command::Scan(args) => scan::run(args),
        Command::Map(args) => map::run(args),
        Command::Serve(args) => serve::run(args),
        Command::Sitl(args) => sitl::run(args),
        Command::Run(args) => run::run(args),
        Command::Demo(args) => demo::run(args),
        Command::Bench(args) => bench::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            // One line: the error and its causes joined by ": ".
            eprintln!("sim: error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::from(2)
        }
    }
}
