//! Tuning of the observer ([`ObserverParams`]) and its errors ([`ObserverError`]).

use serde::{Deserialize, Serialize};

/// Noise model, gate and history of the [`super::Observer`].
///
/// Process noise is given as white-noise spectral densities: a force disturbance on the
/// kinetics (divided by the mass matrix inside) and a random walk of the bias. Measurement
/// noise is the standard deviation of one pose measurement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObserverParams {
    /// Standard deviation of a measured position, per axis [m].
    pub pose_sigma_m: f64,
    /// Standard deviation of a measured heading [rad].
    pub heading_sigma_rad: f64,
    /// Unmodelled force on [surge, sway, yaw] as white noise [N/√Hz, N/√Hz, N·m/√Hz].
    pub force_sigma: [f64; 3],
    /// Random walk of the NED bias [N/√s, N/√s, N·m/√s]: how fast a current or wind may change.
    pub bias_sigma: [f64; 3],
    /// Random walk of the pose itself [m/√s, m/√s, rad/√s] (keeps the covariance positive).
    pub pose_walk_sigma: [f64; 3],
    /// Initial standard deviation of ν [m/s, m/s, rad/s].
    pub initial_velocity_sigma: [f64; 3],
    /// Initial standard deviation of the bias [N, N, N·m].
    pub initial_bias_sigma: [f64; 3],
    /// Mahalanobis gate: a measurement with d² = yᵀS⁻¹y above this is rejected (χ² with
    /// 3 degrees of freedom; 16.27 keeps 99.9 % of good measurements).
    pub gate_chi2: f64,
    /// This many consecutive gated measurements re-initialise the filter at the next one
    /// (a pose source that jumped for good, or a collision the model cannot know about).
    pub reset_after_rejections: u32,
    /// How far back a late measurement may be stamped and still be used [s].
    pub history_s: f64,
    /// Longest integration step [s] (RK4 for the mean, second-order transition for P).
    pub max_step_s: f64,
}

impl Default for ObserverParams {
    fn default() -> Self {
        Self {
            pose_sigma_m: 0.01,
            heading_sigma_rad: 0.5f64.to_radians(),
            force_sigma: [0.1, 0.1, 0.02],
            bias_sigma: [0.02, 0.02, 0.004],
            pose_walk_sigma: [1e-3, 1e-3, 1e-3],
            initial_velocity_sigma: [0.2, 0.2, 0.3],
            initial_bias_sigma: [0.3, 0.3, 0.05],
            gate_chi2: 16.27,
            reset_after_rejections: 10,
            history_s: 0.5,
            max_step_s: 0.01,
        }
    }
}

/// How much slower the bias may be learned and change with SLAM as the pose source
/// ([`ObserverParams::for_slam`]).
pub const SLAM_BIAS_SCALE: f64 = 0.03;

impl ObserverParams {
    /// The parameters for SLAM as the pose source: the bias's initial uncertainty and random
    /// walk scaled by [`SLAM_BIAS_SCALE`] (0.009 N initially, 0.0006 N/√s). With external
    /// positioning every direction is measured and a current is learned in seconds; SLAM leaves
    /// directions free for tens of seconds (a corridor between parallel quays), where the bias
    /// is not observable, and what it learned from the matches' noise just before carries the
    /// pose off: at this hull's low-speed damping (1.96 kg/s in surge) a bias 2 mN wrong is
    /// 1 mm/s, 5 cm over a 50 s corridor (seen in the docking bench, harbour berth 1 of seed 1,
    /// with a scale of 0.1). A real current is still learned, over minutes instead of seconds
    /// (0.1 m/s: 19 % of its bias after 30 s, 85 % after 300 s,
    /// `tests::with_slam_parameters_a_current_is_still_learned`); the pose itself stays
    /// measured meanwhile.
    /// Docking bench with SLAM (n = 60 × seeds 1, 1000, 2000, fixed / mode 1, 2026-12-22):
    /// beside the pooled centroids of `slam::surfels`, 0.1 → 0.03 took the successes from 344
    /// to 352 of 360 in an A/B run (the bench's noise is about ±5 of 360; the final code
    /// measured 347); earlier, 1 → 0.1 from 88 / 88 % to 98 / 98 % (seed 1).
    #[must_use]
    pub fn for_slam(self) -> Self {
        Self {
            bias_sigma: self.bias_sigma.map(|v| v * SLAM_BIAS_SCALE),
            initial_bias_sigma: self.initial_bias_sigma.map(|v| v * SLAM_BIAS_SCALE),
            ..self
        }
    }

    /// Checks every value.
    ///
    /// # Errors
    /// [`ObserverError::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<(), ObserverError> {
        let bad = |name: &'static str, value: f64, reason: &'static str| {
            Err(ObserverError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        let positive = [
            ("pose_sigma_m", self.pose_sigma_m),
            ("heading_sigma_rad", self.heading_sigma_rad),
            ("gate_chi2", self.gate_chi2),
            ("max_step_s", self.max_step_s),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, v, "must be finite and > 0");
            }
        }
        if !(self.history_s.is_finite() && (0.0..=60.0).contains(&self.history_s)) {
            return bad("history_s", self.history_s, "must be within 0..=60 s");
        }
        let triples = [
            ("force_sigma", self.force_sigma),
            ("bias_sigma", self.bias_sigma),
            ("pose_walk_sigma", self.pose_walk_sigma),
            ("initial_velocity_sigma", self.initial_velocity_sigma),
            ("initial_bias_sigma", self.initial_bias_sigma),
        ];
        for (name, t) in triples {
            if let Some(v) = t.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return bad(name, *v, "every entry must be finite and >= 0");
            }
        }
        Ok(())
    }
}

/// What went wrong in the observer. Rejections leave the estimate as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ObserverError {
    /// A parameter cannot be used.
    #[error("observer parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Field name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The applied thrust was not finite: time advanced with the previous τ instead.
    #[error("non-finite applied thrust: predicted with the previous one")]
    NonFiniteThrust,
    /// A pose measurement had a non-finite number: rejected.
    #[error("non-finite pose measurement rejected")]
    NonFiniteMeasurement,
    /// A pose measurement failed the Mahalanobis gate: rejected.
    #[error("pose measurement rejected by the gate: d² = {d2:.1} > {threshold:.2}")]
    Gated {
        /// Its squared Mahalanobis distance.
        d2: f64,
        /// The gate.
        threshold: f64,
    },
    /// A pose measurement was stamped before the kept history: rejected.
    #[error("pose measurement stamped {age_s:.3} s before the filter time, beyond its history")]
    TooOld {
        /// How far before the filter time it was stamped [s].
        age_s: f64,
    },
    /// The innovation covariance was not positive definite (should not happen): rejected.
    #[error("innovation covariance not positive definite")]
    Numerical,
}
