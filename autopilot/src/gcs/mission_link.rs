//! Glue between MAVLink mission messages and the `mission` crate's sans-IO server: field copies
//! in both directions (MISSION_ITEM_INT through `raw.rs`, so an unknown command or frame still
//! reaches the validator and gets its specific MAV_MISSION_* result).

// MISSION_REQUEST is deprecated upstream but older ground stations still send it (PROTOCOL.md).
#![allow(deprecated)]

use super::frame::{Frame, Outbound};
use super::raw;
use mav_dialect::saucer::*;
use mission::wire::{Ack, Count, Incoming, MissionResult, Outgoing, Peer, Request, TypeOnly};

/// A mission-protocol message from a ground station, with its (target_system, target_component).
#[must_use]
pub fn incoming(f: &Frame) -> Option<(Incoming, u8, u8)> {
    if f.msg_id == raw::MISSION_ITEM_INT_ID {
        let (item, ts, tc) = raw::item_from_payload(&f.payload);
        return Some((Incoming::Item(item), ts, tc));
    }
    let m = f.message.as_ref()?;
    Some(match m {
        MavMessage::MISSION_COUNT(c) => (
            Incoming::Count(Count {
                count: c.count,
                mission_type: c.mission_type as u8,
                opaque_id: c.opaque_id,
            }),
            c.target_system,
            c.target_component,
        ),
        MavMessage::MISSION_REQUEST_LIST(r) => (
            Incoming::RequestList(TypeOnly {
                mission_type: r.mission_type as u8,
            }),
            r.target_system,
            r.target_component,
        ),
        MavMessage::MISSION_REQUEST_INT(r) => (
            Incoming::RequestInt(Request {
                seq: r.seq,
                mission_type: r.mission_type as u8,
            }),
            r.target_system,
            r.target_component,
        ),
        MavMessage::MISSION_REQUEST(r) => (
            Incoming::Request(Request {
                seq: r.seq,
                mission_type: r.mission_type as u8,
            }),
            r.target_system,
            r.target_component,
        ),
        MavMessage::MISSION_ACK(a) => (
            Incoming::Ack(Ack {
                result: MissionResult::from_u8(a.mavtype as u8).unwrap_or(MissionResult::Error),
                mission_type: a.mission_type as u8,
                opaque_id: a.opaque_id,
            }),
            a.target_system,
            a.target_component,
        ),
        MavMessage::MISSION_CLEAR_ALL(c) => (
            Incoming::ClearAll(TypeOnly {
                mission_type: c.mission_type as u8,
            }),
            c.target_system,
            c.target_component,
        ),
        _ => return None,
    })
}

fn mission_type(raw: u8) -> MavMissionType {
    num_mission_type(raw).unwrap_or(MavMissionType::MAV_MISSION_TYPE_MISSION)
}

fn num_mission_type(raw: u8) -> Option<MavMissionType> {
    [
        MavMissionType::MAV_MISSION_TYPE_MISSION,
        MavMissionType::MAV_MISSION_TYPE_FENCE,
        MavMissionType::MAV_MISSION_TYPE_RALLY,
        MavMissionType::MAV_MISSION_TYPE_ALL,
    ]
    .into_iter()
    .find(|t| *t as u8 == raw)
}

fn mission_result(r: MissionResult) -> MavMissionResult {
    use MavMissionResult as R;
    [
        R::MAV_MISSION_ACCEPTED,
        R::MAV_MISSION_ERROR,
        R::MAV_MISSION_UNSUPPORTED_FRAME,
        R::MAV_MISSION_UNSUPPORTED,
        R::MAV_MISSION_NO_SPACE,
        R::MAV_MISSION_INVALID,
        R::MAV_MISSION_INVALID_PARAM1,
        R::MAV_MISSION_INVALID_PARAM2,
        R::MAV_MISSION_INVALID_PARAM3,
        R::MAV_MISSION_INVALID_PARAM4,
        R::MAV_MISSION_INVALID_PARAM5_X,
        R::MAV_MISSION_INVALID_PARAM6_Y,
        R::MAV_MISSION_INVALID_PARAM7,
        R::MAV_MISSION_INVALID_SEQUENCE,
        R::MAV_MISSION_DENIED,
        R::MAV_MISSION_OPERATION_CANCELLED,
    ]
    .into_iter()
    .find(|x| *x as u8 == r as u8)
    .unwrap_or(R::MAV_MISSION_ERROR)
}

/// The MAVLink message for a mission-server reply to `to`.
#[must_use]
pub fn outgoing(to: Peer, msg: &Outgoing) -> Outbound {
    let (ts, tc) = (to.system, to.component);
    match msg {
        Outgoing::Count(c) => Outbound::Message(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
            count: c.count,
            target_system: ts,
            target_component: tc,
            mission_type: mission_type(c.mission_type),
            opaque_id: c.opaque_id,
        })),
        Outgoing::RequestInt(r) => {
            Outbound::Message(MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
                seq: r.seq,
                target_system: ts,
                target_component: tc,
                mission_type: mission_type(r.mission_type),
            }))
        }
        Outgoing::Item(w) => Outbound::Raw {
            msg_id: raw::MISSION_ITEM_INT_ID,
            payload: raw::item_to_payload(w, (ts, tc)),
        },
        Outgoing::Ack(a) => Outbound::Message(MavMessage::MISSION_ACK(MISSION_ACK_DATA {
            target_system: ts,
            target_component: tc,
            mavtype: mission_result(a.result),
            mission_type: mission_type(a.mission_type),
            opaque_id: a.opaque_id,
        })),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_map_one_to_one() {
        for v in 0..=15u8 {
            let r = MissionResult::from_u8(v).unwrap();
            assert_eq!(mission_result(r) as u8, v);
        }
        assert_eq!(mission_type(255), MavMissionType::MAV_MISSION_TYPE_ALL);
        assert_eq!(mission_type(2), MavMissionType::MAV_MISSION_TYPE_RALLY);
    }
}
