//! Inline mission items of a scenario (`[[items]]` tables), in SI units and the NED frame.
//!
//! ```toml
//! [[items]]
//! kind = "dock"
//! position = [12.0, 4.5]   # x north, y east [m]
//! heading_deg = 90         # or: side = "port" (bow | stern | port | starboard against the quay)
//! [[items]]
//! kind = "takeoff"
//! [[items]]
//! kind = "waypoint"
//! position = [3.0, 3.0]
//! heading_deg = 0          # optional
//! [[items]]
//! kind = "hold"
//! seconds = 5
//! [[items]]
//! kind = "explore"
//! ```
//! A dock may name a bundled berth instead of a position: `berth = "east"` (its heading or side
//! is used unless the item gives one).

use super::fields::{bad, number, numbers, only_known, positive, string, table};
use super::ScenarioError;
use autopilot::sensors::UltrasonicPosition;
use serde::{Deserialize, Serialize};

/// Which side of the hull faces the quay at a berth.
pub type Side = UltrasonicPosition;

/// How the boat is to lie at a berth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Attitude {
    /// A heading [rad], NED, clockwise from north.
    Heading(f64),
    /// A side of the hull against the nearest quay edge.
    Side(Side),
}

/// Where a dock is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Place {
    /// A berth position x north, y east [m].
    Position([f64; 2]),
    /// A named berth of a bundled map.
    Berth(String),
}

/// One mission item.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Item {
    /// Go to a position, optionally with a heading [rad].
    Waypoint {
        /// x north, y east [m].
        position: [f64; 2],
        /// Heading to hold there [rad], if any.
        heading_rad: Option<f64>,
    },
    /// Dock at a berth.
    Dock {
        /// The berth.
        place: Place,
        /// Heading or side; `None` only for a named berth, whose own attitude is then used.
        attitude: Option<Attitude>,
    },
    /// Leave the current berth along the reverse of the approach.
    TakeOff,
    /// Explore until no reachable frontier is left.
    Explore,
    /// Hold the current pose for a while.
    Hold {
        /// How long [s].
        seconds: f64,
    },
}

const KINDS: &str = "dock, waypoint, takeoff, explore, hold";

/// Parses `items[index]`.
pub(crate) fn parse_item(index: usize, v: &toml::Value) -> Result<Item, ScenarioError> {
    let name = format!("items[{index}]");
    let t = table(&name, v)?;
    let f = |k: &str| format!("{name}.{k}");
    let kind = t
        .get("kind")
        .ok_or_else(|| bad(&f("kind"), format!("missing (one of {KINDS})")))?;
    let kind = string(&f("kind"), kind)?;
    let heading = |t: &toml::Table| -> Result<Option<f64>, ScenarioError> {
        t.get("heading_deg")
            .map(|h| {
                number(&f("heading_deg"), h).map(|d| autopilot::frames::wrap_pi(d.to_radians()))
            })
            .transpose()
    };
    match kind {
        "waypoint" => {
            only_known(&name, t, &["kind", "position", "heading_deg"])?;
            let p = t
                .get("position")
                .ok_or_else(|| bad(&f("position"), "missing: [x, y] in metres"))?;
            Ok(Item::Waypoint {
                position: numbers::<2>(&f("position"), p)?,
                heading_rad: heading(t)?,
            })
        }
        "dock" => {
            only_known(
                &name,
                t,
                &["kind", "position", "berth", "heading_deg", "side"],
            )?;
            let place = match (t.get("position"), t.get("berth")) {
                (Some(p), None) => Place::Position(numbers::<2>(&f("position"), p)?),
                (None, Some(b)) => Place::Berth(string(&f("berth"), b)?.to_string()),
                (Some(_), Some(_)) => {
                    return Err(bad(&f("berth"), "give either position or berth, not both"))
                }
                (None, None) => {
                    return Err(bad(
                        &f("position"),
                        "missing: [x, y] in metres (or berth = \"NAME\")",
                    ))
                }
            };
            let side = t
                .get("side")
                .map(|s| parse_side(&f("side"), s))
                .transpose()?;
            let attitude = match (heading(t)?, side) {
                (Some(h), None) => Some(Attitude::Heading(h)),
                (None, Some(s)) => Some(Attitude::Side(s)),
                (Some(_), Some(_)) => {
                    return Err(bad(&f("side"), "give either heading_deg or side, not both"))
                }
                (None, None) if matches!(place, Place::Berth(_)) => None,
                (None, None) => {
                    return Err(bad(
                        &f("heading_deg"),
                        "missing: a dock needs heading_deg or side = bow|stern|port|starboard",
                    ))
                }
            };
            Ok(Item::Dock { place, attitude })
        }
        "takeoff" | "take_off" | "take-off" => {
            only_known(&name, t, &["kind"])?;
            Ok(Item::TakeOff)
        }
        "explore" => {
            only_known(&name, t, &["kind"])?;
            Ok(Item::Explore)
        }
        "hold" => {
            only_known(&name, t, &["kind", "seconds"])?;
            let s = t
                .get("seconds")
                .ok_or_else(|| bad(&f("seconds"), "missing: how long to hold [s]"))?;
            Ok(Item::Hold {
                seconds: positive(&f("seconds"), s)?,
            })
        }
        other => Err(bad(
            &f("kind"),
            format!("unknown kind {other:?} (one of {KINDS})"),
        )),
    }
}

/// Parses a side name.
pub(crate) fn parse_side(field: &str, v: &toml::Value) -> Result<Side, ScenarioError> {
    let s = string(field, v)?;
    Side::ALL
        .into_iter()
        .find(|p| p.name() == s)
        .ok_or_else(|| {
            bad(
                field,
                format!("unknown side {s:?} (bow, stern, port or starboard)"),
            )
        })
}
