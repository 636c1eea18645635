//! End-to-end SITL: the simulator (firmware in the loop, emulated RPLidar on a pty, ground-truth
//! ODOMETRY) and the daemon (in-process, its real shell) over the real links, driven by the test
//! ground station as QGroundControl would: arm, send a guided dock, see "Dock: complete".
//! A second test flies issue 5's acceptance: a three-item GLOBAL_RELATIVE_ALT_INT mission uploaded in
//! QGC's order ending in a waypoint with a 90° yaw, Auto, MISSION_CURRENT advancing, "Dock: complete"
//! and the reported final pose within the dock tolerance.
//! Real time: each dock takes about a minute (`SAUCER_SITL_SPEEDUP=K` runs simulator and daemon
//! K times faster, to try `--speedup` by hand; CI runs real time). The rig is
//! `saucer_tests::sitl`.
#![allow(clippy::unwrap_used, missing_docs)]

use autopilot::frames::wrap_pi;
use autopilot::world::{Cell, Terrain};
use mav_dialect::saucer::*;
use saucer_tests::sitl::{
    global_wp, last_custom_mode, last_position, local, under_way, Rig, DOCK, FRAME_LOCAL_NED,
};
use sim::boatlink::Electrics;
use std::sync::atomic::Ordering;
use std::time::Duration;

#[test]
fn guided_dock_completes_over_the_real_links() {
    let start = autopilot::frames::PoseNed::new(10.0, 10.0, 0.0);
    let mut rig = Rig::start("sitl-dock", "open", start);
    rig.gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    // Arming waits for the first ODOMETRY from the simulator.
    rig.gs.arm_when_ready(Duration::from_secs(10)).unwrap();
    // A berth outside the map is refused in words, and nothing moves.
    let r = rig
        .gs
        .command_int(
            DOCK,
            FRAME_LOCAL_NED,
            [0.0, 0.0, 0.0, 90.0],
            [local(500.0), local(11.0)],
            0.0,
        )
        .unwrap();
    assert_eq!(r, 2, "MAV_RESULT_DENIED for a berth outside the map");
    rig.wait_text("Dock:", Duration::from_secs(2));
    // The berth: 3 m ahead, 1 m to starboard, heading 90° (east).
    let (bx, by, bpsi) = (13.0, 11.0, 90f64.to_radians());
    let r = rig
        .gs
        .command_int(
            DOCK,
            FRAME_LOCAL_NED,
            [0.0, 0.0, 0.0, 90.0],
            [local(bx), local(by)],
            0.0,
        )
        .unwrap();
    assert_eq!(r, 0, "dock accepted: {:?}", rig.gs.texts());
    let text = rig.wait_text("Dock: complete", Duration::from_secs(150));
    // The live map reached the ground station: a full tile sync mirrors cells the lidar has
    // seen, and they agree with the world.
    assert_eq!(
        rig.gs.param_set("MAP_TILE_BPS", 50_000.0).unwrap(),
        50_000.0
    );
    let since = rig.gs.log.len();
    assert_eq!(rig.gs.request_message(53_001, 0.0).unwrap(), 0);
    let g = *rig.world.grid().geometry();
    let n_tiles = g.rows.div_ceil(16) * g.cols.div_ceil(16);
    let (mirror, seen) = rig
        .gs
        .mirror_tiles(since, n_tiles, Duration::from_secs(10))
        .unwrap();
    assert_eq!(seen, n_tiles, "every tile arrived");
    let (mut free, mut free_ok) = (0usize, 0usize);
    for r in 0..g.rows {
        for c in 0..g.cols {
            if mirror.cells[r * g.cols + c] & 0b11 == 1 {
                free += 1;
                free_ok +=
                    usize::from(rig.world.grid().get(Cell::new(r, c)) != Some(Terrain::Occupied));
            }
        }
    }
    assert!(free > 2_000, "the lidar mapped free water: {free} cells");
    assert!(
        free_ok as f64 >= 0.99 * free as f64,
        "mapped free cells are water in the world: {free_ok} of {free}"
    );
    let s = rig.stop();
    let e = ((s.final_pose.x_m - bx).powi(2) + (s.final_pose.y_m - by).powi(2)).sqrt();
    let eh = wrap_pi(s.final_pose.psi_rad - bpsi).abs().to_degrees();
    eprintln!("{text}; true error {e:.3} m, {eh:.2} deg; {s:?}");
    assert!(
        e < 0.05,
        "true position error {e:.3} m (tolerance 0.05 m); {text}"
    );
    assert!(eh < 3.0, "true heading error {eh:.2} deg (tolerance 3 deg)");
    assert_eq!(s.contacts, 0, "no hull contact");
    assert!(s.watchdog_trips == 0, "the firmware watchdog never tripped");
}

#[test]
fn auto_mission_ending_in_a_dock_waypoint_docks() {
    let start = autopilot::frames::PoseNed::new(10.0, 10.0, 0.0);
    let mut rig = Rig::start("sitl-mission", "open", start);
    rig.gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    let report = rig.gs.connect().unwrap();
    assert!(report.params.len() >= 10 && report.plans[0].is_empty());
    // Three items, the last a waypoint with a yaw of 90° (a dock, DOCK_LASTWP = 1).
    let items = vec![
        global_wp(0, 11.0, 10.0, f32::NAN),
        global_wp(1, 12.0, 11.0, f32::NAN),
        global_wp(2, 13.0, 11.0, 90.0),
    ];
    assert_eq!(rig.gs.upload(0, &items).unwrap(), 0, "{:?}", rig.gs.texts());
    let back = rig.gs.download(0).unwrap();
    assert!(items.iter().zip(&back).all(|(a, b)| a.same_bits(b)) && back.len() == 3);
    rig.gs.arm_when_ready(Duration::from_secs(10)).unwrap();
    // Auto: DO_SET_MODE with CUSTOM_MODE_ENABLED, custom mode 4.
    assert_eq!(
        rig.gs
            .command(176, [1.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            .unwrap(),
        0,
        "{:?}",
        rig.gs.texts()
    );
    let since = rig.gs.log.len();
    rig.wait_text("Dock: complete", Duration::from_secs(150));
    let seqs: Vec<u16> = rig.gs.log[since..]
        .iter()
        .filter_map(|r| match &r.frame.message {
            Some(MavMessage::MISSION_CURRENT(m)) => Some(m.seq),
            _ => None,
        })
        .collect();
    assert!(
        seqs.windows(2).all(|w| w[0] <= w[1]) && seqs.contains(&1) && seqs.contains(&2),
        "MISSION_CURRENT advances 0 → 1 → 2: {seqs:?}"
    );
    rig.gs.pump(Duration::from_millis(500));
    let pos = rig
        .gs
        .log
        .iter()
        .rev()
        .find_map(|r| match &r.frame.message {
            Some(MavMessage::LOCAL_POSITION_NED(p)) => Some((f64::from(p.x), f64::from(p.y))),
            _ => None,
        });
    let yaw = rig
        .gs
        .log
        .iter()
        .rev()
        .find_map(|r| match &r.frame.message {
            Some(MavMessage::ATTITUDE(a)) => Some(f64::from(a.yaw)),
            _ => None,
        });
    let ((x, y), yaw) = (pos.unwrap(), yaw.unwrap());
    let e = (x - 13.0).hypot(y - 11.0);
    let eh = wrap_pi(yaw - 90f64.to_radians()).abs().to_degrees();
    eprintln!("reported final pose error {e:.3} m, {eh:.2} deg");
    assert!(
        e < 0.05,
        "LOCAL_POSITION_NED {e:.3} m from the berth (tolerance 0.05 m)"
    );
    assert!(eh < 3.0, "ATTITUDE yaw {eh:.2} deg off (tolerance 3 deg)");
    let s = rig.stop();
    assert_eq!(s.contacts, 0, "no hull contact");
}

#[test]
fn sagging_battery_returns_home_then_holds() {
    // 10.8 V sagging 1.2 V/min in the simulated pack: below BATT_LOW_VOLT (10.5 V) after
    // 15 s, below BATT_CRT_VOLT (9.9 V) after 45 s; each trips after 5 s below (defaults:
    // low → Return, critical → Hold). The 30 s between the trips leave Return time to stop,
    // turn in place towards home (`pilot::turn_first`, up to 12 s) and head back.
    let home = (10.0, 10.0);
    let start = autopilot::frames::PoseNed::new(home.0, home.1, 0.0);
    let electrics = Electrics {
        battery_v: 10.8,
        battery_drain_v_per_s: 0.02,
        ..Electrics::default()
    };
    let mut rig = Rig::start_with("sitl-battery", "open", start, electrics);
    // The test station sends no heartbeats: only the battery failsafes here (`under_way`
    // switches the ground-station failsafe off).
    under_way(&mut rig);
    rig.wait_text("Failsafe: battery low", Duration::from_secs(30));
    rig.gs.pump(Duration::from_millis(1500));
    let texts = rig.gs.texts().concat();
    assert!(
        texts.contains("V < 10.50 V); returning home"),
        "the low-battery text says what it does: {texts}"
    );
    assert_eq!(
        last_custom_mode(&rig.gs),
        Some(7),
        "Return after a low battery"
    );
    let at_low = last_position(&rig.gs).unwrap();
    // Track the farthest point from home after the trip: the boat first stops, then turns back.
    let from_home = |p: (f64, f64)| (p.0 - home.0).hypot(p.1 - home.1);
    let mut farthest = from_home(at_low);
    let mut last = rig.gs.log.len();
    let mut critical = false;
    let deadline = std::time::Instant::now() + Duration::from_secs(40);
    while !critical {
        assert!(
            std::time::Instant::now() < deadline,
            "no critical-battery failsafe within 40 s: {:?}",
            rig.gs.texts()
        );
        rig.gs.pump(Duration::from_millis(200));
        for r in &rig.gs.log[last..] {
            match &r.frame.message {
                Some(MavMessage::LOCAL_POSITION_NED(p)) => {
                    farthest = farthest.max(from_home((f64::from(p.x), f64::from(p.y))));
                }
                Some(MavMessage::STATUSTEXT(t)) => {
                    critical |= t
                        .text
                        .to_str()
                        .unwrap_or("")
                        .starts_with("Failsafe: battery critical");
                }
                _ => {}
            }
        }
        last = rig.gs.log.len();
    }
    rig.gs.pump(Duration::from_millis(1500));
    assert!(rig.gs.texts().concat().contains("V < 9.90 V); holding"));
    assert_eq!(
        last_custom_mode(&rig.gs),
        Some(2),
        "Hold after a critical battery"
    );
    let at_critical = last_position(&rig.gs).unwrap();
    eprintln!(
        "from home: {:.2} m at the low trip, {farthest:.2} m at most, {:.2} m at the critical trip",
        from_home(at_low),
        from_home(at_critical)
    );
    assert!(
        from_home(at_low) > 0.5,
        "the boat was under way when the battery ran low ({:.2} m from home)",
        from_home(at_low)
    );
    assert!(
        from_home(at_critical) < farthest - 0.1,
        "returning brought the boat ≥ 0.1 m back towards home (it stops first, then turns)"
    );
    let volts = rig
        .gs
        .log
        .iter()
        .rev()
        .find_map(|r| match &r.frame.message {
            Some(MavMessage::SYS_STATUS(s)) => Some(f64::from(s.voltage_battery) / 1000.0),
            _ => None,
        });
    let v = volts.unwrap();
    assert!(v < 9.9, "SYS_STATUS reports the sagging pack: {v:.2} V");
    let s = rig.stop();
    assert_eq!(s.contacts, 0, "no hull contact");
}

#[test]
fn simulator_gone_means_pose_lost_and_boat_link_lost_and_the_daemon_holds() {
    let start = autopilot::frames::PoseNed::new(10.0, 10.0, 0.0);
    let mut rig = Rig::start("sitl-links-lost", "open", start);
    under_way(&mut rig);
    // The boat side goes away: no more ODOMETRY, no more firmware heartbeats.
    rig.stop.store(true, Ordering::Relaxed);
    rig.sim.take().unwrap().join().unwrap();
    rig.wait_text("Pose: no measurement for 1 s", Duration::from_secs(4));
    rig.wait_text("Failsafe: pose lost; holding", Duration::from_secs(1));
    rig.wait_text("Boat link: lost", Duration::from_secs(6));
    rig.gs.pump(Duration::from_millis(1500));
    let texts = rig.gs.texts();
    assert!(
        texts
            .iter()
            .any(|t| t.starts_with("Failsafe: boat link lost; holding")),
        "{texts:?}"
    );
    assert_eq!(
        last_custom_mode(&rig.gs),
        Some(2),
        "Hold after the boat link was lost"
    );
    rig.daemon.take().unwrap().stop().unwrap();
}

#[test]
fn daemon_gone_means_the_firmware_watchdog_stops_the_thrusters() {
    let start = autopilot::frames::PoseNed::new(10.0, 10.0, 0.0);
    let mut rig = Rig::start("sitl-daemon-gone", "open", start);
    under_way(&mut rig);
    // The daemon goes away while the boat is under way; the firmware keeps running.
    rig.daemon.take().unwrap().stop().unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    rig.stop.store(true, Ordering::Relaxed);
    let s = rig.sim.take().unwrap().join().unwrap();
    assert!(
        s.watchdog_trips >= 1,
        "the firmware's 0.5 s command watchdog never tripped: {s:?}"
    );
    assert!(s.commands_applied > 0, "{s:?}");
    assert_eq!(s.contacts, 0);
}
