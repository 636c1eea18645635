//! Issue 10, a known failure: exploring the bundled harbour for 90 s with `pose = "slam"`.
//! Over seeds 1-20 (2026-12-21) the ATE RMSE is 22-83 mm and seeds 18 and 19 diverge (0.29 m
//! off at t = 58.2 s for seed 18). Where the walls within the lidar's 6 m are one straight face
//! or two parallel ones (the breakwater, the strip south of it), the position along them is
//! free and the match keeps the observer's prediction (`slam::degeneracy`), so the pose coasts
//! on the motion model. Traced in the docking bench's harbour-1 (mode 1, seed 2): the model
//! matches the simulated hull, but the observer's bias state picks up the few revolutions
//! where the free direction is not detected (the match then slides 1-5 cm along the speckled
//! faces), and a bias of 0.026 N made the coast 3.6 % fast: 0.27 m off after 8 m along the
//! strip. Seeds 18 and 19 here are not traced revolution by revolution. The next step is to
//! give the observer SLAM's covariance (a large variance along the free direction, so such
//! revolutions cannot pull it), which needs a covariance in `pilot::PoseMeasurement`.
//!
//! `cargo test -p sim --test slam_harbour_explore -- --ignored --nocapture`

mod common;

#[test]
#[ignore = "known failure of issue 10: along parallel harbour walls SLAM coasts on the observer, whose bias drifts (seeds 18, 19 diverge)"]
fn slam_explores_the_harbour_within_three_centimetres() {
    for seed in [18, 19] {
        let r = common::slam_exploration("harbour", 90.0, seed);
        // Issue 10: ATE RMSE ≤ 3 cm, heading RMSE ≤ 1°, no divergence.
        common::assert_slam_within(seed, &r, 0.03);
    }
}
