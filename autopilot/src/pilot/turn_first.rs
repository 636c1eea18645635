//! "Look before you go" (issue 9, the thesis's low obstacles): the four ultrasonic cones (bow,
//! stern, port, starboard, ±15° each) leave 60° blind gaps, and the lidar does not see
//! obstacles below its plane. A boat that moves towards a point outside the bow cone moves
//! into water no sensor has looked at. So a boat that can turn on the spot, when the direction
//! of travel is more than [`TurnFirstParams::start_rad`] off its bow, holds where it is and
//! turns to it first (the bow sensor sweeps the way ahead as it turns), and goes on once the
//! heading is within [`TurnFirstParams::resume_rad`] (hysteresis: no stop-go at the edge).
//! Under way that also keeps the bow within its cone of the direction of travel, so the
//! ultrasonic stop's bow sensor watches where the hull goes.
//!
//! Pure: the decision takes the pose, the wanted setpoint and the time as values. The caller
//! applies it only while following a path in open water (transit, exploration, return), not in
//! the blend to a goal heading, the dock approach, the final glide or at the berth.

use crate::frames::{wrap_pi, PoseNed};
use crate::plan::PointNed;
use crate::time::Instant;
use std::time::Duration;

/// Parameters of the turn-first rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnFirstParams {
    /// Off: the setpoint on the path is passed through.
    pub enabled: bool,
    /// Hold and turn when the direction of travel is farther than this off the bow [rad]
    /// (the bow sensor's half cone, 15°).
    pub start_rad: f64,
    /// Go on when the heading error is below this [rad].
    pub resume_rad: f64,
    /// A turn starts only when the boat is slower than this [m/s] (about to set off).
    pub start_speed_mps: f64,
    /// A turn gives up after this long.
    pub max_turn: Duration,
    /// A turn not continued for this long is over: a new one holds where the boat is then.
    pub forget_after: Duration,
}

impl Default for TurnFirstParams {
    fn default() -> Self {
        Self {
            enabled: true,
            start_rad: 15f64.to_radians(),
            resume_rad: 6f64.to_radians(),
            start_speed_mps: 0.05,
            max_turn: Duration::from_secs(12),
            forget_after: Duration::from_millis(200),
        }
    }
}

/// A turn in progress.
#[derive(Debug, Clone, Copy)]
struct Turn {
    /// Where the boat holds while it turns.
    at: PointNed,
    started: Instant,
    /// When the rule was last asked.
    last: Instant,
}

/// The rule's state.
#[derive(Debug, Clone, Default)]
pub struct TurnFirst {
    params: TurnFirstParams,
    turning: Option<Turn>,
    /// A turn gave up: none starts until the boat was under way again.
    gave_up: bool,
    turns: u64,
}

impl TurnFirst {
    /// A rule with `params`.
    #[must_use]
    pub fn new(params: TurnFirstParams) -> Self {
        Self {
            params,
            turning: None,
            gave_up: false,
            turns: 0,
        }
    }

    /// Turns begun so far.
    #[must_use]
    pub fn turns(&self) -> u64 {
        self.turns
    }

    /// Forgets a turn in progress (a new task, or a setpoint the rule does not judge).
    pub fn reset(&mut self) {
        self.turning = None;
        self.gave_up = false;
    }

    /// The setpoint at `now` for a boat at `pose` moving at `speed_mps` that wants `wanted`,
    /// whose heading is the direction of travel: `wanted` itself, or, while a turn is on, a
    /// hold at the turn's start position with `wanted`'s heading.
    pub fn setpoint(
        &mut self,
        now: Instant,
        pose: PoseNed,
        speed_mps: f64,
        wanted: PoseNed,
    ) -> PoseNed {
        let p = self.params;
        if !p.enabled || !wanted.psi_rad.is_finite() {
            self.turning = None;
            return wanted;
        }
        let at_rest = speed_mps < p.start_speed_mps;
        if !at_rest {
            self.gave_up = false;
        }
        let error = wrap_pi(wanted.psi_rad - pose.psi_rad).abs();
        let current = self
            .turning
            .filter(|t| now.saturating_since(t.last) <= p.forget_after);
        self.turning = match current {
            Some(t) if now.saturating_since(t.started) > p.max_turn => {
                self.gave_up = true;
                None
            }
            Some(t) if error > p.resume_rad => Some(Turn { last: now, ..t }),
            Some(_) => None,
            None if at_rest && !self.gave_up && error > p.start_rad => {
                self.turns += 1;
                Some(Turn {
                    at: PointNed::new(pose.x_m, pose.y_m),
                    started: now,
                    last: now,
                })
            }
            None => None,
        };
        match self.turning {
            Some(t) => PoseNed::new(t.at.x_m, t.at.y_m, wanted.psi_rad),
            None => wanted,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(s: f64) -> Instant {
        Instant::from_secs_f64(s)
    }

    #[test]
    fn a_target_off_the_bow_cone_holds_and_turns_then_goes() {
        let mut t = TurnFirst::default();
        // Heading north, the target 45° to starboard, 0.8 m ahead.
        let pose = PoseNed::new(10.0, 10.0, 0.0);
        let wanted = PoseNed::new(10.566, 10.566, 45f64.to_radians());
        let sp = t.setpoint(at(0.0), pose, 0.0, wanted);
        assert_eq!(sp, PoseNed::new(10.0, 10.0, wanted.psi_rad));
        // Drifted 3 cm while turning to 20°: still holds at the start position.
        let turning = PoseNed::new(10.03, 10.0, 20f64.to_radians());
        let sp = t.setpoint(at(0.1), turning, 0.02, wanted);
        assert!((sp.x_m - 10.0).abs() < 1e-12 && (sp.y_m - 10.0).abs() < 1e-12);
        // 10° off: below the 15° start but above the 6° resume: still turning.
        let nearly = PoseNed::new(10.0, 10.0, 35f64.to_radians());
        assert_eq!(t.setpoint(at(0.2), nearly, 0.0, wanted).x_m, 10.0);
        // 5° off: goes.
        let aligned = PoseNed::new(10.0, 10.0, 40f64.to_radians());
        assert_eq!(t.setpoint(at(0.3), aligned, 0.0, wanted), wanted);
        assert_eq!(t.turns(), 1);
    }

    #[test]
    fn within_the_cone_the_setpoint_passes_through() {
        let mut t = TurnFirst::default();
        let pose = PoseNed::new(0.0, 0.0, 0.0);
        let wanted = PoseNed::new(0.8, 0.14, 10f64.to_radians());
        assert_eq!(t.setpoint(at(0.0), pose, 0.0, wanted), wanted);
        assert_eq!(t.turns(), 0);
    }

    #[test]
    fn under_way_it_does_not_stop_and_a_long_turn_gives_up_until_under_way_again() {
        let mut t = TurnFirst::default();
        let pose = PoseNed::new(0.0, 0.0, 0.0);
        let wanted = PoseNed::new(0.0, 0.8, 90f64.to_radians());
        // 0.15 m/s: under way, no turn.
        assert_eq!(t.setpoint(at(0.0), pose, 0.15, wanted), wanted);
        // At rest: a turn, asked every 20 ms; after the 12 s limit it gives up.
        let mut s = 0.02;
        while s <= 12.0 {
            assert_eq!(t.setpoint(at(s), pose, 0.0, wanted).x_m, 0.0, "{s} s");
            s += 0.02;
        }
        assert_eq!(t.setpoint(at(12.1), pose, 0.0, wanted), wanted);
        assert_eq!(t.setpoint(at(12.2), pose, 0.0, wanted), wanted, "gave up");
        // Under way once, then at rest again: a new turn may start.
        t.setpoint(at(12.3), pose, 0.1, wanted);
        assert_eq!(t.setpoint(at(12.4), pose, 0.0, wanted).y_m, 0.0);
        assert_eq!(t.turns(), 2);
    }

    #[test]
    fn a_stale_turn_holds_where_the_boat_is_now_and_off_passes_through() {
        let mut t = TurnFirst::default();
        let wanted = PoseNed::new(5.0, 5.0, 90f64.to_radians());
        t.setpoint(at(0.0), PoseNed::new(0.0, 0.0, 0.0), 0.0, wanted);
        // 1 s later (the rule was not asked meanwhile): a new turn, at the new position.
        let sp = t.setpoint(at(1.0), PoseNed::new(2.0, 0.0, 0.0), 0.0, wanted);
        assert_eq!((sp.x_m, sp.y_m), (2.0, 0.0));
        assert_eq!(t.turns(), 2);
        let mut off = TurnFirst::new(TurnFirstParams {
            enabled: false,
            ..TurnFirstParams::default()
        });
        assert_eq!(
            off.setpoint(at(0.0), PoseNed::new(0.0, 0.0, 0.0), 0.0, wanted),
            wanted
        );
        // A non-finite heading is not judged.
        let nan = PoseNed::new(1.0, 1.0, f64::NAN);
        let sp = t.setpoint(at(1.02), PoseNed::new(2.0, 0.0, 0.0), 0.0, nan);
        assert!(sp.psi_rad.is_nan() && sp.x_m == 1.0);
    }
}
