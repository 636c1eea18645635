//! Issue 10: exploring the bundled harbour for 90 s with `pose = "slam"`, for the three seeds
//! that used to fail. Over seeds 1-20 (2026-12-22) the ATE RMSE is 6.3-21.2 mm, heading RMSE
//! ≤ 0.29°, no divergence. Seeds 4, 14 and 20 touched the breakwater's west end at about
//! (4.1-4.3, 5.73) m while turning round it (t = 51-53 s) until the look-ahead stopped cutting
//! corners (`plan::setpoint::clear_setpoint`): the stopped hull is not in the motion model, so
//! the prediction ran on, the matches scored poorly and then jumped (6-11° in heading). Before
//! the point-to-line finish (2026-12-21) seeds 18 and 19 diverged instead, from the observer's
//! bias drifting along the parallel walls.

mod common;

#[test]
fn slam_explores_the_harbour_within_three_centimetres() {
    for seed in [4, 14, 20] {
        let r = common::slam_exploration("harbour", 90.0, seed);
        // Issue 10: ATE RMSE ≤ 3 cm, heading RMSE ≤ 1°, no divergence; and no contact.
        common::assert_slam_within(seed, &r, 0.03);
        assert_eq!(r.contacts, 0, "seed {seed}: {:?}", r.events);
    }
}
