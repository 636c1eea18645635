//! The daemon's RPLidar driver against the emulated RPLidar over a pseudo-terminal: the
//! revolutions it assembles are exactly the lidar model's scans; a silent or garbled device
//! gives a clear error quickly.
#![allow(clippy::unwrap_used, missing_docs)]

use autopilot::lidar::{Device, DeviceError, HealthStatus, LidarMount};
use autopilot::time::Instant;
use rand::SeedableRng;
use sim::boatlink::PtyPort;
use sim::lidar::{self, LidarConfig};
use sim::lidar_emu::{nodes_of, Emulator};
use sim::World;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

fn temp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("boatlink-lidar-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join("lidar")
}

#[test]
fn driver_reads_the_emulated_device_exactly() {
    let (world, info) = World::bundled("harbour").unwrap();
    let cfg = LidarConfig::default().ideal();
    let truth = lidar::scan(
        &world,
        info.start,
        &cfg,
        Instant::ZERO,
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(1),
    );
    let path = temp("exact");
    let mut port = PtyPort::open(&path).unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let stop2 = stop.clone();
    let scan_for_thread = truth.clone();
    // The device, paced by the wall clock like the real one (2 kHz).
    let device = std::thread::spawn(move || {
        let mut emu = Emulator::new(cfg.sample_rate_hz);
        let t0 = std::time::Instant::now();
        let mut buf = [0u8; 256];
        let mut out = Vec::new();
        let mut source = |_t: Instant| scan_for_thread.clone();
        while !stop2.load(Ordering::Relaxed) {
            let now = Instant::from_micros(t0.elapsed().as_micros() as u64);
            let n = port.read(&mut buf, Duration::from_millis(1)).unwrap();
            emu.receive(&buf[..n], now);
            emu.poll(now, &mut source);
            out.clear();
            emu.transmit(&mut out);
            port.write_all(&out).unwrap();
        }
        emu.stats()
    });

    let mut dev = Device::open(path.to_str().unwrap(), 115_200).unwrap();
    let t = Duration::from_secs(2);
    dev.stop().unwrap();
    let info = dev.info(t).unwrap();
    assert_eq!(
        (info.model, info.firmware_major, info.firmware_minor),
        (0x18, 1, 29)
    );
    assert_eq!(dev.health(t).unwrap().status, HealthStatus::Good);
    dev.start_scan(t).unwrap();
    let want = nodes_of(&truth);
    for _ in 0..3 {
        let rev = dev.next_revolution(t).unwrap();
        assert_eq!(
            rev.nodes, want,
            "a revolution differs from the model's scan"
        );
        // And as a Scan: every beam within quantisation (1/64° and 0.25 mm) of the model's.
        let scan = rev.to_scan(&LidarMount::default());
        assert_eq!(scan.beams.len(), truth.beams.len());
        let mut sorted = truth.beams.clone();
        sorted.sort_by(|a, b| {
            a.angle_body_rad
                .rem_euclid(std::f64::consts::TAU)
                .total_cmp(&b.angle_body_rad.rem_euclid(std::f64::consts::TAU))
        });
        for (got, exp) in scan.beams.iter().zip(&sorted) {
            let da =
                (got.angle_body_rad - exp.angle_body_rad.rem_euclid(std::f64::consts::TAU)).abs();
            assert!(
                da < 0.5f64.to_radians() / 64.0 + 1e-9,
                "angle off by {da} rad"
            );
            match (got.range_m, exp.range_m) {
                (Some(g), Some(e)) => assert!((g - e).abs() <= 0.000_125 + 1e-9, "{g} vs {e}"),
                (None, None) => {}
                (None, Some(e)) => assert!(!(0.15..=6.0).contains(&e), "return at {e} m lost"),
                (Some(g), None) => panic!("return at {g} m from nowhere"),
            }
        }
    }
    assert_eq!(dev.stats().bad_nodes, 0);
    dev.stop().unwrap();
    stop.store(true, Ordering::Relaxed);
    let stats = device.join().unwrap();
    assert!(stats.revolutions >= 4);
}

#[test]
fn silent_and_garbled_devices_fail_fast() {
    let path = temp("silent");
    let mut port = PtyPort::open(&path).unwrap();
    let t = Duration::from_millis(300);
    let started = std::time::Instant::now();
    let mut dev = Device::open(path.to_str().unwrap(), 115_200).unwrap();
    dev.stop().unwrap();
    let err = dev.info(t).unwrap_err();
    assert!(matches!(err, DeviceError::Silent { .. }), "{err}");
    // Garbled: the "device" answers every request with noise.
    port.write_all(&[0x55; 400]).unwrap();
    let err = dev.info(t).unwrap_err();
    assert!(
        matches!(err, DeviceError::Garbled { bytes: 400, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("garbage"));
    assert!(
        started.elapsed() < Duration::from_secs(3),
        "took {:?}",
        started.elapsed()
    );
}
