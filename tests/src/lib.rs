//! End-to-end test support: a test ground station that speaks like QGroundControl
//! ([`GroundStation`]: QGC's connect sequence, mission upload and download in QGC's order, over
//! UDP on loopback) and the daemon run in-process ([`daemon::Daemon`]).
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod daemon;
mod station;

pub use station::{ConnectReport, GroundStation, Received};
