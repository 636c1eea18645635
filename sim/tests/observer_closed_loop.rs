//! The observer in the closed loop (issue 4's acceptance): PD (eq. 5.4) on the observer's
//! estimate → fixed-mode allocation → simulated boat, pose measured at 20 Hz with 2 cm / 2°
//! seeded noise, the observer predicting with the thrust the simulated thrusters applied.
//! Task: from rest to a pose 2 m away with a 90° heading change, open water.
#![allow(clippy::unwrap_used)]

use autopilot::allocation::{allocator_for, Config, Limits, Mode, Previous};
use autopilot::control::{Gains, Pd};
use autopilot::frames::{wrap_pi, PoseNed};
use autopilot::observer::{Observer, ObserverParams};
use autopilot::pilot::PoseMeasurement;
use autopilot::vessel::VesselParams;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim::{Boat, World};
use std::f64::consts::FRAC_PI_2;

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[test]
fn observer_rms_error_with_noisy_pose_at_20_hz_and_the_boat_still_settles() {
    let (sigma_m, sigma_rad) = (0.02, 2f64.to_radians());
    let (world, _info) = World::bundled("open").unwrap();
    let vessel = VesselParams::default();
    let start = PoseNed::new(10.0, 10.0, 0.0);
    let goal = PoseNed::new(10.0 + 2f64.sqrt(), 10.0 + 2f64.sqrt(), FRAC_PI_2);
    let mut boat = Boat::new(world, vessel, start).unwrap();
    let config = Config {
        layout: vessel.layout,
        limits: Limits::from_vessel(&vessel.limits),
        ..Config::default()
    };
    let mut alloc = allocator_for(Mode::Fixed, config).unwrap();
    let pd = Pd::new(Gains::default());
    let params = ObserverParams {
        pose_sigma_m: sigma_m,
        heading_sigma_rad: sigma_rad,
        ..ObserverParams::default()
    };
    let mut obs = Observer::new(vessel, params).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut prev: Option<Previous> = None;
    let mut cmd = Default::default();
    let mut last_applied = boat.applied_force();
    let (mut e_pos, mut e_psi, mut raw_pos, mut n) = (0.0, 0.0, 0.0, 0.0);
    // 100 Hz physics; control every 2nd step (50 Hz), a pose measurement every 5th (20 Hz).
    for k in 0..6000u64 {
        let now = boat.time();
        let truth = boat.pose();
        if k % 2 == 0 {
            let applied = boat.applied_force();
            let tau_applied = autopilot::frames::ForceBody::new(
                0.5 * (applied.x_n + last_applied.x_n),
                0.5 * (applied.y_n + last_applied.y_n),
                0.5 * (applied.n_nm + last_applied.n_nm),
            );
            last_applied = applied;
            obs.predict(now, tau_applied).unwrap();
        }
        if k % 5 == 0 {
            let z = PoseNed::new(
                truth.x_m + sigma_m * gaussian(&mut rng),
                truth.y_m + sigma_m * gaussian(&mut rng),
                truth.psi_rad + sigma_rad * gaussian(&mut rng),
            );
            // A rare Gaussian tail beyond the 99.9 % gate is rejected and counted; fine.
            let _ = obs.update(PoseMeasurement::new(now, z));
            if k >= 200 {
                raw_pos += z.distance_m(truth).powi(2);
            }
        }
        if k % 2 == 0 {
            let Some(e) = obs.estimate() else {
                boat.step(&cmd);
                continue;
            };
            if k >= 200 {
                e_pos += e.pose.distance_m(truth).powi(2);
                e_psi += wrap_pi(e.pose.psi_rad - truth.psi_rad).powi(2);
                n += 1.0;
            }
            let tau = pd.tau(goal, e.pose, e.velocity);
            let out = alloc.allocate(tau, prev.as_ref());
            cmd = out.command;
            prev = Some(Previous {
                command: cmd,
                dt_s: 0.02,
            });
        }
        boat.step(&cmd);
    }
    let rms_m = (e_pos / n).sqrt();
    let rms_deg = (e_psi / n).sqrt().to_degrees();
    let raw_m = (raw_pos / (n / 2.5)).sqrt();
    let p = boat.pose();
    eprintln!(
        "observer RMS {:.1} mm / {:.2}° (raw measurements {:.1} mm); final error {:.1} mm / {:.2}°; {:?}",
        rms_m * 1e3,
        rms_deg,
        raw_m * 1e3,
        p.distance_m(goal) * 1e3,
        wrap_pi(p.psi_rad - goal.psi_rad).abs().to_degrees(),
        obs.counters()
    );
    // Issue 4: with 2 cm / 2° pose noise at 20 Hz the observer's RMS error is ≤ 2 cm / 1°
    // (from t = 2 s, the whole manoeuvre and the hold after it).
    assert!(rms_m <= 0.02, "{rms_m} m");
    assert!(rms_deg <= 1.0, "{rms_deg}°");
    // And the loop closed on the estimate still settles within 5 cm and 2°, no contact.
    assert!(p.distance_m(goal) <= 0.05, "{p:?}");
    assert!(
        wrap_pi(p.psi_rad - goal.psi_rad).abs().to_degrees() <= 2.0,
        "{p:?}"
    );
    assert_eq!(boat.contacts(), 0);
}
