//! The ultrasonic model: four HC-SR04 (thesis Table 2.2, sec. 2.1.4.6, 6.3) normal to the hull
//! at bow, starboard, stern and port ([`UltrasonicMount::on_hull`]). Each reports the nearest
//! blocking cell (occupied or low: it sits below the lidar plane) inside its ±15° cone,
//! measured from the sensor on the hull surface, exactly (see [`World::cone_range`]).
//!
//! Range: the datasheet says 2 cm-4 m, but the firmware's echo timeout of 12 ms bounds it:
//! sound travels to the obstacle and back, so the farthest echo is c·t/2 =
//! 343 m/s · 0.012 s / 2 ≈ 2.06 m (the thesis: "12 ms … equivalent to 4 m, hence objects
//! further away than 2 m will not be detected"). Seeded Gaussian noise (σ = 3 mm, the
//! datasheet resolution) and optional spurious readings near 10 cm like the real sensors
//! (thesis sec. 6.3).

use crate::collision::SKIN_M;
use crate::noise::{chance, standard_normal};
use crate::world::World;
use autopilot::frames::PoseNed;
use autopilot::sensors::{Range, UltrasonicMount, UltrasonicPosition};
use autopilot::time::Instant;
use rand::Rng;

/// Ultrasonic model parameters (beyond the mount's cone and datasheet range).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UltrasonicConfig {
    /// Echo timeout of the firmware [s] (thesis: 12 ms).
    pub echo_timeout_s: f64,
    /// Speed of sound [m/s] (air at 20 °C).
    pub speed_of_sound_mps: f64,
    /// Range noise, one standard deviation [m].
    pub noise_sigma_m: f64,
    /// Probability that a reading is a spurious near echo instead of the true one.
    pub spurious_probability: f64,
    /// Typical distance of a spurious reading [m] (drawn uniformly ±20 % around it).
    pub spurious_range_m: f64,
}

impl Default for UltrasonicConfig {
    /// 12 ms timeout, 343 m/s, σ = 3 mm, 1 % spurious readings at about 10 cm.
    fn default() -> Self {
        Self {
            echo_timeout_s: 0.012,
            speed_of_sound_mps: 343.0,
            noise_sigma_m: 0.003,
            spurious_probability: 0.01,
            spurious_range_m: 0.10,
        }
    }
}

impl UltrasonicConfig {
    /// The same sensor without noise or spurious readings.
    #[must_use]
    pub fn ideal(self) -> Self {
        Self {
            noise_sigma_m: 0.0,
            spurious_probability: 0.0,
            ..self
        }
    }

    /// Farthest reported range for a mount: the datasheet maximum or c·t/2, whichever is less.
    #[must_use]
    pub fn max_range_m(&self, mount: &UltrasonicMount) -> f64 {
        mount
            .range_max_m
            .min(self.speed_of_sound_mps * self.echo_timeout_s / 2.0)
    }
}

/// The thesis' four sensors on a hull of radius `hull_radius_m`, in bow, starboard, stern,
/// port order.
#[must_use]
pub fn thesis_mounts(hull_radius_m: f64) -> [UltrasonicMount; 4] {
    UltrasonicPosition::ALL.map(|p| UltrasonicMount::on_hull(p, hull_radius_m))
}

/// One reading of one sensor with the boat at `pose`.
pub fn measure(
    world: &World,
    pose: PoseNed,
    mount: &UltrasonicMount,
    config: &UltrasonicConfig,
    stamp: Instant,
    rng: &mut impl Rng,
) -> Range {
    let (x, y) = pose.body_to_ned(mount.x_body_m, mount.y_body_m);
    let max = config.max_range_m(mount);
    let truth = world.cone_range(
        x,
        y,
        pose.psi_rad + mount.yaw_body_rad,
        mount.half_cone_rad,
        max,
    );
    let distance = if chance(rng, config.spurious_probability) {
        let k = 0.8 + 0.4 * rng.random::<f64>();
        Some(config.spurious_range_m * k)
    } else {
        truth.map(|d| {
            if config.noise_sigma_m > 0.0 {
                d + config.noise_sigma_m * standard_normal(rng)
            } else {
                d
            }
        })
    };
    Range {
        stamp,
        mount: *mount,
        distance_m: distance.filter(|d| (mount.range_min_m..=max).contains(d)),
    }
}

/// All four sensors, in the mounts' order.
pub fn measure_all(
    world: &World,
    pose: PoseNed,
    mounts: &[UltrasonicMount; 4],
    config: &UltrasonicConfig,
    stamp: Instant,
    rng: &mut impl Rng,
) -> [Range; 4] {
    mounts.map(|m| measure(world, pose, &m, config, stamp, rng))
}

impl World {
    /// Distance [m] from (x, y) to the nearest point of a cell that blocks the hull (occupied
    /// or low) inside the cone of half angle `half_cone_rad` around NED bearing `axis_rad`,
    /// if within `max_m`. Exact: for each cell the nearest point of (cell ∩ cone) is either
    /// the cell's nearest point (when inside the cone) or lies on one of the two edge rays,
    /// because cell and cone are convex.
    #[must_use]
    pub fn cone_range(
        &self,
        x_ned_m: f64,
        y_ned_m: f64,
        axis_rad: f64,
        half_cone_rad: f64,
        max_m: f64,
    ) -> Option<f64> {
        let [x_lo, x_hi, y_lo, y_hi] = sector_box(x_ned_m, y_ned_m, axis_rad, half_cone_rad, max_m);
        let (i0, i1, j0, j1) = self.lattice_box(x_lo, x_hi, y_lo, y_hi)?;
        let axis = axis_rad.sin_cos();
        let cos_half = half_cone_rad.cos();
        let edges = [
            (axis_rad - half_cone_rad).sin_cos(),
            (axis_rad + half_cone_rad).sin_cos(),
        ];
        let mut best = max_m;
        let mut found = false;
        for i in i0..=i1 {
            for j in j0..=j1 {
                if !self.terrain_lattice(i, j).seen_by_ultrasonic() {
                    continue;
                }
                let [x0, x1, y0, y1] = self.lattice_bounds(i, j);
                let (qx, qy) = (x_ned_m.clamp(x0, x1), y_ned_m.clamp(y0, y1));
                let (ex, ey) = (qx - x_ned_m, qy - y_ned_m);
                // Cheap reject before the exact distance (a relative margin keeps it exact).
                if ex * ex + ey * ey > best * best * (1.0 + 1e-9) {
                    continue;
                }
                let near = ex.hypot(ey);
                if near > best || (found && near == best) {
                    continue;
                }
                let d = if near <= SKIN_M {
                    0.0
                } else if ((qx - x_ned_m) * axis.1 + (qy - y_ned_m) * axis.0) >= near * cos_half {
                    near
                } else {
                    edges
                        .iter()
                        .filter_map(|&(s, c)| {
                            ray_box_entry(x_ned_m, y_ned_m, c, s, [x0, x1, y0, y1])
                        })
                        .fold(f64::INFINITY, f64::min)
                };
                if d <= best {
                    best = d;
                    found = true;
                }
            }
        }
        found.then_some(best)
    }
}

/// The NED box [x_min, x_max, y_min, y_max] around the sector of radius `max_m` and half angle
/// `half_rad` about bearing `axis_rad` from (x, y), grown by the contact skin: every cell that
/// can give a reading lies in it (the sector's corners are its apex, its two edge ends and its
/// arc's extreme points on the N/E/S/W axes inside it).
fn sector_box(x: f64, y: f64, axis_rad: f64, half_rad: f64, max_m: f64) -> [f64; 4] {
    let half = half_rad.abs();
    if half >= std::f64::consts::PI || !half.is_finite() {
        return [
            x - max_m - SKIN_M,
            x + max_m + SKIN_M,
            y - max_m - SKIN_M,
            y + max_m + SKIN_M,
        ];
    }
    let mut b = [x, x, y, y];
    let mut add = |a: f64| {
        let (s, c) = a.sin_cos();
        let (px, py) = (x + max_m * c, y + max_m * s);
        b = [b[0].min(px), b[1].max(px), b[2].min(py), b[3].max(py)];
    };
    add(axis_rad - half);
    add(axis_rad + half);
    for k in 0..4 {
        let cardinal = f64::from(k) * std::f64::consts::FRAC_PI_2;
        if autopilot::frames::wrap_pi(cardinal - axis_rad).abs() <= half {
            add(cardinal);
        }
    }
    [b[0] - SKIN_M, b[1] + SKIN_M, b[2] - SKIN_M, b[3] + SKIN_M]
}

/// Distance along the unit ray (x, y) + t·(dx, dy), t ≥ 0, at which it enters the box.
fn ray_box_entry(x: f64, y: f64, dx: f64, dy: f64, [x0, x1, y0, y1]: [f64; 4]) -> Option<f64> {
    let mut t_in = 0.0_f64;
    let mut t_out = f64::INFINITY;
    for (p, d, lo, hi) in [(x, dx, x0, x1), (y, dy, y0, y1)] {
        if d.abs() < 1e-15 {
            if p < lo || p > hi {
                return None;
            }
        } else {
            let (a, b) = ((lo - p) / d, (hi - p) / d);
            t_in = t_in.max(a.min(b));
            t_out = t_out.min(a.max(b));
        }
    }
    (t_in <= t_out).then_some(t_in)
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::world::TerrainGrid;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    const R: f64 = 0.274;

    /// 100 × 100 cells of 0.05 m, row 0 = north.
    fn world_from(f: impl Fn(usize, usize) -> char) -> World {
        let mut text = String::new();
        for r in 0..100 {
            text.extend((0..100).map(|c| f(r, c)));
            text.push('\n');
        }
        World::new(TerrainGrid::from_text(&text, 0.05, [0.0, 0.0]).unwrap())
    }

    fn bow(world: &World, pose: PoseNed) -> Option<f64> {
        let m = UltrasonicMount::on_hull(UltrasonicPosition::Bow, R);
        let cfg = UltrasonicConfig::default().ideal();
        measure(
            world,
            pose,
            &m,
            &cfg,
            Instant::ZERO,
            &mut ChaCha8Rng::seed_from_u64(0),
        )
        .distance_m
    }

    #[test]
    fn max_range_follows_from_the_echo_timeout() {
        let m = UltrasonicMount::on_hull(UltrasonicPosition::Bow, R);
        // 343 · 0.012 / 2 = 2.058 m (1e-12 m).
        assert!((UltrasonicConfig::default().max_range_m(&m) - 2.058).abs() < 1e-12);
    }

    #[test]
    fn wall_ahead_straight_and_at_an_angle() {
        // North wall: rows < 20 ⇒ x ≥ 4.0 m. Boat at x = 2.5: wall 1.5 m from the centre.
        let w = world_from(|r, _| if r < 20 { '#' } else { '.' });
        let d = bow(&w, PoseNed::new(2.5, 2.5, 0.0)).unwrap();
        assert!((d - (1.5 - R)).abs() < 1e-3, "{d}");
        // Tilted 10° (< 15°): the wall normal is inside the cone ⇒ perpendicular distance
        // from the sensor, 1.5 − R·cos 10°.
        let psi = 10f64.to_radians();
        let d = bow(&w, PoseNed::new(2.5, 2.5, psi)).unwrap();
        assert!((d - (1.5 - R * psi.cos())).abs() < 1e-3, "{d}");
        // Tilted 25°: the nearest return is along the cone edge at 10° from the normal.
        let psi = 25f64.to_radians();
        let d = bow(&w, PoseNed::new(2.5, 2.5, psi)).unwrap();
        let want = (1.5 - R * psi.cos()) / 10f64.to_radians().cos();
        assert!((d - want).abs() < 1e-3, "{d} vs {want}");
    }

    #[test]
    fn corner_ahead_is_the_nearest_point() {
        // Occupied block x ≥ 3.5, y ≥ 2.6 (rows < 30, cols ≥ 52); sensor looks north from
        // (2.5 + R·cos 0, 2.5): the block corner (3.5, 2.6) is 5.7° off the axis, inside the cone.
        let w = world_from(|r, c| if r < 30 && c >= 52 { '#' } else { '.' });
        let d = bow(&w, PoseNed::new(2.5, 2.5, 0.0)).unwrap();
        let want = (3.5 - 2.5 - R).hypot(0.1);
        assert!((d - want).abs() < 1e-3, "{d} vs {want}");
    }

    #[test]
    fn low_cells_are_seen_and_nothing_beyond_two_metres() {
        let w = world_from(|r, _| if r < 20 { 'l' } else { '.' });
        let d = bow(&w, PoseNed::new(2.5, 2.5, 0.0)).unwrap();
        assert!((d - (1.5 - R)).abs() < 1e-3, "{d}");
        // Sensor 2.1 m from the wall: beyond c·t/2 = 2.058 m.
        assert_eq!(bow(&w, PoseNed::new(4.0 - 2.1 - R, 2.5, 0.0)), None);
        let d = bow(&w, PoseNed::new(4.0 - 2.0 - R, 2.5, 0.0)).unwrap();
        assert!((d - 2.0).abs() < 1e-3, "{d}");
        // Facing away (stern sensor looks south into open water).
        let m = UltrasonicMount::on_hull(UltrasonicPosition::Stern, R);
        let cfg = UltrasonicConfig::default().ideal();
        let r = measure(
            &w,
            PoseNed::new(2.5, 2.5, 0.0),
            &m,
            &cfg,
            Instant::ZERO,
            &mut ChaCha8Rng::seed_from_u64(0),
        );
        assert_eq!(r.distance_m, None);
    }

    #[test]
    fn spurious_near_readings_are_seeded() {
        let w = world_from(|_, _| '.');
        let mounts = thesis_mounts(R);
        let cfg = UltrasonicConfig {
            spurious_probability: 0.5,
            ..UltrasonicConfig::default()
        };
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..50)
                .flat_map(|_| {
                    measure_all(
                        &w,
                        PoseNed::new(2.5, 2.5, 0.0),
                        &mounts,
                        &cfg,
                        Instant::ZERO,
                        &mut rng,
                    )
                })
                .map(|r| r.distance_m)
                .collect::<Vec<_>>()
        };
        let a = run(3);
        assert_eq!(a, run(3));
        let spurious: Vec<f64> = a.iter().flatten().copied().collect();
        // About half of 200 readings, all within 8-12 cm.
        assert!((60..140).contains(&spurious.len()), "{}", spurious.len());
        assert!(spurious.iter().all(|d| (0.08..=0.12).contains(d)));
    }

    #[test]
    fn the_sector_box_holds_every_point_of_the_sector() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..2000 {
            let (x, y) = (rng.random_range(-5.0..5.0), rng.random_range(-5.0..5.0));
            let axis = rng.random_range(-7.0..7.0);
            let half = rng.random_range(0.0..1.6);
            let max = rng.random_range(0.1..4.0);
            let [x0, x1, y0, y1] = sector_box(x, y, axis, half, max);
            for _ in 0..20 {
                let a = axis + half * rng.random_range(-1.0..=1.0);
                let r = max * rng.random_range(0.0..=1.0);
                let (px, py) = (x + r * a.cos(), y + r * a.sin());
                // 1 nm of rounding.
                assert!(
                    px >= x0 + SKIN_M - 1e-9 && px <= x1 - SKIN_M + 1e-9,
                    "x {px} m outside [{x0}, {x1}] m"
                );
                assert!(
                    py >= y0 + SKIN_M - 1e-9 && py <= y1 - SKIN_M + 1e-9,
                    "y {py} m outside [{y0}, {y1}] m"
                );
            }
        }
    }
}
