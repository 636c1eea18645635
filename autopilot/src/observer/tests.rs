//! Observer tests against an independent truth: the vessel model integrated finely, with an
//! optional constant current (relative-velocity form), measured with seeded noise.

use super::*;
use crate::frames::{rotation_body_to_ned, wrap_pi};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Control period of the tests [µs] (50 Hz).
const CYCLE_US: u64 = 20_000;

/// The true boat: η (NED), ν_r (body velocity relative to the water), current V_c (NED).
struct Truth {
    vessel: VesselParams,
    eta: Vector3<f64>,
    nu_r: VelocityBody,
    current: (f64, f64),
}

impl Truth {
    fn new(pose: PoseNed, current: (f64, f64)) -> Self {
        Self {
            vessel: VesselParams::default(),
            eta: pose.to_vector(),
            nu_r: VelocityBody::default(),
            current,
        }
    }

    /// Explicit Euler in 1 ms steps over `dt_s`: η̇ = R ν_r + V_c, M ν̇_r + C ν_r + D ν_r = τ.
    fn step(&mut self, tau: ForceBody, dt_s: f64) {
        let n = (dt_s / 1e-3).round() as u32;
        for _ in 0..n {
            let d = rotation_body_to_ned(self.eta[2]) * self.nu_r.to_vector()
                + Vector3::new(self.current.0, self.current.1, 0.0);
            let a = self.vessel.nu_dot(self.nu_r, tau).to_vector();
            self.eta += d * 1e-3;
            self.nu_r = VelocityBody::from_vector(&(self.nu_r.to_vector() + a * 1e-3));
        }
    }

    fn pose(&self) -> PoseNed {
        PoseNed::from_vector(&self.eta)
    }

    /// Velocity over ground in the body frame.
    fn velocity(&self) -> VelocityBody {
        let c = rotation_body_to_ned(self.eta[2]).transpose()
            * Vector3::new(self.current.0, self.current.1, 0.0);
        VelocityBody::from_vector(&(self.nu_r.to_vector() + c))
    }
}

fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn noisy(truth: PoseNed, rng: &mut ChaCha8Rng, sigma_m: f64, sigma_rad: f64) -> PoseNed {
    PoseNed::new(
        truth.x_m + sigma_m * gaussian(rng),
        truth.y_m + sigma_m * gaussian(rng),
        truth.psi_rad + sigma_rad * gaussian(rng),
    )
}

fn observer(sigma_m: f64, sigma_rad: f64) -> Observer {
    let params = ObserverParams {
        pose_sigma_m: sigma_m,
        heading_sigma_rad: sigma_rad,
        ..ObserverParams::default()
    };
    Observer::new(VesselParams::default(), params).unwrap()
}

fn at(cycle: u64) -> Instant {
    Instant::from_micros(cycle * CYCLE_US)
}

/// Errors of an estimate against the truth: position [m], heading [rad], speed [m/s].
fn errors(e: &Estimate, t: &Truth) -> (f64, f64, f64) {
    let v = t.velocity();
    (
        e.pose.distance_m(t.pose()),
        wrap_pi(e.pose.psi_rad - t.pose().psi_rad),
        (e.velocity.u_mps - v.u_mps).hypot(e.velocity.v_mps - v.v_mps),
    )
}

#[test]
fn converges_on_a_noisy_straight_run() {
    // Full surge from rest at ψ = 30°, pose at 20 Hz with 2 cm / 2° noise (issue 4's figures).
    let (sm, sr) = (0.02, 2f64.to_radians());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut truth = Truth::new(PoseNed::new(3.0, -2.0, 30f64.to_radians()), (0.0, 0.0));
    let mut obs = observer(sm, sr);
    let tau = ForceBody::new(1.0, 0.0, 0.0);
    let (mut e_pos, mut e_psi, mut e_vel, mut n) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..2000u64 {
        obs.predict(at(k), tau).unwrap();
        if k % 5 == 0 {
            let z = noisy(truth.pose(), &mut rng, sm, sr);
            // Gaussian noise at the modelled σ: at most a rare gate rejection is expected.
            let _ = obs.update(PoseMeasurement::new(at(k), z));
        }
        if k >= 500 {
            let (p, h, v) = errors(&obs.estimate().unwrap(), &truth);
            e_pos += p * p;
            e_psi += h * h;
            e_vel += v * v;
            n += 1.0;
        }
        truth.step(tau, 0.02);
    }
    let (rp, rh, rv) = ((e_pos / n).sqrt(), (e_psi / n).sqrt(), (e_vel / n).sqrt());
    eprintln!(
        "RMS after 10 s: {:.1} mm, {:.3}°, {:.1} mm/s",
        rp * 1e3,
        rh.to_degrees(),
        rv * 1e3
    );
    // Issue 4: RMS ≤ 2 cm / 1° with 2 cm / 2° noise; velocity within 1 cm/s RMS.
    assert!(rp <= 0.02, "position RMS {rp} m");
    assert!(rh.to_degrees() <= 1.0, "heading RMS {}°", rh.to_degrees());
    assert!(rv <= 0.01, "velocity RMS {rv} m/s");
    // The boat really moved (about 0.26 m/s for 40 s) and no good measurement was lost to
    // more than the gate's 0.1 % (400 measurements: at most 2).
    assert!(truth.pose().distance_m(PoseNed::new(3.0, -2.0, 0.0)) > 8.0);
    assert!(obs.counters().gated <= 2, "{:?}", obs.counters());
}

/// A steady run at 20 Hz with 1 cm / 0.5° noise, returning observer, truth, rng and cycle.
fn steady_run(seconds: f64) -> (Observer, Truth, ChaCha8Rng, u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut truth = Truth::new(PoseNed::new(0.0, 0.0, 0.0), (0.0, 0.0));
    let mut obs = observer(0.01, 0.5f64.to_radians());
    let tau = ForceBody::new(0.5, 0.1, 0.0);
    let cycles = (seconds / 0.02).round() as u64;
    for k in 0..cycles {
        obs.predict(at(k), tau).unwrap();
        if k % 5 == 0 {
            let z = noisy(truth.pose(), &mut rng, 0.01, 0.5f64.to_radians());
            let _ = obs.update(PoseMeasurement::new(at(k), z));
        }
        truth.step(tau, 0.02);
    }
    (obs, truth, rng, cycles)
}

#[test]
fn rejects_an_outlier_jump_and_bad_numbers() {
    let (mut obs, truth, _, k) = steady_run(10.0);
    let tau = ForceBody::new(0.5, 0.1, 0.0);
    obs.predict(at(k), tau).unwrap();
    let before = obs.estimate().unwrap();
    let gated0 = obs.counters().gated;
    // A 1 m jump east (a SLAM mismatch): rejected by the gate, estimate untouched.
    let p = truth.pose();
    let jump = PoseNed::new(p.x_m, p.y_m + 1.0, p.psi_rad);
    let r = obs.update(PoseMeasurement::new(at(k), jump));
    assert!(
        matches!(r, Err(ObserverError::Gated { d2, .. }) if d2 > 100.0),
        "{r:?}"
    );
    assert_eq!(obs.counters().gated, gated0 + 1);
    assert_eq!(obs.estimate().unwrap(), before);
    // The next good measurement is fused.
    let r = obs.update(PoseMeasurement::new(at(k), p));
    assert!(matches!(r, Ok(UpdateOutcome::Fused { .. })), "{r:?}");
    // NaN in a measurement or in the thrust: rejected, counted, the estimate stays finite.
    let nan = PoseNed::new(f64::NAN, 0.0, 0.0);
    let r = obs.update(PoseMeasurement::new(at(k), nan));
    assert_eq!(r, Err(ObserverError::NonFiniteMeasurement));
    let r = obs.predict(at(k + 1), ForceBody::new(f64::NAN, 0.0, 0.0));
    assert_eq!(r, Err(ObserverError::NonFiniteThrust));
    let c = obs.counters();
    assert_eq!((c.non_finite, c.non_finite_thrust), (1, 1));
    let e = obs.estimate().unwrap();
    assert_eq!(e.stamp, at(k + 1));
    assert!(e.pose.x_m.is_finite() && e.velocity.u_mps.is_finite());
    // Predicted with the previous τ: still within 2 cm of where the boat is headed.
    assert!(e.pose.distance_m(truth.pose()) < 0.02, "{e:?}");
}

#[test]
fn a_jump_that_persists_resets_the_filter() {
    let (mut obs, mut truth, mut rng, k0) = steady_run(10.0);
    let tau = ForceBody::new(0.5, 0.1, 0.0);
    let n = obs.params().reset_after_rejections;
    let mut outcomes = Vec::new();
    for k in k0..k0 + 5 * u64::from(n) + 50 {
        obs.predict(at(k), tau).unwrap();
        if k % 5 == 0 {
            // The pose source is now 0.8 m off, for good.
            let p = noisy(truth.pose(), &mut rng, 0.01, 0.5f64.to_radians());
            let z = PoseNed::new(p.x_m + 0.8, p.y_m, p.psi_rad);
            outcomes.push(obs.update(PoseMeasurement::new(at(k), z)));
        }
        truth.step(tau, 0.02);
    }
    // n − 1 rejections, then the reset, then the filter follows the new source.
    assert!(outcomes[..n as usize - 1]
        .iter()
        .all(|o| matches!(o, Err(ObserverError::Gated { .. }))));
    assert_eq!(
        outcomes[n as usize - 1],
        Ok(UpdateOutcome::Reset { rejected: n })
    );
    assert!(outcomes[n as usize..]
        .iter()
        .all(|o| matches!(o, Ok(UpdateOutcome::Fused { .. }))));
    assert_eq!(obs.counters().resets, 1);
    let e = obs.estimate().unwrap();
    let p = truth.pose();
    // Follows the shifted source within 3 cm.
    assert!(
        e.pose.distance_m(PoseNed::new(p.x_m + 0.8, p.y_m, 0.0)) < 0.03,
        "{e:?}"
    );
}

#[test]
fn heading_wraps_through_plus_minus_pi() {
    // Turning at about 0.23 rad/s from ψ = 170° through ±180° and on for 40 s (about one and
    // a half turns), pose measurements wrapped into (−π, π].
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut truth = Truth::new(PoseNed::new(0.0, 0.0, 170f64.to_radians()), (0.0, 0.0));
    let sr = 0.5f64.to_radians();
    let mut obs = observer(0.01, sr);
    let tau = ForceBody::new(0.3, 0.0, 0.6);
    let mut crossings = 0;
    let mut last_psi = truth.pose().psi_rad;
    let mut worst: f64 = 0.0;
    let mut d2s = Vec::new();
    for k in 0..2000u64 {
        obs.predict(at(k), tau).unwrap();
        if k % 5 == 0 {
            let z = noisy(truth.pose(), &mut rng, 0.01, sr);
            match obs.update(PoseMeasurement::new(at(k), z)) {
                Ok(UpdateOutcome::Fused { d2, .. }) | Err(ObserverError::Gated { d2, .. }) => {
                    d2s.push(d2);
                }
                Ok(UpdateOutcome::Initialised) => assert_eq!(k, 0),
                other => panic!("{other:?}"),
            }
        }
        if k > 100 {
            let e = obs.estimate().unwrap();
            worst = worst.max(wrap_pi(e.pose.psi_rad - truth.pose().psi_rad).abs());
            assert!(e.pose.psi_rad > -PI && e.pose.psi_rad <= PI);
        }
        truth.step(tau, 0.02);
        let psi = truth.pose().psi_rad;
        if (psi - last_psi).abs() > PI {
            crossings += 1;
        }
        last_psi = psi;
    }
    assert!(crossings >= 2, "crossed ±π {crossings} times");
    // A heading innovation taken the long way round would be ~2π/σ_ψ (d² ≈ 5·10⁵); the
    // largest is a Gaussian tail (< 30), the mean is the 3 of a consistent filter (2..4), at
    // most one tail value beyond the 99.9 % gate, and the heading stays within 1°.
    let max = d2s.iter().copied().fold(0.0, f64::max);
    let mean = d2s.iter().sum::<f64>() / d2s.len() as f64;
    assert!(
        max < 30.0 && (2.0..4.0).contains(&mean),
        "max {max}, mean {mean}"
    );
    assert!(obs.counters().gated <= 1, "{:?}", obs.counters());
    assert!(
        worst.to_degrees() < 1.0,
        "worst heading error {}°",
        worst.to_degrees()
    );
}

/// RMS position error at the present [m] with measurements delivered 150 ms late, stamped
/// with their true time (`honest`) or with their arrival time.
fn late_run(honest: bool) -> (f64, ObserverCounters) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut truth = Truth::new(PoseNed::new(0.0, 0.0, 0.0), (0.0, 0.0));
    let mut obs = observer(0.01, 0.5f64.to_radians());
    let delay = 150_000u64;
    let mut queue: std::collections::VecDeque<PoseMeasurement> = Default::default();
    let (mut e2, mut n) = (0.0, 0.0);
    for k in 0..2500u64 {
        let t_s = k as f64 * 0.02;
        // A slalom: surge with a yaw moment changing sign every 4 s.
        let tau = ForceBody::new(
            1.0,
            0.0,
            if (t_s / 4.0) as u64 % 2 == 0 {
                0.1
            } else {
                -0.1
            },
        );
        let now = at(k);
        obs.predict(now, tau).unwrap();
        while queue
            .front()
            .is_some_and(|m| m.stamp.as_micros() + delay <= now.as_micros())
        {
            if let Some(mut m) = queue.pop_front() {
                if !honest {
                    m.stamp = now;
                }
                let _ = obs.update(m);
            }
        }
        if k % 5 == 0 {
            let z = noisy(truth.pose(), &mut rng, 0.01, 0.5f64.to_radians());
            queue.push_back(PoseMeasurement::new(now, z));
        }
        if k > 500 {
            let (p, _, _) = errors(&obs.estimate().unwrap(), &truth);
            e2 += p * p;
            n += 1.0;
        }
        truth.step(tau, 0.02);
    }
    ((e2 / n).sqrt(), obs.counters())
}

#[test]
fn late_measurements_are_fused_at_their_stamp() {
    let (rms_stamped, c) = late_run(true);
    let (rms_naive, _) = late_run(false);
    eprintln!(
        "150 ms latency: {:.1} mm stamped, {:.1} mm as if current",
        rms_stamped * 1e3,
        rms_naive * 1e3
    );
    // Fused at the stamp the present estimate stays within 1 cm RMS; treating the same
    // measurements as current lags by ~0.3 m/s × 0.15 s and is at least 3× worse.
    assert!(rms_stamped < 0.01, "{rms_stamped} m");
    assert!(
        rms_naive > 3.0 * rms_stamped,
        "{rms_naive} vs {rms_stamped}"
    );
    assert!(c.late > 400 && c.rejected() == 0, "{c:?}");
}

#[test]
fn out_of_order_and_too_old_measurements() {
    let (mut obs, truth, _, k) = steady_run(10.0);
    let tau = ForceBody::new(0.5, 0.1, 0.0);
    for j in 0..10 {
        obs.predict(at(k + j), tau).unwrap();
    }
    let now = at(k + 9);
    // Two late measurements arriving newest first: both fused.
    let p = truth.pose();
    for back in [60_000u64, 120_000] {
        let m = PoseMeasurement::new(Instant::from_micros(now.as_micros() - back), p);
        assert!(matches!(
            obs.update(m),
            Ok(UpdateOutcome::Fused { late: true, .. })
        ));
    }
    // One stamped 1 s ago, beyond the 0.5 s history: rejected.
    let old = PoseMeasurement::new(Instant::from_micros(now.as_micros() - 1_000_000), p);
    assert!(
        matches!(obs.update(old), Err(ObserverError::TooOld { age_s }) if (age_s - 1.0).abs() < 1e-9)
    );
    assert_eq!(obs.counters().too_old, 1);
    assert_eq!(obs.estimate().unwrap().stamp, now);
}

/// A 0.1 m/s current to the east, no thrust, observed for `seconds` with pose measurements
/// at 10 Hz (σ 1 cm, 0.5°) by an observer with `params` (their pose noise replaced by
/// those): the final estimate, the truth, and the NED bias that balances the hull's damping at
/// 0.1 m/s sway, b_E = −(Y_v + Y_v|v| · 0.1) · 0.1 = 0.54 N (b_N = 0).
fn current_run(params: ObserverParams, seconds: f64) -> (Estimate, Truth, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut truth = Truth::new(PoseNed::new(0.0, 0.0, 0.0), (0.0, 0.1));
    let params = ObserverParams {
        pose_sigma_m: 0.01,
        heading_sigma_rad: 0.5f64.to_radians(),
        ..params
    };
    let mut obs = Observer::new(VesselParams::default(), params).unwrap();
    for k in 0..(seconds / 0.02).round() as u64 {
        obs.predict(at(k), ForceBody::default()).unwrap();
        if k % 5 == 0 {
            let z = noisy(truth.pose(), &mut rng, 0.01, 0.5f64.to_radians());
            let _ = obs.update(PoseMeasurement::new(at(k), z));
        }
        truth.step(ForceBody::default(), 0.02);
    }
    let v = VesselParams::default();
    let want = -(v.y_v_kgps + v.y_vv_kgpm * 0.1) * 0.1;
    (obs.estimate().unwrap(), truth, want)
}

#[test]
fn estimates_a_constant_current() {
    // No thrust: the hull ends up drifting with the water, which in the observer's model
    // takes the bias that balances the damping.
    let (e, truth, want) = current_run(ObserverParams::default(), 200.0);
    eprintln!(
        "bias {:?} (want east {want:.3} N), velocity {:?}",
        e.bias, e.velocity
    );
    // After 200 s: b_E within 10 % of 0.54 N, b_N within 0.05 N, sway speed within 5 mm/s.
    assert!((e.bias.y_n - want).abs() < 0.1 * want, "{:?}", e.bias);
    assert!(e.bias.x_n.abs() < 0.05, "{:?}", e.bias);
    assert!((e.velocity.v_mps - 0.1).abs() < 0.005, "{:?}", e.velocity);
    assert!(e.pose.distance_m(truth.pose()) < 0.01);
}

#[test]
fn with_slam_parameters_a_current_is_still_learned() {
    // The slower bias of `for_slam` (SLAM_BIAS_SCALE) still follows a real current, over
    // minutes instead of seconds.
    let slam = ObserverParams::default().for_slam();
    let (early, _, want) = current_run(slam, 30.0);
    let (e, truth, _) = current_run(slam, 300.0);
    eprintln!(
        "after 30 s bias {:?}, after 300 s {:?} (want east {want:.3} N)",
        early.bias, e.bias
    );
    // Measured: 19 % of 0.54 N after 30 s, 85 % after 300 s (external positioning: within
    // 10 % after 200 s, `estimates_a_constant_current`). Asserted: after 300 s b_E within
    // 25 % and the pose within 1 cm (the pose is measured whatever the bias); after 30 s below
    // half of it (the scale does slow the learning).
    assert!((e.bias.y_n - want).abs() < 0.25 * want, "{:?}", e.bias);
    assert!(e.pose.distance_m(truth.pose()) < 0.01);
    assert!(early.bias.y_n < 0.5 * want, "{:?}", early.bias);
}

#[test]
fn bad_parameters_are_named() {
    let p = ObserverParams {
        gate_chi2: f64::NAN,
        ..ObserverParams::default()
    };
    let e = Observer::new(VesselParams::default(), p).unwrap_err();
    assert!(e.to_string().contains("gate_chi2"), "{e}");
    let p = ObserverParams {
        bias_sigma: [0.0, -1.0, 0.0],
        ..ObserverParams::default()
    };
    assert!(matches!(
        Observer::new(VesselParams::default(), p),
        Err(ObserverError::InvalidParameter {
            name: "bias_sigma",
            ..
        })
    ));
}

/// An observer at rest at the origin after one measurement, predicted 0.2 s on.
fn at_rest() -> Observer {
    let mut obs = Observer::new(VesselParams::default(), ObserverParams::default()).unwrap();
    obs.update(PoseMeasurement::new(Instant::ZERO, PoseNed::default()))
        .unwrap();
    obs.predict(Instant::from_secs_f64(0.2), ForceBody::default())
        .unwrap();
    obs
}

#[test]
fn a_measurement_noisy_along_one_direction_moves_the_estimate_little_along_it() {
    let z = PoseNed::new(0.02, 0.02, 0.0);
    let stamp = Instant::from_secs_f64(0.2);
    let mut plain = at_rest();
    plain.update(PoseMeasurement::new(stamp, z)).unwrap();
    let mut own = at_rest();
    // 1 cm in x (the default), 30 cm in y.
    let c = [[1e-4, 0.0, 0.0], [0.0, 0.09, 0.0], [0.0, 0.0, 7.6e-5]];
    own.update(PoseMeasurement {
        covariance: Some(c),
        ..PoseMeasurement::new(stamp, z)
    })
    .unwrap();
    let (p, o) = (plain.estimate().unwrap().pose, own.estimate().unwrap().pose);
    // Along x both move alike (to 0.1 mm); along y the noisy one moves under a tenth as far.
    assert!((p.x_m - o.x_m).abs() < 1e-4, "{p:?} vs {o:?}");
    assert!(o.y_m.abs() < 0.1 * p.y_m.abs(), "{p:?} vs {o:?}");
}

#[test]
fn an_unusable_measurement_covariance_falls_back_to_the_configured_noise() {
    let z = PoseNed::new(0.02, -0.01, 0.01);
    let stamp = Instant::from_secs_f64(0.2);
    let mut plain = at_rest();
    plain.update(PoseMeasurement::new(stamp, z)).unwrap();
    let bad = [
        [[f64::NAN, 0.0, 0.0], [0.0, 1e-4, 0.0], [0.0, 0.0, 1e-4]],
        // Not positive definite.
        [[1e-4, 0.0, 0.0], [0.0, -1e-4, 0.0], [0.0, 0.0, 1e-4]],
        // Not symmetric.
        [[1e-4, 5e-5, 0.0], [0.0, 1e-4, 0.0], [0.0, 0.0, 1e-4]],
    ];
    for c in bad {
        let mut obs = at_rest();
        obs.update(PoseMeasurement {
            covariance: Some(c),
            ..PoseMeasurement::new(stamp, z)
        })
        .unwrap();
        assert_eq!(obs.estimate(), plain.estimate(), "{c:?}");
    }
}

#[test]
fn retuning_keeps_the_estimate_and_refuses_bad_parameters() {
    let mut obs = at_rest();
    let before = obs.estimate();
    let slam = ObserverParams::default().for_slam();
    assert!((slam.bias_sigma[0] - 0.02 * SLAM_BIAS_SCALE).abs() < 1e-15);
    assert!((slam.initial_bias_sigma[1] - 0.3 * SLAM_BIAS_SCALE).abs() < 1e-15);
    assert_eq!(slam.pose_sigma_m, ObserverParams::default().pose_sigma_m);
    obs.retune(slam).unwrap();
    assert_eq!(obs.estimate(), before);
    assert_eq!(obs.params(), &slam);
    let bad = ObserverParams {
        pose_sigma_m: -1.0,
        ..slam
    };
    assert!(obs.retune(bad).is_err());
    assert_eq!(obs.params(), &slam);
}
