//! Thruster commands between the daemon's SI world and the boat link's wire values:
//! thrust [N] ⇄ normalised thrust (−1 … 1, by the vessel's forward/reverse limits), azimuth
//! [rad] ⇄ servo angle inside the servo's range.
//!
//! An azimuth outside the servo range is reached by the opposite angle with reversed thrust
//! (α ± π, −f gives the same force), so the allocator may use any direction.

use crate::actuation::ThrusterCommand;
use crate::frames::wrap_pi;
use crate::vessel::ThrusterLimits;
use std::f64::consts::{FRAC_PI_2, PI};

/// Scaling between [`ThrusterCommand`] and the wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WireScaling {
    /// Thrust at normalised +1 [N].
    pub max_forward_n: f64,
    /// Thrust magnitude at normalised −1 [N].
    pub max_reverse_n: f64,
    /// Servo range [rad] (the firmware's `ServoRange`), same for the three thrusters.
    pub servo_min_rad: f64,
    /// Upper end of the servo range [rad].
    pub servo_max_rad: f64,
}

impl WireScaling {
    /// From the vessel's thruster limits and a ±90° servo.
    #[must_use]
    pub fn from_limits(limits: &ThrusterLimits) -> Self {
        Self {
            max_forward_n: limits.max_forward_thrust_n,
            max_reverse_n: limits.max_reverse_thrust_n,
            servo_min_rad: -FRAC_PI_2,
            servo_max_rad: FRAC_PI_2,
        }
    }

    /// Wire values (normalised thrust, servo angle [rad]) per thruster; non-finite inputs give
    /// NaN thrust, which the firmware treats as neutral.
    #[must_use]
    pub fn to_wire(&self, cmd: &ThrusterCommand) -> ([f32; 3], [f32; 3]) {
        let mut thrust = [0f32; 3];
        let mut angle = [0f32; 3];
        for i in 0..3 {
            let (f, a) = self.fold(cmd.thrust_n[i], cmd.angle_body_rad[i]);
            let u = if f >= 0.0 {
                f / self.max_forward_n
            } else {
                f / self.max_reverse_n
            };
            thrust[i] = if u.is_finite() {
                u.clamp(-1.0, 1.0) as f32
            } else {
                f32::NAN
            };
            angle[i] = a as f32;
        }
        (thrust, angle)
    }

    /// The command wire values stand for (what the simulator applies).
    #[must_use]
    pub fn from_wire(&self, thrust: [f32; 3], angle: [f32; 3]) -> ThrusterCommand {
        let mut cmd = ThrusterCommand::default();
        for i in 0..3 {
            let u = f64::from(thrust[i]);
            cmd.thrust_n[i] = if !u.is_finite() {
                0.0
            } else if u >= 0.0 {
                u.min(1.0) * self.max_forward_n
            } else {
                u.max(-1.0) * self.max_reverse_n
            };
            cmd.angle_body_rad[i] = f64::from(angle[i]);
        }
        cmd
    }

    /// (thrust, angle) with the angle inside the servo range, flipping direction and thrust
    /// sign when that brings it closer.
    fn fold(&self, f: f64, a: f64) -> (f64, f64) {
        if !(f.is_finite() && a.is_finite()) {
            return (f64::NAN, 0.0);
        }
        let a = wrap_pi(a);
        let flipped = wrap_pi(a + PI);
        let dist = |x: f64| {
            (self.servo_min_rad - x)
                .max(x - self.servo_max_rad)
                .max(0.0)
        };
        let (f, a) = if dist(flipped) < dist(a) && f != 0.0 {
            (-f, flipped)
        } else {
            (f, a)
        };
        (f, a.clamp(self.servo_min_rad, self.servo_max_rad))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scaling() -> WireScaling {
        WireScaling {
            max_forward_n: 2.0,
            max_reverse_n: 1.0,
            servo_min_rad: -FRAC_PI_2,
            servo_max_rad: FRAC_PI_2,
        }
    }

    #[test]
    fn normalises_by_direction_and_round_trips() {
        let s = scaling();
        let cmd = ThrusterCommand {
            thrust_n: [1.0, -0.5, 4.0],
            angle_body_rad: [0.3, -1.0, 1.5],
        };
        let (t, a) = s.to_wire(&cmd);
        assert_eq!(t, [0.5, -0.5, 1.0]);
        let back = s.from_wire(t, a);
        // Round trip within f32 precision (1e-6 N, 1e-6 rad), the third saturated at 2 N.
        assert!((back.thrust_n[0] - 1.0).abs() < 1e-6 && (back.thrust_n[1] + 0.5).abs() < 1e-6);
        assert!((back.thrust_n[2] - 2.0).abs() < 1e-6);
        assert!((back.angle_body_rad[1] + 1.0).abs() < 1e-6);
    }

    #[test]
    fn azimuth_outside_the_servo_range_flips_thrust() {
        let s = scaling();
        // 1 N pointing backwards (π) = −1 N (reverse) at 0.
        let cmd = ThrusterCommand {
            thrust_n: [1.0, 1.0, 0.0],
            angle_body_rad: [PI, -2.5, 0.0],
        };
        let (t, a) = s.to_wire(&cmd);
        assert_eq!(t[0], -1.0);
        assert!(a[0].abs() < 1e-6);
        // −2.5 rad → 0.6416 rad with reverse thrust; same force vector (±1e-6).
        assert!((f64::from(a[1]) - (PI - 2.5)).abs() < 1e-6);
        assert_eq!(t[1], -1.0);
        let (t, _) = s.to_wire(&ThrusterCommand {
            thrust_n: [f64::NAN, 0.0, 0.0],
            ..Default::default()
        });
        assert!(t[0].is_nan());
    }
}
