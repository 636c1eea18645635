//! Sensor readings: one type per kind ([`Scan`] for the lidar, [`Range`] for the ultrasonic
//! sensors), whatever their source (driver, simulator, replay).

use crate::time::Instant;
use serde::{Deserialize, Serialize};

/// One lidar beam: its direction in the body frame and what it returned.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Beam {
    /// Beam direction in the body frame [rad]: 0 = bow, clockwise (towards starboard) positive.
    pub angle_body_rad: f64,
    /// Range from the lidar (at the hull centre) [m]; `None` when nothing returned in range.
    pub range_m: Option<f64>,
}

/// One lidar revolution, taken as if at a single instant `stamp`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scan {
    /// When the revolution completed.
    pub stamp: Instant,
    /// The beams in angular order.
    pub beams: Vec<Beam>,
    /// Shortest range the sensor reports [m] (RPLidar A1: 0.15).
    pub range_min_m: f64,
    /// Longest range the sensor reports [m] (RPLidar A1: 6.0); a beam with no return saw free
    /// space up to here.
    pub range_max_m: f64,
}

/// The four ultrasonic sensors, normal to the hull (thesis sec. 2.1, Table 2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UltrasonicPosition {
    /// Pointing forward.
    Bow,
    /// Pointing to starboard.
    Starboard,
    /// Pointing aft.
    Stern,
    /// Pointing to port.
    Port,
}

impl UltrasonicPosition {
    /// All four, in the order bow, starboard, stern, port.
    pub const ALL: [UltrasonicPosition; 4] = [Self::Bow, Self::Starboard, Self::Stern, Self::Port];

    /// Direction the sensor faces in the body frame [rad] (clockwise from the bow).
    #[must_use]
    pub fn yaw_body_rad(self) -> f64 {
        use std::f64::consts::FRAC_PI_2;
        match self {
            Self::Bow => 0.0,
            Self::Starboard => FRAC_PI_2,
            Self::Stern => std::f64::consts::PI,
            Self::Port => -FRAC_PI_2,
        }
    }

    /// Lower-case name (`"bow"`, …), as used in JSON and parameters.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Bow => "bow",
            Self::Starboard => "starboard",
            Self::Stern => "stern",
            Self::Port => "port",
        }
    }

    /// Index 0..4 in [`Self::ALL`] order.
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Where an ultrasonic sensor sits and what it can measure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UltrasonicMount {
    /// Which sensor.
    pub position: UltrasonicPosition,
    /// Sensor position in the body frame, forward [m].
    pub x_body_m: f64,
    /// Sensor position in the body frame, starboard [m].
    pub y_body_m: f64,
    /// Facing direction in the body frame [rad].
    pub yaw_body_rad: f64,
    /// Half opening angle of the cone [rad] (HC-SR04: 15°).
    pub half_cone_rad: f64,
    /// Shortest reported range [m].
    pub range_min_m: f64,
    /// Longest reported range [m].
    pub range_max_m: f64,
}

impl UltrasonicMount {
    /// The thesis layout: sensor on the hull surface (radius `hull_radius_m`), normal to it,
    /// HC-SR04 cone of ±15°, 2 cm to 4 m.
    #[must_use]
    pub fn on_hull(position: UltrasonicPosition, hull_radius_m: f64) -> Self {
        let yaw = position.yaw_body_rad();
        Self {
            position,
            x_body_m: hull_radius_m * yaw.cos(),
            y_body_m: hull_radius_m * yaw.sin(),
            yaw_body_rad: yaw,
            half_cone_rad: 15f64.to_radians(),
            range_min_m: 0.02,
            range_max_m: 4.0,
        }
    }
}

/// One ultrasonic reading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Range {
    /// When it was measured.
    pub stamp: Instant,
    /// The sensor it came from.
    pub mount: UltrasonicMount,
    /// Distance from the sensor [m]; `None` when no echo came back before the timeout.
    pub distance_m: Option<f64>,
}
