//! Motor speed from a tachometer pulse counter.
//!
//! embedded-hal has no counter trait, so [`PulseCounter`] is ours: a free-running count of
//! tachometer edges (a timer in counter mode, or an interrupt incrementing a variable).

/// A free-running, wrapping pulse count.
pub trait PulseCounter {
    /// Pulses counted since power-up (wraps at `u32::MAX`).
    fn count(&mut self) -> u32;
}

/// RPM from successive counts over a measuring window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RpmMeter {
    pulses_per_rev: u32,
    window_us: u64,
    last: Option<(u32, u64)>,
    rpm: f32,
}

impl RpmMeter {
    /// A meter for a sensor giving `pulses_per_rev` pulses per revolution, updating every
    /// `window_us`.
    #[must_use]
    pub fn new(pulses_per_rev: u32, window_us: u64) -> Self {
        Self {
            pulses_per_rev: pulses_per_rev.max(1),
            window_us: window_us.max(1),
            last: None,
            rpm: 0.0,
        }
    }

    /// Feeds the count read at `now_us`; returns true when a new value was computed.
    pub fn update(&mut self, count: u32, now_us: u64) -> bool {
        match self.last {
            None => {
                self.last = Some((count, now_us));
                false
            }
            Some((c0, t0)) if now_us.saturating_sub(t0) >= self.window_us => {
                let pulses = count.wrapping_sub(c0) as f32;
                let dt_s = (now_us - t0) as f32 * 1e-6;
                self.rpm = pulses / self.pulses_per_rev as f32 / dt_s * 60.0;
                self.last = Some((count, now_us));
                true
            }
            Some(_) => false,
        }
    }

    /// The latest speed [rev/min] (unsigned: a tachometer does not see the direction).
    #[must_use]
    pub fn rpm(&self) -> f32 {
        self.rpm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpm_over_a_window_with_wrap() {
        let mut m = RpmMeter::new(2, 100_000);
        assert!(!m.update(u32::MAX - 9, 0));
        assert!(!m.update(5, 50_000));
        // 20 pulses (across the wrap) in 0.1 s at 2 pulses/rev = 100 rev/s = 6000 rpm (±0.1).
        assert!(m.update(10, 100_000));
        assert!((m.rpm() - 6000.0).abs() < 0.1, "{}", m.rpm());
    }
}
