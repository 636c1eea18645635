//! Shared by the SLAM sim tests: an exploration run with `pose = "slam"` and issue 10's
//! accuracy check on its report.
#![allow(dead_code)] // each test file uses part of it

use sim::report::{Report, SlamSummary};
use sim::runner;
use sim::scenario::Scenario;
use std::path::Path;

/// Explores bundled `map` from its start for `seconds` of simulated time with SLAM as the pose
/// source (lidar noise on), with `seed`.
pub fn slam_exploration(map: &str, seconds: f64, seed: u64) -> Report {
    let s = Scenario::parse(
        &format!(
            "map = \"{map}\"\nmode = \"fixed\"\nexplore_first = true\ntime_limit_s = {seconds}\npose = \"slam\"\nseed = {seed}\n"
        ),
        Path::new("."),
    )
    .expect("the SLAM exploration scenario parses");
    runner::run(&s, &mut |_| {})
        .expect("the SLAM exploration runs")
        .report
}

/// The run's SLAM summary, printed, and asserted: no divergence, ATE RMSE ≤ `ate_max_m` [m]
/// and heading RMSE ≤ 1° (issue 10's targets are 3 cm and 1°).
pub fn assert_slam_within(seed: u64, r: &Report, ate_max_m: f64) -> &SlamSummary {
    let sl = r.slam.as_ref().expect("a SLAM run reports \"slam\"");
    eprintln!(
        "seed {seed}: {:?} ({}), path {:.1} m, explored {:.0} %, {} contacts, ATE RMSE {:.1} mm \
         (max {:.1}), heading RMSE {:.3}° (max {:.3}), {} revolutions, diverged {:?}, untrusted \
         {:?}, revolution CPU median {:.0} µs",
        r.outcome,
        r.reason,
        r.path_length_m,
        100.0 * r.explored_fraction,
        r.contacts,
        1000.0 * sl.ate_rmse_m,
        1000.0 * sl.max_position_error_m,
        sl.heading_rmse_deg,
        sl.max_heading_error_deg,
        sl.revolutions,
        sl.diverged_reason,
        sl.untrusted,
        sl.revolution_cpu_us.median
    );
    assert!(!sl.diverged, "seed {seed}: {:?}", sl.diverged_reason);
    assert!(
        sl.ate_rmse_m <= ate_max_m,
        "seed {seed}: ATE RMSE {} m, want ≤ {ate_max_m} m",
        sl.ate_rmse_m
    );
    assert!(
        sl.heading_rmse_deg <= 1.0,
        "seed {seed}: heading RMSE {}°, want ≤ 1°",
        sl.heading_rmse_deg
    );
    sl
}
