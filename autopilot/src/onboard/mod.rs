//! The autopilot on board, as the daemon runs it: the [`crate::pilot::Pilot`] behind the
//! ground-station link's [`crate::gcs::Vehicle`] seam ([`vehicle`]), and the mission items a
//! ground station uploads turned into the pilot's tasks ([`tasks`]); SLAM as the pose source
//! ([`slam_pose`]); the daemon's link threads ([`links`]) and the bounded queues between them and the control loop ([`queue`]).

pub mod links;
pub mod queue;
pub mod slam_pose;
pub mod tasks;
pub mod vehicle;

pub use tasks::{expand, expand_with, Expanded};
pub use vehicle::PilotVehicle;
