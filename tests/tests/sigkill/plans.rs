//! Random valid plans for the bundled harbour (mission, fence, rally), in the canonical form a
//! download gives back (`mission::codec::encode`), so a stored plan compares bit for bit.

use mission::wire::{cmd, frame, ItemInt};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// MAV_MISSION_TYPE of the three plans.
pub const TYPES: [u8; 3] = [0, 1, 2];

/// The plan's name in messages.
pub fn noun(mission_type: u8) -> &'static str {
    match mission_type {
        0 => "mission",
        1 => "fence",
        _ => "rally",
    }
}

/// A global item at local (north, east) metres from the default origin (ORIGIN_LAT/LON).
fn at(seq: u16, mission_type: u8, command: u16, north_m: f64, east_m: f64) -> ItemInt {
    let origin = mission::FlatEarth::new(
        mav_dialect::units::deg_to_rad(63.4389),
        mav_dialect::units::deg_to_rad(10.3996),
    );
    let (lat, lon) = origin.to_geodetic(mission::PointNed::new(north_m, east_m));
    ItemInt {
        seq,
        current: u8::from(seq == 0),
        frame: frame::GLOBAL_RELATIVE_ALT_INT,
        command,
        autocontinue: 1,
        x: mav_dialect::units::rad_to_deg_e7(lat).unwrap_or(0),
        y: mav_dialect::units::rad_to_deg_e7(lon).unwrap_or(0),
        mission_type,
        ..ItemInt::default()
    }
}

/// A point in open water north of the harbour start (8 m N, 10 m E): free for the planner.
fn water(rng: &mut ChaCha8Rng) -> (f64, f64) {
    (rng.random_range(8.5..13.5), rng.random_range(8.5..11.5))
}

/// A valid plan of `mission_type`; `generation` is folded into a parameter so two plans differ.
pub fn valid(rng: &mut ChaCha8Rng, mission_type: u8, generation: u32) -> Vec<ItemInt> {
    let tag = (generation % 1000) as f32 * 0.25;
    match mission_type {
        0 => (0..rng.random_range(1..=12u16))
            .map(|seq| {
                let (n, e) = water(rng);
                ItemInt {
                    param1: tag,      // hold time [s]
                    param2: 0.5,      // acceptance radius [m]
                    param4: f32::NAN, // no yaw: not a dock
                    ..at(seq, 0, cmd::NAV_WAYPOINT, n, e)
                }
            })
            .collect(),
        1 => {
            // One inclusion polygon around the harbour basin, then up to two exclusion circles.
            let corners = [(0.5, 0.5), (0.5, 25.0), (25.0, 25.0), (25.0, 0.5)];
            let mut items: Vec<ItemInt> = corners
                .iter()
                .zip(0u16..)
                .map(|(&(n, e), seq)| ItemInt {
                    param1: 4.0, // vertex count
                    param2: 0.0, // group
                    ..at(
                        seq,
                        1,
                        cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                        n + rng.random_range(0.0..0.4),
                        e + rng.random_range(0.0..0.4),
                    )
                })
                .collect();
            for seq in 4..4 + rng.random_range(0..=2u16) {
                let (n, e) = water(rng);
                items.push(ItemInt {
                    param1: 1.0 + tag, // radius [m]
                    ..at(seq, 1, cmd::NAV_FENCE_CIRCLE_EXCLUSION, n, e)
                });
            }
            items
        }
        _ => (0..rng.random_range(1..=5u16))
            .map(|seq| {
                let (n, e) = water(rng);
                at(seq, 2, cmd::NAV_RALLY_POINT, n, e)
            })
            .collect(),
    }
}

/// `items` with item `bad` made invalid (an infinite altitude: every item here has a position,
/// and the daemon refuses it as MAV_MISSION_INVALID_PARAM7 when that item arrives).
pub fn spoiled(mut items: Vec<ItemInt>, bad: usize) -> Vec<ItemInt> {
    if let Some(w) = items.get_mut(bad) {
        w.z = f32::INFINITY;
    }
    items
}

/// Two item lists are the same plan, bit for bit (NaN equal to NaN).
pub fn same(a: &[ItemInt], b: &[ItemInt]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.same_bits(y))
}

/// Parameters the test sets: none of them changes whether the plans above validate. Each with
/// its range [min, max] (a quarter step, exact in f32 and f64).
pub const PARAMS: [(&str, f32, f32); 4] = [
    ("FS_GCS_TIMEOUT", 1.0, 120.0),
    ("MAP_SYNC_S", 10.0, 3600.0),
    ("BATT_LOW_VOLT", 0.0, 30.0),
    ("BATT_CRT_VOLT", 0.0, 30.0),
];

/// A random value for parameter `i` of [`PARAMS`].
pub fn param_value(rng: &mut ChaCha8Rng, i: usize) -> f32 {
    let (_, lo, hi) = PARAMS[i % PARAMS.len()];
    let steps = ((hi - lo) * 4.0) as u32;
    lo + rng.random_range(0..=steps) as f32 * 0.25
}
