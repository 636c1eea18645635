//! Allocation parameters: thruster limits, priority weights, hysteresis (all SI units).

use super::Error;
use crate::actuation::ThrusterLayout;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// Physical limits of the thrusters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Largest thrust magnitude of one thruster [N], forward or reverse.
    pub thrust_max_n: f64,
    /// Largest change of thrust [N/s] (applied when a previous command is given).
    pub thrust_rate_n_per_s: f64,
    /// Largest servo angle rate [rad/s] (applied when a previous command is given).
    pub angle_rate_rad_per_s: f64,
    /// Half-width of each stern azimuth's sector around the body x-axis [rad] (thesis: 45°).
    pub stern_sector_half_rad: f64,
    /// Fixed azimuth of the bow thruster in modes 1 and 3 [rad] (thesis Fig. 4.1: 90°).
    pub bow_angle_rad: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            thrust_max_n: 2.0,
            thrust_rate_n_per_s: 4.0,
            angle_rate_rad_per_s: FRAC_PI_2,  // 90°/s
            stern_sector_half_rad: FRAC_PI_4, // 45°, thesis 4.2
            bow_angle_rad: FRAC_PI_2,
        }
    }
}

impl Limits {
    /// Limits from a vessel's thruster limits (`config/vessel.toml`). The allocator's thrust
    /// bound is symmetric, so the weaker reverse thrust bounds both signs (conservative); the
    /// thrust rate is f_max / T of the first-order motor lag, the servo rate as given.
    #[must_use]
    pub fn from_vessel(v: &crate::vessel::ThrusterLimits) -> Self {
        let f = v.max_forward_thrust_n.min(v.max_reverse_thrust_n);
        Self {
            thrust_max_n: f,
            thrust_rate_n_per_s: v.max_forward_thrust_n / v.thrust_time_constant_s.max(1e-3),
            angle_rate_rad_per_s: v.servo_rate_radps,
            ..Self::default()
        }
    }
}

/// Weights of the allocation cost ½ fᵀf + ½ k Σ wⱼ sⱼ² (thesis eq. 4.5-4.7, H = diag(I, kI)).
///
/// Forces are scaled by `thrust_max_n` and the yaw row by r_t inside the solver, so the weights
/// are dimensionless and one unit of yaw error means a force error of one unit at the rim.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Weights {
    /// k: slack weight relative to thrust (thesis: "of order 1000").
    pub slack: f64,
    /// Per-DOF priorities wⱼ for surge, sway and yaw.
    pub priority: [f64; 3],
    /// Sway priority used in mode 4 instead of `priority[1]`: mode 4 cannot sway independently,
    /// so sway is let go and surge and yaw are allocated.
    pub underactuated_sway: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            slack: 1e4,
            priority: [1.0, 1.0, 1.0],
            underactuated_sway: 1e-3,
        }
    }
}

/// Everything an allocator is built from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Thruster positions (thesis Fig. 4.1).
    pub layout: ThrusterLayout,
    /// Thruster limits.
    pub limits: Limits,
    /// Cost weights.
    pub weights: Weights,
    /// Thrust [N] below which a thruster counts as idle: its previous angle is kept.
    pub zero_thrust_n: f64,
    /// Relative cost advantage the other forward/reverse half must offer before a stern
    /// thruster switches to it (hysteresis against chattering through zero thrust).
    pub switch_hysteresis: f64,
    /// τ_d is scaled down (keeping its direction) to at most this multiple of the largest
    /// attainable force before solving: `clarabel` reports absurd right-hand sides infeasible.
    pub tau_limit_factor: f64,
    /// Try the dense interior-point fast path before `clarabel` (the two agree within their
    /// tolerances; `false` only to measure or cross-check `clarabel` alone).
    #[serde(default = "fast_path_default")]
    pub fast_path: bool,
}

fn fast_path_default() -> bool {
    true
}

impl Default for Config {
    fn default() -> Self {
        Self {
            layout: ThrusterLayout::default(),
            limits: Limits::default(),
            weights: Weights::default(),
            zero_thrust_n: 1e-4,
            switch_hysteresis: 0.02,
            tau_limit_factor: 10.0,
            fast_path: true,
        }
    }
}

impl Config {
    /// Checks that every parameter is finite and in range.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad parameter.
    pub fn validate(&self) -> Result<(), Error> {
        let positive = [
            ("radius_m", self.layout.radius_m),
            ("thrust_max_n", self.limits.thrust_max_n),
            ("thrust_rate_n_per_s", self.limits.thrust_rate_n_per_s),
            ("angle_rate_rad_per_s", self.limits.angle_rate_rad_per_s),
            ("stern_sector_half_rad", self.limits.stern_sector_half_rad),
            ("slack", self.weights.slack),
            ("priority_x", self.weights.priority[0]),
            ("priority_y", self.weights.priority[1]),
            ("priority_n", self.weights.priority[2]),
            ("underactuated_sway", self.weights.underactuated_sway),
            ("zero_thrust_n", self.zero_thrust_n),
            ("tau_limit_factor", self.tau_limit_factor),
        ];
        for (name, value) in positive {
            // Rates may be infinite (no rate limit); everything else must be finite.
            let rate = name.contains("rate");
            if value.is_nan() || value <= 0.0 || (!rate && value.is_infinite()) {
                return Err(Error::InvalidParameter { name, value });
            }
        }
        if self.limits.stern_sector_half_rad >= std::f64::consts::FRAC_PI_2 {
            return Err(Error::InvalidParameter {
                name: "stern_sector_half_rad",
                value: self.limits.stern_sector_half_rad,
            });
        }
        for (name, value) in [
            ("bow_angle_rad", self.limits.bow_angle_rad),
            ("switch_hysteresis", self.switch_hysteresis),
        ] {
            if !value.is_finite() || (name == "switch_hysteresis" && value < 0.0) {
                return Err(Error::InvalidParameter { name, value });
            }
        }
        if self.layout.chi_rad.iter().any(|c| !c.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "chi_rad",
                value: f64::NAN,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_are_named() {
        assert!(Config::default().validate().is_ok());
        let mut c = Config::default();
        c.limits.thrust_max_n = -1.0;
        assert!(matches!(
            c.validate(),
            Err(Error::InvalidParameter {
                name: "thrust_max_n",
                ..
            })
        ));
        let mut c = Config::default();
        c.limits.thrust_rate_n_per_s = f64::INFINITY;
        assert!(c.validate().is_ok(), "infinite rate = no rate limit");
        c.weights.slack = f64::NAN;
        assert!(c.validate().is_err());
        let mut c = Config::default();
        c.limits.stern_sector_half_rad = 2.0;
        assert!(c.validate().is_err());
    }
}
