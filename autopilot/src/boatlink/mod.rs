//! The boat link, daemon side (PROTOCOL.md "Boat link"): thruster commands to the firmware at
//! 50 Hz, HEARTBEAT / BOAT_STATUS / DISTANCE_SENSOR back, over a serial port (the real boat,
//! 115 200 8N1) or UDP (SITL) behind one [`Link`] trait, with link health for the failsafes.
//!
//! Layer: [`codec`], [`command`] and [`health`] are pure; [`serial`], [`udp`] and
//! [`session`] are the thin blocking shell.

pub mod codec;
pub mod command;
pub mod health;
pub mod link;
pub mod serial;
pub mod session;
pub mod udp;

pub use codec::{BoatStatus, Codec, CodecStats, Distance, Inbound};
pub use command::WireScaling;
pub use health::{FirmwareWatchdog, LinkHealth, LinkState};
pub use link::{Link, LinkError, Received};
pub use serial::SerialLink;
pub use session::{BoatLink, SessionStats};
pub use udp::UdpLink;
