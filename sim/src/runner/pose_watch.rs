//! The daemon's pose-lost rule in the lock-step runner: the runner drives
//! [`autopilot::pilot::Pilot`] directly, so it applies what
//! [`autopilot::onboard::PilotVehicle`] does on the boat: without a pose measurement for
//! [`PilotVehicle::POSE_TIMEOUT_S`] the thrust is zero (servo angles kept) until one arrives,
//! and the loss is said once. With `pose = "truth"` at ≥ 1 Hz it never trips.

use autopilot::actuation::ThrusterCommand;
use autopilot::onboard::PilotVehicle;
use autopilot::time::Instant;

/// When the last pose measurement was fed, and whether its loss was said.
#[derive(Debug, Clone, Copy, Default)]
pub struct PoseWatch {
    last: Option<Instant>,
    lost_said: bool,
    losses: u64,
}

/// What the watch decided this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gated {
    /// The command to send.
    pub command: ThrusterCommand,
    /// True on the cycle the pose was found lost (once per loss).
    pub just_lost: bool,
}

impl PoseWatch {
    /// Notes a pose measurement fed to the pilot (its stamp, not later than `now`).
    pub fn fed(&mut self, stamp: Instant, now: Instant) {
        self.last = Some(stamp.min(now));
        self.lost_said = false;
    }

    /// The pilot's `command` at `now`, zero thrust when the pose is stale.
    pub fn gate(&mut self, now: Instant, command: ThrusterCommand) -> Gated {
        let fresh = self
            .last
            .is_some_and(|t| now.saturating_since(t).as_secs_f64() <= PilotVehicle::POSE_TIMEOUT_S);
        let just_lost = !fresh && self.last.is_some() && !self.lost_said;
        if just_lost {
            self.lost_said = true;
            self.losses += 1;
        }
        let command = if fresh {
            command
        } else {
            ThrusterCommand {
                thrust_n: [0.0; 3],
                angle_body_rad: command.angle_body_rad,
            }
        };
        Gated { command, just_lost }
    }

    /// Times the pose was lost.
    #[must_use]
    pub fn losses(&self) -> u64 {
        self.losses
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stale_pose_zeroes_thrust_once_said_and_recovers() {
        let cmd = ThrusterCommand {
            thrust_n: [0.5, 0.4, 0.3],
            angle_body_rad: [0.0, 0.2, -0.2],
        };
        let at = |s: f64| Instant::from_secs_f64(s);
        let mut w = PoseWatch::default();
        let g = w.gate(at(0.0), cmd);
        assert_eq!(g.command.thrust_n, [0.0; 3], "no pose yet: no thrust");
        assert!(!g.just_lost, "never had a pose: nothing lost");
        w.fed(at(0.1), at(0.1));
        assert_eq!(
            w.gate(at(1.1), cmd).command,
            cmd,
            "1.0 s old is still fresh"
        );
        let g = w.gate(at(1.12), cmd);
        assert!(g.just_lost);
        assert_eq!(g.command.thrust_n, [0.0; 3]);
        assert_eq!(g.command.angle_body_rad, cmd.angle_body_rad);
        assert!(!w.gate(at(1.14), cmd).just_lost, "said once");
        w.fed(at(2.0), at(2.0));
        assert_eq!(w.gate(at(2.0), cmd).command, cmd);
        assert_eq!(w.losses(), 1);
    }
}
