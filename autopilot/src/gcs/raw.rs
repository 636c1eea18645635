//! Field-by-field readers and writers for the messages whose generated types cannot carry every
//! value a ground station may send: COMMAND_LONG / COMMAND_INT with an unknown command (which
//! still needs a COMMAND_ACK `UNSUPPORTED`), MISSION_ITEM_INT with an unknown command or frame
//! (which needs the specific MAV_MISSION_* result), and COMMAND_ACK for such commands.
//! Offsets are the MAVLink 2 wire order (fields sorted by size, extensions last).

use mission::wire::ItemInt;

/// MISSION_ITEM_INT message id.
pub const MISSION_ITEM_INT_ID: u32 = 73;
/// COMMAND_INT message id.
pub const COMMAND_INT_ID: u32 = 75;
/// COMMAND_LONG message id.
pub const COMMAND_LONG_ID: u32 = 76;
/// COMMAND_ACK message id.
pub const COMMAND_ACK_ID: u32 = 77;

fn f32_at(p: &[u8], at: usize) -> f32 {
    p.get(at..at + 4)
        .and_then(|b| b.try_into().ok())
        .map_or(0.0, f32::from_le_bytes)
}

fn i32_at(p: &[u8], at: usize) -> i32 {
    p.get(at..at + 4)
        .and_then(|b| b.try_into().ok())
        .map_or(0, i32::from_le_bytes)
}

fn u16_at(p: &[u8], at: usize) -> u16 {
    p.get(at..at + 2)
        .and_then(|b| b.try_into().ok())
        .map_or(0, u16::from_le_bytes)
}

fn u8_at(p: &[u8], at: usize) -> u8 {
    p.get(at).copied().unwrap_or(0)
}

/// A COMMAND_LONG or COMMAND_INT, numbers only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// MAV_CMD value.
    pub command: u16,
    /// param1..param4.
    pub params: [f32; 4],
    /// param5 / x: degE7 or local (COMMAND_INT); a float for COMMAND_LONG, see `long_xyz`.
    pub x: i32,
    /// param6 / y.
    pub y: i32,
    /// param7 / z.
    pub z: f32,
    /// COMMAND_LONG's param5 and param6 as sent (floats); `None` for COMMAND_INT.
    pub long_xy: Option<[f32; 2]>,
    /// MAV_FRAME (COMMAND_INT only, 0 for COMMAND_LONG).
    pub frame: u8,
    /// Addressee system.
    pub target_system: u8,
    /// Addressee component.
    pub target_component: u8,
}

impl Command {
    /// Reads a COMMAND_LONG payload (zero-extended).
    #[must_use]
    pub fn from_long(p: &[u8]) -> Self {
        Self {
            command: u16_at(p, 28),
            params: [f32_at(p, 0), f32_at(p, 4), f32_at(p, 8), f32_at(p, 12)],
            x: 0,
            y: 0,
            z: f32_at(p, 24),
            long_xy: Some([f32_at(p, 16), f32_at(p, 20)]),
            frame: 0,
            target_system: u8_at(p, 30),
            target_component: u8_at(p, 31),
        }
    }

    /// Reads a COMMAND_INT payload (zero-extended).
    #[must_use]
    pub fn from_int(p: &[u8]) -> Self {
        Self {
            command: u16_at(p, 28),
            params: [f32_at(p, 0), f32_at(p, 4), f32_at(p, 8), f32_at(p, 12)],
            x: i32_at(p, 16),
            y: i32_at(p, 20),
            z: f32_at(p, 24),
            long_xy: None,
            frame: u8_at(p, 32),
            target_system: u8_at(p, 30),
            target_component: u8_at(p, 31),
        }
    }
}

/// MISSION_ITEM_INT payload → the mission crate's wire struct, plus (target_system, component).
#[must_use]
pub fn item_from_payload(p: &[u8]) -> (ItemInt, u8, u8) {
    let item = ItemInt {
        param1: f32_at(p, 0),
        param2: f32_at(p, 4),
        param3: f32_at(p, 8),
        param4: f32_at(p, 12),
        x: i32_at(p, 16),
        y: i32_at(p, 20),
        z: f32_at(p, 24),
        seq: u16_at(p, 28),
        command: u16_at(p, 30),
        frame: u8_at(p, 34),
        current: u8_at(p, 35),
        autocontinue: u8_at(p, 36),
        mission_type: u8_at(p, 37),
    };
    (item, u8_at(p, 32), u8_at(p, 33))
}

/// MISSION_ITEM_INT payload from the wire struct, addressed to `target`.
#[must_use]
pub fn item_to_payload(w: &ItemInt, target: (u8, u8)) -> Vec<u8> {
    let mut p = Vec::with_capacity(38);
    for f in [w.param1, w.param2, w.param3, w.param4] {
        p.extend_from_slice(&f.to_le_bytes());
    }
    p.extend_from_slice(&w.x.to_le_bytes());
    p.extend_from_slice(&w.y.to_le_bytes());
    p.extend_from_slice(&w.z.to_le_bytes());
    p.extend_from_slice(&w.seq.to_le_bytes());
    p.extend_from_slice(&w.command.to_le_bytes());
    p.extend_from_slice(&[
        target.0,
        target.1,
        w.frame,
        w.current,
        w.autocontinue,
        w.mission_type,
    ]);
    p
}

/// COMMAND_ACK payload for any command value (`result` is the MAV_RESULT value).
#[must_use]
pub fn command_ack_payload(command: u16, result: u8, target: (u8, u8)) -> Vec<u8> {
    let c = command.to_le_bytes();
    // command, result, [ext] progress, result_param2 (i32), target_system, target_component
    vec![c[0], c[1], result, 0, 0, 0, 0, 0, target.0, target.1]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gcs::frame::{decode_datagram, encode, DecodeStats, Outbound};
    use mav_dialect::saucer::{
        MavCmd, MavFrame, MavMessage, MavMissionType, MavResult, COMMAND_INT_DATA,
        COMMAND_LONG_DATA, MISSION_ITEM_INT_DATA,
    };

    fn roundtrip(m: MavMessage) -> Vec<u8> {
        let bytes = encode(&Outbound::Message(m), 255, 190, 0);
        let mut s = DecodeStats::default();
        decode_datagram(&bytes, &mut s).remove(0).payload
    }

    #[test]
    #[allow(deprecated)] // the *_INT frames are what QGC sends
    fn offsets_match_generated_code() {
        let p = roundtrip(MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            param1: 1.0,
            param5: 5.0,
            param7: 7.0,
            command: MavCmd::MAV_CMD_REQUEST_MESSAGE,
            target_system: 3,
            target_component: 4,
            ..COMMAND_LONG_DATA::default()
        }));
        let c = Command::from_long(&p);
        assert_eq!(
            (c.command, c.target_system, c.target_component),
            (512, 3, 4)
        );
        assert_eq!((c.params[0], c.long_xy, c.z), (1.0, Some([5.0, 0.0]), 7.0));

        let p = roundtrip(MavMessage::COMMAND_INT(COMMAND_INT_DATA {
            param4: 90.0,
            x: -5,
            y: 6,
            command: MavCmd::MAV_CMD_DO_REPOSITION,
            frame: MavFrame::MAV_FRAME_GLOBAL_INT,
            target_system: 1,
            target_component: 1,
            ..COMMAND_INT_DATA::default()
        }));
        let c = Command::from_int(&p);
        assert_eq!(
            (c.command, c.x, c.y, c.frame, c.params[3]),
            (192, -5, 6, 5, 90.0)
        );

        let generated = MISSION_ITEM_INT_DATA {
            param2: 0.5,
            x: 11,
            y: -12,
            z: 1.5,
            seq: 2,
            command: MavCmd::MAV_CMD_NAV_WAYPOINT,
            target_system: 9,
            target_component: 8,
            frame: MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT,
            current: 1,
            autocontinue: 1,
            mission_type: MavMissionType::MAV_MISSION_TYPE_FENCE,
            ..MISSION_ITEM_INT_DATA::default()
        };
        let p = roundtrip(MavMessage::MISSION_ITEM_INT(generated.clone()));
        let (w, ts, tc) = item_from_payload(&p);
        assert_eq!(
            (ts, tc, w.seq, w.command, w.frame, w.mission_type),
            (9, 8, 2, 16, 6, 1)
        );
        assert_eq!(
            (w.x, w.y, w.z, w.param2, w.current, w.autocontinue),
            (11, -12, 1.5, 0.5, 1, 1)
        );
        let mut back = item_to_payload(&w, (9, 8));
        back.resize(255, 0);
        assert_eq!(back, p);
    }

    #[test]
    fn ack_of_unknown_command_parses() {
        let bytes = encode(
            &Outbound::Raw {
                msg_id: COMMAND_ACK_ID,
                payload: command_ack_payload(512, 3, (255, 190)),
            },
            1,
            1,
            0,
        );
        let mut s = DecodeStats::default();
        let f = decode_datagram(&bytes, &mut s).remove(0);
        match f.message {
            Some(MavMessage::COMMAND_ACK(a)) => {
                assert_eq!(a.command, MavCmd::MAV_CMD_REQUEST_MESSAGE);
                assert_eq!(a.result, MavResult::MAV_RESULT_UNSUPPORTED);
                assert_eq!((a.target_system, a.target_component), (255, 190));
            }
            other => panic!("not an ack: {other:?}"),
        }
    }
}
