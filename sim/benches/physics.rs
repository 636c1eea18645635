//! `cargo bench -p sim`: physics and lidar speed, each beside a baseline measured in the same run.
//!
//! 1. Hull + thruster steps per second (RK4 of the 3-DOF model and the thruster dynamics), as
//!    a multiple of real time at 100 Hz (goal ≥ 2000×); also with collision checks on the
//!    harbour (the full `Boat::step`).
//! 2. One 360-beam lidar revolution on the 256 × 256 harbour with exact grid traversal
//!    (Amanatides–Woo) beside a naive fixed-step ray marcher (step 1 cm = resolution / 10)
//!    on the same beams (goal ≤ 50 µs and ≥ 10× faster).

use autopilot::actuation::ThrusterCommand;
use autopilot::frames::PoseNed;
use autopilot::time::Instant as SimInstant;
use autopilot::vessel::VesselParams;
use autopilot::world::Terrain;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::boat::BoatState;
use sim::lidar::{self, LidarConfig};
use sim::{hull, thrusters, Boat, World};
use std::hint::black_box;
use std::time::Instant;

/// On-CPU time of this thread [s] (Linux `/proc/thread-self/schedstat`, first field in ns),
/// `None` elsewhere. The benchmark machine is shared, so wall-clock time includes waiting for
/// a core; CPU time does not.
fn thread_cpu_s() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Seconds per call of `f`: (median wall-clock, median CPU time if known), from batches of
/// about 10 ms run for about `budget_s`.
fn time_per_call(budget_s: f64, mut f: impl FnMut()) -> (f64, Option<f64>) {
    let mut batch = 1u64;
    loop {
        let t = Instant::now();
        for _ in 0..batch {
            f();
        }
        if t.elapsed().as_secs_f64() > 0.01 || batch > 1 << 30 {
            break;
        }
        batch *= 2;
    }
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < budget_s || wall.len() < 5 {
        let c0 = thread_cpu_s();
        let t = Instant::now();
        for _ in 0..batch {
            f();
        }
        wall.push(t.elapsed().as_secs_f64() / batch as f64);
        if let (Some(c0), Some(c1)) = (c0, thread_cpu_s()) {
            cpu.push((c1 - c0) / batch as f64);
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let cpu = (cpu.len() == wall.len()).then(|| median(&mut cpu));
    (median(&mut wall), cpu)
}

/// CPU time when known, else wall-clock, and a note saying which.
fn best((wall, cpu): (f64, Option<f64>)) -> (f64, String) {
    match cpu {
        Some(c) => (c, format!("CPU time; wall-clock {:.1} us", wall * 1e6)),
        None => (wall, "wall-clock".to_owned()),
    }
}

fn command(k: u64) -> ThrusterCommand {
    let s = (k as f64 * 0.013).sin();
    ThrusterCommand {
        thrust_n: [0.3 * s, 0.8, 0.7 + 0.2 * s],
        angle_body_rad: [1.57, -0.4 * s, 0.3],
    }
}

fn main() -> anyhow::Result<()> {
    let vessel = VesselParams::default();
    let dt = 1.0 / hull::DEFAULT_RATE_HZ;

    // 1a. Hull + thrusters only.
    let mut state = BoatState::default();
    let mut k = 0u64;
    let per_step = time_per_call(1.0, || {
        k += 1;
        let thr = thrusters::step(&vessel.limits, state.thrusters, &command(k), dt);
        let tau = vessel.layout.force_of(&thr);
        state.hull = hull::step(&vessel, state.hull, tau, dt);
        state.thrusters = thr;
        black_box(&state);
    });
    let (per_step, note) = best(per_step);
    println!(
        "hull+thrusters: {:.0} steps/s = {:.0}x real time at 100 Hz (goal >= 2000x) [{note}]",
        1.0 / per_step,
        dt / per_step
    );

    // 1b. Full boat step with collisions, circling in the harbour's open water.
    let (world, info) = World::bundled("harbour")?;
    let mut boat = Boat::new(world.clone(), vessel, info.start)?;
    let turn = ThrusterCommand {
        thrust_n: [0.4, 0.6, 0.6],
        angle_body_rad: [1.57, 0.0, 0.0],
    };
    let per_boat = time_per_call(1.0, || {
        black_box(boat.step(&turn));
    });
    let (per_boat, note) = best(per_boat);
    println!(
        "boat step (hull+thrusters+collision, harbour): {:.0} steps/s = {:.0}x real time \
         ({} contacts) [{note}]",
        1.0 / per_boat,
        dt / per_boat,
        boat.contacts()
    );

    // 2. Lidar revolution: exact traversal vs naive marcher, same 360 beams, several poses.
    let cfg = LidarConfig {
        rotation_hz: 2000.0 / 360.0,
        ..LidarConfig::default()
    }
    .ideal();
    assert_eq!(cfg.beams_per_revolution(), 360);
    let mut poses = vec![info.start];
    poses.extend(info.berths.iter().map(|b| b.pose));
    poses.push(PoseNed::new(12.0, 20.0, 0.7));
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut i = 0usize;
    let exact = time_per_call(1.0, || {
        i += 1;
        let pose = poses[i % poses.len()];
        black_box(lidar::scan(&world, pose, &cfg, SimInstant::ZERO, &mut rng));
    });
    let step_m = 0.01;
    let rev = |pose: PoseNed, ray: &dyn Fn(f64, f64, f64) -> Option<f64>| -> Vec<Option<f64>> {
        (0..360)
            .map(|b| {
                ray(
                    pose.x_m,
                    pose.y_m,
                    pose.psi_rad + b as f64 * std::f64::consts::TAU / 360.0,
                )
            })
            .collect()
    };
    let max = cfg.range_max_m;
    let march = |x, y, b| world.march_ray(x, y, b, max, step_m, Terrain::seen_by_lidar);
    let plain = |x, y, b| world.cast_ray(x, y, b, max, Terrain::seen_by_lidar);
    let march_rev = |pose: PoseNed| rev(pose, &march);
    let mut j = 0usize;
    let marched = time_per_call(1.0, || {
        j += 1;
        black_box(march_rev(poses[j % poses.len()]));
    });
    let plain_rev = time_per_call(1.0, || {
        j += 1;
        black_box(rev(poses[j % poses.len()], &plain));
    });
    // Same answers (within one marcher step) so the comparison is fair.
    let mut worst = 0.0f64;
    for &pose in &poses {
        let s = lidar::scan(&world, pose, &cfg, SimInstant::ZERO, &mut rng);
        for (b, m) in s.beams.iter().zip(march_rev(pose)) {
            if let (Some(a), Some(m)) = (b.range_m, m) {
                worst = worst.max((a - m).abs());
            }
        }
    }
    let (exact, note) = best(exact);
    let (marched, _) = best(marched);
    let (plain_rev, _) = best(plain_rev);
    println!(
        "lidar revolution (360 beams, 256x256 harbour, 0.15-6 m): exact traversal with \
         distance-field jumps {:.1} us [{note}]; naive 1 cm marcher {:.1} us; ratio {:.1}x \
         (goal <= 50 us and >= 10x); plain Amanatides-Woo without jumps {:.1} us; max \
         disagreement with the marcher {:.4} m (its step)",
        exact * 1e6,
        marched * 1e6,
        marched / exact,
        plain_rev * 1e6,
        worst
    );
    Ok(())
}
