//! Failsafes end to end (in-process daemon, test ground station): a ground station that stops
//! sending heartbeats makes a moving boat hold, in words; its return is announced.
#![allow(clippy::unwrap_used, missing_docs)]

use mav_dialect::saucer::*;
use saucer_tests::daemon::{temp_dir, Daemon, Options};
use saucer_tests::GroundStation;
use std::time::{Duration, Instant};

fn gcs_heartbeat(gs: &mut GroundStation) {
    gs.send(MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        ..HEARTBEAT_DATA::DEFAULT
    }))
    .unwrap();
}

/// Keeps the link alive (pose, and heartbeats if `heartbeats`) for `d`.
fn run_for(gs: &mut GroundStation, d: Duration, heartbeats: bool) {
    let end = Instant::now() + d;
    while Instant::now() < end {
        gs.send_pose(8.0, 10.0, 0.0).unwrap();
        if heartbeats {
            gcs_heartbeat(gs);
        }
        gs.pump(Duration::from_millis(100));
    }
}

fn mode_of_last_heartbeat(gs: &GroundStation) -> Option<u32> {
    gs.log.iter().rev().find_map(|r| match &r.frame.message {
        Some(MavMessage::HEARTBEAT(h)) => Some(h.custom_mode),
        _ => None,
    })
}

#[test]
fn lost_ground_station_makes_a_moving_boat_hold_and_says_so() {
    let gs_ = GroundStation::bind().unwrap();
    let opts = Options {
        gcs: vec![format!("udpout:127.0.0.1:{}", gs_.port().unwrap())],
        state_dir: temp_dir("failsafe-gcs"),
        ..Options::default()
    };
    let d = Daemon::start(&opts);
    let mut gs = gs_;
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    assert_eq!(gs.param_set("FS_GCS_TIMEOUT", 1.0).unwrap(), 1.0);
    run_for(&mut gs, Duration::from_millis(300), true);
    assert_eq!(
        gs.command(400, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            .unwrap(),
        0,
        "armed"
    );
    // A guided go-to 4 m north (DO_REPOSITION, LOCAL_NED m × 1e4): Guided, custom mode 5.
    let r = gs
        .command_int(192, 1, [-1.0, 0.0, 0.0, f32::NAN], [120_000, 100_000], 0.0)
        .unwrap();
    assert_eq!(r, 0, "{:?}", gs.texts());
    run_for(&mut gs, Duration::from_millis(1500), true);
    assert_eq!(mode_of_last_heartbeat(&gs), Some(5), "guided while heard");
    assert!(
        !gs.texts().iter().any(|t| t.starts_with("Failsafe")),
        "{:?}",
        gs.texts()
    );
    // Silence (poses still arrive: only the ground station is gone).
    run_for(&mut gs, Duration::from_millis(2500), false);
    let texts = gs.texts();
    assert!(
        texts
            .iter()
            .any(|t| t.starts_with("Failsafe: ground station lost") && t.ends_with("holding")),
        "{texts:?}"
    );
    assert_eq!(
        mode_of_last_heartbeat(&gs),
        Some(2),
        "Hold after the failsafe"
    );
    run_for(&mut gs, Duration::from_millis(600), true);
    assert!(
        gs.texts()
            .iter()
            .any(|t| t == "Failsafe: ground station back"),
        "{:?}",
        gs.texts()
    );
    d.stop().unwrap();
}
