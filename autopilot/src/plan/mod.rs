//! Path planning over the cost map (thesis sec. 5.3.5).
//!
//! - [`astar`]: the optimal 8-connected A* core on flat arrays (also the Moving AI runner's);
//!   on a loaded weighted grid it searches from both ends (`bidir`, with the decrease-key
//!   heap [`indexed`]).
//! - [`Planner`]: plans on a [`crate::map::CostMap`] from the vessel pose to a goal point and
//!   returns a [`Path`] of NED points (shortcut, then re-discretised at a fixed spacing).
//! - [`HybridPlanner`]: heading-aware Hybrid A* on (x, y, ψ) with a minimum turning radius and a
//!   Dubins shot to the goal pose ([`dubins`]), for modes that cannot move sideways.
//! - [`scen`]: Moving AI `.scen` files and octile queries.
//! - [`still_clear`]: whether a path is still traversable after a map change, on the map.
//! - [`setpoint`]: the look-ahead point on the path the LOS steering aims at (thesis 5.2.1).
//!
//! ```no_run
//! # use autopilot::{map::*, plan::*, frames::PoseNed};
//! # fn demo(cost: &CostMap) -> Result<(), PlanError> {
//! let mut planner = Planner::new(PlannerParams::default());
//! let path = planner.plan(cost, PoseNed::new(1.0, 1.0, 0.0), PointNed::new(20.0, 5.0))?;
//! println!("{} points, {:.2} m", path.points.len(), path.length_m);
//! # Ok(()) }
//! ```

pub mod astar;
mod bidir;
mod clear;
pub mod dubins;
mod grid;
pub mod heap;
mod hybrid;
pub mod indexed;
mod jps;
mod path;
pub mod scen;
pub mod setpoint;

pub use clear::still_clear;
pub use grid::{PlanError, Planner, PlannerParams};
pub use hybrid::{HybridParams, HybridPlanner, PosePath};
pub use path::{resample, Path, PointNed};

#[cfg(test)]
mod tests;
