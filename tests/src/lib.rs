//! End-to-end test support: a test ground station that speaks like QGroundControl
//! ([`GroundStation`]: QGC's connect sequence, mission upload and download in QGC's order, over
//! UDP on loopback), the daemon run in-process ([`daemon::Daemon`]) and the load harness
//! ([`load`]: many stations flooding it) and the SITL rig ([`sitl`]: simulator and daemon over
//! the real links).
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod daemon;
pub mod load;
pub mod sitl;
mod station;

pub use station::{ConnectReport, GroundStation, Received};
