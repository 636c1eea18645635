//! # sim
//!
//! The software-in-the-loop simulator: world from map files, hull and thruster dynamics, lidar and
//! ultrasonic models, firmware in the loop, scenario runner, reports and plots.
//! It has no control logic of its own: it drives the `autopilot` crate's cores.
//!
//! Layer: pure models. Every model is a function of (state, input, dt) → state; randomness
//! comes from a seeded RNG passed in, time from the caller. The `sim` binary is the shell.
//!
//! - [`World`]: the terrain grid and its geometric queries (exact swept-circle collision,
//!   Amanatides–Woo ray casting, exact cone ranges).
//! - [`hull`]: RK4 of the thesis' 3-DOF model at 100 Hz; [`thrusters`]: servo rate limit,
//!   thrust lag, saturation, minimum thrust; [`boat`]: both plus collisions, and [`Boat`],
//!   the simple stepping API for closed-loop tests.
//! - [`lidar`]: RPLidar A1 → [`autopilot::sensors::Scan`]; [`ultrasonic`]: HC-SR04 →
//!   [`autopilot::sensors::Range`].
//!
//! ```
//! use autopilot::actuation::ThrusterCommand;
//! use rand::SeedableRng;
//! use sim::{lidar, Boat, World};
//! let (world, info) = World::bundled("harbour").unwrap();
//! let mut boat = Boat::new(world, Default::default(), info.start).unwrap();
//! boat.run(&ThrusterCommand::default(), 1.0);
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
//! let scan = lidar::scan(boat.world(), boat.pose(), &Default::default(), boat.time(), &mut rng);
//! assert!(scan.beams.iter().any(|b| b.range_m.is_some()));
//! ```
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod boat;
pub mod boatlink;
mod collision;
pub mod hull;
pub mod lidar;
pub mod lidar_emu;
mod lidar_ray;
mod noise;
pub mod plot;
mod raycast;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod sitl;
pub mod thrusters;
pub mod ultrasonic;
mod world;

pub use boat::{Boat, BoatError, BoatState, StepOutcome};
pub use collision::SKIN_M;
pub use world::World;
