//! Control-loop overruns end to end (issue 9): the in-process daemon with
//! `--inject-cycle-delay 25:100` (every 25th control cycle sleeps 100 ms, twice a second), a
//! test ground station feeding it a pose and a guided go-to, and a UDP socket in the firmware's
//! place that records every BOAT_THRUSTER_COMMAND. Checked: the overruns are counted
//! (NAMED_VALUE_INT LOOP_OVER / LOOP_SKIP, SYS_STATUS errors_count1), said in words
//! (STATUSTEXT "Control: ..."), and the output is the defined safe one: a cycle that overran
//! sends neutral (zero thrust, angles kept), never its late command, and thrust comes back at
//! the allocator's rate limit, not in a burst.
#![allow(clippy::unwrap_used, missing_docs)]

use autopilot::boatlink::WireScaling;
use autopilot::gcs::frame::{decode_datagram, DecodeStats};
use autopilot::pilot::{PilotConfig, MAX_RATE_DT_S};
use autopilot::vessel::VesselParams;
use mav_dialect::saucer::*;
use saucer_tests::daemon::{temp_dir, Daemon, Options};
use saucer_tests::GroundStation;
use std::net::UdpSocket;
use std::time::{Duration, Instant};

/// One command the "firmware" received.
struct Received {
    at: Instant,
    armed: bool,
    thrust_n: [f64; 3],
}

/// Keeps the pose coming (10 Hz) for `d`.
fn feed_pose(gs: &mut GroundStation, d: Duration) {
    let end = Instant::now() + d;
    while Instant::now() < end {
        gs.send_pose(8.0, 10.0, 0.0).unwrap();
        gs.pump(Duration::from_millis(100));
    }
}

fn last_int(gs: &GroundStation, name: &str) -> Option<i32> {
    gs.log.iter().rev().find_map(|r| match &r.frame.message {
        Some(MavMessage::NAMED_VALUE_INT(v)) if v.name.to_str().unwrap_or("") == name => {
            Some(v.value)
        }
        _ => None,
    })
}

#[test]
fn overrunning_cycles_are_counted_reported_and_send_neutral() {
    let boat = UdpSocket::bind(("127.0.0.1", 0)).unwrap();
    boat.set_read_timeout(Some(Duration::from_millis(20)))
        .unwrap();
    let gs_ = GroundStation::bind().unwrap();
    let d = Daemon::start(&Options {
        gcs: vec![format!("udpout:127.0.0.1:{}", gs_.port().unwrap())],
        state_dir: temp_dir("overrun"),
        boat: Some(format!("udpout:{}", boat.local_addr().unwrap())),
        inject_cycle_delay: Some("25:100".to_owned()),
        ..Options::default()
    });
    let mut gs = gs_;
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    // No ground-station heartbeats here: the failsafe does not watch.
    feed_pose(&mut gs, Duration::from_millis(300));
    gs.arm_when_ready(Duration::from_secs(5)).unwrap();
    // A guided go-to 4 m north (DO_REPOSITION, LOCAL_NED m × 1e4); the pose stays put, so the
    // pilot keeps driving.
    let r = gs
        .command_int(192, 1, [-1.0, 0.0, 0.0, f32::NAN], [120_000, 100_000], 0.0)
        .unwrap();
    assert_eq!(r, 0, "{:?}", gs.texts());
    // The firmware side, on a thread of its own (arrival times to the millisecond): every
    // command for 5 s, while the pose keeps coming.
    let recorder = std::thread::spawn(move || {
        let scaling = WireScaling::from_limits(&VesselParams::default().limits);
        let mut got = Vec::new();
        let end = Instant::now() + Duration::from_secs(5);
        let mut buf = [0u8; 512];
        let mut stats = DecodeStats::default();
        // What queued up before is not timed: drop it.
        boat.set_nonblocking(true).unwrap();
        while boat.recv(&mut buf).is_ok() {}
        boat.set_nonblocking(false).unwrap();
        while Instant::now() < end {
            let Ok(n) = boat.recv(&mut buf) else { continue };
            let at = Instant::now();
            for f in decode_datagram(&buf[..n], &mut stats) {
                if let Some(MavMessage::BOAT_THRUSTER_COMMAND(c)) = f.message {
                    got.push(Received {
                        at,
                        armed: c.armed != 0,
                        thrust_n: scaling.from_wire(c.thrust, c.angle).thrust_n,
                    });
                }
            }
        }
        got
    });
    feed_pose(&mut gs, Duration::from_secs(5));
    let got = recorder.join().unwrap();
    feed_pose(&mut gs, Duration::from_millis(1500));
    let neutral = |c: &Received| c.thrust_n.iter().all(|f| f.abs() < 1e-6);
    let armed: Vec<&Received> = got.iter().filter(|c| c.armed).collect();
    assert!(armed.len() > 150, "{} armed commands in 5 s", armed.len());
    // A stall: a command ≥ 60 ms after the one before (the cycles are 20 ms apart).
    let gap = |i: usize| armed[i].at.duration_since(armed[i - 1].at);
    let stalls: Vec<usize> = (1..armed.len())
        .filter(|&i| gap(i) >= Duration::from_millis(60))
        .collect();
    let neutrals = armed.iter().filter(|c| neutral(c)).count();
    eprintln!(
        "{} armed commands, {} stalls, {neutrals} neutral",
        armed.len(),
        stalls.len()
    );
    // Twice a second for 5 s: 10 stalls, ±2 for where the window cut.
    assert!(
        (8..=12).contains(&stalls.len()),
        "{} stalls of ≥ 60 ms in 5 s (10 ± 2)",
        stalls.len()
    );
    for &i in &stalls {
        assert!(
            neutral(armed[i]),
            "the command of the cycle that overran ({:?} after the last) is not neutral: {:?} N",
            gap(i),
            armed[i].thrust_n
        );
    }
    // Every overran cycle sent neutral: the stalled one and the one started late behind it.
    assert!(
        neutrals >= 2 * stalls.len(),
        "{neutrals} neutral commands for {} stalls (2 overrun cycles each)",
        stalls.len()
    );
    // The others drive the boat (a busy machine may overrun now and then: ≥ 80 % driven).
    assert!(
        (armed.len() - neutrals) as f64 >= 0.8 * (armed.len() - 2 * stalls.len()) as f64,
        "{neutrals} of {} commands neutral",
        armed.len()
    );
    // No burst: the first command after neutral changes each thrust by at most the rate
    // limit over two periods (MAX_RATE_DT_S), ±1 mN for the wire's rounding.
    let cfg = PilotConfig::new(
        autopilot::world::GridGeometry::new(10, 10, 0.1, [0.0, 0.0]),
        VesselParams::default(),
        autopilot::allocation::Mode::Fixed,
        Vec::new(),
    );
    let step_n = cfg.allocation.limits.thrust_rate_n_per_s * MAX_RATE_DT_S + 1e-3;
    let mut ramps = 0;
    for w in armed.windows(2) {
        if neutral(w[0]) && !neutral(w[1]) {
            ramps += 1;
            let jump = w[1].thrust_n.iter().fold(0f64, |m, f| m.max(f.abs()));
            assert!(
                jump <= step_n,
                "thrust jumped {jump:.3} N from neutral (rate limit {step_n:.3} N per cycle)"
            );
        }
    }
    assert!(ramps >= stalls.len() - 1, "{ramps} ramps after neutral");
    // Counted and reported.
    let over = last_int(&gs, "LOOP_OVER").unwrap();
    let skip = last_int(&gs, "LOOP_SKIP").unwrap();
    eprintln!("LOOP_OVER {over}, LOOP_SKIP {skip}");
    assert!(
        over as usize >= 2 * stalls.len(),
        "LOOP_OVER {over} for {} stalls",
        stalls.len()
    );
    assert!(skip > 0, "LOOP_SKIP {skip}: a 100 ms stall skips ticks");
    let errors1 = gs.log.iter().rev().find_map(|r| match &r.frame.message {
        Some(MavMessage::SYS_STATUS(s)) => Some(s.errors_count1),
        _ => None,
    });
    assert!(errors1.unwrap() > 0, "SYS_STATUS errors_count1 {errors1:?}");
    let texts = gs.lines();
    assert!(
        texts.iter().any(|t| t.starts_with("Control: ")
            && t.contains(" over 20 ms")
            && t.ends_with("those cycles sent neutral thrust")),
        "{texts:?}"
    );
    d.stop().unwrap();
}
