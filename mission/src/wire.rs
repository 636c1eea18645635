//! The mission protocol's messages as plain structs that mirror the MAVLink fields one to one
//! (MISSION_COUNT 44, MISSION_REQUEST_LIST 43, MISSION_REQUEST_INT 51, MISSION_REQUEST 40,
//! MISSION_ITEM_INT 73, MISSION_ACK 47, MISSION_CLEAR_ALL 45), so the daemon's glue to the
//! generated `mav_dialect` types is a field copy. Target system / component are not here: the
//! caller addresses replies to the [`Peer`] that sent the request.

use serde::{Deserialize, Serialize};

/// MAVLink command ids (`MAV_CMD`) the mission crate understands.
pub mod cmd {
    /// MAV_CMD_NAV_WAYPOINT: param1 hold (s), param2 acceptance radius (m), param3 pass radius
    /// (m), param4 yaw (deg) (NaN = free).
    pub const NAV_WAYPOINT: u16 = 16;
    /// MAV_CMD_NAV_RETURN_TO_LAUNCH.
    pub const NAV_RETURN_TO_LAUNCH: u16 = 20;
    /// MAV_CMD_NAV_TAKEOFF (for a boat: leave the berth).
    pub const NAV_TAKEOFF: u16 = 22;
    /// MAV_CMD_NAV_DELAY: param1 delay (s) (-1 = time of day, not supported).
    pub const NAV_DELAY: u16 = 93;
    /// MAV_CMD_CONDITION_DELAY: param1 delay (s).
    pub const CONDITION_DELAY: u16 = 112;
    /// MAV_CMD_DO_JUMP: param1 target seq, param2 repeat count (-1 = forever).
    pub const DO_JUMP: u16 = 177;
    /// MAV_CMD_DO_CHANGE_SPEED: param1 speed type, param2 speed (m/s), param3 throttle (%).
    pub const DO_CHANGE_SPEED: u16 = 178;
    /// MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION: param1 vertex count, param2 group.
    pub const NAV_FENCE_POLYGON_VERTEX_INCLUSION: u16 = 5001;
    /// MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION: param1 vertex count.
    pub const NAV_FENCE_POLYGON_VERTEX_EXCLUSION: u16 = 5002;
    /// MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION: param1 radius (m), param2 group.
    pub const NAV_FENCE_CIRCLE_INCLUSION: u16 = 5003;
    /// MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION: param1 radius (m).
    pub const NAV_FENCE_CIRCLE_EXCLUSION: u16 = 5004;
    /// MAV_CMD_NAV_RALLY_POINT.
    pub const NAV_RALLY_POINT: u16 = 5100;
    /// Our dialect's dock command (`MAV_CMD_SAUCER_NAV_DOCK` in `saucer.xml`): param1 side
    /// (0 = by heading, 1 bow, 2 stern, 3 port, 4 starboard), param2 approach distance (m)
    /// (0 / NaN = default), param3 final speed (m/s) (0 / NaN = default), param4 berth heading
    /// (deg) (used when param1 = 0; with a side the heading follows the quay), x / y / z the
    /// berth. 45 100 is unused by common.xml, development.xml and ardupilotmega.xml of mavlink
    /// 0.21 (ardupilotmega uses 42 000–43 005, AVSSUAS and storm32 60 002–60 072).
    pub const NAV_DOCK: u16 = 45_100;
}

/// MAVLink frame ids (`MAV_FRAME`) accepted in MISSION_ITEM_INT.
pub mod frame {
    /// MAV_FRAME_GLOBAL: in MISSION_ITEM_INT treated like GLOBAL_INT (degE7, AMSL), as MAVProxy
    /// and Mission Planner files use it.
    pub const GLOBAL: u8 = 0;
    /// MAV_FRAME_LOCAL_NED: x north, y east in `m * 1e4`, z down (m).
    pub const LOCAL_NED: u8 = 1;
    /// MAV_FRAME_MISSION: not a coordinate frame (non-positional commands).
    pub const MISSION: u8 = 2;
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT: in MISSION_ITEM_INT treated like GLOBAL_RELATIVE_ALT_INT.
    pub const GLOBAL_RELATIVE_ALT: u8 = 3;
    /// MAV_FRAME_GLOBAL_INT: degE7, altitude AMSL (m).
    pub const GLOBAL_INT: u8 = 5;
    /// MAV_FRAME_GLOBAL_RELATIVE_ALT_INT: degE7, altitude above home (m).
    pub const GLOBAL_RELATIVE_ALT_INT: u8 = 6;
}

/// The system / component ids of a ground station (who sent a request, who gets the reply).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Peer {
    /// MAVLink system id.
    pub system: u8,
    /// MAVLink component id.
    pub component: u8,
}

/// `MAV_MISSION_TYPE`: which of the three plans a message is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum MissionType {
    /// MAV_MISSION_TYPE_MISSION (0).
    Mission = 0,
    /// MAV_MISSION_TYPE_FENCE (1).
    Fence = 1,
    /// MAV_MISSION_TYPE_RALLY (2).
    Rally = 2,
}

impl MissionType {
    /// MAV_MISSION_TYPE_ALL (255), only meaningful in MISSION_CLEAR_ALL.
    pub const ALL: u8 = 255;
    /// The three plan types in order.
    pub const EACH: [MissionType; 3] =
        [MissionType::Mission, MissionType::Fence, MissionType::Rally];

    /// The type for a MAVLink value; `None` for 255 (ALL) and unknown values.
    #[must_use]
    pub fn from_u8(value: u8) -> Option<Self> {
        match value {
            0 => Some(Self::Mission),
            1 => Some(Self::Fence),
            2 => Some(Self::Rally),
            _ => None,
        }
    }

    /// Index 0..3 for arrays of per-type state.
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// A lower-case word for messages ("mission", "fence", "rally").
    #[must_use]
    pub fn noun(self) -> &'static str {
        match self {
            Self::Mission => "mission",
            Self::Fence => "fence",
            Self::Rally => "rally",
        }
    }
}

/// `MAV_MISSION_RESULT`, the `type` field of MISSION_ACK, with MAVLink's numeric values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
#[allow(missing_docs)] // each variant is the MAVLink entry of the same name
pub enum MissionResult {
    Accepted = 0,
    Error = 1,
    UnsupportedFrame = 2,
    Unsupported = 3,
    NoSpace = 4,
    Invalid = 5,
    InvalidParam1 = 6,
    InvalidParam2 = 7,
    InvalidParam3 = 8,
    InvalidParam4 = 9,
    InvalidParam5X = 10,
    InvalidParam6Y = 11,
    InvalidParam7 = 12,
    InvalidSequence = 13,
    Denied = 14,
    OperationCancelled = 15,
}

impl MissionResult {
    /// The result for a MAVLink value; `None` if unknown.
    #[must_use]
    pub fn from_u8(value: u8) -> Option<Self> {
        use MissionResult::*;
        const ALL: [MissionResult; 16] = [
            Accepted,
            Error,
            UnsupportedFrame,
            Unsupported,
            NoSpace,
            Invalid,
            InvalidParam1,
            InvalidParam2,
            InvalidParam3,
            InvalidParam4,
            InvalidParam5X,
            InvalidParam6Y,
            InvalidParam7,
            InvalidSequence,
            Denied,
            OperationCancelled,
        ];
        ALL.get(usize::from(value)).copied()
    }

    /// The MAVLink enum entry name, e.g. `MAV_MISSION_INVALID_PARAM4`.
    #[must_use]
    pub fn mavlink_name(self) -> &'static str {
        use MissionResult::*;
        match self {
            Accepted => "MAV_MISSION_ACCEPTED",
            Error => "MAV_MISSION_ERROR",
            UnsupportedFrame => "MAV_MISSION_UNSUPPORTED_FRAME",
            Unsupported => "MAV_MISSION_UNSUPPORTED",
            NoSpace => "MAV_MISSION_NO_SPACE",
            Invalid => "MAV_MISSION_INVALID",
            InvalidParam1 => "MAV_MISSION_INVALID_PARAM1",
            InvalidParam2 => "MAV_MISSION_INVALID_PARAM2",
            InvalidParam3 => "MAV_MISSION_INVALID_PARAM3",
            InvalidParam4 => "MAV_MISSION_INVALID_PARAM4",
            InvalidParam5X => "MAV_MISSION_INVALID_PARAM5_X",
            InvalidParam6Y => "MAV_MISSION_INVALID_PARAM6_Y",
            InvalidParam7 => "MAV_MISSION_INVALID_PARAM7",
            InvalidSequence => "MAV_MISSION_INVALID_SEQUENCE",
            Denied => "MAV_MISSION_DENIED",
            OperationCancelled => "MAV_MISSION_OPERATION_CANCELLED",
        }
    }
}

/// MISSION_ITEM_INT (73), field for field. `mission_type` is the raw MAV_MISSION_TYPE.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)] // fields are the MAVLink fields of the same name
pub struct ItemInt {
    pub seq: u16,
    pub frame: u8,
    pub command: u16,
    pub current: u8,
    pub autocontinue: u8,
    pub param1: f32,
    pub param2: f32,
    pub param3: f32,
    pub param4: f32,
    pub x: i32,
    pub y: i32,
    pub z: f32,
    pub mission_type: u8,
}

impl ItemInt {
    /// Bitwise equality: NaN params compare equal to NaN (QGC sends NaN for "unset").
    #[must_use]
    pub fn same_bits(&self, other: &ItemInt) -> bool {
        self.seq == other.seq
            && self.frame == other.frame
            && self.command == other.command
            && self.current == other.current
            && self.autocontinue == other.autocontinue
            && same_f32(self.param1, other.param1)
            && same_f32(self.param2, other.param2)
            && same_f32(self.param3, other.param3)
            && same_f32(self.param4, other.param4)
            && self.x == other.x
            && self.y == other.y
            && same_f32(self.z, other.z)
            && self.mission_type == other.mission_type
    }
}

fn same_f32(a: f32, b: f32) -> bool {
    (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
}

/// MISSION_COUNT (44).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Count {
    /// Number of items.
    pub count: u16,
    /// Raw MAV_MISSION_TYPE.
    pub mission_type: u8,
    /// Plan id on download (0 on upload, 0 = no plan).
    pub opaque_id: u32,
}

/// MISSION_REQUEST_INT (51) or the legacy MISSION_REQUEST (40).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Request {
    /// Requested sequence number.
    pub seq: u16,
    /// Raw MAV_MISSION_TYPE.
    pub mission_type: u8,
}

/// MISSION_REQUEST_LIST (43) and MISSION_CLEAR_ALL (45): only the mission type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct TypeOnly {
    /// Raw MAV_MISSION_TYPE (255 = all, in MISSION_CLEAR_ALL).
    pub mission_type: u8,
}

/// MISSION_ACK (47).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Ack {
    /// The `type` field.
    pub result: MissionResult,
    /// Raw MAV_MISSION_TYPE.
    pub mission_type: u8,
    /// Plan id of the new plan on a successful upload, else 0.
    pub opaque_id: u32,
}

/// A mission-protocol message from a ground station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Incoming {
    /// MISSION_COUNT: start of an upload.
    Count(Count),
    /// MISSION_ITEM_INT during an upload.
    Item(ItemInt),
    /// MISSION_REQUEST_LIST: start of a download.
    RequestList(TypeOnly),
    /// MISSION_REQUEST_INT during a download.
    RequestInt(Request),
    /// Legacy MISSION_REQUEST during a download (answered with MISSION_ITEM_INT all the same).
    Request(Request),
    /// MISSION_ACK: end of a download, or a cancellation.
    Ack(Ack),
    /// MISSION_CLEAR_ALL.
    ClearAll(TypeOnly),
}

/// A mission-protocol message for a ground station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outgoing {
    /// MISSION_COUNT (download reply).
    Count(Count),
    /// MISSION_REQUEST_INT (upload).
    RequestInt(Request),
    /// MISSION_ITEM_INT (download reply).
    Item(ItemInt),
    /// MISSION_ACK.
    Ack(Ack),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_mirror_mavlink_values() {
        for v in 0..=15u8 {
            let r = MissionResult::from_u8(v).unwrap();
            assert_eq!(r as u8, v);
        }
        assert_eq!(MissionResult::from_u8(16), None);
        assert_eq!(MissionResult::InvalidParam4 as u8, 9);
        assert_eq!(
            MissionResult::InvalidSequence.mavlink_name(),
            "MAV_MISSION_INVALID_SEQUENCE"
        );
    }

    #[test]
    fn mission_types_mirror_mavlink_values() {
        for t in MissionType::EACH {
            assert_eq!(MissionType::from_u8(t as u8), Some(t));
        }
        assert_eq!(MissionType::from_u8(MissionType::ALL), None);
        assert_eq!(MissionType::Rally.index(), 2);
    }

    #[test]
    fn same_bits_treats_nan_as_equal() {
        let a = ItemInt {
            param4: f32::NAN,
            ..ItemInt::default()
        };
        assert!(a.same_bits(&a));
        let b = ItemInt { param4: 90.0, ..a };
        assert!(!a.same_bits(&b));
    }
}
