//! # autopilot
//!
//! The boat's autopilot companion as a library: vessel model, occupancy map, planner, exploration,
//! guidance, observer, control, thrust allocation and the sequencer, plus the daemon's pure cores.
//! Layer: pure cores (no IO, time passed in); the `autopilot` binary is the thin tokio shell.
//! It does not simulate anything (that is the `sim` crate).
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod actuation;
pub mod allocation;
pub mod boatlink;
pub mod control;
pub mod explore;
pub mod frames;
pub mod gcs;
pub mod guidance;
pub mod lidar;
pub mod map;
pub mod observer;
pub mod onboard;
pub mod pilot;
pub mod plan;
pub mod pose_source;
pub mod sensors;
pub mod slam;
pub mod time;
pub mod vessel;
pub mod view;
pub mod world;
