//! The lidar model: RPLidar A1 (thesis sec. 2.1.4.5). One revolution at 5.5 Hz (2-10 Hz),
//! 2 kHz sampling ⇒ about 364 beams, 0.15-6 m, seeded Gaussian range noise and dropouts. It
//! sits at the hull centre, scans above the low obstacles and so sees occupied (red) cells
//! only. Each beam is cast exactly through the grid (`lidar_ray.rs`).
//!
//! [`scan`] takes the revolution from one pose; [`scan_moving`] interpolates the pose over the
//! 0.18 s revolution so that motion distorts the scan like the real sensor's.

use crate::noise::{chance, standard_normal};
use crate::world::World;
use autopilot::frames::{wrap_pi, PoseNed};
use autopilot::sensors::{Beam, Scan};
use autopilot::time::Instant;
use rand::Rng;

/// Lidar parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LidarConfig {
    /// Revolutions per second [Hz] (RPLidar A1: 2-10, default 5.5).
    pub rotation_hz: f64,
    /// Samples per second [Hz] (RPLidar A1: 2000, fixed).
    pub sample_rate_hz: f64,
    /// Shortest reported range [m].
    pub range_min_m: f64,
    /// Longest reported range [m].
    pub range_max_m: f64,
    /// Range noise, one standard deviation, constant part [m].
    pub noise_sigma_m: f64,
    /// Range noise, one standard deviation, per metre of range.
    pub noise_sigma_per_m: f64,
    /// Probability that a beam returns nothing although it hit.
    pub dropout_probability: f64,
}

impl Default for LidarConfig {
    /// RPLidar A1 at 5.5 Hz; noise ≈ the datasheet's "< 1 % of range" (σ = 2 mm + 0.5 %),
    /// 1 % dropouts (assumed).
    fn default() -> Self {
        Self {
            rotation_hz: 5.5,
            sample_rate_hz: 2000.0,
            range_min_m: 0.15,
            range_max_m: 6.0,
            noise_sigma_m: 0.002,
            noise_sigma_per_m: 0.005,
            dropout_probability: 0.01,
        }
    }
}

impl LidarConfig {
    /// The same sensor without noise or dropouts.
    #[must_use]
    pub fn ideal(self) -> Self {
        Self {
            noise_sigma_m: 0.0,
            noise_sigma_per_m: 0.0,
            dropout_probability: 0.0,
            ..self
        }
    }

    /// Beams per revolution: sample rate / rotation rate, rounded (5.5 Hz ⇒ 364).
    #[must_use]
    pub fn beams_per_revolution(&self) -> usize {
        let n = (self.sample_rate_hz / self.rotation_hz).round();
        if n.is_finite() && n >= 1.0 {
            (n as usize).min(100_000)
        } else {
            1
        }
    }

    /// Duration of one revolution [s].
    #[must_use]
    pub fn period_s(&self) -> f64 {
        1.0 / self.rotation_hz
    }
}

/// One revolution from the lidar at `pose` (hull centre). Beam k points at k·2π/n clockwise
/// from the bow (body frame, wrapped to (−π, π]); ranges are from the hull centre.
pub fn scan(
    world: &World,
    pose: PoseNed,
    config: &LidarConfig,
    stamp: Instant,
    rng: &mut impl Rng,
) -> Scan {
    scan_moving(world, pose, pose, config, stamp, rng)
}

/// One revolution while the boat moves from `start` (pose when the revolution began) to `end`
/// (pose at `stamp`, when it completed): beam k is cast from the pose interpolated at k/n
/// of the way (heading the short way round), as the real sensor samples over 1/rotation_hz
/// seconds. Angles stay in the body frame of each beam's own instant, so a consumer that takes
/// the scan as taken at `end` sees the motion distortion a real lidar shows.
pub fn scan_moving(
    world: &World,
    start: PoseNed,
    end: PoseNed,
    config: &LidarConfig,
    stamp: Instant,
    rng: &mut impl Rng,
) -> Scan {
    let n = config.beams_per_revolution();
    let step = std::f64::consts::TAU / n as f64;
    let turn = wrap_pi(end.psi_rad - start.psi_rad);
    let beams = (0..n)
        .map(|k| {
            let f = k as f64 / n as f64;
            let x = start.x_m + (end.x_m - start.x_m) * f;
            let y = start.y_m + (end.y_m - start.y_m) * f;
            let psi = start.psi_rad + turn * f;
            let angle = wrap_pi(k as f64 * step);
            let range = world
                .cast_lidar_ray(x, y, psi + angle, config.range_max_m)
                .and_then(|d| measured(d, config, rng));
            Beam {
                angle_body_rad: angle,
                range_m: range,
            }
        })
        .collect();
    Scan {
        stamp,
        beams,
        range_min_m: config.range_min_m,
        range_max_m: config.range_max_m,
    }
}

/// Applies dropout and noise to a true range, `None` outside the sensor's range.
fn measured(true_m: f64, config: &LidarConfig, rng: &mut impl Rng) -> Option<f64> {
    if chance(rng, config.dropout_probability) {
        return None;
    }
    let sigma = config.noise_sigma_m + config.noise_sigma_per_m * true_m;
    let d = if sigma > 0.0 {
        true_m + sigma * standard_normal(rng)
    } else {
        true_m
    };
    (config.range_min_m..=config.range_max_m)
        .contains(&d)
        .then_some(d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::world::TerrainGrid;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// 100 × 100 cells of 0.05 m (5 m square) from text rows, row 0 = north.
    fn world_from(f: impl Fn(usize, usize) -> char) -> World {
        let mut text = String::new();
        for r in 0..100 {
            text.extend((0..100).map(|c| f(r, c)));
            text.push('\n');
        }
        World::new(TerrainGrid::from_text(&text, 0.05, [0.0, 0.0]).unwrap())
    }

    fn rng() -> ChaCha8Rng {
        ChaCha8Rng::seed_from_u64(1)
    }

    #[test]
    fn wall_at_known_distance_and_angle() {
        // East wall: columns ≥ 80 ⇒ y ≥ 4.0 m. Boat at (2.5, 1.5) heading 30°.
        let w = world_from(|_, c| if c >= 80 { '#' } else { '.' });
        let pose = PoseNed::new(2.5, 1.5, 30f64.to_radians());
        let s = scan(
            &w,
            pose,
            &LidarConfig::default().ideal(),
            Instant::ZERO,
            &mut rng(),
        );
        let mut checked = 0;
        for b in &s.beams {
            let bearing = pose.psi_rad + b.angle_body_rad;
            if bearing.sin() > 0.5 {
                // Perpendicular distance 2.5 m ⇒ range 2.5 / sin(bearing) (1 mm).
                let want = 2.5 / bearing.sin();
                let x_hit = 2.5 + want * bearing.cos();
                if want <= 6.0 && (0.05..4.95).contains(&x_hit) {
                    let got = b.range_m.unwrap();
                    assert!(
                        (got - want).abs() < 1e-3,
                        "beam {}: {got} vs {want}",
                        b.angle_body_rad
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 50, "{checked} beams checked");
        assert_eq!(s.beams.len(), 364, "2 kHz / 5.5 Hz");
    }

    #[test]
    fn corner_is_measured_exactly() {
        // Occupied quadrant north-east of (3.0, 3.0): rows < 40 (x ≥ 3.0) and cols ≥ 60.
        let w = world_from(|r, c| if r < 40 && c >= 60 { '#' } else { '.' });
        let pose = PoseNed::new(2.0, 2.0, 0.0);
        let s = scan(
            &w,
            pose,
            &LidarConfig::default().ideal(),
            Instant::ZERO,
            &mut rng(),
        );
        let mut checked = 0;
        for b in &s.beams {
            let th = b.angle_body_rad;
            let (sn, cs) = th.sin_cos();
            if cs <= 0.0 || sn <= 0.0 {
                continue;
            }
            // Hit the face x = 3 (if y there ≥ 3) or the face y = 3 (if x there ≥ 3).
            // Inside the quadrant once both x ≥ 3 and y ≥ 3.
            let want = (1.0 / cs).max(1.0 / sn);
            // Leaves the 5 m grid first: nothing to see.
            let inside = 2.0 + want * cs <= 5.0 && 2.0 + want * sn <= 5.0;
            let want = if inside { want } else { f64::INFINITY };
            match b.range_m {
                Some(got) => assert!((got - want).abs() < 1e-3, "angle {th}: {got} vs {want}"),
                None => assert!(want > 6.0 - 1e-9, "angle {th}: missed at {want} m"),
            }
            checked += usize::from(want < 6.0);
        }
        assert!(checked > 40, "{checked} beams checked");
    }

    #[test]
    fn lidar_never_sees_green_cells() {
        let w = world_from(|r, c| {
            if (40..60).contains(&r) && c >= 70 {
                'l'
            } else {
                '.'
            }
        });
        let s = scan(
            &w,
            PoseNed::new(2.5, 2.5, 0.0),
            &LidarConfig::default(),
            Instant::ZERO,
            &mut rng(),
        );
        assert!(
            s.beams.iter().all(|b| b.range_m.is_none()),
            "a beam hit a low cell"
        );
    }

    #[test]
    fn noise_is_seeded_and_bounded() {
        let w = world_from(|_, c| if c >= 80 { '#' } else { '.' });
        let pose = PoseNed::new(2.5, 3.0, std::f64::consts::FRAC_PI_2);
        let cfg = LidarConfig::default();
        let seeded = |seed| {
            scan(
                &w,
                pose,
                &cfg,
                Instant::ZERO,
                &mut ChaCha8Rng::seed_from_u64(seed),
            )
        };
        let (a, b, c) = (seeded(5), seeded(5), seeded(6));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // Straight ahead the wall is 1.0 m away: noisy reading within 5 σ (σ = 7 mm).
        if let Some(r) = a.beams[0].range_m {
            assert!((r - 1.0).abs() < 0.035, "{r}");
        }
    }

    #[test]
    fn moving_scan_samples_along_the_path() {
        // North wall at x ≥ 4.0 m; the boat moves from x = 2.0 to x = 3.0 during the turn.
        let w = world_from(|r, _| if r < 20 { '#' } else { '.' });
        let cfg = LidarConfig::default().ideal();
        let (a, b) = (PoseNed::new(2.0, 2.5, 0.0), PoseNed::new(3.0, 2.5, 0.0));
        let s = scan_moving(&w, a, b, &cfg, Instant::ZERO, &mut rng());
        // Beam 0 at the start: 2.0 m; a still scan from the end would say 1.0 m (1 mm).
        assert!((s.beams[0].range_m.unwrap() - 2.0).abs() < 1e-3);
        let still = scan(&w, b, &cfg, Instant::ZERO, &mut rng());
        assert!((still.beams[0].range_m.unwrap() - 1.0).abs() < 1e-3);
        // The last beam (just left of the bow) is cast from almost the end pose.
        let last = s.beams[s.beams.len() - 1];
        let want = 1.0 / last.angle_body_rad.cos() + 1.0 / 364.0 / last.angle_body_rad.cos();
        assert!(
            (last.range_m.unwrap() - want).abs() < 1e-3,
            "{last:?} vs {want}"
        );
    }
}
