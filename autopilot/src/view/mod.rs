//! The operator's map view (`autopilot view`), as pure parts the binary wires to sockets:
//!
//! - [`model`]: the page state rebuilt from the daemon's MAVLink only (map mirror from
//!   MAP_INFO / MAP_TILE via [`crate::gcs::tiles::Mirror`], vessel pose and trail, mode, mission
//!   progress, STATUSTEXT log, the last command answer), and its wire form for the page.
//! - [`request`]: strict validation of what the browser sends; only a [`request::Request`]
//!   can become a command, everything else is dropped and counted.
//! - [`link`]: the view as a ground station: its HEARTBEAT, the tile sync request, and the
//!   COMMAND_INT for a dock (MAV_CMD_SAUCER_NAV_DOCK) or a guided go-to (DO_REPOSITION).
//! - [`ws`]: a minimal RFC 6455 WebSocket codec (handshake, frames) with hard size limits.
//!
//! Thesis sec. 5.3.7 / Fig. 5.4: click a cell, "Dock here? (x, y)", enter the docking heading.

pub mod link;
pub mod model;
pub mod request;
pub mod ws;

/// The single page (canvas, dialog, log), served at `/`.
pub const PAGE_HTML: &str = include_str!("page.html");
