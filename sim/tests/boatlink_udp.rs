//! The boat link over UDP (SITL): daemon ⇄ firmware in the loop, one frame per datagram,
//! 10 s of simulated time at 50 Hz, zero lost or corrupt frames.
#![allow(clippy::unwrap_used, missing_docs)]

use autopilot::actuation::ThrusterCommand;
use autopilot::boatlink::{
    BoatLink, Codec, Inbound, Link, LinkHealth, Received, UdpLink, WireScaling,
};
use autopilot::vessel::VesselParams;
use firmware::boat::Params;
use sim::boatlink::{Electrics, FirmwareInLoop};
use sim::ultrasonic::UltrasonicConfig;
use sim::{Boat, World};
use std::time::Duration;

#[test]
fn ten_seconds_over_udp() {
    let (world, info) = World::bundled("harbour").unwrap();
    let vessel = VesselParams::default();
    let boat = Boat::new(world, vessel, info.start).unwrap();
    let mut sim = FirmwareInLoop::new(
        boat,
        Params::default(),
        UltrasonicConfig::default(),
        Electrics::default(),
        3,
    )
    .unwrap();
    let any = "127.0.0.1:0".parse().unwrap();
    let mut sim_end = UdpLink::bind(any, None).unwrap();
    let daemon_end = UdpLink::bind(any, Some(sim_end.local_addr().unwrap())).unwrap();
    let codec = Codec::new(1, WireScaling::from_limits(&vessel.limits));
    let mut daemon = BoatLink::new(daemon_end, codec, LinkHealth::new(Duration::from_secs(3)));
    let mut buf = [0u8; 512];
    let mut sent_frames = 0u32;
    let mut statuses = 0;
    for k in 0..500u32 {
        let cmd = ThrusterCommand {
            thrust_n: [0.3, 0.3, 0.3],
            angle_body_rad: [0.0, 0.1 * f64::from(k % 5), 0.0],
        };
        daemon.send_command(&cmd, true).unwrap();
        let before = sim.firmware().counters().gate.applied;
        let deadline = std::time::Instant::now() + Duration::from_secs(2);
        while sim.firmware().counters().gate.applied == before {
            assert!(std::time::Instant::now() < deadline, "command {k} lost");
            if let Received::Datagram(n) =
                sim_end.recv(&mut buf, Duration::from_millis(50)).unwrap()
            {
                sim.receive(&buf[..n]);
            }
        }
        sim.run(0.02);
        let mut out = Vec::new();
        sim.transmit(&mut out);
        let mut i = 0;
        while i < out.len() {
            let n = 12 + usize::from(out[i + 1]);
            sim_end.send(&out[i..i + n]).unwrap();
            sent_frames += 1;
            i += n;
        }
        let deadline = std::time::Instant::now() + Duration::from_secs(2);
        while daemon.stats().codec.framer.frames < sent_frames {
            assert!(
                std::time::Instant::now() < deadline,
                "daemon missing frames at tick {k}"
            );
            for m in daemon.poll(sim.time(), Duration::from_millis(20)).unwrap() {
                statuses += u32::from(matches!(m, Inbound::Status(_)));
            }
        }
    }
    let s = daemon.stats().codec;
    assert_eq!(s.framer.frames, sent_frames);
    assert_eq!((s.framer.bad_crc, s.framer.truncated, s.lost), (0, 0, 0));
    assert_eq!(sim.firmware().counters().gate.applied, 500);
    assert_eq!(sim.firmware().receiver().lost_frames(), 0);
    assert_eq!(statuses, 100, "10 Hz for 10 s");
}
