//! Issue 10's acceptance, shortened for CI: exploring the bundled basin with `pose = "slam"`
//! (lidar noise on, the autopilot steered by the SLAM pose alone) for 90 s, over three seeds.
//!
//! Asserted: no divergence, heading RMSE ≤ 1° (the issue's target) and ATE RMSE ≤ 2 cm per run
//! (the issue's 3 cm, with margin). Seeds 1-3 give 13.4, 7.1 and 12.4 mm (heading RMSE 0.12,
//! 0.09, 0.08°) with the point-to-line finish (2026-12-22; 13.3, 11.9 and 13.6 mm before it, and
//! 26.8, 24.7 and 25.3 mm before the matcher read free cells as unknown). Seeds 1-20: 2.6-17.9 mm.
//! The error is largest (3-4 cm) along the basin's 13 m length where neither end wall is within
//! the lidar's 6 m (only the side walls and two small obstacles fix the position along it).

mod common;

use sim::runner;
use sim::scenario::{PoseSource, Scenario};
use std::path::Path;

/// Explore the basin from its start for 90 s of simulated time with SLAM as the pose source.
const BASIN_EXPLORE: &str = r#"
map = "basin"
mode = "fixed"
explore_first = true
time_limit_s = 90
pose = "slam"
"#;

#[test]
fn slam_explores_the_basin_within_three_centimetres_and_one_degree() {
    let base = Scenario::parse(BASIN_EXPLORE, Path::new(".")).unwrap();
    assert_eq!(base.pose, PoseSource::Slam);
    for seed in [1, 2, 3] {
        let mut s = base.clone();
        s.seed = seed;
        let r = runner::run(&s, &mut |_| {}).unwrap().report;
        // Issue 10: ATE RMSE ≤ 3 cm (here ≤ 2 cm), heading RMSE ≤ 1°, no divergence.
        let sl = common::assert_slam_within(seed, &r, 0.02);
        // The run explored: it moved at least 10 m and knows half the reachable water.
        assert!(r.path_length_m > 10.0, "seed {seed}: {r:?}");
        assert!(r.explored_fraction > 0.5, "seed {seed}: {r:?}");
        // Every revolution of the run was given to SLAM (5.5 Hz ± one).
        let expected = r.sim_time_s * 5.5;
        assert!(
            (sl.revolutions as f64 - expected).abs() <= 1.5,
            "seed {seed}: {} revolutions in {} s",
            sl.revolutions,
            r.sim_time_s
        );
    }
}

#[test]
fn a_slam_run_is_deterministic() {
    let mut s = Scenario::parse(BASIN_EXPLORE, Path::new(".")).unwrap();
    s.time_limit_s = 30.0;
    let a = runner::run(&s, &mut |_| {}).unwrap().report;
    let b = runner::run(&s, &mut |_| {}).unwrap().report;
    assert_eq!(a.deterministic_json(), b.deterministic_json());
    assert!(a.slam.as_ref().is_some_and(|sl| sl.revolutions > 100));
    assert!(a.path_length_m > 2.0, "it moved: {} m", a.path_length_m);
}

#[test]
fn a_bad_pose_source_is_refused_naming_the_field() {
    let e = Scenario::parse(
        "map = \"basin\"\nexplore_first = true\npose = \"gps\"",
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        "scenario field `pose`: unknown pose source \"gps\" (truth or slam)"
    );
}
