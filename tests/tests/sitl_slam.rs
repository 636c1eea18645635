//! End-to-end SITL with lidar SLAM as the daemon's pose source (issue 10) and its failsafe
//! (issue 9): the simulator sends no ground truth, the daemon runs with `--pose-source slam`
//! (POSE_SOURCE = 1) on the emulated RPLidar's revolutions, its SLAM frame placed at the start
//! pose (`--start`), or switched to by PARAM_SET POSE_SOURCE = 1 at the current pose. Rig in
//! `saucer_tests::sitl`. Real time, each test 5-30 s.
#![allow(clippy::unwrap_used, missing_docs)]

use autopilot::frames::PoseNed;
use saucer_tests::sitl::{
    last_custom_mode, last_named_int, last_position, throttles_since, under_way_to, Rig, RigOptions,
};
use sim::World;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Custom modes (autopilot::gcs::Mode).
const HOLD: u32 = 2;
const GUIDED: u32 = 5;

/// The basin's start (its TOML), where SLAM's frame is placed.
fn basin_start() -> PoseNed {
    World::bundled("basin").unwrap().1.start
}

fn slam_rig(name: &str, blind: Option<Arc<AtomicBool>>) -> Rig {
    let (world, _) = World::bundled("basin").unwrap();
    let opts = RigOptions {
        slam: true,
        lidar_blind: blind,
        ..RigOptions::default()
    };
    Rig::start_opts(name, "basin", world, basin_start(), &opts)
}

fn distance_m(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

#[test]
fn with_slam_and_no_ground_truth_the_daemon_arms_and_completes_a_guided_go_to() {
    let mut rig = slam_rig("sitl-slam-goto", None);
    let started = rig.wait_text(
        "SLAM: started at 1.00 m N, 3.20 m E",
        Duration::from_secs(5),
    );
    eprintln!("{started}");
    let goal = (3.5, 3.2);
    under_way_to(&mut rig, goal.0, goal.1);
    rig.wait_text("Guided: done, holding", Duration::from_secs(40));
    rig.gs.pump(Duration::from_millis(1200));
    // NAMED_VALUE_INT (1 Hz): SLAM is the source and tracking; some revolutions in all.
    assert_eq!(last_named_int(&rig.gs, "POSE_SRC"), Some(1));
    assert_eq!(last_named_int(&rig.gs, "SLAM_STATE"), Some(1));
    let revs = last_named_int(&rig.gs, "SLAM_REVS").unwrap();
    let untrusted = last_named_int(&rig.gs, "SLAM_UNTR").unwrap();
    eprintln!("SLAM revolutions {revs}, untrusted {untrusted}");
    // 5.5 revolutions a second for more than 10 s.
    assert!(revs > 50, "{revs}");
    let estimate = last_position(&rig.gs).unwrap();
    let texts = rig.gs.texts();
    assert!(
        !texts
            .iter()
            .any(|t| t.starts_with("SLAM: lost") || t.starts_with("Pose: no measurement")),
        "SLAM kept track throughout: {texts:?}"
    );
    let s = rig.stop();
    let truth = (s.final_pose.x_m, s.final_pose.y_m);
    eprintln!(
        "goal {goal:?}, estimate ({:.3}, {:.3}) m, truth ({:.3}, {:.3}) m, {} poses sent, {:.1} s",
        estimate.0, estimate.1, truth.0, truth.1, s.poses_sent, s.sim_s
    );
    assert_eq!(s.poses_sent, 0, "no ground truth left the simulator");
    // The go-to's acceptance radius plus the hold's drift: the boat within 0.3 m of the goal;
    // SLAM's estimate within 0.1 m of the truth (the runner calls 0.25 m diverged).
    assert!(distance_m(truth, goal) < 0.3, "{truth:?}");
    assert!(
        distance_m(estimate, truth) < 0.1,
        "{estimate:?} vs {truth:?}"
    );
    assert_eq!(s.contacts, 0, "no hull contact");
}

#[test]
fn a_blinded_lidar_means_slam_lost_track_and_the_daemon_stops_and_holds() {
    let blind = Arc::new(AtomicBool::new(false));
    let mut rig = slam_rig("sitl-slam-blind", Some(blind.clone()));
    let goal = (9.0, 3.2);
    under_way_to(&mut rig, goal.0, goal.1);
    assert_eq!(last_custom_mode(&rig.gs), Some(GUIDED));
    let before = last_position(&rig.gs).unwrap();
    // Every beam without a return from now on: the revolutions keep coming, empty.
    blind.store(true, Ordering::Relaxed);
    let blinded = Instant::now();
    rig.wait_text("SLAM: lost track", Duration::from_secs(4));
    let lost_after_s = blinded.elapsed().as_secs_f64();
    rig.wait_text("Failsafe: SLAM lost track; holding", Duration::from_secs(1));
    let failsafe = Instant::now();
    rig.gs.pump(Duration::from_millis(2500));
    let line = rig
        .gs
        .lines()
        .into_iter()
        .find(|l| l.starts_with("SLAM: lost track"))
        .unwrap();
    eprintln!("{line} ({lost_after_s:.2} s after blinding)");
    assert!(line.contains("too_few_beams"), "{line}");
    // 1 s without a trusted revolution (SlamTracker::LOST_AFTER_S) after the last one (up to
    // a revolution, 0.18 s, before the blinding), checked every control cycle: 0.8-2.0 s
    // after the blinding on a busy machine.
    assert!(
        (0.8..2.0).contains(&lost_after_s),
        "lost {lost_after_s:.2} s after blinding"
    );
    assert_eq!(
        last_custom_mode(&rig.gs),
        Some(HOLD),
        "Hold after SLAM lost track"
    );
    assert_eq!(last_named_int(&rig.gs, "SLAM_STATE"), Some(2), "lost");
    // Stopped: from 0.3 s after the failsafe no thrust at all while blind (VFR_HUD, 4 Hz).
    let blind_throttle = throttles_since(&rig.gs, failsafe + Duration::from_millis(300));
    assert!(blind_throttle.len() >= 6, "{blind_throttle:?}");
    assert!(blind_throttle.iter().all(|t| *t == 0), "{blind_throttle:?}");
    // The lidar sees again: SLAM has track again, the boat stays in Hold (no resumed go-to).
    blind.store(false, Ordering::Relaxed);
    let seen = Instant::now();
    rig.wait_text("SLAM: tracking again", Duration::from_secs(4));
    rig.gs.pump(Duration::from_secs(3));
    assert_eq!(last_custom_mode(&rig.gs), Some(HOLD), "still holding");
    assert_eq!(
        last_named_int(&rig.gs, "SLAM_STATE"),
        Some(1),
        "tracking again"
    );
    // Thrust comes back for station keeping at the rate limits, not in a burst: no VFR_HUD
    // above 50 % of full thrust after the lidar returned.
    let after = throttles_since(&rig.gs, seen);
    eprintln!("throttle while blind {blind_throttle:?}, after {after:?} %");
    assert!(after.iter().all(|t| *t <= 50), "{after:?}");
    let s = rig.stop();
    let truth = (s.final_pose.x_m, s.final_pose.y_m);
    eprintln!(
        "under way at ({:.2}, {:.2}) m when blinded, stopped at ({:.2}, {:.2}) m (truth)",
        before.0, before.1, truth.0, truth.1
    );
    // Stopped and held: at most 1 m beyond where it was blinded (coasting from under way),
    // far from the goal 9 m north.
    assert!(distance_m(truth, before) < 1.0, "{truth:?} vs {before:?}");
    assert!(distance_m(truth, goal) > 3.0, "{truth:?}");
    assert_eq!(s.poses_sent, 0);
    assert_eq!(s.contacts, 0, "no hull contact");
}

#[test]
fn switching_pose_source_by_parameter_starts_slam_at_the_current_pose() {
    // Ground truth flows (POSE_SOURCE = 0 by default); PARAM_SET POSE_SOURCE = 1 switches to
    // SLAM, which places its frame at the pose the daemon has (thesis 3.1.1: SLAM initialises
    // the frame where it starts), and from then on ODOMETRY is ignored (counted). The boat
    // starts away from the map's start (1.00, 3.20), where SLAM would start without a pose.
    let start = PoseNed::new(2.0, 2.5, 0.0);
    let mut rig = Rig::start("sitl-slam-switch", "basin", start);
    rig.gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    rig.gs.pump(Duration::from_millis(1500));
    assert_eq!(last_named_int(&rig.gs, "POSE_SRC"), Some(0));
    assert_eq!(rig.gs.param_set("POSE_SOURCE", 1.0).unwrap(), 1.0);
    rig.wait_text("Pose: source is lidar SLAM", Duration::from_secs(2));
    let started = rig.wait_text("SLAM: started at", Duration::from_secs(2));
    eprintln!("{started}");
    // The boat's pose, to the text's centimetre.
    assert!(
        started.starts_with("SLAM: started at 2.00 m N, 2.50 m E"),
        "{started}"
    );
    rig.gs.pump(Duration::from_millis(2500));
    assert_eq!(last_named_int(&rig.gs, "POSE_SRC"), Some(1));
    assert_eq!(last_named_int(&rig.gs, "SLAM_STATE"), Some(1));
    let ignored = last_named_int(&rig.gs, "POSE_XIGN").unwrap();
    // ODOMETRY at 20 Hz for more than 1.5 s since the switch.
    assert!(ignored > 30, "{ignored} external poses ignored");
    rig.gs.arm_when_ready(Duration::from_secs(5)).unwrap();
    assert_eq!(rig.gs.param_set("POSE_SOURCE", 0.0).unwrap(), 0.0);
    rig.wait_text(
        "Pose: source is external positioning",
        Duration::from_secs(2),
    );
    let s = rig.stop();
    assert!(s.poses_sent > 0);
}
