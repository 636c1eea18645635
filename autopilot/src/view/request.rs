//! What the browser may ask for, and the strict parse that guards the daemon from it.
//! The page is untrusted (any local web page can open a WebSocket to 127.0.0.1), so a text
//! becomes a command only if it is one small JSON object of an allowed shape with finite
//! numbers in range; anything else is an error the shell counts and drops.

use serde_json::{Map, Value};

/// Longest accepted request text [bytes]; real requests are < 120.
pub const MAX_REQUEST_BYTES: usize = 512;
/// How far outside the map a click may lie [m] (a berth on the map edge).
pub const MAP_MARGIN_M: f64 = 1.0;

/// Quay side for a side dock (SAUCER_DOCK_SIDE 1..4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Bow against the quay.
    Bow,
    /// Stern against the quay.
    Stern,
    /// Port side against the quay.
    Port,
    /// Starboard side against the quay.
    Starboard,
}

impl Side {
    /// SAUCER_DOCK_SIDE value (param1 of MAV_CMD_SAUCER_NAV_DOCK).
    #[must_use]
    pub fn dock_side(self) -> u8 {
        match self {
            Side::Bow => 1,
            Side::Stern => 2,
            Side::Port => 3,
            Side::Starboard => 4,
        }
    }
}

/// How the berth heading is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Berth {
    /// Heading [rad], clockwise from north, in [0, 2π).
    Heading(f64),
    /// Against the nearest quay with this side; the daemon computes the heading.
    Side(Side),
}

/// A validated browser request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Request {
    /// Dock at (x north, y east) [m, local NED].
    Dock {
        /// North [m].
        x_ned_m: f64,
        /// East [m].
        y_ned_m: f64,
        /// Heading or side.
        berth: Berth,
    },
    /// Guided go-to (DO_REPOSITION), heading free.
    GoTo {
        /// North [m].
        x_ned_m: f64,
        /// East [m].
        y_ned_m: f64,
    },
}

/// The area clicks must fall in: the mirrored map plus [`MAP_MARGIN_M`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// South-west corner [m NED].
    pub min_ned_m: [f64; 2],
    /// North-east corner [m NED].
    pub max_ned_m: [f64; 2],
}

/// Why a browser text was dropped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RequestError {
    /// Longer than [`MAX_REQUEST_BYTES`].
    #[error("request longer than {MAX_REQUEST_BYTES} bytes")]
    TooLong,
    /// Not JSON, or not an object.
    #[error("not a JSON object")]
    NotObject,
    /// `type` missing or not one we know.
    #[error("unknown request type")]
    UnknownType,
    /// A key outside the schema of the type.
    #[error("unexpected key {0:?}")]
    UnexpectedKey(String),
    /// A required field is missing or not a number / string as required.
    #[error("field {0:?} missing or of the wrong kind")]
    BadField(&'static str),
    /// A number not finite or out of range.
    #[error("field {0:?} out of range")]
    OutOfRange(&'static str),
    /// No map yet: there is nothing a click could refer to.
    #[error("no map yet")]
    NoMap,
}

fn number(o: &Map<String, Value>, key: &'static str) -> Result<f64, RequestError> {
    let v = o
        .get(key)
        .and_then(Value::as_f64)
        .ok_or(RequestError::BadField(key))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(RequestError::OutOfRange(key))
    }
}

fn only_keys(o: &Map<String, Value>, allowed: &[&str]) -> Result<(), RequestError> {
    match o.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(RequestError::UnexpectedKey(k.chars().take(32).collect())),
        None => Ok(()),
    }
}

fn point(o: &Map<String, Value>, b: Option<&Bounds>) -> Result<(f64, f64), RequestError> {
    let b = b.ok_or(RequestError::NoMap)?;
    let x = number(o, "x")?;
    let y = number(o, "y")?;
    if x < b.min_ned_m[0] - MAP_MARGIN_M || x > b.max_ned_m[0] + MAP_MARGIN_M {
        return Err(RequestError::OutOfRange("x"));
    }
    if y < b.min_ned_m[1] - MAP_MARGIN_M || y > b.max_ned_m[1] + MAP_MARGIN_M {
        return Err(RequestError::OutOfRange("y"));
    }
    Ok((x, y))
}

/// Parses one WebSocket text. Schemas (no other keys allowed):
/// `{"type":"dock","x":N,"y":N,"heading_deg":N}` with 0 ≤ heading < 360 (0 = north, clockwise),
/// `{"type":"dock","x":N,"y":N,"side":"bow"|"stern"|"port"|"starboard"}`,
/// `{"type":"goto","x":N,"y":N}`; x north, y east [m], inside `bounds`.
///
/// # Errors
/// [`RequestError`] for anything else.
pub fn parse(text: &str, bounds: Option<&Bounds>) -> Result<Request, RequestError> {
    if text.len() > MAX_REQUEST_BYTES {
        return Err(RequestError::TooLong);
    }
    let v: Value = serde_json::from_str(text).map_err(|_| RequestError::NotObject)?;
    let o = v.as_object().ok_or(RequestError::NotObject)?;
    match o.get("type").and_then(Value::as_str) {
        Some("goto") => {
            only_keys(o, &["type", "x", "y"])?;
            let (x_ned_m, y_ned_m) = point(o, bounds)?;
            Ok(Request::GoTo { x_ned_m, y_ned_m })
        }
        Some("dock") => {
            let berth = match (o.get("heading_deg"), o.get("side")) {
                (Some(_), None) => {
                    only_keys(o, &["type", "x", "y", "heading_deg"])?;
                    let h = number(o, "heading_deg")?;
                    if !(0.0..360.0).contains(&h) {
                        return Err(RequestError::OutOfRange("heading_deg"));
                    }
                    Berth::Heading(mav_dialect::units::deg_to_rad(h))
                }
                (None, Some(s)) => {
                    only_keys(o, &["type", "x", "y", "side"])?;
                    Berth::Side(match s.as_str() {
                        Some("bow") => Side::Bow,
                        Some("stern") => Side::Stern,
                        Some("port") => Side::Port,
                        Some("starboard") => Side::Starboard,
                        _ => return Err(RequestError::BadField("side")),
                    })
                }
                _ => return Err(RequestError::BadField("heading_deg")),
            };
            let (x_ned_m, y_ned_m) = point(o, bounds)?;
            Ok(Request::Dock {
                x_ned_m,
                y_ned_m,
                berth,
            })
        }
        _ => Err(RequestError::UnknownType),
    }
}

/// Counters of browser input (nothing dropped silently).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct InputStats {
    /// Requests that became commands.
    pub accepted: u64,
    /// Texts dropped by [`parse`].
    pub rejected: u64,
    /// Frames dropped by the WebSocket codec (binary, oversized, unmasked, bad opcode).
    pub bad_frames: u64,
}
