//! # sim
//!
//! The software-in-the-loop simulator: world from map files, hull and thruster dynamics, lidar and
//! ultrasonic models, firmware in the loop, scenario runner, reports and plots.
//! It has no control logic of its own: it drives the `autopilot` crate's cores.
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod plot;
pub mod report;
pub mod scenario;
