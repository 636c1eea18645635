//! The view as one more ground station (PROTOCOL.md): its own HEARTBEAT (MAV_TYPE_GCS) once a
//! second, a full tile sync request (MAV_CMD_REQUEST_MESSAGE 53001, param2 0) when it first
//! hears the daemon and again whenever the map is still empty after a while, and the
//! COMMAND_INT for a validated [`Request`]. Sans-IO: time in, messages out.

use super::request::{Berth, Request};
use mav_dialect::saucer::*;
use mav_dialect::units;
use std::time::Duration;

/// Our system id (the usual ground-station id).
pub const SYSTEM_ID: u8 = 255;
/// Our component id (MAV_COMP_ID_MISSIONPLANNER).
pub const COMPONENT_ID: u8 = 190;
/// HEARTBEAT period.
const HEARTBEAT_PERIOD: Duration = Duration::from_secs(1);
/// Re-request the full sync this often while no tile has arrived.
const RESYNC_PERIOD: Duration = Duration::from_secs(3);

/// Link state towards one daemon.
#[derive(Debug, Clone, Default)]
pub struct ViewLink {
    /// The daemon's system / component id, from its HEARTBEAT.
    pub target: Option<(u8, u8)>,
    next_heartbeat: Duration,
    next_sync: Option<Duration>,
    /// Commands sent.
    pub commands_sent: u64,
}

impl ViewLink {
    /// Notes a message from the daemon (its ids come from the frame header).
    pub fn heard(&mut self, msg: &MavMessage, system: u8, component: u8, now: Duration) {
        if let MavMessage::HEARTBEAT(h) = msg {
            if h.mavtype != MavType::MAV_TYPE_GCS && self.target.is_none() {
                self.target = Some((system, component));
                self.next_sync = Some(now);
            }
        }
    }

    /// What to send at `now`; `have_tiles` says whether the map mirror holds any tile.
    pub fn poll(&mut self, now: Duration, have_tiles: bool) -> Vec<MavMessage> {
        let mut out = Vec::new();
        if now >= self.next_heartbeat {
            self.next_heartbeat = now + HEARTBEAT_PERIOD;
            out.push(MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                custom_mode: 0,
                mavtype: MavType::MAV_TYPE_GCS,
                autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
                base_mode: MavModeFlag::empty(),
                system_status: MavState::MAV_STATE_ACTIVE,
                mavlink_version: 3,
            }));
        }
        if let (Some(at), Some((sys, comp))) = (self.next_sync, self.target) {
            if now >= at {
                self.next_sync = (!have_tiles).then_some(now + RESYNC_PERIOD);
                if !have_tiles {
                    out.push(command_long(
                        sys,
                        comp,
                        MavCmd::MAV_CMD_REQUEST_MESSAGE,
                        53001.0,
                    ));
                }
            }
        }
        out
    }

    /// The COMMAND_INT for a validated request, `None` before the daemon is known.
    pub fn command(&mut self, r: &Request) -> Option<MavMessage> {
        let (sys, comp) = self.target?;
        let msg = command_int(sys, comp, r)?;
        self.commands_sent += 1;
        Some(msg)
    }
}

fn command_long(sys: u8, comp: u8, command: MavCmd, p1: f32) -> MavMessage {
    MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        param1: p1,
        command,
        target_system: sys,
        target_component: comp,
        ..COMMAND_LONG_DATA::default()
    })
}

/// COMMAND_INT in MAV_FRAME_LOCAL_NED (x, y in m · 1e4): MAV_CMD_SAUCER_NAV_DOCK with param1
/// side, param2/3 = 0 (the daemon's DOCK_APPROACH / DOCK_SPEED), param4 heading [deg]; or
/// MAV_CMD_DO_REPOSITION with param1 = -1 (default speed) and param4 = NaN (free yaw).
/// `None` if a coordinate does not fit.
#[must_use]
pub fn command_int(sys: u8, comp: u8, r: &Request) -> Option<MavMessage> {
    let (command, x, y, p1, p4) = match *r {
        Request::Dock {
            x_ned_m,
            y_ned_m,
            berth,
        } => {
            let (side, heading_deg) = match berth {
                Berth::Heading(h) => (0.0, units::rad_to_deg(h) as f32),
                Berth::Side(s) => (f32::from(s.dock_side()), 0.0),
            };
            (
                MavCmd::MAV_CMD_SAUCER_NAV_DOCK,
                x_ned_m,
                y_ned_m,
                side,
                heading_deg,
            )
        }
        Request::GoTo { x_ned_m, y_ned_m } => (
            MavCmd::MAV_CMD_DO_REPOSITION,
            x_ned_m,
            y_ned_m,
            -1.0,
            f32::NAN,
        ),
    };
    Some(MavMessage::COMMAND_INT(COMMAND_INT_DATA {
        param1: p1,
        param2: 0.0,
        param3: 0.0,
        param4: p4,
        x: units::m_to_m_e4(x)?,
        y: units::m_to_m_e4(y)?,
        z: 0.0,
        command,
        target_system: sys,
        target_component: comp,
        frame: MavFrame::MAV_FRAME_LOCAL_NED,
        current: 0,
        autocontinue: 0,
    }))
}
