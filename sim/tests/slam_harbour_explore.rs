//! Issue 10, a known failure: exploring the bundled harbour for 90 s with `pose = "slam"`.
//! Over seeds 1-20 (2026-12-22, with the point-to-line finish, the fusion noise and the slower
//! bias) the ATE RMSE is 6-26 mm in 17 seeds; seeds 4, 14 and 20 diverge. Each of those touched
//! the breakwater's west end at about (4.1-4.3, 5.73) m while turning round it (t = 51-53 s;
//! with `pose = "truth"` the same seeds have no contact): the stopped hull is not in the motion
//! model, so the prediction runs on, the matches score poorly and then jump (6-11° in heading).
//! Before these changes (2026-12-21) seeds 18 and 19 diverged instead, from the observer's bias
//! drifting along the parallel walls; they now stay within 16 mm.
//!
//! `cargo test -p sim --test slam_harbour_explore -- --ignored --nocapture`

mod common;

#[test]
#[ignore = "known failure of issue 10: seeds 4, 14, 20 touch the breakwater's end while turning round it, and SLAM diverges after the contact"]
fn slam_explores_the_harbour_within_three_centimetres() {
    for seed in [4, 14, 20] {
        let r = common::slam_exploration("harbour", 90.0, seed);
        // Issue 10: ATE RMSE ≤ 3 cm, heading RMSE ≤ 1°, no divergence.
        common::assert_slam_within(seed, &r, 0.03);
    }
}
