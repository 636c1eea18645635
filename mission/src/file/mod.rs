//! Plan files of other ground stations: QGroundControl `.plan` JSON ([`qgc_plan`]) and the
//! `QGC WPL 110` text format ([`wpl`]). Both store MAVLink items with x / y as plain numbers
//! (degrees for global frames, metres for local ones); they go through MISSION_ITEM_INT and
//! [`crate::codec`], so a file is checked exactly like an upload and round-trips bit for bit.

pub mod qgc_plan;
pub mod wpl;

use crate::codec::{scale, Scale};
use crate::item::Item;
use crate::wire::{cmd, ItemInt, MissionType};
use mav_dialect::units;

/// A mission item as files hold it: MAVLink fields, params 5 / 6 as plain numbers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FileItem {
    pub frame: u8,
    pub command: u16,
    pub autocontinue: bool,
    /// params 1–7; 5 / 6 in degrees (global frames), metres (local frames) or raw (others).
    pub params: [f64; 7],
}

/// The shortest decimal of an f32, as f64: files read `0.1`, not `0.10000000149011612`, and
/// parse back to the same f32.
fn short(v: f32) -> f64 {
    if !v.is_finite() {
        return f64::from(v);
    }
    format!("{v}").parse().unwrap_or(f64::from(v))
}

impl FileItem {
    pub(crate) fn from_wire(w: &ItemInt) -> Self {
        let xy = |v: i32| match scale(w.frame) {
            Scale::DegE7 => units::deg_e7_to_deg(v),
            Scale::MetresE4 => units::m_e4_to_m(v),
            Scale::Raw => f64::from(v),
        };
        Self {
            frame: w.frame,
            command: w.command,
            autocontinue: w.autocontinue != 0,
            params: [
                short(w.param1),
                short(w.param2),
                short(w.param3),
                short(w.param4),
                xy(w.x),
                xy(w.y),
                short(w.z),
            ],
        }
    }

    /// The MISSION_ITEM_INT of this item; `Err` names the field that does not fit.
    pub(crate) fn to_wire(self, seq: u16, mission_type: MissionType) -> Result<ItemInt, String> {
        let xy = |v: f64, name: &str| -> Result<i32, String> {
            let r = match scale(self.frame) {
                Scale::DegE7 => units::deg_to_deg_e7(v),
                Scale::MetresE4 => units::m_to_m_e4(v),
                Scale::Raw if v.fract() == 0.0 => i32::try_from(v as i64).ok(),
                Scale::Raw => None,
            };
            r.ok_or_else(|| {
                format!(
                    "{name} {v} does not fit MISSION_ITEM_INT for frame {}",
                    self.frame
                )
            })
        };
        let [p1, p2, p3, p4, p5, p6, p7] = self.params;
        Ok(ItemInt {
            seq,
            frame: self.frame,
            command: self.command,
            current: u8::from(seq == 0),
            autocontinue: u8::from(self.autocontinue),
            param1: p1 as f32,
            param2: p2 as f32,
            param3: p3 as f32,
            param4: p4 as f32,
            x: xy(p5, "param5 (x / latitude)")?,
            y: xy(p6, "param6 (y / longitude)")?,
            z: p7 as f32,
            mission_type: mission_type as u8,
        })
    }

    /// Shifts a DO_JUMP target between vehicle sequence numbers and file numbering that counts
    /// a home item at 0 (`delta` = +1 on export, -1 on import).
    pub(crate) fn shift_jump(&mut self, delta: f64) {
        if self.command == cmd::DO_JUMP {
            self.params[0] += delta;
        }
    }
}

/// Items of a file → checked [`Item`]s, via MISSION_ITEM_INT; `Err((index, reason))`.
pub(crate) fn decode_all(
    rows: &[FileItem],
    mission_type: MissionType,
) -> Result<Vec<Item>, (usize, String)> {
    rows.iter()
        .enumerate()
        .map(|(i, row)| {
            let seq = u16::try_from(i).map_err(|_| (i, "too many items".to_string()))?;
            let w = row.to_wire(seq, mission_type).map_err(|e| (i, e))?;
            crate::codec::decode(&w, mission_type).map_err(|r| (i, format!("{r}")))
        })
        .collect()
}

/// [`Item`]s → file items, via MISSION_ITEM_INT.
pub(crate) fn encode_all(items: &[Item], mission_type: MissionType) -> Vec<FileItem> {
    items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let seq = u16::try_from(i).unwrap_or(u16::MAX);
            FileItem::from_wire(&crate::codec::encode(item, seq, mission_type))
        })
        .collect()
}
