//! The sensor schedule of a lock-step run: lidar revolutions at their rate, the four ultrasonic
//! sensors fired one after another (as the firmware does against cross-talk), and pose
//! measurements with seeded noise. Each source has its own seeded random stream, so changing
//! one rate does not change the others' noise.

use crate::scenario::Noise;
use crate::{lidar, ultrasonic, World};
use autopilot::frames::PoseNed;
use autopilot::pilot::PoseMeasurement;
use autopilot::sensors::{Range, Scan, UltrasonicMount};
use autopilot::time::Instant;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Time between two ultrasonic firings [s]: the 12 ms echo timeout plus a settling gap,
/// so each sensor reads at about 16 Hz.
const ULTRASONIC_SLOT_S: f64 = 0.015;

/// Random stream ids, one per source.
const STREAM_LIDAR: u64 = 1;
const STREAM_ULTRASONIC: u64 = 2;
const STREAM_POSE: u64 = 3;

/// Sensor models, their schedule and their random streams.
#[derive(Debug, Clone)]
pub struct Sensors {
    lidar: lidar::LidarConfig,
    ultrasonic: ultrasonic::UltrasonicConfig,
    mounts: [UltrasonicMount; 4],
    pose_sigma_m: f64,
    pose_sigma_rad: f64,
    pose_period_s: f64,
    next_scan_s: f64,
    next_ping_s: f64,
    next_pose_s: f64,
    next_mount: usize,
    rng_lidar: ChaCha8Rng,
    rng_ultrasonic: ChaCha8Rng,
    rng_pose: ChaCha8Rng,
}

/// What the sensors produced in one control period.
#[derive(Debug, Clone, Default)]
pub struct Readings {
    /// A completed lidar revolution.
    pub scan: Option<Scan>,
    /// Ultrasonic readings, in firing order.
    pub ranges: Vec<Range>,
    /// A pose measurement.
    pub pose: Option<PoseMeasurement>,
}

impl Sensors {
    /// The sensors of the thesis boat with the scenario's noise, seeded by `seed`.
    #[must_use]
    pub fn new(noise: &Noise, seed: u64, hull_radius_m: f64, pose_rate_hz: f64) -> Self {
        let mut lidar = lidar::LidarConfig::default();
        let mut us = ultrasonic::UltrasonicConfig::default();
        let (mut ps, mut pr) = (noise.pose_sigma_m, noise.pose_sigma_rad);
        // Lidar dropouts default to none: the simulator reports a dropout as "no return in
        // range", which the map must read as free space up to the maximum range (see
        // autopilot::sensors::Scan), so dropouts clear cells behind walls. A scenario can still
        // ask for them with noise.lidar_dropout.
        lidar.dropout_probability = 0.0;
        if noise.enabled {
            if let Some(v) = noise.lidar_sigma_m {
                lidar.noise_sigma_m = v;
                lidar.noise_sigma_per_m = 0.0;
            }
            if let Some(v) = noise.lidar_dropout {
                lidar.dropout_probability = v;
            }
            if let Some(v) = noise.ultrasonic_sigma_m {
                us.noise_sigma_m = v;
            }
            if let Some(v) = noise.ultrasonic_spurious {
                us.spurious_probability = v;
            }
        } else {
            lidar = lidar.ideal();
            us = us.ideal();
            ps = 0.0;
            pr = 0.0;
        }
        let rng = |stream| {
            let mut r = ChaCha8Rng::seed_from_u64(seed);
            r.set_stream(stream);
            r
        };
        Self {
            lidar,
            ultrasonic: us,
            mounts: ultrasonic::thesis_mounts(hull_radius_m),
            pose_sigma_m: ps,
            pose_sigma_rad: pr,
            pose_period_s: 1.0 / pose_rate_hz.clamp(1.0, 100.0),
            next_scan_s: 0.0,
            next_ping_s: 0.0,
            next_pose_s: 0.0,
            next_mount: 0,
            rng_lidar: rng(STREAM_LIDAR),
            rng_ultrasonic: rng(STREAM_ULTRASONIC),
            rng_pose: rng(STREAM_POSE),
        }
    }

    /// Lidar parameters in use.
    #[must_use]
    pub fn lidar_config(&self) -> &lidar::LidarConfig {
        &self.lidar
    }

    /// Everything due at or before `now`, with the boat at `pose` (true pose).
    pub fn poll(&mut self, world: &World, pose: PoseNed, now: Instant) -> Readings {
        let t = now.as_secs_f64();
        let mut out = Readings::default();
        // A revolution is taken as if at one instant (autopilot::sensors::Scan); if the loop
        // fell behind by more than one period only the latest is delivered.
        if t + 1e-9 >= self.next_scan_s {
            out.scan = Some(lidar::scan(
                world,
                pose,
                &self.lidar,
                now,
                &mut self.rng_lidar,
            ));
            while self.next_scan_s <= t + 1e-9 {
                self.next_scan_s += self.lidar.period_s();
            }
        }
        while t + 1e-9 >= self.next_ping_s {
            let m = self.mounts[self.next_mount % 4];
            out.ranges.push(ultrasonic::measure(
                world,
                pose,
                &m,
                &self.ultrasonic,
                now,
                &mut self.rng_ultrasonic,
            ));
            self.next_mount = (self.next_mount + 1) % 4;
            self.next_ping_s += ULTRASONIC_SLOT_S;
        }
        if t + 1e-9 >= self.next_pose_s {
            let n = |rng: &mut ChaCha8Rng, s: f64| if s > 0.0 { s * gaussian(rng) } else { 0.0 };
            let measured = PoseNed::new(
                pose.x_m + n(&mut self.rng_pose, self.pose_sigma_m),
                pose.y_m + n(&mut self.rng_pose, self.pose_sigma_m),
                pose.psi_rad + n(&mut self.rng_pose, self.pose_sigma_rad),
            );
            out.pose = Some(PoseMeasurement::new(now, measured));
            while self.next_pose_s <= t + 1e-9 {
                self.next_pose_s += self.pose_period_s;
            }
        }
        out
    }
}

/// A standard normal sample (Box–Muller), from our own stream.
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    use rand::Rng;
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
