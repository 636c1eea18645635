//! End-to-end: the daemon (in-process, its real shell and sockets) and the test ground station
//! over UDP on loopback.
#![allow(clippy::unwrap_used, deprecated)]

use autopilot::gcs::frame::{decode_datagram, DecodeStats};
use autopilot::gcs::{tlog, PARAMS};
use mav_dialect::saucer::*;
use mission::wire::{cmd, frame, ItemInt};
use rand::{Rng, SeedableRng};
use saucer_tests::daemon::{temp_dir, Daemon, Options};
use saucer_tests::GroundStation;
use std::time::{Duration, Instant};

fn start(name: &str) -> (Daemon, GroundStation, Options) {
    let gs = GroundStation::bind().unwrap();
    let opts = Options {
        gcs: vec![format!("udpout:127.0.0.1:{}", gs.port().unwrap())],
        state_dir: temp_dir(name),
        ..Options::default()
    };
    (Daemon::start(&opts), gs, opts)
}

fn mission() -> Vec<ItemInt> {
    // Three items in the bundled harbour, placed through the default origin (ORIGIN_LAT/LON):
    // two waypoints north of the start (8, 10) and a dock by heading 90° at berth pier1-north.
    let origin = mission::FlatEarth::new(
        mav_dialect::units::deg_to_rad(63.4389),
        mav_dialect::units::deg_to_rad(10.3996),
    );
    let wp = |seq: u16, north_m: f64, east_m: f64, yaw: f32| {
        let (lat, lon) = origin.to_geodetic(mission::PointNed::new(north_m, east_m));
        ItemInt {
            seq,
            current: u8::from(seq == 0), // QGC marks the first item current
            frame: frame::GLOBAL_RELATIVE_ALT_INT,
            command: cmd::NAV_WAYPOINT,
            autocontinue: 1,
            param2: 0.3,
            param4: yaw,
            x: mav_dialect::units::rad_to_deg_e7(lat).unwrap(),
            y: mav_dialect::units::rad_to_deg_e7(lon).unwrap(),
            mission_type: 0,
            ..ItemInt::default()
        }
    };
    vec![
        wp(0, 10.0, 10.0, f32::NAN),
        wp(1, 13.0, 10.0, f32::NAN),
        wp(2, 17.42, 9.3, 90.0),
    ]
}

#[test]
fn qgc_connect_sequence_completes() {
    let (d, mut gs, _) = start("connect");
    let hb = gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    assert_eq!(hb.mavtype, MavType::MAV_TYPE_SURFACE_BOAT);
    assert_eq!(hb.autopilot, MavAutopilot::MAV_AUTOPILOT_GENERIC);
    assert!(hb
        .base_mode
        .contains(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED));
    let r = gs.connect().unwrap();
    let caps = r.version.capabilities;
    for c in [
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_INT,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_COMMAND_INT,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_FENCE,
        MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_RALLY,
    ] {
        assert!(caps.contains(c), "missing capability {c:?}");
    }
    assert_ne!(r.version.uid, 0);
    assert_eq!(r.modes.len(), 7);
    assert_eq!(r.modes[&1].mode_name.to_str().unwrap(), "Manual");
    assert_eq!(r.params.len(), PARAMS.len());
    assert_eq!(r.params["SYSID_THISMAV"], 1.0);
    assert!(
        r.plans.iter().all(Vec::is_empty),
        "fresh state dir: empty plans"
    );
    // Every step got its answer: an unknown command is UNSUPPORTED, never silence.
    assert_eq!(gs.command(31_999, [0.0; 7]).unwrap(), 3);
    d.stop().unwrap();
}

#[test]
fn mission_uploads_downloads_identical_and_survives_restart_with_params() {
    let (d, mut gs, opts) = start("mission");
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    let items = mission();
    assert_eq!(gs.upload(0, &items).unwrap(), 0, "MAV_MISSION_ACCEPTED");
    let back = gs.download(0).unwrap();
    assert_eq!(back.len(), 3);
    for (a, b) in items.iter().zip(&back) {
        assert!(a.same_bits(b), "{a:?} != {b:?}");
    }
    assert_eq!(gs.param_set("DOCK_MARGIN", 0.25).unwrap(), 0.25);
    // Arming needs a pose: refused (MAV_RESULT_TEMPORARILY_REJECTED) until external
    // positioning has sent one.
    assert_eq!(
        gs.command(400, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            .unwrap(),
        1
    );
    gs.send_pose(8.0, 10.0, 0.0).unwrap();
    gs.pump(Duration::from_millis(100));
    // Arm and switch to Auto (DO_SET_MODE with CUSTOM_MODE_ENABLED, custom mode 4).
    assert_eq!(
        gs.command(400, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            .unwrap(),
        0
    );
    assert_eq!(
        gs.command(176, [1.0, 4.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            .unwrap(),
        0
    );
    gs.expect(
        "HEARTBEAT armed in Auto",
        Duration::from_secs(3),
        |f| match &f.message {
            Some(MavMessage::HEARTBEAT(h))
                if h.custom_mode == 4
                    && h.base_mode
                        .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED) =>
            {
                Some(())
            }
            _ => None,
        },
    )
    .unwrap();
    gs.expect(
        "MISSION_CURRENT total 3",
        Duration::from_secs(3),
        |f| match &f.message {
            Some(MavMessage::MISSION_CURRENT(m)) if m.total == 3 => Some(()),
            _ => None,
        },
    )
    .unwrap();
    d.stop().unwrap();

    gs.pump(Duration::from_millis(100));
    gs.forget();
    let d = Daemon::start(&opts);
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    let params = gs.param_list().unwrap();
    assert!(
        (params["DOCK_MARGIN"] - 0.25).abs() < 1e-6,
        "param persisted (f32 tolerance)"
    );
    let again = gs.download(0).unwrap();
    assert!(
        items.iter().zip(&again).all(|(a, b)| a.same_bits(b)) && again.len() == 3,
        "plans persisted"
    );
    d.stop().unwrap();
}

#[test]
fn bad_item_is_rejected_in_words_and_mission_unchanged() {
    let (d, mut gs, _) = start("badinput");
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    let good = mission();
    assert_eq!(gs.upload(0, &good).unwrap(), 0);
    let mut bad = mission();
    bad[1].param4 = f32::INFINITY; // yaw must be finite or NaN
    let result = gs.upload(0, &bad).unwrap();
    assert_ne!(result, 0, "an infinite yaw is refused");
    gs.pump(Duration::from_millis(200));
    assert!(
        gs.texts().iter().any(|t| t.starts_with("Mission")),
        "STATUSTEXT says why: {:?}",
        gs.texts()
    );
    let stored = gs.download(0).unwrap();
    assert!(
        good.iter().zip(&stored).all(|(a, b)| a.same_bits(b)) && stored.len() == 3,
        "stored mission unchanged"
    );
    d.stop().unwrap();
}

#[test]
fn set_message_interval_changes_measured_rate() {
    let (d, mut gs, _) = start("interval");
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    let t = Instant::now();
    gs.pump(Duration::from_secs(1));
    let default = gs.count_since(30, t);
    // Default 10 Hz: 1 s window, ± 3 messages for scheduling jitter.
    assert!(
        (7..=13).contains(&default),
        "ATTITUDE default rate {default}/s"
    );
    assert_eq!(
        gs.command(511, [30.0, 40_000.0, 0.0, 0.0, 0.0, 0.0, 0.0])
            .unwrap(),
        0
    ); // 25 Hz
    gs.pump(Duration::from_millis(200));
    let t = Instant::now();
    gs.pump(Duration::from_secs(1));
    let fast = gs.count_since(30, t);
    assert!(
        (21..=29).contains(&fast),
        "ATTITUDE at 25 Hz: {fast}/s (± 4)"
    );
    gs.command(510, [30.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        .unwrap();
    let iv = gs
        .expect("MESSAGE_INTERVAL", Duration::from_secs(2), |f| {
            match &f.message {
                Some(MavMessage::MESSAGE_INTERVAL(m)) if m.message_id == 30 => Some(m.interval_us),
                _ => None,
            }
        })
        .unwrap();
    assert_eq!(iv, 40_000);
    d.stop().unwrap();
}

#[test]
fn malformed_frames_never_stop_the_heartbeat_or_the_control_loop_and_are_counted() {
    let (d, mut gs, _) = start("fuzz");
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let good = autopilot::gcs::frame::encode(
        &autopilot::gcs::frame::Outbound::Message(MavMessage::PARAM_REQUEST_READ(
            PARAM_REQUEST_READ_DATA {
                param_index: 0,
                target_system: 1,
                target_component: 1,
                param_id: "".into(),
            },
        )),
        255,
        190,
        0,
    );
    let t = Instant::now();
    for i in 0..600 {
        let mut dgram: Vec<u8> = match i % 3 {
            // random bytes, often starting with a start byte
            0 => (0..rng.random_range(1..300))
                .map(|_| rng.random())
                .collect(),
            // a good frame with one byte flipped
            1 => {
                let mut g = good.clone();
                let k = rng.random_range(1..g.len());
                g[k] ^= 1 << rng.random_range(0..8);
                g
            }
            // a truncated frame
            _ => good[..rng.random_range(1..good.len())].to_vec(),
        };
        if i % 50 == 0 {
            dgram.push(0xFD);
        }
        gs.send_bytes(&dgram).unwrap();
        if i % 30 == 0 {
            gs.pump(Duration::from_millis(100));
        }
    }
    // After the storm a truncated frame followed by a good one in the next datagram is answered.
    gs.send_bytes(&good[..5]).unwrap();
    gs.send_bytes(&good).unwrap();
    gs.expect(
        "PARAM_VALUE index 0",
        Duration::from_secs(2),
        |f| match &f.message {
            Some(MavMessage::PARAM_VALUE(p)) if p.param_index == 0 => Some(()),
            _ => None,
        },
    )
    .unwrap();
    gs.pump(Duration::from_millis(1500));
    let secs = t.elapsed().as_secs_f64();
    let beats = gs.count_since(0, t) as f64;
    assert!(beats >= secs - 1.5, "{beats} heartbeats in {secs:.1} s");
    let errors = gs
        .expect(
            "SYS_STATUS with errors counted",
            Duration::from_secs(2),
            |f| match &f.message {
                Some(MavMessage::SYS_STATUS(s)) if s.errors_comm > 0 => Some(s.errors_comm),
                _ => None,
            },
        )
        .unwrap();
    assert!(errors >= 300, "dropped frames counted: {errors}");
    // The control loop ran through it: LOOP_N (NAMED_VALUE_INT, 1 Hz) advanced at 50 Hz of the
    // daemon's own time (± 2 % + 2 cycles), the ticks it missed counted in LOOP_SKIP.
    let named = |name: &str| -> Vec<(i64, i64)> {
        gs.log
            .iter()
            .filter_map(|r| match &r.frame.message {
                Some(MavMessage::NAMED_VALUE_INT(v)) if v.name.to_str().unwrap_or("") == name => {
                    Some((i64::from(v.value), i64::from(v.time_boot_ms)))
                }
                _ => None,
            })
            .collect()
    };
    let (loop_n, skips) = (named("LOOP_N"), named("LOOP_SKIP"));
    let ((n0, t0), (n1, t1)) = (loop_n[0], loop_n[loop_n.len() - 1]);
    let skipped = skips[skips.len() - 1].0 - skips[0].0;
    let expected = (t1 - t0) as f64 * 50.0 / 1000.0;
    assert!(
        expected >= 100.0,
        "{} ms between the first and last report",
        t1 - t0
    );
    let ran = (n1 - n0 + skipped) as f64;
    assert!(
        (ran - expected).abs() <= 0.02 * expected + 2.0,
        "{} cycles + {skipped} skipped in {} ms (50 Hz ± 2 % + 2)",
        n1 - n0,
        t1 - t0
    );
    d.stop().unwrap();
}

#[test]
fn tlog_parses_frame_by_frame() {
    let gs = GroundStation::bind().unwrap();
    let dir = temp_dir("tlog");
    let path = dir.join("run.tlog");
    let opts = Options {
        gcs: vec![format!("udpout:127.0.0.1:{}", gs.port().unwrap())],
        state_dir: dir.clone(),
        tlog: Some(path.clone()),
        ..Options::default()
    };
    let mut gs = gs;
    let d = Daemon::start(&opts);
    gs.connect().unwrap();
    d.stop().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let records = tlog::parse(&bytes).unwrap();
    assert!(records.len() > 50, "{} records", records.len());
    let mut stats = DecodeStats::default();
    let mut last = 0;
    let mut incoming = 0;
    for (ts, f) in &records {
        assert!(*ts >= last, "timestamps never go back");
        last = *ts;
        let frames = decode_datagram(f, &mut stats);
        assert_eq!(frames.len(), 1, "one good frame per record");
        incoming += usize::from(frames[0].header.system_id == 255);
    }
    assert_eq!(stats.dropped, 0);
    assert!(incoming > 5, "the ground station's frames are logged too");
}

#[test]
fn map_tiles_rebuild_the_daemons_map_cell_by_cell() {
    // Without sensors the daemon's live map is the chart's extent, every cell unknown; the
    // SITL test (sitl.rs) checks the mirrored cells against the harbour once the lidar has
    // filled them in.
    let (d, mut gs, _) = start("tiles");
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    // Faster than a radio for the test: 20 kB/s.
    assert_eq!(gs.param_set("MAP_TILE_BPS", 20_000.0).unwrap(), 20_000.0);
    let since = gs.log.len();
    assert_eq!(gs.request_message(53_001, 0.0).unwrap(), 0);
    let map = autopilot::world::bundled("harbour").unwrap();
    let g = map.grid.geometry();
    let (rows, cols) = (g.rows, g.cols);
    let n_tiles = rows.div_ceil(16) * cols.div_ceil(16);
    let (mirror, seen) = gs
        .mirror_tiles(since, n_tiles, Duration::from_secs(10))
        .unwrap();
    assert_eq!(seen, n_tiles, "every tile arrived");
    assert_eq!(mirror.size, (rows, cols));
    let known = mirror.cells.iter().filter(|&&c| c != 0).count();
    assert_eq!(known, 0, "no sensor ran, so no cell is known");
    d.stop().unwrap();
}

#[test]
fn udpin_answers_every_peer() {
    let probe = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let port = probe.local_addr().unwrap().port();
    drop(probe);
    let opts = Options {
        gcs: vec![format!("udpin:127.0.0.1:{port}")],
        state_dir: temp_dir("udpin"),
        ..Options::default()
    };
    let d = Daemon::start(&opts);
    let addr: std::net::SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
    let mut a = GroundStation::bind().unwrap();
    let mut b = GroundStation::bind().unwrap();
    a.set_vehicle(addr);
    b.set_vehicle(addr);
    let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        mavtype: MavType::MAV_TYPE_GCS,
        ..HEARTBEAT_DATA::default()
    });
    std::thread::sleep(Duration::from_millis(300));
    a.send(hb.clone()).unwrap();
    b.send(hb).unwrap();
    a.wait_heartbeat(Duration::from_secs(3)).unwrap();
    b.wait_heartbeat(Duration::from_secs(3)).unwrap();
    d.stop().unwrap();
}
