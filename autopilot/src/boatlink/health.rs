//! Link health from the firmware's heartbeats and status: an input for the daemon's failsafes.

use crate::time::Instant;
use std::time::Duration;

/// The firmware's command watchdog as it reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FirmwareWatchdog {
    /// No command since boot: neutral.
    Waiting,
    /// Applying commands.
    Active,
    /// Commands stopped: neutral.
    Tripped,
}

/// What the failsafes see.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkState {
    /// No heartbeat ever received.
    NeverSeen,
    /// Heartbeats arrive in time.
    Healthy,
    /// The last heartbeat is older than the timeout.
    Lost {
        /// When the last heartbeat arrived.
        last_heartbeat: Instant,
    },
}

/// Heartbeat bookkeeping.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkHealth {
    heartbeat_timeout: Duration,
    last_heartbeat: Option<Instant>,
    last_status: Option<Instant>,
    watchdog: Option<FirmwareWatchdog>,
    last_applied_seq: Option<u16>,
    losses: u32,
    was_healthy: bool,
}

impl LinkHealth {
    /// Declares the link lost after `heartbeat_timeout` without a HEARTBEAT (1 Hz from the
    /// firmware; 3 s tolerates two lost heartbeats).
    #[must_use]
    pub fn new(heartbeat_timeout: Duration) -> Self {
        Self {
            heartbeat_timeout,
            last_heartbeat: None,
            last_status: None,
            watchdog: None,
            last_applied_seq: None,
            losses: 0,
            was_healthy: false,
        }
    }

    /// A HEARTBEAT from the firmware arrived.
    pub fn on_heartbeat(&mut self, now: Instant) {
        self.last_heartbeat = Some(now);
    }

    /// A BOAT_STATUS arrived.
    pub fn on_status(&mut self, now: Instant, watchdog: FirmwareWatchdog, last_applied_seq: u16) {
        self.last_status = Some(now);
        self.watchdog = Some(watchdog);
        self.last_applied_seq = Some(last_applied_seq);
    }

    /// The link state at `now` (also counts transitions to lost).
    pub fn update(&mut self, now: Instant) -> LinkState {
        let state = self.state(now);
        let healthy = state == LinkState::Healthy;
        if self.was_healthy && !healthy {
            self.losses += 1;
        }
        self.was_healthy = healthy;
        state
    }

    /// The link state at `now`.
    #[must_use]
    pub fn state(&self, now: Instant) -> LinkState {
        match self.last_heartbeat {
            None => LinkState::NeverSeen,
            Some(t) if now.saturating_since(t) <= self.heartbeat_timeout => LinkState::Healthy,
            Some(t) => LinkState::Lost { last_heartbeat: t },
        }
    }

    /// The firmware's watchdog as last reported.
    #[must_use]
    pub fn firmware_watchdog(&self) -> Option<FirmwareWatchdog> {
        self.watchdog
    }

    /// Sequence number of the last command the firmware applied, as last reported.
    #[must_use]
    pub fn last_applied_seq(&self) -> Option<u16> {
        self.last_applied_seq
    }

    /// Times the link went from healthy to lost (counted by [`Self::update`]).
    #[must_use]
    pub fn losses(&self) -> u32 {
        self.losses
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heartbeat_timeout_marks_the_link_lost() {
        let mut h = LinkHealth::new(Duration::from_secs(3));
        let t = Instant::from_secs_f64;
        assert_eq!(h.update(t(0.0)), LinkState::NeverSeen);
        h.on_heartbeat(t(1.0));
        assert_eq!(h.update(t(3.9)), LinkState::Healthy);
        assert_eq!(h.update(t(4.0)), LinkState::Healthy);
        assert_eq!(
            h.update(t(4.1)),
            LinkState::Lost {
                last_heartbeat: t(1.0)
            }
        );
        assert_eq!(h.losses(), 1);
        h.on_heartbeat(t(5.0));
        assert_eq!(h.update(t(5.0)), LinkState::Healthy);
        h.on_status(t(5.0), FirmwareWatchdog::Tripped, 42);
        assert_eq!(h.firmware_watchdog(), Some(FirmwareWatchdog::Tripped));
        assert_eq!(h.last_applied_seq(), Some(42));
    }
}
