//! The deprecated float MISSION_ITEM (39) as MISSION_ITEM_INT: mavlink.io asks implementations to
//! accept it "in the same way", so the daemon converts it here and the item then takes the
//! normal path. Also the x / y scaling of each frame, shared with the file formats.

use crate::rejection::Rejection;
use crate::wire::{frame, ItemInt, MissionResult};
use mav_dialect::units;

/// How x / y of a frame are scaled in MISSION_ITEM_INT.
pub(crate) enum Scale {
    /// degE7 (global frames).
    DegE7,
    /// m × 1e4 (local frames).
    MetresE4,
    /// As is (MAV_FRAME_MISSION: not a position).
    Raw,
}

pub(crate) fn scale(frame_id: u8) -> Scale {
    match frame_id {
        // GLOBAL, GLOBAL_RELATIVE_ALT, GLOBAL_INT, GLOBAL_RELATIVE_ALT_INT, TERRAIN_ALT(_INT).
        0 | 3 | 5 | 6 | 10 | 11 => Scale::DegE7,
        frame::MISSION => Scale::Raw,
        _ => Scale::MetresE4,
    }
}

/// The fields of a legacy MISSION_ITEM (x / y / z as floats: degrees in global frames, metres in
/// local ones).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[allow(missing_docs)] // fields are the MAVLink fields of the same name
pub struct FloatItem {
    pub seq: u16,
    pub frame: u8,
    pub command: u16,
    pub current: u8,
    pub autocontinue: u8,
    pub param1: f32,
    pub param2: f32,
    pub param3: f32,
    pub param4: f32,
    pub x: f32,
    pub y: f32,
    pub z: f32,
    pub mission_type: u8,
}

/// MISSION_ITEM → MISSION_ITEM_INT.
///
/// # Errors
/// MAV_MISSION_INVALID_PARAM5_X / INVALID_PARAM6_Y when x / y is not finite or does not fit.
pub fn from_float_item(f: &FloatItem) -> Result<ItemInt, Rejection> {
    let convert = |v: f32, result: MissionResult, name: &str| -> Result<i32, Rejection> {
        let v = f64::from(v);
        let r = match scale(f.frame) {
            Scale::DegE7 => units::deg_to_deg_e7(v),
            Scale::MetresE4 => units::m_to_m_e4(v),
            Scale::Raw if v.fract() == 0.0 => i32::try_from(v as i64).ok(),
            Scale::Raw => None,
        };
        r.ok_or_else(|| {
            Rejection::new(
                result,
                format!(
                    "{name} {v} does not fit MISSION_ITEM_INT for frame {}",
                    f.frame
                ),
            )
        })
    };
    Ok(ItemInt {
        seq: f.seq,
        frame: f.frame,
        command: f.command,
        current: f.current,
        autocontinue: f.autocontinue,
        param1: f.param1,
        param2: f.param2,
        param3: f.param3,
        param4: f.param4,
        x: convert(f.x, MissionResult::InvalidParam5X, "x / latitude")?,
        y: convert(f.y, MissionResult::InvalidParam6Y, "y / longitude")?,
        z: f.z,
        mission_type: f.mission_type,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_items_scale_by_frame() {
        let g = FloatItem {
            frame: frame::GLOBAL_RELATIVE_ALT,
            x: 63.5,
            y: -10.25,
            ..FloatItem::default()
        };
        let w = from_float_item(&g).unwrap();
        assert_eq!((w.x, w.y), (635_000_000, -102_500_000));
        let l = FloatItem {
            frame: frame::LOCAL_NED,
            x: 1.5,
            y: -2.25,
            ..FloatItem::default()
        };
        let w = from_float_item(&l).unwrap();
        assert_eq!((w.x, w.y), (15_000, -22_500));
        let m = FloatItem {
            frame: frame::MISSION,
            x: 3.0,
            y: 0.5,
            ..FloatItem::default()
        };
        assert_eq!(
            from_float_item(&m).unwrap_err().result,
            MissionResult::InvalidParam6Y
        );
        let bad = FloatItem {
            frame: frame::GLOBAL,
            x: f32::NAN,
            ..FloatItem::default()
        };
        assert_eq!(
            from_float_item(&bad).unwrap_err().result,
            MissionResult::InvalidParam5X
        );
    }
}
