//! Issue 10, the harbour start: exploring the bundled harbour with `pose = "slam"` for 30 s.
//! From the start (8, 10) m the only wall within the lidar's 6 m is the straight breakwater
//! face to the south (x = 4.8 m), which fixes the position across it and the heading but leaves
//! the position along it free: there the matcher keeps the prediction, the observer's motion
//! model (`slam::degeneracy`, `runner::slam_source::observer_hint`).
//!
//! It used to diverge at t = 23.5 s (0.33 m off along the breakwater): a moored boat at the
//! west quay came into range, its few points made the scan's normals look like they constrain
//! the position along the breakwater, and the match slid along the breakwater's speckled face
//! by 0.29 m in one revolution. Now only points on surfaces the map already knows count for
//! the degeneracy (`Slam::known_weights`): a surface just come into range has nothing to be
//! matched against until it is in the map.
//!
//! Across the breakwater the match used to settle 2-4 cm into it (ATE RMSE 30-34 mm over seeds
//! 1-3): the matcher read free cells as they are, so the free water in front of a wall pulled
//! the noisy endpoints into it harder than the unknown cells behind pulled them out; it now reads
//! free cells as unknown (`OccupancyGrid::interpolate_occupied`): 16.4 / 9.1 / 13.1 mm.
mod common;

#[test]
fn slam_holds_the_harbour_start() {
    for seed in [1, 2, 3] {
        let r = common::slam_exploration("harbour", 30.0, seed);
        // Issue 10: ATE RMSE ≤ 3 cm, heading RMSE ≤ 1°, no divergence.
        common::assert_slam_within(seed, &r, 0.03);
        // It moved off the start along the breakwater (at least 2 m).
        assert!(r.path_length_m > 2.0, "seed {seed}: {} m", r.path_length_m);
    }
}
