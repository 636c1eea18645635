//! End-to-end SITL (rig in `saucer_tests::sitl`), issue 9's pose-lost failsafe with external
//! positioning: the simulator's ground-truth ODOMETRY (the daemon's only pose source here)
//! drops out while the boat is under way; after 1 s (`PilotVehicle::POSE_TIMEOUT_S`) the daemon
//! stops the thrusters and holds, saying so in words, and when the pose returns it holds there
//! rather than resuming the go-to. The SLAM variant (lidar blinded) is in `sitl_slam.rs`.
//! Real time, about 15 s.
#![allow(clippy::unwrap_used, missing_docs)]

use autopilot::frames::PoseNed;
use saucer_tests::sitl::{
    last_custom_mode, last_position, throttles_since, under_way, Rig, RigOptions,
};
use sim::World;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Custom modes (autopilot::gcs::Mode).
const HOLD: u32 = 2;
const GUIDED: u32 = 5;

#[test]
fn external_pose_lost_under_way_means_stop_and_hold_said_in_words() {
    let paused = Arc::new(AtomicBool::new(false));
    let (world, _) = World::bundled("open").unwrap();
    let opts = RigOptions {
        pose_paused: Some(paused.clone()),
        ..RigOptions::default()
    };
    let start = PoseNed::new(10.0, 10.0, 0.0);
    let mut rig = Rig::start_opts("sitl-pose-lost", "open", world, start, &opts);
    // A go-to 6 m north of the start, under way for 3 s.
    under_way(&mut rig);
    assert_eq!(last_custom_mode(&rig.gs), Some(GUIDED));
    let before = last_position(&rig.gs).unwrap();
    paused.store(true, Ordering::Relaxed);
    let dropped = Instant::now();
    rig.wait_text("Pose: no measurement for 1 s", Duration::from_secs(4));
    rig.wait_text("Failsafe: pose lost; holding", Duration::from_secs(1));
    let lost_after_s = dropped.elapsed().as_secs_f64();
    let failsafe = Instant::now();
    eprintln!("pose lost {lost_after_s:.2} s after the last ODOMETRY");
    // The 1 s timeout after the last ODOMETRY (20 Hz: it left up to 50 ms before the pause),
    // checked every control cycle: 0.9-2.0 s after the pause on a busy machine.
    assert!((0.9..2.0).contains(&lost_after_s), "{lost_after_s:.2} s");
    rig.gs.pump(Duration::from_millis(2500));
    assert_eq!(
        last_custom_mode(&rig.gs),
        Some(HOLD),
        "Hold once the pose was lost"
    );
    // No thrust at all from 0.3 s after the failsafe while the pose is away (VFR_HUD, 4 Hz).
    let lost = throttles_since(&rig.gs, failsafe + Duration::from_millis(300));
    assert!(lost.len() >= 6, "{lost:?}");
    assert!(lost.iter().all(|t| *t == 0), "{lost:?}");
    // The pose returns: the boat holds (the go-to is not resumed), thrust at the rate limits.
    paused.store(false, Ordering::Relaxed);
    let back = Instant::now();
    rig.gs.pump(Duration::from_secs(3));
    assert_eq!(last_custom_mode(&rig.gs), Some(HOLD), "still holding");
    let after = throttles_since(&rig.gs, back);
    eprintln!("throttle while lost {lost:?}, after {after:?} %");
    assert!(after.iter().all(|t| *t <= 50), "{after:?}");
    let s = rig.stop();
    let truth = (s.final_pose.x_m, s.final_pose.y_m);
    let d = (truth.0 - before.0).hypot(truth.1 - before.1);
    eprintln!(
        "under way at ({:.2}, {:.2}) m when the pose dropped out, {d:.2} m further at the end",
        before.0, before.1
    );
    // Stopped and held: within 1 m of where the pose dropped out (coasting), short of the goal.
    assert!(d < 1.0, "{truth:?} vs {before:?}");
    assert!(
        truth.0 < 15.0,
        "the go-to to 16 m N was not resumed: {truth:?}"
    );
    assert_eq!(s.contacts, 0);
}
