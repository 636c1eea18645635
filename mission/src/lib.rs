//! # mission
//!
//! Mission items, the MAVLink mission protocol (upload, download, clear for mission, fence and
//! rally) as sans-IO state machines, validation against a map, persistence and QGC `.plan` /
//! `QGC WPL 110` import/export.
//!
//! **Layer:** a pure core. No sockets and no clock reads: the caller passes messages and the time
//! in and sends what comes out. It does not depend on the generated MAVLink types: [`wire`] holds
//! plain structs with the MAVLink fields, so the daemon's glue is a field copy. It does not plan
//! paths or know the grid: validation asks a [`MapQuery`] the daemon implements.
//!
//! ```
//! use mission::wire::{Count, Incoming, ItemInt, MissionType, Outgoing, Peer, frame, cmd};
//! use mission::{Output, Plans, ProtocolConfig, Server, Validator};
//! use std::time::Duration;
//!
//! let mut server = Server::new(Plans::default(), ProtocolConfig::default());
//! let gcs = Peer { system: 255, component: 190 };
//! let validator = Validator::new(); // no map, no origin: numbers and structure only
//! let t = Duration::from_millis(0);
//!
//! let out = server.handle(gcs, Incoming::Count(Count { count: 1, mission_type: 0, opaque_id: 0 }), t, &validator);
//! assert!(matches!(out[0], Output::Send { msg: Outgoing::RequestInt(r), .. } if r.seq == 0));
//!
//! let item = ItemInt {
//!     seq: 0, frame: frame::LOCAL_NED, command: cmd::NAV_WAYPOINT, autocontinue: 1,
//!     param4: 90.0, x: 50_000, y: 20_000, // 5 m north, 2 m east (m × 1e4)
//!     ..ItemInt::default()
//! };
//! let out = server.handle(gcs, Incoming::Item(item), t, &validator);
//! assert!(out.iter().any(|o| matches!(o, Output::PlanChanged { .. })));
//! assert_eq!(server.plan(MissionType::Mission).items.len(), 1);
//! // The daemon then sleeps until `server.poll_at()` and calls `server.poll(now)`.
//! ```
//!
//! Modules: [`wire`] (messages, MAV_MISSION_RESULT, ids), [`item`] (SI items), [`codec`]
//! (MISSION_ITEM_INT ⇄ item), [`validate`] ([`MapQuery`], [`Validator`]), [`machine`] /
//! [`server`] (the protocol), [`plan`], [`persist`] (atomic save / typed load), [`file`](mod@file) (QGC
//! `.plan` and `QGC WPL 110`), [`geo`] (local NED, flat earth), [`zone`] (fence areas for the
//! planner). Every refusal is a
//! [`Rejection`]: the MISSION_ACK result and the words for STATUSTEXT.

pub mod codec;
pub mod file;
pub mod geo;
pub mod item;
pub mod machine;
pub mod output;
pub mod persist;
pub mod plan;
pub mod rejection;
pub mod server;
pub mod validate;
pub mod wire;
pub mod zone;

pub use geo::{FlatEarth, GeoFrame, PointNed};
pub use item::{DelayKind, Dock, DockSide, GlobalFrame, Item, Position, Setting, Waypoint};
pub use machine::{Machine, ProtocolConfig};
pub use output::{Output, Severity, Stats};
pub use plan::{Plan, Plans};
pub use rejection::Rejection;
pub use server::Server;
pub use validate::{MapQuery, QuayEdge, Reachability, ValidationConfig, Validator};
pub use zone::{zones, Zone};
