//! The `QGC WPL 110` text format (QGC, Mission Planner, MAVProxy): a header line, then one item per
//! line, `INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 X Y Z AUTOCONTINUE`, tab-separated (any
//! whitespace is accepted on input). Mission Planner files hold the home position as line 0.

use super::{decode_all, encode_all, FileItem};
use crate::item::Item;
use crate::wire::{cmd, frame, MissionType};
use mav_dialect::units;
use std::fmt::Write;

/// The header line.
pub const HEADER: &str = "QGC WPL 110";

/// Whether the first item line is the home position (Mission Planner writes it; for our
/// generic autopilot home is not a mission item, PROTOCOL.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HomeLine {
    /// Line 0 is home; DO_JUMP targets count it.
    First,
    /// Every line is a mission item.
    Absent,
}

/// A home position [rad, m AMSL].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Home {
    /// Latitude (rad).
    pub lat_rad: f64,
    /// Longitude (rad).
    pub lon_rad: f64,
    /// Altitude (m).
    pub alt_m: f64,
}

/// A parsed waypoint file.
#[derive(Debug, Clone, PartialEq)]
pub struct Wpl {
    /// Home, when the file has a home line.
    pub home: Option<Home>,
    /// The mission items.
    pub items: Vec<Item>,
}

/// Why a waypoint file could not be read; every variant names the line (1-based).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WplError {
    /// The first line is not `QGC WPL 110`.
    #[error("line 1: expected the header {HEADER:?}, found {found:?}")]
    Header {
        /// What the first line says.
        found: String,
    },
    /// A line without the 12 fields.
    #[error("line {line}: expected 12 fields (INDEX CURRENT FRAME COMMAND P1..P7 AUTOCONTINUE), found {found}")]
    Fields {
        /// The line.
        line: usize,
        /// How many fields it has.
        found: usize,
    },
    /// A field that is not a number of its kind.
    #[error("line {line}, field {field}: {value:?} is not a valid {kind}")]
    Number {
        /// The line.
        line: usize,
        /// The field name.
        field: &'static str,
        /// The text.
        value: String,
        /// "integer" or "number".
        kind: &'static str,
    },
    /// INDEX does not count up from 0.
    #[error("line {line}: item index {found}, expected {expected}")]
    Index {
        /// The line.
        line: usize,
        /// The index in the file.
        found: u64,
        /// The index it should have.
        expected: u64,
    },
    /// An item MAVLink would refuse (the reason names the MAV_MISSION_* result).
    #[error("line {line}: {reason}")]
    Item {
        /// The line.
        line: usize,
        /// Why.
        reason: String,
    },
}

const NAMES: [&str; 12] = [
    "INDEX",
    "CURRENT",
    "FRAME",
    "COMMAND",
    "P1",
    "P2",
    "P3",
    "P4",
    "X",
    "Y",
    "Z",
    "AUTOCONTINUE",
];

/// Parses a `QGC WPL 110` file.
///
/// # Errors
/// [`WplError`] naming the line and field.
pub fn parse(text: &str, home_line: HomeLine) -> Result<Wpl, WplError> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let header = lines.next().map_or("", |(_, l)| l.trim());
    if header != HEADER {
        return Err(WplError::Header {
            found: header.to_string(),
        });
    }
    let mut rows = Vec::new();
    let mut line_of = Vec::new();
    for (expected, (i, l)) in lines.enumerate() {
        let line = i + 1;
        let f: Vec<&str> = l.split_whitespace().collect();
        if f.len() != 12 {
            return Err(WplError::Fields {
                line,
                found: f.len(),
            });
        }
        let int = |k: usize| -> Result<u64, WplError> {
            f[k].parse::<u64>().map_err(|_| WplError::Number {
                line,
                field: NAMES[k],
                value: f[k].to_string(),
                kind: "integer",
            })
        };
        let num = |k: usize| -> Result<f64, WplError> {
            f[k].parse::<f64>().map_err(|_| WplError::Number {
                line,
                field: NAMES[k],
                value: f[k].to_string(),
                kind: "number",
            })
        };
        let index = int(0)?;
        if index != expected as u64 {
            return Err(WplError::Index {
                line,
                found: index,
                expected: expected as u64,
            });
        }
        let small = |k: usize, max: u64| -> Result<u64, WplError> {
            let v = int(k)?;
            if v > max {
                return Err(WplError::Number {
                    line,
                    field: NAMES[k],
                    value: f[k].to_string(),
                    kind: "integer in range",
                });
            }
            Ok(v)
        };
        let mut params = [0.0; 7];
        for (p, slot) in params.iter_mut().enumerate() {
            *slot = num(4 + p)?;
        }
        rows.push(FileItem {
            frame: small(2, 255)? as u8,
            command: small(3, 65_535)? as u16,
            autocontinue: small(11, 1)? == 1,
            params,
        });
        line_of.push(line);
    }
    let home = match home_line {
        HomeLine::First if !rows.is_empty() => {
            let h = rows.remove(0);
            line_of.remove(0);
            for r in &mut rows {
                r.shift_jump(-1.0);
            }
            let deg = |v: f64| units::deg_to_deg_e7(v).map(units::deg_e7_to_rad);
            match (deg(h.params[4]), deg(h.params[5])) {
                (Some(lat_rad), Some(lon_rad)) => Some(Home {
                    lat_rad,
                    lon_rad,
                    alt_m: h.params[6],
                }),
                _ => {
                    return Err(WplError::Item {
                        line: 2,
                        reason: "home position is not a valid latitude / longitude".into(),
                    })
                }
            }
        }
        _ => None,
    };
    let items = decode_all(&rows, MissionType::Mission).map_err(|(i, reason)| WplError::Item {
        line: line_of.get(i).copied().unwrap_or(0),
        reason,
    })?;
    Ok(Wpl { home, items })
}

/// Writes items (and a home line when `home` is given) as a `QGC WPL 110` file.
#[must_use]
pub fn emit(items: &[Item], home: Option<&Home>) -> String {
    let mut rows = encode_all(items, MissionType::Mission);
    if let Some(h) = home {
        for r in &mut rows {
            r.shift_jump(1.0);
        }
        let deg = |rad: f64| units::rad_to_deg_e7(rad).map_or(0.0, units::deg_e7_to_deg);
        let home_row = FileItem {
            frame: frame::GLOBAL,
            command: cmd::NAV_WAYPOINT,
            autocontinue: true,
            params: [0.0, 0.0, 0.0, 0.0, deg(h.lat_rad), deg(h.lon_rad), h.alt_m],
        };
        rows.insert(0, home_row);
    }
    let mut out = format!("{HEADER}\n");
    for (i, r) in rows.iter().enumerate() {
        let _ = write!(out, "{i}\t{}\t{}\t{}", u8::from(i == 0), r.frame, r.command);
        for p in r.params {
            let _ = write!(out, "\t{p}");
        }
        let _ = writeln!(out, "\t{}", u8::from(r.autocontinue));
    }
    out
}
