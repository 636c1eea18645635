//! Thruster commands from the daemon: the sequence check and the watchdog.
//!
//! A command is applied only if it is valid (finite values) and newer than the last applied
//! one (wrapping sequence comparison). When no valid command arrived for `timeout_us` the
//! watchdog trips and the thrusters go neutral (PROTOCOL.md "Boat link", default 0.5 s); after
//! a trip any sequence number is accepted again, because the daemon may have restarted.

/// Number of thrusters.
pub const THRUSTERS: usize = 3;

/// What the daemon asks each thruster to do.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Setpoint {
    /// Normalised thrust per thruster, −1 (full reverse) … +1 (full forward).
    pub thrust: [f32; THRUSTERS],
    /// Servo angle per thruster [rad].
    pub angle_rad: [f32; THRUSTERS],
}

impl Setpoint {
    /// Zero thrust with the given angles.
    #[must_use]
    pub fn neutral_at(angle_rad: [f32; THRUSTERS]) -> Self {
        Self {
            thrust: [0.0; THRUSTERS],
            angle_rad,
        }
    }

    fn is_finite(&self) -> bool {
        self.thrust
            .iter()
            .chain(self.angle_rad.iter())
            .all(|v| v.is_finite())
    }

    fn clamped(mut self) -> Self {
        for t in &mut self.thrust {
            *t = t.clamp(-1.0, 1.0);
        }
        self
    }
}

/// Watchdog state, as reported in BOAT_STATUS.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WatchdogState {
    /// No valid command since power-up: neutral.
    Waiting,
    /// Commands are arriving: the last one is applied.
    Active,
    /// Commands stopped for longer than the timeout: neutral.
    Tripped,
}

/// What happened to an offered command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Applied.
    Applied,
    /// Same sequence number as the last applied command.
    Duplicate,
    /// Older than the last applied command.
    Stale,
    /// Contains a non-finite value.
    Invalid,
}

/// Counts of offered commands by verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GateCounters {
    /// Applied commands.
    pub applied: u32,
    /// Duplicates dropped.
    pub duplicate: u32,
    /// Stale commands dropped.
    pub stale: u32,
    /// Invalid commands dropped.
    pub invalid: u32,
    /// Times the watchdog tripped.
    pub trips: u32,
}

/// The sequence check and watchdog.
#[derive(Debug, Clone)]
pub struct CommandGate {
    timeout_us: u64,
    last_seq: Option<u16>,
    last_valid_us: u64,
    setpoint: Setpoint,
    state: WatchdogState,
    counters: GateCounters,
}

impl CommandGate {
    /// A gate whose watchdog trips after `timeout_us` without a valid command.
    #[must_use]
    pub fn new(timeout_us: u64) -> Self {
        Self {
            timeout_us,
            last_seq: None,
            last_valid_us: 0,
            setpoint: Setpoint::default(),
            state: WatchdogState::Waiting,
            counters: GateCounters::default(),
        }
    }

    /// Offers the command `seq` received at `now_us`.
    pub fn offer(&mut self, seq: u16, setpoint: Setpoint, now_us: u64) -> Verdict {
        self.update(now_us);
        if !setpoint.is_finite() {
            self.counters.invalid += 1;
            return Verdict::Invalid;
        }
        if let (Some(last), WatchdogState::Active) = (self.last_seq, self.state) {
            let ahead = seq.wrapping_sub(last);
            if ahead == 0 {
                self.counters.duplicate += 1;
                return Verdict::Duplicate;
            }
            if ahead >= 1 << 15 {
                self.counters.stale += 1;
                return Verdict::Stale;
            }
        }
        self.last_seq = Some(seq);
        self.last_valid_us = now_us;
        self.setpoint = setpoint.clamped();
        self.state = WatchdogState::Active;
        self.counters.applied += 1;
        Verdict::Applied
    }

    /// Advances the watchdog to `now_us`.
    pub fn update(&mut self, now_us: u64) {
        if self.state == WatchdogState::Active
            && now_us.saturating_sub(self.last_valid_us) > self.timeout_us
        {
            self.state = WatchdogState::Tripped;
            self.counters.trips += 1;
        }
    }

    /// What the thrusters should do now: the applied command, or neutral thrust (servos hold
    /// their last angle) unless the watchdog is [`WatchdogState::Active`].
    #[must_use]
    pub fn output(&self) -> Setpoint {
        match self.state {
            WatchdogState::Active => self.setpoint,
            WatchdogState::Waiting | WatchdogState::Tripped => {
                Setpoint::neutral_at(self.setpoint.angle_rad)
            }
        }
    }

    /// Watchdog state.
    #[must_use]
    pub fn state(&self) -> WatchdogState {
        self.state
    }

    /// Sequence number of the last applied command.
    #[must_use]
    pub fn last_applied_seq(&self) -> Option<u16> {
        self.last_seq
    }

    /// Counters.
    #[must_use]
    pub fn counters(&self) -> GateCounters {
        self.counters
    }

    /// When the watchdog will trip if nothing arrives [µs], while active.
    #[must_use]
    pub fn deadline_us(&self) -> Option<u64> {
        (self.state == WatchdogState::Active)
            .then(|| self.last_valid_us.saturating_add(self.timeout_us) + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::time::CONTROL_PERIOD_US;

    fn sp(t: f32) -> Setpoint {
        Setpoint {
            thrust: [t; 3],
            angle_rad: [0.1, 0.2, 0.3],
        }
    }

    #[test]
    fn sequence_check_drops_duplicates_and_stale() {
        let mut g = CommandGate::new(500_000);
        assert_eq!(g.offer(10, sp(0.5), 0), Verdict::Applied);
        assert_eq!(g.offer(10, sp(0.6), 1), Verdict::Duplicate);
        assert_eq!(g.offer(9, sp(0.6), 2), Verdict::Stale);
        assert_eq!(g.offer(11, sp(f32::NAN), 3), Verdict::Invalid);
        assert_eq!(g.output().thrust, [0.5; 3]);
        // Wrap-around: u16::MAX → 0 is "newer".
        let mut g = CommandGate::new(500_000);
        assert_eq!(g.offer(u16::MAX, sp(0.1), 0), Verdict::Applied);
        assert_eq!(g.offer(0, sp(0.2), 1), Verdict::Applied);
        assert_eq!(g.counters().applied, 2);
    }

    #[test]
    fn out_of_range_thrust_is_clamped() {
        let mut g = CommandGate::new(500_000);
        g.offer(1, sp(3.0), 0);
        assert_eq!(g.output().thrust, [1.0; 3]);
    }

    /// The firmware loop runs `update` once per control period; the output must be neutral at
    /// the first tick later than timeout + one period after the last command, and not before
    /// the timeout.
    #[test]
    fn watchdog_goes_neutral_within_timeout_plus_one_period() {
        for phase_us in [0u64, 1, 7_000, 19_999] {
            let timeout = 500_000;
            let mut g = CommandGate::new(timeout);
            let last_cmd = 1_000_000 + phase_us;
            g.offer(1, sp(0.8), last_cmd);
            let mut neutral_at = None;
            let mut t = 1_000_000;
            while t < last_cmd + 2 * timeout {
                g.update(t);
                let neutral = g.output().thrust == [0.0; 3];
                if t < last_cmd + timeout {
                    assert!(!neutral, "neutral too early at {t} µs (phase {phase_us})");
                }
                if neutral && neutral_at.is_none() {
                    neutral_at = Some(t);
                }
                t += CONTROL_PERIOD_US;
            }
            let at = neutral_at.expect("watchdog never tripped");
            assert!(
                at <= last_cmd + timeout + CONTROL_PERIOD_US,
                "tripped at {at}"
            );
            assert_eq!(g.state(), WatchdogState::Tripped);
            // Servos hold their angle, thrust is zero.
            assert_eq!(g.output().angle_rad, [0.1, 0.2, 0.3]);
        }
    }

    #[test]
    fn after_a_trip_any_sequence_is_accepted() {
        let mut g = CommandGate::new(500_000);
        g.offer(1000, sp(0.5), 0);
        g.update(600_000);
        assert_eq!(g.state(), WatchdogState::Tripped);
        assert_eq!(g.offer(0, sp(0.4), 600_001), Verdict::Applied);
        assert_eq!(g.state(), WatchdogState::Active);
        assert_eq!(g.counters().trips, 1);
    }

    #[test]
    fn invalid_commands_do_not_feed_the_watchdog() {
        let mut g = CommandGate::new(500_000);
        g.offer(1, sp(0.5), 0);
        for (i, t) in (100_000..=600_000).step_by(100_000).enumerate() {
            g.offer(2 + i as u16, sp(f32::INFINITY), t);
        }
        g.update(600_000);
        assert_eq!(g.state(), WatchdogState::Tripped);
    }
}
