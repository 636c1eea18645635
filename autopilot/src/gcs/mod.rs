//! The ground-station link as sans-IO cores: MAVLink frames in, messages out, the time passed in.
//! The daemon (`autopilot run`) owns the sockets and the clock and calls [`Gcs::handle`] for
//! every received frame and [`Gcs::poll`] at [`Gcs::poll_at`].
//!
//! - [`cycle`]: the control cycle's timing (jitter histogram, overruns) as a pure tracker.
//! - [`health`]: how that timing and every dropped frame are reported (SYS_STATUS,
//!   NAMED_VALUE_FLOAT / NAMED_VALUE_INT).
//! - [`frame`]: per-datagram and stream decoders (dropped frames counted), MAVLink 2 encoder.
//! - [`raw`]: field readers for COMMAND_* and MISSION_ITEM_INT whose values the generated
//!   enums cannot hold (an unknown command still gets its COMMAND_ACK).
//! - [`params`]: the parameter registry every module adds its tunables to.
//! - [`streams`]: telemetry rates (SET/GET_MESSAGE_INTERVAL).
//! - [`telemetry`]: messages built from a [`VehicleState`].
//! - [`tiles`]: MAP_INFO / MAP_TILE sync within a byte budget, and [`tiles::Mirror`], the
//!   receiving side.
//! - [`vehicle`]: the seam to the autopilot core loop ([`Vehicle`], [`VehicleState`],
//!   [`VehicleCommand`]) and the stand-in [`HoldVehicle`].
//! - [`terrain_query`]: `mission::MapQuery` over the static terrain (stand-in for the planner).
//! - [`signing`], [`signing_link`]: MAVLink 2 signing (the pure core, and the link's policy,
//!   SETUP_SIGNING and the key file).
//! - [`tlog`]: the `.tlog` format.
//!
//! ```
//! use autopilot::gcs::{frame, Context, Gcs, HoldVehicle, Params, PARAMS};
//! use std::time::Duration;
//!
//! let mut params = Params::new();
//! params.register_all(PARAMS).unwrap();
//! let mut gcs = Gcs::new(params, Default::default(), Default::default()).unwrap();
//! let mut boat = HoldVehicle::new(Default::default(), Default::default());
//! let mut ctx = Context { vehicle: &mut boat, map: None, tiles: None };
//! let out = gcs.poll(Duration::ZERO, &mut ctx);
//! // The first poll sends the HEARTBEAT (and the other streams).
//! let bytes = frame::encode(&out[0], gcs.system_id(), 1, 0);
//! assert_eq!(bytes[0], 0xFD);
//! ```

mod core;
pub mod cycle;
pub mod failsafe;
pub mod frame;
pub mod health;
mod mission_link;
pub mod modes;
pub mod params;
pub mod pose_health;
pub mod pose_in;
pub mod raw;
mod requests;
pub mod signing;
pub mod signing_link;
pub mod streams;
pub mod telemetry;
pub mod terrain_query;
pub mod tiles;
pub mod tlog;
pub mod vehicle;

pub use self::core::{Context, Gcs, LinkStats, Persist, COMPONENT_ID, PARAMS};
pub use modes::Mode;
pub use params::{ParamDef, ParamError, Params};
pub use vehicle::{HoldVehicle, Outcome, Vehicle, VehicleCommand, VehicleEvent, VehicleState};
