//! MAVLink 2 signing end to end: the daemon (in-process, its real shell and sockets) against a
//! ground station that signs and checks with the `mavlink` crate's own implementation, and an
//! unsigned (or wrongly keyed) second station on the same `udpin` endpoint.
#![allow(clippy::unwrap_used)]

use autopilot::gcs::signing::timestamp_from_unix_us;
use mav_dialect::saucer::*;
use mission::wire::{cmd, frame, ItemInt};
use saucer_tests::daemon::{temp_dir, Daemon, Options};
use saucer_tests::GroundStation;
use std::net::SocketAddr;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// The key of the test (any non-zero 32 bytes).
const KEY: [u8; 32] = [
    0x5a, 0x17, 0xc3, 0x08, 0x9e, 0x41, 0xd2, 0x6b, 0x33, 0xf0, 0x0d, 0x87, 0x29, 0xbe, 0x64, 0x1c,
    0x92, 0x4f, 0xe5, 0x7a, 0x01, 0xcc, 0x58, 0xb3, 0x6e, 0x2d, 0x99, 0x10, 0xa7, 0x45, 0xfb, 0x3e,
];

fn gcs_heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        mavtype: MavType::MAV_TYPE_GCS,
        ..HEARTBEAT_DATA::default()
    })
}

fn now_ts() -> u64 {
    let us = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_micros()).unwrap_or(u64::MAX));
    timestamp_from_unix_us(us)
}

fn heartbeats_in(gs: &mut GroundStation, window: Duration) -> usize {
    gs.drain().unwrap();
    let since = Instant::now();
    gs.pump(window);
    gs.count_since(0, since)
}

fn dock_margin(gs: &mut GroundStation) -> f32 {
    match gs.param_read("DOCK_MARGIN") {
        Ok(v) => v,
        Err(e) => {
            let ids: Vec<u32> = gs
                .log
                .iter()
                .rev()
                .take(40)
                .map(|r| r.frame.msg_id)
                .collect();
            panic!(
                "{e}: texts {:?} last ids {ids:?} sig {:?}",
                gs.texts(),
                gs.signature_counts
            )
        }
    }
}

fn one_waypoint() -> Vec<ItemInt> {
    vec![ItemInt {
        seq: 0,
        current: 1,
        frame: frame::LOCAL_NED,
        command: cmd::NAV_WAYPOINT,
        autocontinue: 1,
        x: 100_000, // 10 m north (LOCAL_NED items are m × 1e4)
        y: 100_000,
        mission_type: 0,
        ..ItemInt::default()
    }]
}

#[test]
fn with_a_key_only_signed_frames_are_obeyed_and_the_key_survives_a_restart() {
    let probe = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    let port = probe.local_addr().unwrap().port();
    drop(probe);
    let opts = Options {
        gcs: vec![format!("udpin:127.0.0.1:{port}")],
        state_dir: temp_dir("signing"),
        ..Options::default()
    };
    let d = Daemon::start(&opts);
    let addr: SocketAddr = format!("127.0.0.1:{port}").parse().unwrap();
    let mut a = GroundStation::bind().unwrap();
    let mut b = GroundStation::bind().unwrap();
    a.set_vehicle(addr);
    b.set_vehicle(addr);
    std::thread::sleep(Duration::from_millis(300));
    a.send(gcs_heartbeat()).unwrap();
    b.send(gcs_heartbeat()).unwrap();
    a.wait_heartbeat(Duration::from_secs(3)).unwrap();
    b.wait_heartbeat(Duration::from_secs(3)).unwrap();
    let tol = 1e-6; // m (f32 parameter values)
    assert!((a.param_set("DOCK_MARGIN", 0.12).unwrap() - 0.12).abs() < tol);

    // SETUP_SIGNING over the open link, then station a signs with the mavlink crate.
    a.send(MavMessage::SETUP_SIGNING(SETUP_SIGNING_DATA {
        initial_timestamp: now_ts(),
        target_system: a.target,
        target_component: 1,
        secret_key: KEY,
    }))
    .unwrap();
    a.expect("Signing: key set", Duration::from_secs(2), |f| {
        match &f.message {
            Some(MavMessage::STATUSTEXT(t))
                if t.text
                    .to_str()
                    .unwrap_or("")
                    .starts_with("Signing: key set") =>
            {
                Some(())
            }
            _ => None,
        }
    })
    .unwrap();
    a.set_signing(Some(KEY), 1);
    assert!((a.param_set("DOCK_MARGIN", 0.15).unwrap() - 0.15).abs() < tol);
    let replay = a.last_sent.clone();
    assert!((a.param_set("DOCK_MARGIN", 0.18).unwrap() - 0.18).abs() < tol);
    a.pump(Duration::from_millis(500));
    let (good, bad) = a.signature_counts;
    assert!(
        good >= 3 && bad == 0,
        "daemon frames checked by the mavlink crate: {good} good, {bad} bad"
    );

    // Unsigned, wrongly signed and replayed: refused (no echo, no ACK, no upload), value kept.
    // (b drains first: it heard a's echoes, telemetry is still open.)
    b.drain().unwrap();
    assert!(
        b.param_set("DOCK_MARGIN", 0.3).is_err(),
        "unsigned PARAM_SET obeyed"
    );
    assert!(
        b.command(400, [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).is_err(),
        "unsigned ARM answered"
    );
    assert!(
        b.upload(0, &one_waypoint()).is_err(),
        "unsigned mission upload accepted"
    );
    b.set_signing(Some([0x11; 32]), 2);
    b.drain().unwrap();
    assert!(
        b.param_set("DOCK_MARGIN", 0.3).is_err(),
        "wrongly signed PARAM_SET obeyed"
    );
    b.set_signing(None, 0);
    a.drain().unwrap();
    a.send_bytes(&replay).unwrap();
    assert!(
        (dock_margin(&mut a) - 0.18).abs() < tol,
        "the replayed 0.15 was applied"
    );
    assert!(
        a.download(0).unwrap().is_empty(),
        "the refused upload changed the mission"
    );
    assert!(
        b.texts().iter().any(|t| t.starts_with("Signing: refused")),
        "the refusals are reported in words: {:?}",
        b.texts()
    );

    // Telemetry to unsigned peers off: b hears nothing, a still does.
    a.drain().unwrap();
    assert!(a.param_set("SIGN_TLM_OPEN", 0.0).unwrap().abs() < tol);
    let window = Duration::from_millis(1500);
    assert_eq!(
        heartbeats_in(&mut b, window),
        0,
        "unsigned peer still gets telemetry"
    );
    assert!(
        heartbeats_in(&mut a, window) >= 1,
        "signed peer lost telemetry"
    );

    // Restart: the key, its file's permissions and the parameters are kept.
    d.stop().unwrap();
    let key_file = opts.state_dir.join("signing.json");
    let mode = std::os::unix::fs::PermissionsExt::mode(
        &std::fs::metadata(&key_file).unwrap().permissions(),
    );
    assert_eq!(mode & 0o777, 0o600, "signing.json must be owner-only");
    let d = Daemon::start(&opts);
    std::thread::sleep(Duration::from_millis(300));
    a.drain().unwrap();
    b.drain().unwrap();
    a.send(gcs_heartbeat()).unwrap();
    b.send(gcs_heartbeat()).unwrap();
    a.wait_heartbeat(Duration::from_secs(3)).unwrap();
    assert!(
        b.wait_heartbeat(Duration::from_millis(1500)).is_err(),
        "unsigned peer heard after restart"
    );
    assert!(
        b.param_set("DOCK_MARGIN", 0.4).is_err(),
        "unsigned PARAM_SET obeyed after restart"
    );
    assert!((dock_margin(&mut a) - 0.18).abs() < tol);
    d.stop().unwrap();
}
