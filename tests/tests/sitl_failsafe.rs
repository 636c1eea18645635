//! End-to-end SITL (simulator with the firmware in the loop, the daemon's real shell, the real
//! links; rig in `saucer_tests::sitl`): the ground station's heartbeat is lost while the boat
//! is under way, and the daemon does what `FS_ACTION` says (0 continue, 1 return, 2 hold) after
//! `FS_GCS_TIMEOUT` (set to its 1 s minimum here), saying so in words; the heartbeat's return
//! is announced. Each test takes 15-25 s of real time.
#![allow(clippy::unwrap_used, missing_docs)]

use mav_dialect::saucer::*;
use saucer_tests::sitl::{global_wp, last_custom_mode, last_position, Rig};
use saucer_tests::GroundStation;
use std::time::{Duration, Instant};

/// Custom modes (autopilot::gcs::Mode).
const HOLD: u32 = 2;
const AUTO: u32 = 4;
const GUIDED: u32 = 5;
const RETURN: u32 = 7;

fn gcs_heartbeat(gs: &mut GroundStation) {
    gs.send(MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        ..HEARTBEAT_DATA::DEFAULT
    }))
    .unwrap();
}

/// Receives for `d`, sending a ground-station HEARTBEAT every 250 ms (QGC sends 1 Hz); when
/// the last one went out.
fn beat_for(gs: &mut GroundStation, d: Duration) -> Instant {
    let end = Instant::now() + d;
    let mut last = Instant::now();
    while Instant::now() < end {
        gcs_heartbeat(gs);
        last = Instant::now();
        gs.pump(Duration::from_millis(250));
    }
    last
}

/// Sets the failsafe up (`FS_ACTION` = `action`, 1 s timeout), gets under way with `start`,
/// lets the ground station's heartbeat be heard for 2 s (no failsafe), then goes silent and
/// waits for the failsafe's text; returns it. The failsafe only watches once a heartbeat was
/// heard, so the set-up before needs none.
fn lose_the_ground_station(
    rig: &mut Rig,
    action: f32,
    start: impl FnOnce(&mut Rig),
    mode: u32,
) -> String {
    rig.gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    assert_eq!(rig.gs.param_set("FS_GCS_TIMEOUT", 1.0).unwrap(), 1.0);
    assert_eq!(rig.gs.param_set("FS_ACTION", action).unwrap(), action);
    start(rig);
    let last_beat = beat_for(&mut rig.gs, Duration::from_secs(2));
    assert_eq!(
        last_custom_mode(&rig.gs),
        Some(mode),
        "under way while heard"
    );
    assert!(
        !rig.gs.texts().iter().any(|t| t.starts_with("Failsafe")),
        "no failsafe while the ground station is heard: {:?}",
        rig.gs.texts()
    );
    // Silence: the test station keeps listening but sends nothing.
    rig.wait_text("Failsafe: ground station lost", Duration::from_secs(4));
    let after = last_beat.elapsed().as_secs_f64();
    // The whole line (a STATUSTEXT carries 50 characters; longer lines come in chunks).
    rig.gs.pump(Duration::from_millis(200));
    let text = rig
        .gs
        .lines()
        .into_iter()
        .find(|l| l.starts_with("Failsafe: ground station lost"))
        .unwrap();
    eprintln!("{text} ({after:.2} s after the last heartbeat)");
    // The 1 s timeout, checked every control cycle (20 ms): heard 1.0-1.5 s after the last
    // heartbeat on a busy machine.
    assert!(
        (1.0..1.5).contains(&after),
        "tripped {after:.2} s after the last heartbeat (1 s timeout, ≤ 0.5 s late)"
    );
    text
}

/// The heartbeat comes back: said in words.
fn ground_station_back(rig: &mut Rig) {
    gcs_heartbeat(&mut rig.gs);
    rig.wait_text("Failsafe: ground station back", Duration::from_secs(3));
}

/// Distance [m] between two (north, east) points.
fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

#[test]
fn lost_ground_station_with_fs_action_hold_stops_the_boat() {
    let start = autopilot::frames::PoseNed::new(10.0, 10.0, 0.0);
    let mut rig = Rig::start("sitl-fs-gcs-hold", "open", start);
    let text = lose_the_ground_station(
        &mut rig,
        2.0,
        |r| r.go_to(16.0, 10.0, Duration::from_secs(2)),
        GUIDED,
    );
    assert!(text.ends_with("; holding"), "{text}");
    rig.gs.pump(Duration::from_millis(500));
    assert_eq!(
        last_custom_mode(&rig.gs),
        Some(HOLD),
        "Hold after the failsafe"
    );
    let at_trip = last_position(&rig.gs).unwrap();
    // Holding: after 2 s to brake, the boat stays put (±0.1 m over 2 s).
    rig.gs.pump(Duration::from_secs(2));
    let braked = last_position(&rig.gs).unwrap();
    rig.gs.pump(Duration::from_secs(2));
    let later = last_position(&rig.gs).unwrap();
    eprintln!(
        "at the trip {at_trip:?}, 2 s later {braked:?} ({:.2} m), 4 s later {later:?} ({:.2} m)",
        dist(at_trip, braked),
        dist(braked, later)
    );
    assert!(
        at_trip.0 > 10.3,
        "under way north when the failsafe tripped: {at_trip:?}"
    );
    assert!(
        dist(braked, later) < 0.1,
        "holds station: moved {:.3} m in 2 s (tolerance 0.1 m)",
        dist(braked, later)
    );
    assert!(
        later.0 < 16.0 - 1.0,
        "stopped well short of the go-to's target (16 m north): {later:?}"
    );
    ground_station_back(&mut rig);
    assert_eq!(last_custom_mode(&rig.gs), Some(HOLD), "still holding");
    let s = rig.stop();
    assert_eq!(s.contacts, 0, "no hull contact");
}

#[test]
fn lost_ground_station_with_fs_action_continue_lets_the_mission_go_on() {
    let start = autopilot::frames::PoseNed::new(10.0, 10.0, 0.0);
    let mut rig = Rig::start("sitl-fs-gcs-continue", "open", start);
    // A two-waypoint mission 1.5 m and 3 m north (no yaw: not a dock), in Auto.
    let items = vec![
        global_wp(0, 11.5, 10.0, f32::NAN),
        global_wp(1, 13.0, 10.0, f32::NAN),
    ];
    let auto = |r: &mut Rig| {
        assert_eq!(r.gs.upload(0, &items).unwrap(), 0, "{:?}", r.gs.texts());
        r.gs.arm_when_ready(Duration::from_secs(10)).unwrap();
        // DO_SET_MODE with CUSTOM_MODE_ENABLED, Auto.
        let ack =
            r.gs.command(176, [1.0, AUTO as f32, 0.0, 0.0, 0.0, 0.0, 0.0])
                .unwrap();
        assert_eq!(ack, 0, "{:?}", r.gs.texts());
    };
    let text = lose_the_ground_station(&mut rig, 0.0, auto, AUTO);
    assert!(text.ends_with("; continuing"), "{text}");
    let since = rig.gs.log.len();
    // The mission goes on: still Auto, and the last item is reached after the failsafe.
    rig.gs
        .expect("MISSION_ITEM_REACHED 1", Duration::from_secs(25), |f| {
            matches!(&f.message, Some(MavMessage::MISSION_ITEM_REACHED(m)) if m.seq == 1)
                .then_some(())
        })
        .unwrap_or_else(|e| panic!("{e}: {:?}", rig.gs.texts()));
    let modes: Vec<u32> = rig.gs.log[since..]
        .iter()
        .filter_map(|r| match &r.frame.message {
            Some(MavMessage::HEARTBEAT(h)) => Some(h.custom_mode),
            _ => None,
        })
        .collect();
    assert!(
        !modes.is_empty() && modes.iter().all(|&m| m == AUTO),
        "Auto all the way to the last item: {modes:?}"
    );
    let end = last_position(&rig.gs).unwrap();
    assert!(
        dist(end, (13.0, 10.0)) < 0.3,
        "at the last waypoint (13, 10): {end:?} (tolerance 0.3 m)"
    );
    ground_station_back(&mut rig);
    let s = rig.stop();
    assert_eq!(s.contacts, 0, "no hull contact");
}

#[test]
fn lost_ground_station_with_fs_action_return_brings_the_boat_home() {
    // Home is the bundled map's start, (10, 10).
    let home = (10.0, 10.0);
    let start = autopilot::frames::PoseNed::new(home.0, home.1, 0.0);
    let mut rig = Rig::start("sitl-fs-gcs-return", "open", start);
    let text = lose_the_ground_station(
        &mut rig,
        1.0,
        |r| r.go_to(16.0, 10.0, Duration::from_secs(3)),
        GUIDED,
    );
    assert!(text.ends_with("; returning home"), "{text}");
    rig.gs.pump(Duration::from_millis(500));
    assert_eq!(
        last_custom_mode(&rig.gs),
        Some(RETURN),
        "Return after the failsafe"
    );
    let at_trip = last_position(&rig.gs).unwrap();
    assert!(
        dist(at_trip, home) > 0.5,
        "under way when the failsafe tripped: {:.2} m from home",
        dist(at_trip, home)
    );
    rig.wait_text("Return: done", Duration::from_secs(25));
    rig.gs.pump(Duration::from_millis(500));
    let back = last_position(&rig.gs).unwrap();
    eprintln!(
        "{:.2} m from home at the trip, {:.2} m when Return was done",
        dist(at_trip, home),
        dist(back, home)
    );
    assert!(
        dist(back, home) < 0.3,
        "home (10, 10) reached: {back:?} (tolerance 0.3 m)"
    );
    ground_station_back(&mut rig);
    let s = rig.stop();
    assert_eq!(s.contacts, 0, "no hull contact");
}
