//! The autopilot core the simulator's runner and the daemon call once per control cycle:
//! [`Pilot::step`] takes what arrived (scan, ranges, pose measurement, applied thrust) and the
//! time, and returns the thruster command, the events and a telemetry snapshot.
//!
//! It composes the other cores, in this order each cycle:
//! observer ([`crate::observer`]: predict with the applied thrust, fuse the pose measurement)
//! → map update ([`crate::map`]) → cost map → planner ([`crate::plan`], replanned on map
//! change and at ≥ 2 Hz, see [`navigation`]) → sequencer (setpoint on the path,
//! [`crate::plan::setpoint`], LOS heading, [`crate::guidance`]) → control ([`crate::control`])
//! → allocation ([`crate::allocation`]). It decides nothing those cores decide; what is its own is the order,
//! the rates and the bookkeeping of the mission ([`Task`]s).

pub mod approach;
mod cycle;
mod explore;
pub mod io;
pub mod navigation;
pub mod proximity_stop;
pub mod sequence;
mod task;
pub mod turn_first;

pub use cycle::{Pilot, PilotConfig, PilotError, MAX_RATE_DT_S};
pub use io::{Activity, Event, Inputs, Outputs, PoseMeasurement, Telemetry};
pub use navigation::{Navigation, ReplanPolicy};
pub use task::{DockAttitude, Task};
