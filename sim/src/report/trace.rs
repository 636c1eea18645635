//! The time series a run records for its figures: true pose, setpoint, forces and thruster
//! commands, sampled at a fixed rate.

use autopilot::actuation::ThrusterCommand;
use autopilot::frames::{ForceBody, PoseNed};
use serde::{Deserialize, Serialize};

/// One sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Simulated time [s].
    pub t_s: f64,
    /// True pose η.
    pub eta: PoseNed,
    /// Setpoint η_d given to the controller (None while the autopilot idles).
    pub eta_d: Option<PoseNed>,
    /// Desired generalised force τ_d from the controller.
    pub tau_desired: ForceBody,
    /// τ the allocated command produces.
    pub tau_achieved: ForceBody,
    /// The thruster command sent.
    pub command: ThrusterCommand,
}

/// Samples in time order, plus the planned paths seen along the way.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Trace {
    /// The samples.
    pub samples: Vec<Sample>,
    /// The last planned path, north / east [m].
    pub last_path: Vec<[f64; 2]>,
}

impl Trace {
    /// Appends a sample.
    pub fn push(&mut self, s: Sample) {
        self.samples.push(s);
    }

    /// Length of the travelled path [m].
    #[must_use]
    pub fn path_length_m(&self) -> f64 {
        self.samples
            .windows(2)
            .map(|w| w[0].eta.distance_m(w[1].eta))
            .sum()
    }
}
