//! Thruster dynamics (thesis sec. 6.3 and the limits in `config/vessel.toml`): per thruster
//! an azimuth servo with a slew-rate limit, thrust with a first-order lag, saturation with a
//! weaker reverse, and a minimum non-zero thrust, so that the boat cannot creep to a stop.
//!
//! The state is a [`ThrusterCommand`] describing what the thrusters actually do.

use autopilot::actuation::ThrusterCommand;
use autopilot::frames::wrap_pi;
use autopilot::vessel::ThrusterLimits;

/// A commanded |thrust| below this [N] switches the motor off (allocation outputs tiny
/// numbers instead of exact zeros; the motor either runs at ≥ min thrust or not at all).
pub const OFF_BELOW_N: f64 = 1e-3;

/// The thrust the motor settles at for a command [N]: off below [`OFF_BELOW_N`], otherwise
/// saturated to [−max reverse, max forward] and raised to at least the minimum thrust.
/// A non-finite command is treated as off.
#[must_use]
pub fn settled_thrust_n(limits: &ThrusterLimits, command_n: f64) -> f64 {
    if !command_n.is_finite() || command_n.abs() < OFF_BELOW_N {
        return 0.0;
    }
    let f = command_n.clamp(-limits.max_reverse_thrust_n, limits.max_forward_thrust_n);
    if f.abs() < limits.min_thrust_n {
        limits.min_thrust_n.copysign(f)
    } else {
        f
    }
}

/// Advances the thrusters by `dt_s` towards `command`. Servos turn the short way round at
/// most `servo_rate · dt`; thrust follows the settled value with time constant T (exact
/// discretisation f += (f* − f)(1 − e^(−dt/T))). A non-finite angle holds the servo.
#[must_use]
pub fn step(
    limits: &ThrusterLimits,
    actual: ThrusterCommand,
    command: &ThrusterCommand,
    dt_s: f64,
) -> ThrusterCommand {
    let mut next = actual;
    let max_turn = limits.servo_rate_radps * dt_s;
    let blend = 1.0 - (-dt_s / limits.thrust_time_constant_s).exp();
    for k in 0..3 {
        let want = command.angle_body_rad[k];
        if want.is_finite() {
            let err = wrap_pi(want - actual.angle_body_rad[k]);
            next.angle_body_rad[k] =
                wrap_pi(actual.angle_body_rad[k] + err.clamp(-max_turn, max_turn));
        }
        let target = settled_thrust_n(limits, command.thrust_n[k]);
        next.thrust_n[k] = actual.thrust_n[k] + (target - actual.thrust_n[k]) * blend;
    }
    next
}

/// True when every number in the command is finite.
#[must_use]
pub fn is_finite(command: &ThrusterCommand) -> bool {
    command
        .thrust_n
        .iter()
        .chain(&command.angle_body_rad)
        .all(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use autopilot::vessel::VesselParams;

    fn limits() -> ThrusterLimits {
        VesselParams::default().limits
    }

    #[test]
    fn saturation_weaker_reverse_and_minimum_thrust() {
        let l = limits();
        assert_eq!(settled_thrust_n(&l, 10.0), l.max_forward_thrust_n);
        assert_eq!(settled_thrust_n(&l, -10.0), -l.max_reverse_thrust_n);
        assert!(l.max_reverse_thrust_n < l.max_forward_thrust_n);
        assert_eq!(settled_thrust_n(&l, 0.01), l.min_thrust_n);
        assert_eq!(settled_thrust_n(&l, -0.01), -l.min_thrust_n);
        assert_eq!(settled_thrust_n(&l, 1e-4), 0.0);
        assert_eq!(settled_thrust_n(&l, f64::NAN), 0.0);
    }

    #[test]
    fn thrust_lags_with_the_time_constant() {
        let l = limits();
        let cmd = ThrusterCommand {
            thrust_n: [1.0; 3],
            angle_body_rad: [0.0; 3],
        };
        let mut s = ThrusterCommand::default();
        let dt = 0.01;
        let n = (l.thrust_time_constant_s / dt).round() as usize;
        for _ in 0..n {
            s = step(&l, s, &cmd, dt);
        }
        // After one time constant: 1 − e⁻¹ of the way (1e-9 N).
        assert!(
            (s.thrust_n[0] - (1.0 - (-1.0f64).exp())).abs() < 1e-9,
            "{:?}",
            s.thrust_n
        );
    }

    #[test]
    fn servo_turns_the_short_way_at_the_rate_limit() {
        let l = limits();
        let start = ThrusterCommand {
            thrust_n: [0.0; 3],
            angle_body_rad: [3.0, 0.0, 0.0],
        };
        let cmd = ThrusterCommand {
            thrust_n: [0.0; 3],
            angle_body_rad: [-3.0, 0.5, f64::NAN],
        };
        let s = step(&l, start, &cmd, 0.01);
        // 3.0 → −3.0 the short way is +0.283 rad through π; one step turns 0.03 rad.
        assert!(
            (s.angle_body_rad[0] - 3.03).abs() < 1e-12,
            "{:?}",
            s.angle_body_rad
        );
        assert!((s.angle_body_rad[1] - 0.03).abs() < 1e-12);
        assert_eq!(s.angle_body_rad[2], 0.0, "NaN holds the servo");
        let mut s = start;
        for _ in 0..100 {
            s = step(&l, s, &cmd, 0.01);
        }
        assert!((wrap_pi(s.angle_body_rad[0] + 3.0)).abs() < 1e-12);
    }
}
