//! # mav-dialect
//!
//! The boat's MAVLink dialect and the one place where MAVLink units are converted.
//! Layer: wire format only (generated message types, unit conversions, the map-tile cell
//! codec); no protocol logic, no IO.
//!
//! [`saucer`] is generated at build time by `mavlink-bindgen` from
//! `message_definitions/saucer.xml`, which `<include>`s the `common.xml` shipped with the
//! `mavlink` crate (located in the Cargo registry by `build.rs`, never copied into the
//! repository). Its `MavMessage` holds every common message and ours, so one connection
//! handles both. Extension fields (`mission_type`, ...) are always generated.
//!
//! Our additions (ids chosen and explained in the XML):
//! | id | name | direction | why |
//! |---|---|---|---|
//! | 53000 | `MAP_INFO` | daemon → GCS | grid geometry + revision of the occupancy map |
//! | 53001 | `MAP_TILE` | daemon → GCS | one 16×16 tile, both layers, run-length or packed ([`tile`]) |
//! | 53002 | `BOAT_THRUSTER_COMMAND` | daemon → firmware, 50 Hz | normalised thrust + servo angle per thruster, sequence-numbered |
//! | 53003 | `BOAT_STATUS` | firmware → daemon | battery, RPM, last applied seq, watchdog state |
//! | 53004 | `MAP_PATH` | daemon → GCS | the planned path, up to 16 points, for map views |
//! | cmd 45100 | `MAV_CMD_SAUCER_NAV_DOCK` | GCS → daemon | berth + side/heading + approach distance + final speed, in COMMAND_INT or a mission item |
//!
//! Enums: `SaucerMode` (HEARTBEAT custom_mode, 1-based), `SaucerDockSide`, `SaucerCellState`,
//! `SaucerTileEncoding`, `SaucerWatchdogState`.
//!
//! Features: `std` (default) or `embedded` (no_std, mavlink-core's `embedded`); the firmware
//! uses `default-features = false, features = ["embedded"]`.
//!
//! ```
//! use mav_dialect::saucer::{MavMessage, BOAT_THRUSTER_COMMAND_DATA};
//! use mav_dialect::mavlink_core::{MavHeader, MAVLinkV2MessageRaw, Message};
//!
//! let cmd = MavMessage::BOAT_THRUSTER_COMMAND(BOAT_THRUSTER_COMMAND_DATA {
//!     thrust: [0.5, -0.25, 0.0],
//!     angle: [0.0, 1.0, -1.0],
//!     seq: 7,
//!     target_system: 1,
//!     target_component: 1,
//!     armed: 1,
//! });
//! let mut raw = MAVLinkV2MessageRaw::new();
//! raw.serialize_message(MavHeader::default(), &cmd);
//! assert_eq!(raw.message_id(), 53002);
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub use mavlink_core;

include!(concat!(env!("OUT_DIR"), "/generated/dialects.rs"));

pub mod tile;
pub mod units;

#[cfg(test)]
mod golden;
