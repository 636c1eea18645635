//! Guidance: the heading to steer (LOS, thesis eq. 5.2; integral LOS after Caharija et al.
//! 2014) and how fast to go (slower near the goal and near obstacles).
//!
//! The thesis steers at the planner's setpoint on the path: χ_d = atan2(y_d − y, x_d − x)
//! (eq. 5.2), with the setpoint as the LOS point. Against a current the plain law leaves a
//! cross-track offset; [`IntegralLos`] adds the integral term of Caharija et al. (2014):
//! χ_d = α_k − atan((e + σ y_int)/Δ), ẏ_int = Δ e / ((e + σ y_int)² + Δ²), with e the signed
//! cross-track error of the path segment, α_k its direction and Δ the lookahead. Pure: time
//! steps are passed in.

pub mod manoeuvre;

use crate::frames::{wrap_pi, PoseNed};
use serde::{Deserialize, Serialize};

/// Heading towards a setpoint (eq. 5.2), `None` when the setpoint is on the boat (eq. 5.3's
/// "undefined" case) or not finite: keep the current heading then.
#[must_use]
pub fn los_heading(vessel: PoseNed, setpoint_x_m: f64, setpoint_y_m: f64) -> Option<f64> {
    let dx = setpoint_x_m - vessel.x_m;
    let dy = setpoint_y_m - vessel.y_m;
    (dx.is_finite() && dy.is_finite() && dx.hypot(dy) > 1e-6).then(|| dy.atan2(dx))
}

/// Integral line-of-sight guidance along a straight segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct IntegralLos {
    /// Lookahead distance Δ [m].
    pub lookahead_m: f64,
    /// Integral gain σ (0 gives plain LOS on the segment).
    pub sigma: f64,
    /// Integral state y_int [m].
    pub y_int_m: f64,
}

impl IntegralLos {
    /// A fresh integrator with lookahead `lookahead_m` and gain `sigma`.
    #[must_use]
    pub fn new(lookahead_m: f64, sigma: f64) -> Self {
        Self {
            lookahead_m: lookahead_m.max(1e-3),
            sigma,
            y_int_m: 0.0,
        }
    }

    /// Desired course for the segment `from → to` [m, NED] and advances the integral by `dt_s`.
    /// Returns `None` for a degenerate segment or non-finite input (state unchanged).
    pub fn step(
        &mut self,
        vessel: PoseNed,
        from: (f64, f64),
        to: (f64, f64),
        dt_s: f64,
    ) -> Option<f64> {
        let (dx, dy) = (to.0 - from.0, to.1 - from.1);
        let len = dx.hypot(dy);
        if !(len.is_finite() && len > 1e-9 && dt_s.is_finite() && dt_s >= 0.0) {
            return None;
        }
        let alpha = dy.atan2(dx);
        // Signed cross-track error, positive to starboard of the path direction.
        let e = (-(vessel.x_m - from.0) * alpha.sin() + (vessel.y_m - from.1) * alpha.cos())
            .clamp(-1e3, 1e3);
        let d = self.lookahead_m;
        let ei = e + self.sigma * self.y_int_m;
        let chi = wrap_pi(alpha - (ei / d).atan());
        self.y_int_m += dt_s * d * e / (ei * ei + d * d);
        chi.is_finite().then_some(chi)
    }
}

/// How speed is reduced near the goal and near obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedLimits {
    /// Cruise speed [m/s].
    pub cruise_mps: f64,
    /// Below this distance to the goal the speed ramps down linearly [m].
    pub slow_goal_m: f64,
    /// Below this clearance to the nearest obstacle the speed ramps down [m].
    pub slow_obstacle_m: f64,
    /// Lowest speed while moving [m/s] (the final glide).
    pub min_mps: f64,
}

impl Default for SpeedLimits {
    fn default() -> Self {
        Self {
            cruise_mps: 0.3,
            slow_goal_m: 1.5,
            slow_obstacle_m: 0.8,
            min_mps: 0.05,
        }
    }
}

impl SpeedLimits {
    /// Desired speed [m/s] given the distance to the goal and the clearance to obstacles
    /// (both [m]); non-finite distances count as far.
    #[must_use]
    pub fn speed_mps(&self, goal_m: f64, clearance_m: f64) -> f64 {
        let ramp = |d: f64, r: f64| {
            if d.is_finite() && r > 0.0 {
                (d / r).clamp(0.0, 1.0)
            } else {
                1.0
            }
        };
        let f = ramp(goal_m, self.slow_goal_m).min(ramp(clearance_m, self.slow_obstacle_m));
        (self.cruise_mps * f).max(self.min_mps.min(self.cruise_mps))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn los_points_at_the_setpoint() {
        let p = PoseNed::new(1.0, 1.0, 0.0);
        // East of the boat: 90° within 1e-12 rad; behind: ±180°.
        assert!((los_heading(p, 1.0, 3.0).unwrap() - FRAC_PI_2).abs() < 1e-12);
        assert!((los_heading(p, -1.0, 1.0).unwrap().abs() - PI).abs() < 1e-12);
        assert!(los_heading(p, 1.0, 1.0).is_none());
        assert!(los_heading(p, f64::NAN, 1.0).is_none());
    }

    #[test]
    fn integral_los_steers_harder_against_a_steady_offset() {
        // A boat held 0.5 m to starboard (a constant current it cannot see): the integral
        // keeps growing and turns the course further to port than plain LOS does.
        let mut plain = IntegralLos::new(2.0, 0.0);
        let mut ilos = IntegralLos::new(2.0, 1.0);
        let p = PoseNed::new(0.0, 0.5, 0.0);
        let (mut c0, mut c1) = (0.0, 0.0);
        for _ in 0..500 {
            c0 = plain.step(p, (0.0, 0.0), (10.0, 0.0), 0.1).unwrap();
            c1 = ilos.step(p, (0.0, 0.0), (10.0, 0.0), 0.1).unwrap();
        }
        // Plain LOS: −atan(0.5/2) within 1e-12 rad; integral LOS steers harder to port.
        assert!((c0 + (0.25f64).atan()).abs() < 1e-12);
        assert!(c1 < c0 - 0.1, "{c1} vs {c0}");
        assert!(plain.step(p, (0.0, 0.0), (0.0, 0.0), 0.1).is_none());
    }

    #[test]
    fn speed_ramps_down_near_goal_and_obstacles() {
        let s = SpeedLimits::default();
        assert!((s.speed_mps(10.0, 10.0) - s.cruise_mps).abs() < 1e-12);
        assert!((s.speed_mps(0.75, 10.0) - 0.5 * s.cruise_mps).abs() < 1e-12);
        assert!((s.speed_mps(10.0, 0.4) - 0.5 * s.cruise_mps).abs() < 1e-12);
        assert!((s.speed_mps(0.0, 10.0) - s.min_mps).abs() < 1e-12);
    }
}
