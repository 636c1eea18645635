//! `sim demo`: the one-command demo on the bundled harbour — explore until done, dock at a
//! berth with a heading, take off, dock at a second berth by side — with live progress lines,
//! a summary, and a report folder (report.json, map.png, pose.png, thrust.png).

use anyhow::Context;
use autopilot::allocation::Mode;
use autopilot::sensors::UltrasonicPosition;
use sim::runner::{self, describe, Progress};
use sim::scenario::{Attitude, Item, MapSource, Noise, Place, Scenario};
use std::path::PathBuf;
use std::process::ExitCode;

/// Flags of `sim demo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folder for the report.
    #[arg(long, default_value = "demo-report")]
    report: PathBuf,
    /// Allocation mode: fixed, 1, 2, 3 or 4.
    #[arg(long, default_value = "fixed", value_parser = parse_mode)]
    mode: Mode,
    /// Seed for every random source.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Skip the exploration (dock straight away on an unknown map).
    #[arg(long)]
    no_explore: bool,
    /// Seconds of simulated time between progress lines.
    #[arg(long, default_value_t = 10.0)]
    every_s: f64,
}

fn parse_mode(s: &str) -> Result<Mode, String> {
    Mode::ALL
        .into_iter()
        .find(|m| m.name() == s)
        .ok_or_else(|| format!("unknown mode {s:?} (fixed, 1, 2, 3 or 4)"))
}

/// The demo's scenario: berth `pier1-north` with its 90° heading, take-off, then `west-quay`
/// with the port side against the quay.
fn scenario(args: &Args) -> Scenario {
    Scenario {
        name: "demo".into(),
        map: MapSource::Bundled("harbour".into()),
        resolution_m: None,
        origin_ned: None,
        start: None,
        mode: args.mode,
        seed: args.seed,
        explore_first: !args.no_explore,
        time_limit_s: 1500.0,
        items: vec![
            Item::Dock {
                place: Place::Berth("pier1-north".into()),
                attitude: None,
            },
            Item::TakeOff,
            Item::Dock {
                place: Place::Berth("west-quay".into()),
                attitude: Some(Attitude::Side(UltrasonicPosition::Port)),
            },
        ],
        mission_file: None,
        noise: Noise::default(),
        current_ned_mps: [0.0, 0.0],
        pose_rate_hz: 20.0,
        pose: sim::scenario::PoseSource::Truth,
    }
}

/// Runs the demo.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let s = scenario(&args);
    println!(
        "demo: harbour, mode {}, seed {}: {}dock at pier1-north (heading 90°), take off, dock at west-quay (port side)",
        s.mode.name(),
        s.seed,
        if s.explore_first { "explore, " } else { "" }
    );
    let every = args.every_s.max(0.5);
    let mut next = 0.0;
    let mut last_activity = None;
    let mut print = |p: &Progress<'_>| {
        for e in p.events {
            println!("  t={:7.2} s  {}", p.t_s, describe(e));
        }
        let a = p.telemetry.activity;
        if p.t_s >= next || last_activity != Some(a) {
            println!(
                "  t={:7.2} s  {:<8} x={:6.2} y={:6.2} ψ={:7.1}°  contacts {}",
                p.t_s,
                format!("{a:?}").to_lowercase(),
                p.pose.x_m,
                p.pose.y_m,
                p.pose.psi_rad.to_degrees(),
                p.contacts
            );
            if p.t_s >= next {
                next = p.t_s + every;
            }
            last_activity = Some(a);
        }
    };
    let out = runner::run(&s, &mut print).map_err(|e| anyhow::anyhow!("{e}"))?;
    let files = out
        .write(&args.report)
        .with_context(|| format!("writing the report into {}", args.report.display()))?;
    let r = &out.report;
    println!("summary: {:?}: {}", r.outcome, r.reason);
    for (i, d) in r.docks.iter().enumerate() {
        println!(
            "  dock {}: {} at t={:.1} s, position error {:.1} mm, heading error {:.2}°",
            i + 1,
            if d.settled { "settled" } else { "NOT settled" },
            d.time_s,
            1000.0 * d.position_error_m,
            d.heading_error_deg
        );
    }
    println!(
        "  contacts {}, min clearance {:.3} m, path {:.1} m, explored {:.0} %, {:.0} s simulated in {:.1} s wall ({:.0}× real time), control cycle {:.0} µs median / {:.0} µs p99",
        r.contacts,
        r.min_clearance_m,
        r.path_length_m,
        100.0 * r.explored_fraction,
        r.sim_time_s,
        r.wall_time_s,
        r.sim_time_s / r.wall_time_s.max(1e-9),
        r.cycle_cpu_us.median,
        r.cycle_cpu_us.p99
    );
    for f in files {
        println!("  wrote {}", f.display());
    }
    Ok(if r.outcome == sim::report::Outcome::Docked {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
