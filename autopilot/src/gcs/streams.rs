//! Telemetry rates: which message goes out how often, settable with SET_MESSAGE_INTERVAL and
//! read with GET_MESSAGE_INTERVAL (MAV_CMD 511 / 510). Defaults are PROTOCOL.md's table.

use std::collections::BTreeMap;
use std::time::Duration;

/// Message ids of the streamed messages.
pub mod id {
    /// HEARTBEAT.
    pub const HEARTBEAT: u32 = 0;
    /// SYS_STATUS.
    pub const SYS_STATUS: u32 = 1;
    /// ATTITUDE.
    pub const ATTITUDE: u32 = 30;
    /// LOCAL_POSITION_NED.
    pub const LOCAL_POSITION_NED: u32 = 32;
    /// GLOBAL_POSITION_INT.
    pub const GLOBAL_POSITION_INT: u32 = 33;
    /// MISSION_CURRENT.
    pub const MISSION_CURRENT: u32 = 42;
    /// GPS_GLOBAL_ORIGIN.
    pub const GPS_GLOBAL_ORIGIN: u32 = 49;
    /// VFR_HUD.
    pub const VFR_HUD: u32 = 74;
    /// DISTANCE_SENSOR.
    pub const DISTANCE_SENSOR: u32 = 132;
    /// BATTERY_STATUS.
    pub const BATTERY_STATUS: u32 = 147;
    /// AUTOPILOT_VERSION.
    pub const AUTOPILOT_VERSION: u32 = 148;
    /// HOME_POSITION.
    pub const HOME_POSITION: u32 = 242;
    /// EXTENDED_SYS_STATE.
    pub const EXTENDED_SYS_STATE: u32 = 245;
    /// PROTOCOL_VERSION.
    pub const PROTOCOL_VERSION: u32 = 300;
    /// OBSTACLE_DISTANCE.
    pub const OBSTACLE_DISTANCE: u32 = 330;
    /// NAMED_VALUE_FLOAT (control-cycle jitter, `gcs::health`).
    pub const NAMED_VALUE_FLOAT: u32 = 251;
    /// NAMED_VALUE_INT (cycle and drop counters, `gcs::health`).
    pub const NAMED_VALUE_INT: u32 = 252;

    /// AVAILABLE_MODES.
    pub const AVAILABLE_MODES: u32 = 435;
    /// CURRENT_MODE.
    pub const CURRENT_MODE: u32 = 436;
    /// MAP_INFO (ours).
    pub const MAP_INFO: u32 = 53_000;
    /// MAP_TILE (ours).
    pub const MAP_TILE: u32 = 53_001;
    /// MAP_PATH (ours): the planned path.
    pub const MAP_PATH: u32 = 53_004;
}

/// Default interval of every streamed message; `None` = off until requested.
pub const DEFAULTS: &[(u32, Option<Duration>)] = &[
    (id::HEARTBEAT, Some(Duration::from_secs(1))),
    (id::SYS_STATUS, Some(Duration::from_secs(1))),
    (id::ATTITUDE, Some(Duration::from_millis(100))),
    (id::LOCAL_POSITION_NED, Some(Duration::from_millis(100))),
    (id::GLOBAL_POSITION_INT, Some(Duration::from_millis(100))),
    (id::MISSION_CURRENT, Some(Duration::from_secs(1))),
    (id::GPS_GLOBAL_ORIGIN, Some(Duration::from_secs(10))),
    (id::VFR_HUD, Some(Duration::from_millis(250))),
    (id::DISTANCE_SENSOR, Some(Duration::from_millis(100))),
    (id::BATTERY_STATUS, Some(Duration::from_secs(1))),
    (id::HOME_POSITION, Some(Duration::from_secs(1))),
    (id::EXTENDED_SYS_STATE, Some(Duration::from_secs(1))),
    (id::OBSTACLE_DISTANCE, Some(Duration::from_millis(200))),
    (id::CURRENT_MODE, Some(Duration::from_secs(2))),
    (id::MAP_INFO, Some(Duration::from_secs(5))),
    (id::MAP_PATH, Some(Duration::from_millis(500))),
    (id::NAMED_VALUE_FLOAT, Some(Duration::from_secs(1))),
    (id::NAMED_VALUE_INT, Some(Duration::from_secs(1))),
];

/// Why an interval request was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum IntervalError {
    /// The message is not one we stream.
    #[error("message {0} is not streamed")]
    NotStreamed(u32),
    /// Interval below 1 ms or NaN.
    #[error("interval {0} us is not valid")]
    BadInterval(i64),
}

#[derive(Debug, Clone, Copy)]
struct Stream {
    interval: Option<Duration>,
    default: Option<Duration>,
    next: Duration,
}

/// The stream scheduler.
#[derive(Debug, Clone)]
pub struct Streams {
    streams: BTreeMap<u32, Stream>,
}

impl Default for Streams {
    fn default() -> Self {
        Self::new()
    }
}

impl Streams {
    /// All streams at their defaults, first due at time zero.
    #[must_use]
    pub fn new() -> Self {
        let streams = DEFAULTS
            .iter()
            .map(|&(id, d)| {
                (
                    id,
                    Stream {
                        interval: d,
                        default: d,
                        next: Duration::ZERO,
                    },
                )
            })
            .collect();
        Self { streams }
    }

    /// SET_MESSAGE_INTERVAL: `interval_us` -1 = off, 0 = default, > 0 = that interval.
    ///
    /// # Errors
    /// [`IntervalError`] for a message we do not stream or an interval below 1 ms.
    pub fn set_interval(
        &mut self,
        msg_id: u32,
        interval_us: f32,
        now: Duration,
    ) -> Result<(), IntervalError> {
        let s = self
            .streams
            .get_mut(&msg_id)
            .ok_or(IntervalError::NotStreamed(msg_id))?;
        if interval_us == -1.0 {
            s.interval = None;
        } else if interval_us == 0.0 {
            s.interval = s.default;
        } else if interval_us.is_finite() && interval_us >= 1000.0 {
            s.interval = Some(Duration::from_micros(interval_us as u64));
        } else {
            return Err(IntervalError::BadInterval(interval_us as i64));
        }
        s.next = now;
        Ok(())
    }

    /// GET_MESSAGE_INTERVAL: interval [µs], -1 if off, 0 if not streamed at all.
    #[must_use]
    pub fn interval_us(&self, msg_id: u32) -> i32 {
        match self.streams.get(&msg_id) {
            None => 0,
            Some(Stream { interval: None, .. }) => -1,
            Some(Stream {
                interval: Some(d), ..
            }) => i32::try_from(d.as_micros()).unwrap_or(i32::MAX),
        }
    }

    /// The streams due at `now` (each advanced to its next slot).
    pub fn due(&mut self, now: Duration) -> Vec<u32> {
        let mut out = Vec::new();
        for (&id, s) in &mut self.streams {
            if let Some(iv) = s.interval {
                if now >= s.next {
                    out.push(id);
                    s.next += iv;
                    // Catch up without bursts after a stall.
                    if s.next <= now {
                        s.next = now + iv;
                    }
                }
            }
        }
        out
    }

    /// Sends `msg_id` again at the next poll (e.g. CURRENT_MODE on change).
    pub fn trigger(&mut self, msg_id: u32, now: Duration) {
        if let Some(s) = self.streams.get_mut(&msg_id) {
            s.next = now;
        }
    }

    /// The earliest next deadline.
    #[must_use]
    pub fn poll_at(&self) -> Option<Duration> {
        self.streams
            .values()
            .filter(|s| s.interval.is_some())
            .map(|s| s.next)
            .min()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(s: &mut Streams, msg: u32, until: Duration, step: Duration) -> usize {
        let mut t = Duration::ZERO;
        let mut n = 0;
        while t < until {
            n += s.due(t).iter().filter(|&&m| m == msg).count();
            t += step;
        }
        n
    }

    #[test]
    fn default_rates() {
        let mut s = Streams::new();
        // 10 Hz for 1 s sampled every 10 ms: exactly 10.
        assert_eq!(
            count(
                &mut s,
                id::ATTITUDE,
                Duration::from_secs(1),
                Duration::from_millis(10)
            ),
            10
        );
    }

    #[test]
    fn set_get_interval() {
        let mut s = Streams::new();
        s.set_interval(id::ATTITUDE, 50_000.0, Duration::ZERO)
            .unwrap();
        assert_eq!(s.interval_us(id::ATTITUDE), 50_000);
        assert_eq!(
            count(
                &mut s,
                id::ATTITUDE,
                Duration::from_secs(1),
                Duration::from_millis(10)
            ),
            20
        );
        s.set_interval(id::ATTITUDE, -1.0, Duration::ZERO).unwrap();
        assert_eq!(s.interval_us(id::ATTITUDE), -1);
        s.set_interval(id::ATTITUDE, 0.0, Duration::ZERO).unwrap();
        assert_eq!(s.interval_us(id::ATTITUDE), 100_000);
        assert_eq!(
            s.set_interval(9999, 1e5, Duration::ZERO),
            Err(IntervalError::NotStreamed(9999))
        );
        assert!(s.set_interval(id::ATTITUDE, 10.0, Duration::ZERO).is_err());
        assert_eq!(s.interval_us(9999), 0);
    }
}
