//! A KNOWN FAILURE of issue 10 (ignored in CI; `cargo test -p sim --test slam_harbour_start --
//! --ignored --nocapture`, seconds): exploring the bundled harbour with `pose = "slam"`, SLAM
//! diverges within seconds of the start. From the start (8, 10) m the only wall within the
//! lidar's 6 m is the straight quay to the south, which fixes the position across it and the
//! heading but leaves the position along it free; the match wanders along the quay and the
//! constant-velocity prediction carries it away (an odometry hint from the observer's model
//! slows this, to 0.3 m off after 5-11 s, but does not stop it). The report says so:
//! `"slam": {"diverged": true, "diverged_reason": "t=… position error … > 0.25 m"}`.

use sim::runner;
use sim::scenario::Scenario;
use std::path::Path;

#[test]
#[ignore = "known failure: SLAM diverges at the harbour start (one straight quay in range)"]
fn slam_holds_the_harbour_start() {
    let s = Scenario::parse(
        "map = \"harbour\"\nexplore_first = true\ntime_limit_s = 30\npose = \"slam\"\nseed = 1\n",
        Path::new("."),
    )
    .unwrap();
    let r = runner::run(&s, &mut |_| {}).unwrap().report;
    let sl = r.slam.as_ref().expect("a SLAM run reports \"slam\"");
    eprintln!(
        "ATE RMSE {:.3} m (max {:.3} m), diverged: {:?}, untrusted {:?}",
        sl.ate_rmse_m, sl.max_position_error_m, sl.diverged_reason, sl.untrusted
    );
    assert!(!sl.diverged, "{:?}", sl.diverged_reason);
    // Issue 10: ATE RMSE ≤ 3 cm.
    assert!(sl.ate_rmse_m <= 0.03, "ATE RMSE {} m", sl.ate_rmse_m);
}
