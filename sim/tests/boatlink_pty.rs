//! End to end over pseudo-terminals: the daemon's boat link (serial, reconnecting) ⇄ the
//! firmware running in the simulator, lock-stepped so 60 s of simulated time take a few
//! seconds. Zero lost or corrupt frames either way; unplugging the pty (closing the pair)
//! makes the daemon reconnect once it is back, and the firmware is neutral in between.
#![allow(clippy::unwrap_used, missing_docs)]

use autopilot::actuation::ThrusterCommand;
use autopilot::boatlink::{
    BoatLink, Codec, Inbound, Link, LinkHealth, LinkState, SerialLink, WireScaling,
};
use autopilot::vessel::VesselParams;
use firmware::boat::Params;
use firmware::command::WatchdogState;
use sim::boatlink::{Electrics, FirmwareInLoop, PtyPort};
use sim::ultrasonic::UltrasonicConfig;
use sim::{Boat, World};
use std::time::Duration;

const TICK_S: f64 = 0.02; // 50 Hz commands
const TICKS: u32 = 3000; // 60 s
const UNPLUG_AT: u32 = 1000; // 20 s
const UNPLUG_TICKS: u32 = 200; // 4 s: longer than the 3 s heartbeat timeout

fn command(k: u32) -> ThrusterCommand {
    let t = f64::from(k) * TICK_S;
    ThrusterCommand {
        thrust_n: [0.5 + 0.3 * (0.5 * t).sin(), 0.8, -0.4],
        angle_body_rad: [0.2 * (0.3 * t).cos(), 0.1, -0.1],
    }
}

#[test]
fn sixty_seconds_over_a_pty_with_an_unplug() {
    let (world, info) = World::bundled("harbour").unwrap();
    let vessel = VesselParams::default();
    let boat = Boat::new(world, vessel, info.start).unwrap();
    let mut sim = FirmwareInLoop::new(
        boat,
        Params::default(),
        UltrasonicConfig::default().ideal(),
        Electrics::default(),
        7,
    )
    .unwrap();

    let dir = std::env::temp_dir().join(format!("boatlink-e2e-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut port = PtyPort::open(&dir.join("boat")).unwrap();
    eprintln!(
        "boat link on {} -> {}",
        port.link_path().display(),
        port.slave_name()
    );

    let codec = Codec::new(1, WireScaling::from_limits(&vessel.limits));
    let serial = SerialLink::new(port.link_path().to_str().unwrap(), 115_200, Duration::ZERO);
    let mut daemon = BoatLink::new(serial, codec, LinkHealth::new(Duration::from_secs(3)));

    let mut sent = 0u32; // commands the daemon wrote successfully
    let mut expected_frames = 0u32; // firmware frames written while the daemon was connected
    let mut statuses = 0u32;
    let mut last_seq = 0u16;
    let mut last_sent_seq = 0u16;
    let mut last_applied_s = 0.0;
    let mut neutral_checks = 0u32;
    let mut saw_lost = false;
    let mut buf = [0u8; 4096];

    for k in 0..TICKS {
        if k == UNPLUG_AT {
            port.unplug();
        }
        if k == UNPLUG_AT + UNPLUG_TICKS {
            port.replug().unwrap();
        }
        let now = sim.time();
        let before = sim.firmware().counters().gate.applied;
        if let Ok(seq) = daemon.send_command(&command(k), true) {
            sent += 1;
            last_sent_seq = seq;
            // The firmware's serial port: read until the command is in (lock-step).
            let deadline = std::time::Instant::now() + Duration::from_secs(2);
            while sim.firmware().counters().gate.applied == before {
                assert!(
                    std::time::Instant::now() < deadline,
                    "command {k} never arrived"
                );
                let n = port.read(&mut buf, Duration::from_millis(50)).unwrap();
                sim.receive(&buf[..n]);
            }
            last_applied_s = now.as_secs_f64();
        }
        sim.run(TICK_S);
        let unplugged = (UNPLUG_AT..UNPLUG_AT + UNPLUG_TICKS).contains(&k);
        if unplugged && sim.time().as_secs_f64() > last_applied_s + 0.5 + TICK_S {
            assert_eq!(
                sim.esc_pulses_us(),
                [1500; 3],
                "not neutral at {} s",
                sim.time().as_secs_f64()
            );
            assert_eq!(sim.firmware().watchdog(), WatchdogState::Tripped);
            neutral_checks += 1;
        }
        let mut out = Vec::new();
        sim.transmit(&mut out);
        if port.is_plugged() && daemon.link().is_connected() {
            port.write_all(&out).unwrap();
            expected_frames += frames_in(&out);
        }
        // The daemon reads until everything written has been framed.
        let deadline = std::time::Instant::now() + Duration::from_secs(2);
        loop {
            let framed = daemon.stats().codec.framer.frames;
            if framed >= expected_frames {
                break;
            }
            assert!(
                std::time::Instant::now() < deadline,
                "daemon missing frames at tick {k}"
            );
            if let Ok(msgs) = daemon.poll(sim.time(), Duration::from_millis(20)) {
                for m in msgs {
                    if let Inbound::Status(s) = m {
                        statuses += 1;
                        last_seq = s.last_seq;
                    }
                }
            }
        }
        if let LinkState::Lost { .. } = daemon.state(sim.time()) {
            saw_lost = true;
        }
    }

    // One more status period so the last BOAT_STATUS covers the last command (10 Hz).
    sim.run(0.1);
    let mut out = Vec::new();
    sim.transmit(&mut out);
    port.write_all(&out).unwrap();
    expected_frames += frames_in(&out);
    let deadline = std::time::Instant::now() + Duration::from_secs(2);
    while daemon.stats().codec.framer.frames < expected_frames {
        assert!(
            std::time::Instant::now() < deadline,
            "daemon missing the final frames"
        );
        for m in daemon
            .poll(sim.time(), Duration::from_millis(20))
            .unwrap_or_default()
        {
            if let Inbound::Status(st) = m {
                statuses += 1;
                last_seq = st.last_seq;
            }
        }
    }

    let s = daemon.stats();
    eprintln!("daemon: {s:?}");
    eprintln!("firmware: {:?}", sim.firmware().counters());
    // Zero corrupt or lost frames, both directions.
    assert_eq!(s.codec.framer.frames, expected_frames);
    assert_eq!(s.codec.framer.bad_crc, 0);
    assert_eq!(s.codec.framer.garbage_bytes, 0);
    assert_eq!(s.codec.lost, 0);
    let fw = sim.firmware();
    assert_eq!(
        fw.counters().gate.applied,
        sent,
        "every command sent was applied"
    );
    assert_eq!(fw.receiver().lost_frames(), 0);
    assert_eq!(fw.receiver().rx_errors(), 0);
    assert_eq!(fw.counters().tx_dropped, 0);
    // Commands went out at 50 Hz except while unplugged (one failed send notices it).
    assert!(sent >= TICKS - UNPLUG_TICKS - 1, "sent {sent}");
    assert_eq!(s.codec.commands, sent);
    assert_eq!(last_seq, last_sent_seq, "BOAT_STATUS acks the last command");
    // 10 Hz status for the plugged time (±1 for the edges).
    let plugged_s = f64::from(TICKS - UNPLUG_TICKS) * TICK_S + 0.1;
    assert!(
        (f64::from(statuses) - plugged_s * 10.0).abs() <= 2.0,
        "{statuses} statuses"
    );
    // The unplug was seen: reconnect, neutral thrust, and a lost link for the failsafes.
    assert_eq!(s.connections, 2);
    assert!(s.disconnects >= 1);
    assert!(
        neutral_checks >= UNPLUG_TICKS - 30,
        "{neutral_checks} neutral checks"
    );
    assert!(saw_lost, "the heartbeat timeout never fired");
    assert_eq!(daemon.state(sim.time()), LinkState::Healthy);
    assert_eq!(fw.watchdog(), WatchdogState::Active);
    assert_ne!(sim.esc_pulses_us(), [1500; 3]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Number of MAVLink 2 frames in a byte string the firmware produced (whole frames only).
fn frames_in(bytes: &[u8]) -> u32 {
    let mut n = 0;
    let mut i = 0;
    while i + 2 < bytes.len() {
        assert_eq!(bytes[i], 0xFD, "firmware output not frame-aligned");
        i += 12 + usize::from(bytes[i + 1]);
        n += 1;
    }
    assert_eq!(i, bytes.len());
    n
}
