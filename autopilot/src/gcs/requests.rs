//! COMMAND_LONG / COMMAND_INT handling (every command gets a COMMAND_ACK, unknown ones
//! MAV_RESULT_UNSUPPORTED) and the messages sent on request or on a stream.

// PROTOCOL_VERSION is deprecated upstream but QGC still requests it on connect.
#![allow(deprecated)]

use super::core::{Context, Gcs};
use super::frame::Outbound;
use super::modes::Mode;
use super::raw::{self, Command};
use super::streams::id;
use super::telemetry as tm;
use super::tiles;
use super::vehicle::{Outcome, VehicleCommand, VehicleState};
use mav_dialect::saucer::*;
use mav_dialect::units;
use mission::wire::{ItemInt, MissionType, Peer};
use mission::{GeoFrame, Item, PointNed, Validator};
use std::time::Duration;

/// MAV_RESULT values.
mod result {
    pub const ACCEPTED: u8 = 0;
    pub const TEMPORARILY_REJECTED: u8 = 1;
    pub const DENIED: u8 = 2;
    pub const UNSUPPORTED: u8 = 3;
    pub const FAILED: u8 = 4;
}

/// MAV_CMD values handled here.
mod cmd {
    pub const NAV_RETURN_TO_LAUNCH: u16 = 20;
    pub const DO_SET_MODE: u16 = 176;
    pub const DO_SET_HOME: u16 = 179;
    pub const DO_REPOSITION: u16 = 192;
    pub const DO_SET_MISSION_CURRENT: u16 = 224;
    pub const DO_SET_STANDARD_MODE: u16 = 262;
    pub const MISSION_START: u16 = 300;
    pub const COMPONENT_ARM_DISARM: u16 = 400;
    pub const GET_MESSAGE_INTERVAL: u16 = 510;
    pub const SET_MESSAGE_INTERVAL: u16 = 511;
    pub const REQUEST_MESSAGE: u16 = 512;
    pub const REQUEST_PROTOCOL_VERSION: u16 = 519;
    pub const REQUEST_AUTOPILOT_CAPABILITIES: u16 = 520;
    pub const SAUCER_NAV_DOCK: u16 = mission::wire::cmd::NAV_DOCK;
}

/// COMPONENT_ARM_DISARM param2 magic that forces (MAVLink common.xml).
const FORCE_MAGIC: f32 = 21196.0;

impl Gcs {
    /// Puts the COMMAND_ACK at `at` in the output: before the messages the command produced,
    /// as QGC expects (ACK first, then e.g. AUTOPILOT_VERSION).
    fn ack(&mut self, at: usize, command: u16, result: u8, to: Peer) {
        let at = at.min(self.out.len());
        self.out.insert(
            at,
            Outbound::Raw {
                msg_id: raw::COMMAND_ACK_ID,
                payload: raw::command_ack_payload(command, result, (to.system, to.component)),
            },
        );
    }

    fn outcome(&mut self, o: Outcome) -> u8 {
        match o {
            Outcome::Accepted => result::ACCEPTED,
            Outcome::Rejected(why) => {
                self.text(4, &why);
                result::TEMPORARILY_REJECTED
            }
            Outcome::Denied(why) => {
                self.text(4, &why);
                result::DENIED
            }
        }
    }

    /// A local point from a command's x/y: COMMAND_INT in a global frame (degE7) or LOCAL_NED
    /// (m · 1e4), COMMAND_LONG in degrees.
    fn command_point(&self, c: &Command) -> Option<PointNed> {
        let geo = self.origin().geo;
        match c.long_xy {
            Some([lat, lon]) => geo.to_ned(
                units::deg_to_rad(f64::from(lat)),
                units::deg_to_rad(f64::from(lon)),
            ),
            None if c.frame == 1 => {
                Some(PointNed::new(f64::from(c.x) * 1e-4, f64::from(c.y) * 1e-4))
            }
            None => geo.to_ned(units::deg_e7_to_rad(c.x), units::deg_e7_to_rad(c.y)),
        }
    }

    pub(super) fn command(
        &mut self,
        c: &Command,
        from: Peer,
        now: Duration,
        ctx: &mut Context<'_>,
    ) {
        let p = c.params;
        let mark = self.out.len();
        let r = match c.command {
            cmd::REQUEST_MESSAGE => self.request_message(p[0], p[1], now, ctx),
            cmd::REQUEST_PROTOCOL_VERSION => self.request_message(300.0, 0.0, now, ctx),
            cmd::REQUEST_AUTOPILOT_CAPABILITIES => self.request_message(148.0, 0.0, now, ctx),
            cmd::SET_MESSAGE_INTERVAL => match self.streams.set_interval(p[0] as u32, p[1], now) {
                Ok(()) => result::ACCEPTED,
                Err(e) => {
                    self.text(4, &format!("Interval: {e}"));
                    result::DENIED
                }
            },
            cmd::GET_MESSAGE_INTERVAL => {
                let msg_id = p[0] as u32;
                self.send(MavMessage::MESSAGE_INTERVAL(MESSAGE_INTERVAL_DATA {
                    interval_us: self.streams.interval_us(msg_id),
                    message_id: msg_id as u16,
                }));
                result::ACCEPTED
            }
            cmd::COMPONENT_ARM_DISARM => {
                let o = ctx.vehicle.command(VehicleCommand::Arm {
                    arm: p[0] >= 0.5,
                    force: p[1] == FORCE_MAGIC,
                });
                self.outcome(o)
            }
            cmd::DO_SET_MODE => match Mode::from_custom_mode(p[1] as u32) {
                Some(m) if (p[0] as u32) & 1 == 1 => self.set_mode(m, ctx),
                _ => {
                    self.text(4, &format!("Mode: custom mode {} is not one of ours", p[1]));
                    result::DENIED
                }
            },
            cmd::DO_SET_STANDARD_MODE => match Mode::from_standard(p[0] as u32) {
                Some(m) => self.set_mode(m, ctx),
                None => result::DENIED,
            },
            cmd::MISSION_START => {
                let o = ctx.vehicle.command(VehicleCommand::StartMission {
                    first: p[0].max(0.0) as u16,
                });
                self.outcome(o)
            }
            cmd::DO_SET_MISSION_CURRENT => {
                let o = ctx
                    .vehicle
                    .command(VehicleCommand::SetMissionCurrent(p[0].max(0.0) as u16));
                self.streams.trigger(id::MISSION_CURRENT, now);
                self.outcome(o)
            }
            cmd::NAV_RETURN_TO_LAUNCH => {
                let o = ctx.vehicle.command(VehicleCommand::ReturnHome);
                self.outcome(o)
            }
            cmd::DO_SET_HOME => {
                let home = if p[0] >= 0.5 {
                    let s = ctx.vehicle.state();
                    Some(PointNed::new(s.pose.x_m, s.pose.y_m))
                } else {
                    self.command_point(c)
                };
                match home {
                    Some(h) => {
                        self.home = h;
                        let _ = ctx.vehicle.command(VehicleCommand::SetHome(h));
                        self.streams.trigger(id::HOME_POSITION, now);
                        result::ACCEPTED
                    }
                    None => result::DENIED,
                }
            }
            cmd::DO_REPOSITION => match self.command_point(c) {
                Some(point) => {
                    let heading_rad = if p[3].is_finite() {
                        units::deg_to_rad(f64::from(p[3]))
                    } else {
                        f64::NAN
                    };
                    let o = ctx
                        .vehicle
                        .command(VehicleCommand::GoTo { point, heading_rad });
                    self.outcome(o)
                }
                None => {
                    self.text(
                        4,
                        "Reposition: the point cannot be placed in the local frame",
                    );
                    result::DENIED
                }
            },
            cmd::SAUCER_NAV_DOCK => self.guided_dock(c, ctx),
            _ => {
                self.stats.unsupported += 1;
                result::UNSUPPORTED
            }
        };
        self.ack(mark, c.command, r, from);
    }

    fn set_mode(&mut self, m: Mode, ctx: &mut Context<'_>) -> u8 {
        let o = ctx.vehicle.command(VehicleCommand::SetMode(m));
        self.outcome(o)
    }

    /// Guided docking: the same decoding and validation as an uploaded item.
    fn guided_dock(&mut self, c: &Command, ctx: &mut Context<'_>) -> u8 {
        let (x, y, frame) = match c.long_xy {
            Some([lat, lon]) => (
                units::rad_to_deg_e7(units::deg_to_rad(f64::from(lat))).unwrap_or(i32::MAX),
                units::rad_to_deg_e7(units::deg_to_rad(f64::from(lon))).unwrap_or(i32::MAX),
                5,
            ),
            None => (c.x, c.y, c.frame),
        };
        let w = ItemInt {
            command: c.command,
            frame,
            param1: c.params[0],
            param2: c.params[1],
            param3: c.params[2],
            param4: c.params[3],
            x,
            y,
            z: c.z,
            autocontinue: 1,
            mission_type: MissionType::Mission as u8,
            ..ItemInt::default()
        };
        let geo = self.origin().geo;
        let validator = Validator {
            config: self.validation_config(),
            map: ctx.map,
            geo: Some(&geo),
        };
        match validator.check_command(&w) {
            Ok(Item::Dock(d)) => {
                let o = ctx.vehicle.command(VehicleCommand::Dock(d));
                self.outcome(o)
            }
            Ok(_) => result::FAILED,
            Err(rej) => {
                self.text(4, &format!("Dock: {rej}"));
                result::DENIED
            }
        }
    }

    /// MAV_CMD_REQUEST_MESSAGE: the message once (after the ACK, as QGC expects either order).
    fn request_message(&mut self, msg: f32, p2: f32, now: Duration, ctx: &mut Context<'_>) -> u8 {
        let msg_id = msg as u32;
        match msg_id {
            id::AUTOPILOT_VERSION => self.send(self.autopilot_version()),
            id::PROTOCOL_VERSION => {
                self.send(MavMessage::PROTOCOL_VERSION(PROTOCOL_VERSION_DATA {
                    version: 200,
                    min_version: 100,
                    max_version: 200,
                    ..PROTOCOL_VERSION_DATA::default()
                }))
            }
            id::AVAILABLE_MODES => {
                let which = p2 as usize;
                for (i, m) in Mode::ALL.into_iter().enumerate() {
                    if which == 0 || which == i + 1 {
                        self.send(available_mode(m));
                    }
                }
            }
            id::MAP_TILE => match ctx.tiles {
                Some(src) => {
                    self.send(tiles::info(src));
                    self.tiles.request(src, p2.max(0.0) as u32);
                }
                None => return result::DENIED,
            },
            _ => {
                let state = ctx.vehicle.state();
                if !self.stream_once(msg_id, &state, now, ctx) {
                    return result::UNSUPPORTED;
                }
            }
        }
        result::ACCEPTED
    }

    fn autopilot_version(&self) -> MavMessage {
        let caps = MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_INT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_COMMAND_INT
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
            | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT;
        let v = |s: &str| s.parse::<u32>().unwrap_or(0);
        let version = (v(env!("CARGO_PKG_VERSION_MAJOR")) << 24)
            | (v(env!("CARGO_PKG_VERSION_MINOR")) << 16)
            | (v(env!("CARGO_PKG_VERSION_PATCH")) << 8);
        // Stable uid: FNV-1a of the product name and the system id.
        let mut uid: u64 = 0xcbf2_9ce4_8422_2325;
        for b in b"cs-saucer-autopilot".iter().chain(&[self.system_id()]) {
            uid = (uid ^ u64::from(*b)).wrapping_mul(0x0100_0000_01b3);
        }
        MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
            capabilities: caps,
            uid,
            flight_sw_version: version,
            ..AUTOPILOT_VERSION_DATA::default()
        })
    }

    /// One message of a stream; `false` if we do not produce it.
    fn stream_once(
        &mut self,
        msg_id: u32,
        s: &VehicleState,
        now: Duration,
        ctx: &Context<'_>,
    ) -> bool {
        let origin = self.origin();
        match msg_id {
            id::HEARTBEAT => self.send(tm::heartbeat(s)),
            id::SYS_STATUS => {
                let stats = self.stats;
                self.send(tm::sys_status(s, &stats));
            }
            id::NAMED_VALUE_FLOAT => {
                for m in super::health::named_floats(&self.stats.cycle, now) {
                    self.send(m);
                }
            }
            id::NAMED_VALUE_INT => {
                let st = self.stats;
                for m in super::health::named_ints(&st.cycle, &st.decode, &st.queues, now) {
                    self.send(m);
                }
                for m in super::pose_health::named_pose_ints(&st.pose, now) {
                    self.send(m);
                }
            }
            id::ATTITUDE => self.send(tm::attitude(s, now)),
            id::MAP_PATH => self.send(tm::map_path(s, now)),
            id::LOCAL_POSITION_NED => {
                // No position before the first pose: a ground station would draw a jump
                // from the origin.
                if s.pose_valid {
                    self.send(tm::local_position(s, now));
                }
            }
            id::GLOBAL_POSITION_INT => {
                if let Some(m) = tm::global_position(s, &origin, now) {
                    self.send(m);
                }
            }
            id::MISSION_CURRENT => {
                let plans = self.server.plans();
                let total = plans.mission.items.len() as u16;
                let ids = [
                    plans.mission.opaque_id(),
                    plans.fence.opaque_id(),
                    plans.rally.opaque_id(),
                ];
                self.send(tm::mission_current(s, total, ids));
            }
            id::GPS_GLOBAL_ORIGIN => {
                if let Some(m) = tm::gps_origin(&origin) {
                    self.send(m);
                }
            }
            id::VFR_HUD => self.send(tm::vfr_hud(s)),
            id::DISTANCE_SENSOR => {
                for (i, r) in s.ranges.iter().enumerate() {
                    self.send(tm::distance_sensor(r, i as u8, now));
                }
            }
            id::BATTERY_STATUS => self.send(tm::battery(s)),
            id::HOME_POSITION => {
                if let Some(m) = tm::home_position(self.home, &origin) {
                    self.send(m);
                }
            }
            id::EXTENDED_SYS_STATE => self.send(tm::extended_sys_state()),
            id::OBSTACLE_DISTANCE => {
                if let Some(scan) = &s.scan {
                    self.send(tm::obstacle_distance(scan, now));
                }
            }
            id::CURRENT_MODE => self.send(MavMessage::CURRENT_MODE(CURRENT_MODE_DATA {
                custom_mode: s.mode.custom_mode(),
                intended_custom_mode: s.mode.custom_mode(),
                standard_mode: s.mode.standard(),
            })),
            id::MAP_INFO => match ctx.tiles {
                Some(src) => self.send(tiles::info(src)),
                None => return false,
            },
            _ => return false,
        }
        true
    }

    pub(super) fn stream(
        &mut self,
        msg_id: u32,
        s: &VehicleState,
        now: Duration,
        ctx: &Context<'_>,
    ) {
        let _ = self.stream_once(msg_id, s, now, ctx);
    }
}

/// AVAILABLE_MODES for one mode (names only for non-standard modes, as the spec asks).
fn available_mode(m: Mode) -> MavMessage {
    let standard = m.standard();
    let name = if standard == MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD {
        m.name()
    } else {
        ""
    };
    MavMessage::AVAILABLE_MODES(AVAILABLE_MODES_DATA {
        custom_mode: m.custom_mode(),
        properties: MavModeProperty::empty(),
        number_modes: Mode::ALL.len() as u8,
        mode_index: m.index(),
        standard_mode: standard,
        mode_name: name.into(),
    })
}
