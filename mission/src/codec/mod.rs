//! MISSION_ITEM_INT ⇄ [`Item`]: which commands and frames are accepted, parameter checks with
//! the specific MAV_MISSION_INVALID_PARAMn result, and the exact reverse for downloads.

mod legacy;
mod param;

pub use legacy::{from_float_item, FloatItem};
pub(crate) use legacy::{scale, Scale};

use crate::item::{DelayKind, Dock, DockSide, GlobalFrame, Item, Position, Waypoint};
use crate::rejection::Rejection;
use crate::wire::{cmd, frame, ItemInt, MissionResult, MissionType};
use mav_dialect::units;
use param::{finite, group, integer, non_negative, setting, setting_value, yaw};

/// Decodes one received item of a `mission_type` plan.
///
/// # Errors
/// A [`Rejection`] naming the MAV_MISSION_* result (unsupported command or frame, the invalid
/// parameter) and the reason in words.
pub fn decode(w: &ItemInt, mission_type: MissionType) -> Result<Item, Rejection> {
    let allowed: &[u16] = match mission_type {
        MissionType::Mission => &[
            cmd::NAV_WAYPOINT,
            cmd::NAV_DOCK,
            cmd::NAV_TAKEOFF,
            cmd::NAV_RETURN_TO_LAUNCH,
            cmd::DO_CHANGE_SPEED,
            cmd::NAV_DELAY,
            cmd::CONDITION_DELAY,
            cmd::DO_JUMP,
        ],
        MissionType::Fence => &[
            cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION,
            cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
            cmd::NAV_FENCE_CIRCLE_INCLUSION,
            cmd::NAV_FENCE_CIRCLE_EXCLUSION,
        ],
        MissionType::Rally => &[cmd::NAV_RALLY_POINT],
    };
    if !allowed.contains(&w.command) {
        return Err(Rejection::new(
            MissionResult::Unsupported,
            format!(
                "command {} is not supported in a {} plan",
                w.command,
                mission_type.noun()
            ),
        ));
    }
    let item = match w.command {
        cmd::NAV_WAYPOINT => Item::Waypoint(Waypoint {
            position: position(w)?,
            hold_s: non_negative(w.param1, MissionResult::InvalidParam1, "hold time")?,
            acceptance_radius_m: non_negative(
                w.param2,
                MissionResult::InvalidParam2,
                "acceptance radius",
            )?,
            pass_radius_m: finite(w.param3, MissionResult::InvalidParam3, "pass radius")?,
            yaw_rad: yaw(w.param4)?,
        }),
        cmd::NAV_DOCK => dock(w)?,
        cmd::NAV_TAKEOFF => Item::Takeoff {
            position: if w.frame == frame::MISSION {
                None
            } else {
                Some(position(w)?)
            },
            yaw_rad: yaw(w.param4)?,
        },
        cmd::NAV_RETURN_TO_LAUNCH => Item::Return,
        cmd::DO_CHANGE_SPEED => Item::SpeedChange {
            speed_type: integer(w.param1, 0, 255, MissionResult::InvalidParam1, "speed type")?
                as u8,
            speed_mps: setting(
                w.param2,
                MissionResult::InvalidParam2,
                "speed",
                f64::INFINITY,
            )?,
            throttle_pct: setting(w.param3, MissionResult::InvalidParam3, "throttle", 100.0)?,
        },
        cmd::NAV_DELAY | cmd::CONDITION_DELAY => {
            if w.param1 == -1.0 && w.command == cmd::NAV_DELAY {
                return Err(Rejection::new(
                    MissionResult::InvalidParam1,
                    "delay until a time of day (param1 = -1) is not supported",
                ));
            }
            Item::Delay {
                delay_s: non_negative(w.param1, MissionResult::InvalidParam1, "delay")?,
                kind: if w.command == cmd::NAV_DELAY {
                    DelayKind::Nav
                } else {
                    DelayKind::Condition
                },
            }
        }
        cmd::DO_JUMP => Item::Jump {
            target_seq: integer(
                w.param1,
                0,
                65_535,
                MissionResult::InvalidParam1,
                "jump target",
            )? as u16,
            repeat: integer(
                w.param2,
                -1,
                1_000_000,
                MissionResult::InvalidParam2,
                "repeat count",
            )? as i32,
        },
        cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION | cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION => {
            let inclusion = w.command == cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION;
            Item::FenceVertex {
                inclusion,
                vertex_count: integer(
                    w.param1,
                    3,
                    65_535,
                    MissionResult::InvalidParam1,
                    "vertex count",
                )? as u16,
                group: if inclusion { group(w.param2)? } else { 0 },
                position: position(w)?,
            }
        }
        cmd::NAV_FENCE_CIRCLE_INCLUSION | cmd::NAV_FENCE_CIRCLE_EXCLUSION => {
            let inclusion = w.command == cmd::NAV_FENCE_CIRCLE_INCLUSION;
            let radius_m = finite(w.param1, MissionResult::InvalidParam1, "circle radius")?;
            if radius_m <= 0.0 {
                return Err(Rejection::new(
                    MissionResult::InvalidParam1,
                    format!("circle radius must be > 0 m, got {radius_m} m"),
                ));
            }
            Item::FenceCircle {
                inclusion,
                radius_m,
                group: if inclusion { group(w.param2)? } else { 0 },
                position: position(w)?,
            }
        }
        _ => Item::Rally {
            position: position(w)?,
        },
    };
    Ok(item)
}

/// Encodes an item as MISSION_ITEM_INT number `seq` of a `mission_type` plan; the exact reverse
/// of [`decode`] (a NaN parameter stays NaN). Non-positional items go out in MAV_FRAME_MISSION.
/// A non-finite coordinate (never produced by [`decode`]) encodes as 0.
#[must_use]
pub fn encode(item: &Item, seq: u16, mission_type: MissionType) -> ItemInt {
    let mut w = ItemInt {
        seq,
        frame: frame::MISSION,
        current: u8::from(seq == 0),
        autocontinue: 1,
        mission_type: mission_type as u8,
        ..ItemInt::default()
    };
    if let Some(p) = item.position() {
        put_position(&mut w, p);
    }
    let yaw_deg = |y: Option<f64>| y.map_or(f32::NAN, |r| units::rad_to_deg(r) as f32);
    let opt = |v: Option<f64>| v.map_or(f32::NAN, |v| v as f32);
    match *item {
        Item::Waypoint(wp) => {
            w.command = cmd::NAV_WAYPOINT;
            w.param1 = wp.hold_s as f32;
            w.param2 = wp.acceptance_radius_m as f32;
            w.param3 = wp.pass_radius_m as f32;
            w.param4 = yaw_deg(wp.yaw_rad);
        }
        Item::Dock(d) => {
            w.command = cmd::NAV_DOCK;
            w.param1 = match d.side {
                None => 0.0,
                Some(DockSide::Bow) => 1.0,
                Some(DockSide::Stern) => 2.0,
                Some(DockSide::Port) => 3.0,
                Some(DockSide::Starboard) => 4.0,
            };
            w.param2 = opt(d.approach_distance_m);
            w.param3 = opt(d.final_speed_mps);
            w.param4 = yaw_deg(d.yaw_rad);
        }
        Item::Takeoff { yaw_rad, .. } => {
            w.command = cmd::NAV_TAKEOFF;
            w.param4 = yaw_deg(yaw_rad);
        }
        Item::Return => w.command = cmd::NAV_RETURN_TO_LAUNCH,
        Item::SpeedChange {
            speed_type,
            speed_mps,
            throttle_pct,
        } => {
            w.command = cmd::DO_CHANGE_SPEED;
            w.param1 = f32::from(speed_type);
            w.param2 = setting_value(speed_mps);
            w.param3 = setting_value(throttle_pct);
        }
        Item::Delay { delay_s, kind } => {
            w.command = match kind {
                DelayKind::Nav => cmd::NAV_DELAY,
                DelayKind::Condition => cmd::CONDITION_DELAY,
            };
            w.param1 = delay_s as f32;
            if kind == DelayKind::Nav {
                // Hour / minute / second "ignore" markers of MAV_CMD_NAV_DELAY.
                (w.param2, w.param3, w.param4) = (-1.0, -1.0, -1.0);
            }
        }
        Item::Jump { target_seq, repeat } => {
            w.command = cmd::DO_JUMP;
            w.param1 = f32::from(target_seq);
            w.param2 = repeat as f32;
        }
        Item::FenceVertex {
            inclusion,
            vertex_count,
            group,
            ..
        } => {
            w.command = if inclusion {
                cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION
            } else {
                cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION
            };
            w.param1 = f32::from(vertex_count);
            w.param2 = f32::from(group);
        }
        Item::FenceCircle {
            inclusion,
            radius_m,
            group,
            ..
        } => {
            w.command = if inclusion {
                cmd::NAV_FENCE_CIRCLE_INCLUSION
            } else {
                cmd::NAV_FENCE_CIRCLE_EXCLUSION
            };
            w.param1 = radius_m as f32;
            w.param2 = f32::from(group);
        }
        Item::Rally { .. } => w.command = cmd::NAV_RALLY_POINT,
    }
    w
}

fn put_position(w: &mut ItemInt, p: Position) {
    match p {
        Position::Global {
            lat_rad,
            lon_rad,
            alt_m,
            frame: f,
        } => {
            w.frame = match f {
                GlobalFrame::Global => frame::GLOBAL,
                GlobalFrame::GlobalRelativeAlt => frame::GLOBAL_RELATIVE_ALT,
                GlobalFrame::GlobalInt => frame::GLOBAL_INT,
                GlobalFrame::GlobalRelativeAltInt => frame::GLOBAL_RELATIVE_ALT_INT,
            };
            w.x = units::rad_to_deg_e7(lat_rad).unwrap_or(0);
            w.y = units::rad_to_deg_e7(lon_rad).unwrap_or(0);
            w.z = alt_m as f32;
        }
        Position::LocalNed {
            north_m,
            east_m,
            down_m,
        } => {
            w.frame = frame::LOCAL_NED;
            w.x = units::m_to_m_e4(north_m).unwrap_or(0);
            w.y = units::m_to_m_e4(east_m).unwrap_or(0);
            w.z = down_m as f32;
        }
    }
}

fn position(w: &ItemInt) -> Result<Position, Rejection> {
    let z = finite(w.z, MissionResult::InvalidParam7, "altitude / z")?;
    let global = match w.frame {
        frame::GLOBAL => GlobalFrame::Global,
        frame::GLOBAL_RELATIVE_ALT => GlobalFrame::GlobalRelativeAlt,
        frame::GLOBAL_INT => GlobalFrame::GlobalInt,
        frame::GLOBAL_RELATIVE_ALT_INT => GlobalFrame::GlobalRelativeAltInt,
        frame::LOCAL_NED => {
            return Ok(Position::LocalNed {
                north_m: units::m_e4_to_m(w.x),
                east_m: units::m_e4_to_m(w.y),
                down_m: z,
            })
        }
        other => {
            return Err(Rejection::new(
                MissionResult::UnsupportedFrame,
                format!(
                    "frame {other} is not supported for a positional item; use GLOBAL_INT (5), \
                     GLOBAL_RELATIVE_ALT_INT (6), GLOBAL (0), GLOBAL_RELATIVE_ALT (3) or LOCAL_NED (1)"
                ),
            ))
        }
    };
    if w.x.unsigned_abs() > 900_000_000 {
        return Err(Rejection::new(
            MissionResult::InvalidParam5X,
            format!("latitude {:.7}° is outside ±90°", units::deg_e7_to_deg(w.x)),
        ));
    }
    if w.y.unsigned_abs() > 1_800_000_000 {
        return Err(Rejection::new(
            MissionResult::InvalidParam6Y,
            format!(
                "longitude {:.7}° is outside ±180°",
                units::deg_e7_to_deg(w.y)
            ),
        ));
    }
    Ok(Position::Global {
        lat_rad: units::deg_e7_to_rad(w.x),
        lon_rad: units::deg_e7_to_rad(w.y),
        alt_m: z,
        frame: global,
    })
}

fn dock(w: &ItemInt) -> Result<Item, Rejection> {
    let side = match integer(w.param1, 0, 4, MissionResult::InvalidParam1, "dock side")? {
        0 => None,
        1 => Some(DockSide::Bow),
        2 => Some(DockSide::Stern),
        3 => Some(DockSide::Port),
        _ => Some(DockSide::Starboard),
    };
    let yaw_rad = yaw(w.param4)?;
    if side.is_none() && yaw_rad.is_none() {
        return Err(Rejection::new(
            MissionResult::InvalidParam4,
            "a dock by heading (param1 = 0) needs a finite heading in param4",
        ));
    }
    let optional = |v: f32, result, what: &str| -> Result<Option<f64>, Rejection> {
        if v.is_nan() {
            Ok(None)
        } else {
            non_negative(v, result, what).map(Some)
        }
    };
    Ok(Item::Dock(Dock {
        position: position(w)?,
        side,
        yaw_rad,
        approach_distance_m: optional(w.param2, MissionResult::InvalidParam2, "approach distance")?,
        final_speed_mps: optional(w.param3, MissionResult::InvalidParam3, "final speed")?,
    }))
}
