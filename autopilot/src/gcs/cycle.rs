//! Control-cycle timing as a pure tracker: the shell passes when each 50 Hz cycle was scheduled,
//! when it started and when it finished (durations since its own epoch, no clock read here);
//! [`CycleTiming`] keeps the start jitter in a fixed-bin [`Histogram`] (p50 / p99 / max since
//! start) and the last [`WINDOW`] cycles (p50 / p99 / max of a bounded ring), counts cycles,
//! overruns and skipped ticks, and a load average. [`CycleReport`] is what the link reports
//! (see [`super::health`] for the messages).

use std::collections::VecDeque;
use std::time::Duration;

/// Cycles in the recent window (10 s at 50 Hz): a load test reads the jitter of the last
/// seconds without the start-up in it.
pub const WINDOW: usize = 500;

/// Width of one histogram bin [µs].
const BIN_US: u64 = 50;
/// Bins: 0 to 50 ms at 50 µs; later starts land in the overflow bin (the exact maximum is kept).
const BINS: usize = 1000;

/// A histogram of durations with [`BIN_US`]-wide bins and an overflow bin, exact maximum.
///
/// Quantiles are the upper edge of the bin that holds them, so they are never optimistic by
/// more than one bin (50 µs) and never report more than the exact maximum.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Histogram {
    bins: Vec<u32>,
    overflow: u64,
    count: u64,
    max_us: u64,
}

impl Default for Histogram {
    fn default() -> Self {
        Self {
            bins: vec![0; BINS],
            overflow: 0,
            count: 0,
            max_us: 0,
        }
    }
}

impl Histogram {
    /// Adds one sample.
    pub fn add(&mut self, d: Duration) {
        let us = u64::try_from(d.as_micros()).unwrap_or(u64::MAX);
        match self.bins.get_mut((us / BIN_US) as usize) {
            Some(b) => *b = b.saturating_add(1),
            None => self.overflow += 1,
        }
        self.count += 1;
        self.max_us = self.max_us.max(us);
    }

    /// Samples added.
    #[must_use]
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The largest sample (zero when empty).
    #[must_use]
    pub fn max(&self) -> Duration {
        Duration::from_micros(self.max_us)
    }

    /// The `q`-quantile (`q` in 0..=1, clamped; NaN counts as 1): the upper edge of the bin
    /// holding the ⌈q·n⌉-th smallest sample, at most the maximum. `None` when empty.
    #[must_use]
    pub fn quantile(&self, q: f64) -> Option<Duration> {
        if self.count == 0 {
            return None;
        }
        let q = if q.is_nan() { 1.0 } else { q.clamp(0.0, 1.0) };
        let rank = ((q * self.count as f64).ceil() as u64).clamp(1, self.count);
        let mut seen = 0u64;
        for (i, &n) in self.bins.iter().enumerate() {
            seen += u64::from(n);
            if seen >= rank {
                let edge = (i as u64 + 1) * BIN_US;
                return Some(Duration::from_micros(edge.min(self.max_us)));
            }
        }
        Some(self.max())
    }
}

/// What the link reports about the control cycle.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CycleReport {
    /// The cycle's period (20 ms; shorter under `--speedup`).
    pub period: Duration,
    /// Cycles run since start.
    pub cycles: u64,
    /// Cycles that finished after the next one was due (scheduled start + period).
    pub overruns: u64,
    /// Scheduled cycles that never ran because the loop was late (ticks skipped).
    pub skipped: u64,
    /// Start jitter (actual start − scheduled start) since start: median.
    pub jitter_p50: Duration,
    /// Start jitter: 99th percentile.
    pub jitter_p99: Duration,
    /// Start jitter: the largest.
    pub jitter_max: Duration,
    /// Start jitter over the last [`WINDOW`] cycles: median, 99th percentile (the 5th largest
    /// of 500) and the largest.
    pub recent: [Duration; 3],
    /// The longest cycle (start to finish).
    pub busy_max: Duration,
    /// Load: busy time over the period, averaged over about a second, in ‰ (MAVLink
    /// SYS_STATUS.load, d%; 1000 = the whole period).
    pub load_permille: u16,
}

/// Samples in the load average's time constant (50 cycles = 1 s at 50 Hz).
const LOAD_CYCLES: f64 = 50.0;

/// The control-cycle tracker.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleTiming {
    period: Duration,
    jitter: Histogram,
    cycles: u64,
    overruns: u64,
    skipped: u64,
    last_scheduled: Option<Duration>,
    busy_max: Duration,
    load: f64,
    /// Start jitter of the last [`WINDOW`] cycles [µs], oldest first.
    window: VecDeque<u32>,
}

impl CycleTiming {
    /// A tracker for cycles every `period` (zero is taken as 1 µs).
    #[must_use]
    pub fn new(period: Duration) -> Self {
        Self {
            period: period.max(Duration::from_micros(1)),
            jitter: Histogram::default(),
            cycles: 0,
            overruns: 0,
            skipped: 0,
            last_scheduled: None,
            busy_max: Duration::ZERO,
            load: 0.0,
            window: VecDeque::with_capacity(WINDOW),
        }
    }

    /// Records one cycle: when it was `scheduled`, when it `started` and `finished`. Returns
    /// true when it overran (finished after the next cycle was due).
    pub fn record(&mut self, scheduled: Duration, started: Duration, finished: Duration) -> bool {
        self.cycles += 1;
        let jitter = started.saturating_sub(scheduled);
        self.jitter.add(jitter);
        if self.window.len() == WINDOW {
            self.window.pop_front();
        }
        self.window
            .push_back(u32::try_from(jitter.as_micros()).unwrap_or(u32::MAX));
        if let Some(last) = self.last_scheduled {
            let periods = scheduled.saturating_sub(last).as_secs_f64() / self.period.as_secs_f64();
            self.skipped += (periods.round() as u64).saturating_sub(1);
        }
        self.last_scheduled = Some(scheduled);
        let busy = finished.saturating_sub(started);
        self.busy_max = self.busy_max.max(busy);
        let fraction = busy.as_secs_f64() / self.period.as_secs_f64();
        self.load += (fraction - self.load) / LOAD_CYCLES.min(self.cycles as f64);
        let late = finished > scheduled + self.period;
        if late {
            self.overruns += 1;
        }
        late
    }

    /// Cycles recorded.
    #[must_use]
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    /// The period.
    #[must_use]
    pub fn period(&self) -> Duration {
        self.period
    }

    /// What the link reports (sorts a copy of the window, 500 values).
    #[must_use]
    pub fn report(&self) -> CycleReport {
        let q = |q| self.jitter.quantile(q).unwrap_or_default();
        let mut w: Vec<u32> = self.window.iter().copied().collect();
        w.sort_unstable();
        let rank = |q: f64| {
            let k = ((q * w.len() as f64).ceil() as usize).clamp(1, w.len().max(1));
            Duration::from_micros(w.get(k - 1).copied().map_or(0, u64::from))
        };
        CycleReport {
            period: self.period,
            cycles: self.cycles,
            overruns: self.overruns,
            skipped: self.skipped,
            jitter_p50: q(0.5),
            jitter_p99: q(0.99),
            jitter_max: self.jitter.max(),
            recent: [rank(0.5), rank(0.99), rank(1.0)],
            busy_max: self.busy_max,
            load_permille: (self.load * 1000.0).round().clamp(0.0, 65_535.0) as u16,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn us(n: u64) -> Duration {
        Duration::from_micros(n)
    }

    #[test]
    fn quantiles_within_one_bin() {
        let mut h = Histogram::default();
        assert_eq!(h.quantile(0.5), None);
        // 1..=1000 µs: p50 = 500 µs, p99 = 990 µs, each within one 50 µs bin above.
        for i in 1..=1000 {
            h.add(us(i));
        }
        let p50 = h.quantile(0.5).unwrap().as_micros() as i64;
        let p99 = h.quantile(0.99).unwrap().as_micros() as i64;
        assert!((500..=550).contains(&p50), "p50 {p50} µs (500 µs, +50 µs)");
        assert!(
            (990..=1000).contains(&p99),
            "p99 {p99} µs (990 µs, at most the max)"
        );
        assert_eq!(h.quantile(1.0), Some(us(1000)));
        assert_eq!(h.quantile(f64::NAN), Some(us(1000)));
        assert!(h.quantile(0.0).unwrap() <= us(50));
        assert_eq!(h.count(), 1000);
    }

    #[test]
    fn overflow_reports_the_exact_maximum() {
        let mut h = Histogram::default();
        for _ in 0..98 {
            h.add(us(100));
        }
        h.add(Duration::from_secs(2));
        h.add(Duration::from_secs(3));
        assert_eq!(h.max(), Duration::from_secs(3));
        // rank 99 of 100 lies in the overflow bin: the maximum.
        assert_eq!(h.quantile(0.99), Some(Duration::from_secs(3)));
        assert_eq!(h.quantile(0.5), Some(us(150)));
    }

    #[test]
    fn on_time_cycles_have_no_overruns_or_skips() {
        let p = Duration::from_millis(20);
        let mut t = CycleTiming::new(p);
        for k in 0..100u32 {
            let s = p * k;
            assert!(!t.record(s, s + us(300), s + us(2300)));
        }
        let r = t.report();
        assert_eq!((r.cycles, r.overruns, r.skipped), (100, 0, 0));
        assert!(r.jitter_p99 <= us(350) && r.jitter_p99 >= us(300));
        assert_eq!(r.jitter_max, us(300));
        assert_eq!(r.recent, [us(300); 3]);
        assert_eq!(r.busy_max, Duration::from_millis(2));
        // 2 ms of 20 ms = 100 ‰.
        assert_eq!(r.load_permille, 100);
    }

    #[test]
    fn a_late_cycle_overruns_and_skips_ticks() {
        let p = Duration::from_millis(20);
        let mut t = CycleTiming::new(p);
        t.record(Duration::ZERO, us(100), us(200));
        // Cycle 1 starts 5 ms late and runs 45 ms: it overruns, and the ticks at 40 and 60 ms
        // are skipped (the next one run is scheduled at 80 ms).
        assert!(t.record(p, p + us(5000), p + us(50_000)));
        t.record(p * 4, p * 4 + us(100), p * 4 + us(200));
        let r = t.report();
        assert_eq!((r.cycles, r.overruns, r.skipped), (3, 1, 2));
        assert_eq!(r.jitter_max, us(5000));
        assert_eq!(r.busy_max, us(45_000));
        // The one late cycle is the p99 of three.
        assert_eq!(r.jitter_p99, us(5000));
        assert!(r.jitter_p50 <= us(150));
    }

    #[test]
    fn the_window_forgets_the_start_up() {
        let p = Duration::from_millis(20);
        let mut t = CycleTiming::new(p);
        assert_eq!(t.report().recent, [Duration::ZERO; 3]);
        // 10 late cycles at start-up, then 1000 on time with jitter 1..=1000 µs... of which the
        // window holds the last 500 (501..=1000 µs).
        for k in 0..1010u32 {
            let s = p * k;
            let j = if k < 10 {
                us(9000)
            } else {
                us(u64::from(k) - 9)
            };
            t.record(s, s + j, s + j + us(10));
        }
        let r = t.report();
        assert_eq!(r.jitter_max, us(9000));
        assert!(r.jitter_p99 >= us(990), "since start: {:?}", r.jitter_p99);
        // p50 of 501..=1000 is the 250th: 750 µs; p99 the 495th: 995 µs; max 1000 µs.
        assert_eq!(r.recent, [us(750), us(995), us(1000)]);
    }

    #[test]
    fn a_start_before_the_schedule_is_zero_jitter() {
        let mut t = CycleTiming::new(Duration::ZERO);
        t.record(us(1000), us(900), us(950));
        assert_eq!(t.report().jitter_max, Duration::ZERO);
        assert_eq!(t.period(), us(1));
    }
}
