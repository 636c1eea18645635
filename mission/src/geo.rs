//! Where items are in the boat's local frame: a horizontal point in NED and the converter from
//! WGS84 to it (a lab has no GPS; the daemon keeps a geodetic origin, PROTOCOL.md "No GPS in a lab").

use serde::{Deserialize, Serialize};

/// A horizontal point in the local NED frame (m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PointNed {
    /// North of the origin (m).
    pub north_m: f64,
    /// East of the origin (m).
    pub east_m: f64,
}

impl PointNed {
    /// A point `north_m`, `east_m` from the origin.
    #[must_use]
    pub fn new(north_m: f64, east_m: f64) -> Self {
        Self { north_m, east_m }
    }
}

/// Converts WGS84 positions of global items to the local NED frame.
pub trait GeoFrame {
    /// The local point of latitude / longitude (rad); `None` if it cannot be placed (e.g. too
    /// far from the origin for the approximation).
    fn to_ned(&self, lat_rad: f64, lon_rad: f64) -> Option<PointNed>;
}

/// Flat-earth (equirectangular) conversion around a geodetic origin: exact enough at harbour
/// scale (error grows with the square of the distance; < 1 cm within 1 km).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlatEarth {
    /// Latitude of the local origin (rad).
    pub origin_lat_rad: f64,
    /// Longitude of the local origin (rad).
    pub origin_lon_rad: f64,
}

/// WGS84 equatorial radius (m).
const EARTH_RADIUS_M: f64 = 6_378_137.0;
/// Beyond this distance from the origin the flat-earth error exceeds a few metres.
const MAX_RANGE_M: f64 = 50_000.0;

impl FlatEarth {
    /// The converter around `origin_lat_rad`, `origin_lon_rad`.
    #[must_use]
    pub fn new(origin_lat_rad: f64, origin_lon_rad: f64) -> Self {
        Self {
            origin_lat_rad,
            origin_lon_rad,
        }
    }

    /// Latitude / longitude (rad) of a local point (the inverse of [`GeoFrame::to_ned`]).
    #[must_use]
    pub fn to_geodetic(&self, p: PointNed) -> (f64, f64) {
        let lat = self.origin_lat_rad + p.north_m / EARTH_RADIUS_M;
        let lon = self.origin_lon_rad + p.east_m / (EARTH_RADIUS_M * self.origin_lat_rad.cos());
        (lat, lon)
    }
}

impl GeoFrame for FlatEarth {
    fn to_ned(&self, lat_rad: f64, lon_rad: f64) -> Option<PointNed> {
        let cos_lat = self.origin_lat_rad.cos();
        if !(lat_rad.is_finite() && lon_rad.is_finite()) || cos_lat < 1e-6 {
            return None;
        }
        // Longitude difference across the antimeridian takes the short way round.
        let mut dlon = lon_rad - self.origin_lon_rad;
        if dlon > std::f64::consts::PI {
            dlon -= std::f64::consts::TAU;
        } else if dlon < -std::f64::consts::PI {
            dlon += std::f64::consts::TAU;
        }
        let p = PointNed::new(
            (lat_rad - self.origin_lat_rad) * EARTH_RADIUS_M,
            dlon * EARTH_RADIUS_M * cos_lat,
        );
        (p.north_m.hypot(p.east_m) <= MAX_RANGE_M).then_some(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_earth_round_trips_and_scales() {
        let f = FlatEarth::new(63.4_f64.to_radians(), 10.4_f64.to_radians());
        let p = f
            .to_ned(63.401_f64.to_radians(), 10.4_f64.to_radians())
            .unwrap();
        // 0.001° of latitude ≈ 111.3 m; tolerance 0.1 m.
        assert!((p.north_m - 111.32).abs() < 0.1, "{p:?}");
        assert!(p.east_m.abs() < 1e-9);
        let (lat, lon) = f.to_geodetic(PointNed::new(12.0, -30.0));
        let back = f.to_ned(lat, lon).unwrap();
        // Inverse within 1 µm.
        assert!((back.north_m - 12.0).abs() < 1e-6 && (back.east_m + 30.0).abs() < 1e-6);
        assert_eq!(f.to_ned(f64::NAN, 0.0), None);
        assert_eq!(f.to_ned(0.0, 0.0), None, "thousands of km away");
    }
}
