//! Mission, fence and rally items in SI units (metres, seconds, radians). Positions keep the frame
//! they arrived in, so a download returns exactly what was uploaded.

use serde::{Deserialize, Serialize};

/// The MAVLink frame a global position arrived in. GLOBAL (0) / GLOBAL_RELATIVE_ALT (3) mean the
/// same as the `_INT` frames inside MISSION_ITEM_INT (PROTOCOL.md); the id is kept for the reply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum GlobalFrame {
    /// MAV_FRAME_GLOBAL (0), altitude AMSL.
    Global,
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT (3), altitude above home.
    GlobalRelativeAlt,
    /// MAV_FRAME_GLOBAL_INT (5), altitude AMSL.
    GlobalInt,
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT_INT (6), altitude above home.
    GlobalRelativeAltInt,
}

/// Where a positional item is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Position {
    /// WGS84 latitude / longitude (rad) and altitude (m) (ignored by a boat, kept for the reply).
    Global {
        /// Latitude (rad).
        lat_rad: f64,
        /// Longitude (rad).
        lon_rad: f64,
        /// Altitude (m), AMSL or relative to home by `frame`.
        alt_m: f64,
        /// The frame it arrived in.
        frame: GlobalFrame,
    },
    /// MAV_FRAME_LOCAL_NED (1) relative to the local origin (m).
    LocalNed {
        /// North (m).
        north_m: f64,
        /// East (m).
        east_m: f64,
        /// Down (m).
        down_m: f64,
    },
}

/// Which side of the hull faces the quay at the berth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DockSide {
    /// Bow to the quay (param1 = 1).
    Bow,
    /// Stern to the quay (param1 = 2).
    Stern,
    /// Port side to the quay (param1 = 3).
    Port,
    /// Starboard side to the quay (param1 = 4).
    Starboard,
}

impl DockSide {
    /// The berth heading [rad, NED, 0 = north, clockwise] that puts this side towards a quay
    /// face whose inward normal (berth → quay) points along `quay_normal_rad`.
    #[must_use]
    pub fn heading_for_quay(self, quay_normal_rad: f64) -> f64 {
        use std::f64::consts::{FRAC_PI_2, PI};
        let h = match self {
            DockSide::Bow => quay_normal_rad,
            DockSide::Stern => quay_normal_rad + PI,
            // Port is 90° anticlockwise of the bow, so the bow is 90° clockwise of the normal.
            DockSide::Port => quay_normal_rad + FRAC_PI_2,
            DockSide::Starboard => quay_normal_rad - FRAC_PI_2,
        };
        // Into (-π, π]; `autopilot::frames::wrap_pi` lives downstream of this crate.
        h.sin().atan2(h.cos())
    }

    /// Lower-case word for messages.
    #[must_use]
    pub fn noun(self) -> &'static str {
        match self {
            DockSide::Bow => "bow",
            DockSide::Stern => "stern",
            DockSide::Port => "port",
            DockSide::Starboard => "starboard",
        }
    }
}

/// MAV_CMD_NAV_WAYPOINT. With a finite yaw it is a "waypoint with heading"; if it ends a mission
/// it is a dock (see [`crate::Plan::final_dock`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Waypoint {
    /// Where.
    pub position: Position,
    /// param1: hold time at the waypoint (s).
    pub hold_s: f64,
    /// param2: acceptance radius (m) (0 = the vehicle's default).
    pub acceptance_radius_m: f64,
    /// param3: pass radius (m) (0 = pass through).
    pub pass_radius_m: f64,
    /// param4: heading at the waypoint (rad); `None` (NaN on the wire) = free.
    pub yaw_rad: Option<f64>,
}

/// Our dialect's dock command ([`crate::wire::cmd::NAV_DOCK`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Dock {
    /// The berth.
    pub position: Position,
    /// param1: the side towards the quay; `None` (0) = dock by heading.
    pub side: Option<DockSide>,
    /// param4: berth heading (rad); required when `side` is `None`. With a side the heading
    /// follows the quay face and this is kept only so a download returns what was uploaded.
    pub yaw_rad: Option<f64>,
    /// param2: straight final approach length (m); `None` (NaN) or 0 = the configured default.
    pub approach_distance_m: Option<f64>,
    /// param3: speed over the final approach (m/s); `None` (NaN) or 0 = the configured default.
    pub final_speed_mps: Option<f64>,
}

/// A speed or throttle setting of MAV_CMD_DO_CHANGE_SPEED.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Setting {
    /// -1: leave as it is.
    Unchanged,
    /// -2: back to the vehicle's default.
    Default,
    /// A value (m/s for speed, percent for throttle).
    Value(f64),
}

/// Which delay command an item came as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum DelayKind {
    /// MAV_CMD_NAV_DELAY (93).
    Nav,
    /// MAV_CMD_CONDITION_DELAY (112).
    Condition,
}

/// One item of a mission, fence or rally plan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Item {
    /// Go to a point (optionally with a heading, optionally holding there).
    Waypoint(Waypoint),
    /// Dock at a berth, by heading or by side.
    Dock(Dock),
    /// Leave the berth (MAV_CMD_NAV_TAKEOFF); position and heading are optional.
    Takeoff {
        /// Where to go after leaving the berth (`None` in MAV_FRAME_MISSION).
        position: Option<Position>,
        /// param4 heading (rad); `None` = free.
        yaw_rad: Option<f64>,
    },
    /// Go home (MAV_CMD_NAV_RETURN_TO_LAUNCH).
    Return,
    /// MAV_CMD_DO_CHANGE_SPEED.
    SpeedChange {
        /// param1: MAVLink SPEED_TYPE (0 airspeed, 1 ground speed, …), kept as sent.
        speed_type: u8,
        /// param2 (m/s).
        speed_mps: Setting,
        /// param3 (%).
        throttle_pct: Setting,
    },
    /// Wait.
    Delay {
        /// param1 (s).
        delay_s: f64,
        /// Which command.
        kind: DelayKind,
    },
    /// MAV_CMD_DO_JUMP.
    Jump {
        /// param1: the item to continue at.
        target_seq: u16,
        /// param2: how many times (-1 = forever).
        repeat: i32,
    },
    /// A fence polygon vertex (MAV_CMD_NAV_FENCE_POLYGON_VERTEX_*).
    FenceVertex {
        /// Inclusion (stay inside) or exclusion (stay outside).
        inclusion: bool,
        /// param1: vertices in this polygon.
        vertex_count: u16,
        /// param2: inclusion group (0 for exclusion polygons).
        group: u8,
        /// Where (global or local).
        position: Position,
    },
    /// A fence circle (MAV_CMD_NAV_FENCE_CIRCLE_*).
    FenceCircle {
        /// Inclusion or exclusion.
        inclusion: bool,
        /// param1 (m).
        radius_m: f64,
        /// param2: inclusion group (0 for exclusion circles).
        group: u8,
        /// Centre.
        position: Position,
    },
    /// A rally point (MAV_CMD_NAV_RALLY_POINT).
    Rally {
        /// Where.
        position: Position,
    },
}

impl Item {
    /// The item's position, if it has one.
    #[must_use]
    pub fn position(&self) -> Option<Position> {
        match self {
            Item::Waypoint(w) => Some(w.position),
            Item::Dock(d) => Some(d.position),
            Item::Takeoff { position, .. } => *position,
            Item::FenceVertex { position, .. }
            | Item::FenceCircle { position, .. }
            | Item::Rally { position } => Some(*position),
            Item::Return | Item::SpeedChange { .. } | Item::Delay { .. } | Item::Jump { .. } => {
                None
            }
        }
    }

    /// A short name for messages ("waypoint", "dock", …).
    #[must_use]
    pub fn noun(&self) -> &'static str {
        match self {
            Item::Waypoint(_) => "waypoint",
            Item::Dock(_) => "dock",
            Item::Takeoff { .. } => "take-off",
            Item::Return => "return",
            Item::SpeedChange { .. } => "speed change",
            Item::Delay { .. } => "delay",
            Item::Jump { .. } => "jump",
            Item::FenceVertex { .. } => "fence vertex",
            Item::FenceCircle { .. } => "fence circle",
            Item::Rally { .. } => "rally point",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn side_heading_faces_the_quay() {
        // Quay to the east (normal 90°): port side to it means heading south (180°).
        let tol = 1e-12; // rad
        assert!((DockSide::Port.heading_for_quay(FRAC_PI_2).abs() - PI).abs() < tol);
        assert!((DockSide::Starboard.heading_for_quay(FRAC_PI_2)).abs() < tol);
        assert!((DockSide::Bow.heading_for_quay(FRAC_PI_2) - FRAC_PI_2).abs() < tol);
        assert!((DockSide::Stern.heading_for_quay(FRAC_PI_2) + FRAC_PI_2).abs() < tol);
    }
}
