//! HC-SR04 ultrasonic ranging: a polled state machine firing the sensors one after another.
//!
//! Per sensor: trigger high for 10 µs, wait for the echo pin to rise, measure how long it stays
//! high; the distance is d = t·v_s/2 (thesis eq. 1.1) with the speed of sound compensated for
//! the air temperature. An echo that does not end within 12 ms is "no echo" (thesis sec. 6.3:
//! 12 ms ≈ 2 m), and readings below the lower truncation (15 cm, sec. 6.3: the sensors report
//! noise around 10 cm) are discarded. Only one sensor pings at a time, with a settling gap
//! between pings, so one sensor does not hear another's burst (cross-talk).
//!
//! The machine is polled: [`Ranger::poll`] must be called at least at [`Ranger::poll_at`] and
//! whenever the board may have seen an echo edge; the echo width resolution is the polling
//! interval (a board using pin-change interrupts polls on every edge).

pub use embedded_hal::digital::{InputPin, OutputPin};

/// Ranging parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangingParams {
    /// Trigger pulse width [µs] (datasheet: 10).
    pub trigger_us: u64,
    /// Longest echo accepted [µs] (thesis: 12 ms).
    pub echo_timeout_us: u64,
    /// Longest wait for the echo to rise after the trigger [µs].
    pub rise_timeout_us: u64,
    /// Quiet time after a ping before the next sensor fires [µs].
    pub settle_us: u64,
    /// Readings shorter than this are discarded [m] (thesis sec. 6.3: 0.15).
    pub min_range_m: f32,
    /// Air temperature for the speed of sound [°C].
    pub air_temperature_c: f32,
}

impl Default for RangingParams {
    fn default() -> Self {
        Self {
            trigger_us: 10,
            echo_timeout_us: 12_000,
            rise_timeout_us: 12_000,
            settle_us: 10_000,
            min_range_m: 0.15,
            air_temperature_c: 20.0,
        }
    }
}

impl RangingParams {
    /// Speed of sound in air [m/s] at the configured temperature: 331.3 + 0.606·T, the linear
    /// form of 331.3·√(1 + T/273.15) (within 0.1 % over 0-40 °C; needs no `libm`).
    #[must_use]
    pub fn speed_of_sound_m_s(&self) -> f32 {
        331.3 + 0.606 * self.air_temperature_c
    }

    /// Distance [m] for an echo lasting `echo_us` (eq. 1.1).
    #[must_use]
    pub fn distance_m(&self, echo_us: u64) -> f32 {
        echo_us as f32 * 1e-6 * self.speed_of_sound_m_s() / 2.0
    }

    /// Longest distance a reading can have [m] (the echo timeout).
    #[must_use]
    pub fn max_range_m(&self) -> f32 {
        self.distance_m(self.echo_timeout_us)
    }
}

/// The result of one ping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// An echo: the distance [m].
    Distance(f32),
    /// An echo shorter than the lower truncation [m]: discarded as noise.
    TooClose(f32),
    /// No echo within the timeout: nothing in range.
    NoEcho,
    /// The echo pin was already high when the sensor was triggered (still busy from the last
    /// ping, or wiring): no measurement.
    Busy,
}

/// One ping's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// Index of the sensor (0..N).
    pub sensor: usize,
    /// What it measured.
    pub outcome: Outcome,
    /// When the measurement ended [µs].
    pub at_us: u64,
}

/// A pin failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PinError<T, E> {
    /// The trigger pin's error.
    Trigger(T),
    /// The echo pin's error.
    Echo(E),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Waiting until `ready_at` to trigger.
    Idle { ready_at: u64 },
    /// Trigger high until `until`.
    Trigger { until: u64 },
    /// Waiting for the echo to rise.
    WaitRise { deadline: u64 },
    /// Echo high since `rise`.
    WaitFall { rise: u64, deadline: u64 },
}

/// The ranging state machine for `N` sensors.
#[derive(Debug)]
pub struct Ranger<T, E, const N: usize> {
    triggers: [T; N],
    echoes: [E; N],
    params: RangingParams,
    current: usize,
    phase: Phase,
}

impl<T: OutputPin, E: InputPin, const N: usize> Ranger<T, E, N> {
    /// Sensors `i` with trigger pin `triggers[i]` and echo pin `echoes[i]`; the first ping
    /// starts at `now_us`.
    pub fn new(triggers: [T; N], echoes: [E; N], params: RangingParams, now_us: u64) -> Self {
        Self {
            triggers,
            echoes,
            params,
            current: 0,
            phase: Phase::Idle { ready_at: now_us },
        }
    }

    /// Parameters.
    #[must_use]
    pub fn params(&self) -> &RangingParams {
        &self.params
    }

    /// Replaces the parameters (takes effect at the next ping).
    pub fn set_params(&mut self, params: RangingParams) {
        self.params = params;
    }

    /// The latest time by which [`Self::poll`] must be called again [µs].
    #[must_use]
    pub fn poll_at(&self) -> u64 {
        match self.phase {
            Phase::Idle { ready_at } => ready_at,
            Phase::Trigger { until } => until,
            Phase::WaitRise { deadline } | Phase::WaitFall { deadline, .. } => deadline,
        }
    }

    /// The sensor being pinged and whether its trigger pulse has ended and the echo is awaited
    /// (the simulator starts its echo there).
    #[must_use]
    pub fn listening(&self) -> Option<usize> {
        matches!(self.phase, Phase::WaitRise { .. } | Phase::WaitFall { .. })
            .then_some(self.current)
    }

    /// Advances the machine to `now_us`; returns a reading when a ping finished.
    ///
    /// # Errors
    /// A pin error; the machine moves on to the next sensor so one broken sensor does not
    /// stop the others.
    pub fn poll(&mut self, now_us: u64) -> Result<Option<Reading>, PinError<T::Error, E::Error>> {
        if N == 0 {
            return Ok(None);
        }
        let i = self.current;
        let p = self.params;
        match self.phase {
            Phase::Idle { ready_at } if now_us >= ready_at => {
                let busy = self.echo_high(i, now_us)?;
                if busy {
                    return Ok(Some(self.finish(Outcome::Busy, now_us)));
                }
                self.trigger(i, true, now_us)?;
                self.phase = Phase::Trigger {
                    until: now_us + p.trigger_us,
                };
            }
            Phase::Trigger { until } if now_us >= until => {
                self.trigger(i, false, now_us)?;
                self.phase = Phase::WaitRise {
                    deadline: now_us + p.rise_timeout_us,
                };
            }
            Phase::WaitRise { deadline } => {
                if self.echo_high(i, now_us)? {
                    self.phase = Phase::WaitFall {
                        rise: now_us,
                        deadline: now_us + p.echo_timeout_us,
                    };
                } else if now_us >= deadline {
                    return Ok(Some(self.finish(Outcome::NoEcho, now_us)));
                }
            }
            Phase::WaitFall { rise, deadline } => {
                if !self.echo_high(i, now_us)? {
                    let d = p.distance_m(now_us - rise);
                    let outcome = if d < p.min_range_m {
                        Outcome::TooClose(d)
                    } else {
                        Outcome::Distance(d)
                    };
                    return Ok(Some(self.finish(outcome, now_us)));
                } else if now_us >= deadline {
                    return Ok(Some(self.finish(Outcome::NoEcho, now_us)));
                }
            }
            Phase::Idle { .. } | Phase::Trigger { .. } => {}
        }
        Ok(None)
    }

    fn echo_high(&mut self, i: usize, now_us: u64) -> Result<bool, PinError<T::Error, E::Error>> {
        let pin = self.echoes.get_mut(i);
        match pin.map(InputPin::is_high) {
            Some(Ok(level)) => Ok(level),
            Some(Err(e)) => {
                self.skip(now_us);
                Err(PinError::Echo(e))
            }
            None => Ok(false),
        }
    }

    fn trigger(
        &mut self,
        i: usize,
        high: bool,
        now_us: u64,
    ) -> Result<(), PinError<T::Error, E::Error>> {
        let r = match self.triggers.get_mut(i) {
            Some(pin) if high => pin.set_high(),
            Some(pin) => pin.set_low(),
            None => Ok(()),
        };
        r.map_err(|e| {
            self.skip(now_us);
            PinError::Trigger(e)
        })
    }

    fn skip(&mut self, now_us: u64) {
        // Best effort: leave the failed trigger low, then go to the next sensor.
        if let Some(pin) = self.triggers.get_mut(self.current) {
            let _ignored_second_failure = pin.set_low();
        }
        self.advance(now_us);
    }

    fn advance(&mut self, now_us: u64) {
        self.current = (self.current + 1) % N;
        self.phase = Phase::Idle {
            ready_at: now_us + self.params.settle_us,
        };
    }

    fn finish(&mut self, outcome: Outcome, now_us: u64) -> Reading {
        let r = Reading {
            sensor: self.current,
            outcome,
            at_us: now_us,
        };
        self.advance(now_us);
        r
    }

    /// The pins (the simulator reads the trigger levels).
    #[must_use]
    pub fn pins(&self) -> (&[T; N], &[E; N]) {
        (&self.triggers, &self.echoes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::cell::Cell;
    use core::convert::Infallible;
    use std::rc::Rc;

    /// Mock time shared by the pins.
    type Clock = Rc<Cell<u64>>;
    /// Trigger edges (level, time) of one sensor.
    type Edges = Rc<std::cell::RefCell<Vec<(bool, u64)>>>;
    /// Echo-high window of one sensor.
    type Window = Rc<Cell<Option<(u64, u64)>>>;

    /// A trigger pin recording when it went high and low.
    struct Trig {
        clock: Clock,
        edges: Edges,
    }
    impl embedded_hal::digital::ErrorType for Trig {
        type Error = Infallible;
    }
    impl OutputPin for Trig {
        fn set_low(&mut self) -> Result<(), Infallible> {
            self.edges.borrow_mut().push((false, self.clock.get()));
            Ok(())
        }
        fn set_high(&mut self) -> Result<(), Infallible> {
            self.edges.borrow_mut().push((true, self.clock.get()));
            Ok(())
        }
    }

    /// An echo pin high during `[rise, fall)` of mock time.
    struct Echo {
        clock: Clock,
        window: Window,
    }
    impl embedded_hal::digital::ErrorType for Echo {
        type Error = Infallible;
    }
    impl InputPin for Echo {
        fn is_high(&mut self) -> Result<bool, Infallible> {
            let t = self.clock.get();
            Ok(self.window.get().is_some_and(|(r, f)| t >= r && t < f))
        }
        fn is_low(&mut self) -> Result<bool, Infallible> {
            self.is_high().map(|h| !h)
        }
    }

    struct Rig {
        clock: Clock,
        edges: Vec<Edges>,
        windows: Vec<Window>,
        ranger: Ranger<Trig, Echo, 4>,
    }

    fn rig(params: RangingParams) -> Rig {
        let clock: Clock = Rc::new(Cell::new(0));
        let edges: Vec<_> = (0..4)
            .map(|_| Rc::new(std::cell::RefCell::new(Vec::new())))
            .collect();
        let windows: Vec<_> = (0..4).map(|_| Rc::new(Cell::new(None))).collect();
        let triggers = core::array::from_fn(|i| Trig {
            clock: clock.clone(),
            edges: edges[i].clone(),
        });
        let echoes = core::array::from_fn(|i| Echo {
            clock: clock.clone(),
            window: windows[i].clone(),
        });
        let ranger = Ranger::new(triggers, echoes, params, 0);
        Rig {
            clock,
            edges,
            windows,
            ranger,
        }
    }

    impl Rig {
        /// Polls every `step_us` until a reading arrives; the echo of the pinged sensor starts
        /// `delay_us` after the trigger falls and lasts `width_us` (None: no echo).
        fn ping(&mut self, step_us: u64, delay_us: u64, width_us: Option<u64>) -> Reading {
            for _ in 0..1_000_000 {
                let now = self.clock.get();
                if let Some(r) = self.ranger.poll(now).unwrap() {
                    return r;
                }
                if let Some(i) = self.ranger.listening() {
                    if self.windows[i].get().is_none() {
                        let rise = now + delay_us;
                        let fall = width_us.map_or(u64::MAX, |w| rise + w);
                        self.windows[i].set(Some((rise, fall)));
                    }
                }
                self.clock.set(now + step_us);
            }
            panic!("no reading");
        }

        fn clear(&mut self) {
            for w in &self.windows {
                w.set(None);
            }
        }
    }

    #[test]
    fn distance_is_exact_for_synthetic_echo_times() {
        let params = RangingParams {
            air_temperature_c: 20.0,
            ..RangingParams::default()
        };
        let v = 331.3 + 0.606 * 20.0; // 343.42 m/s
        let mut r = rig(params);
        for (k, width_us) in [1_000u64, 2_000, 5_831, 11_999].into_iter().enumerate() {
            r.clear();
            let reading = r.ping(1, 300, Some(width_us));
            assert_eq!(reading.sensor, k % 4);
            let want = width_us as f32 * 1e-6 * v / 2.0;
            match reading.outcome {
                // 1 µs polling = exact edge times; f32 rounding only (1e-6 m).
                Outcome::Distance(d) => assert!((d - want).abs() < 1e-6, "{d} vs {want}"),
                o => panic!("{o:?}"),
            }
        }
    }

    #[test]
    fn speed_of_sound_follows_temperature() {
        let cold = RangingParams {
            air_temperature_c: 0.0,
            ..RangingParams::default()
        };
        let warm = RangingParams {
            air_temperature_c: 30.0,
            ..RangingParams::default()
        };
        // 331.3 m/s at 0 °C, 349.48 m/s at 30 °C (±0.01 m/s).
        assert!((cold.speed_of_sound_m_s() - 331.3).abs() < 0.01);
        assert!((warm.speed_of_sound_m_s() - 349.48).abs() < 0.01);
        // 5.831 ms of echo: 0.9659 m cold, 1.0189 m warm (±0.1 mm).
        assert!((cold.distance_m(5_831) - 0.96591).abs() < 1e-4);
        assert!((warm.distance_m(5_831) - 1.01891).abs() < 1e-4);
    }

    #[test]
    fn coarse_polling_costs_at_most_one_step() {
        let mut r = rig(RangingParams::default());
        let reading = r.ping(50, 300, Some(5_000));
        let Outcome::Distance(d) = reading.outcome else {
            panic!("{:?}", reading.outcome)
        };
        // 50 µs polling: width error ≤ 50 µs → ≤ 8.6 mm at 343 m/s.
        assert!((d - 0.85855).abs() <= 0.0087, "{d}");
    }

    #[test]
    fn timeouts_give_no_echo() {
        let mut r = rig(RangingParams::default());
        // Echo never ends (HC-SR04 holds it ~38 ms without a target): timeout at 12 ms.
        let reading = r.ping(1, 300, None);
        assert_eq!(reading.outcome, Outcome::NoEcho);
        // Trigger fell at 10 µs, echo rose at 310 µs, timed out 12 ms later.
        assert_eq!(reading.at_us, 310 + 12_000);
        // Echo never rises: timeout 12 ms after the trigger.
        r.clear();
        let start = r.clock.get();
        let reading = r.ping(1, u64::MAX / 4, Some(10));
        assert_eq!(reading.outcome, Outcome::NoEcho);
        assert_eq!(reading.sensor, 1);
        assert_eq!(reading.at_us, start + 10_000 + 10 + 12_000); // settle + trigger + timeout
                                                                 // An echo just inside the timeout is still a distance.
        r.clear();
        assert!(matches!(
            r.ping(1, 300, Some(11_999)).outcome,
            Outcome::Distance(_)
        ));
    }

    #[test]
    fn readings_below_15_cm_are_truncated() {
        let mut r = rig(RangingParams::default());
        // 0.10 m ≈ 582 µs: discarded (thesis sec. 6.3 noise around 10 cm).
        let reading = r.ping(1, 300, Some(582));
        assert!(matches!(reading.outcome, Outcome::TooClose(d) if (d - 0.0999).abs() < 1e-3));
        // 0.15 m needs 873.6 µs; 874 µs is kept, 873 µs is not.
        r.clear();
        assert!(matches!(
            r.ping(1, 300, Some(874)).outcome,
            Outcome::Distance(_)
        ));
        r.clear();
        assert!(matches!(
            r.ping(1, 300, Some(873)).outcome,
            Outcome::TooClose(_)
        ));
        // The truncation is a parameter.
        let mut r = rig(RangingParams {
            min_range_m: 0.05,
            ..RangingParams::default()
        });
        assert!(matches!(
            r.ping(1, 300, Some(582)).outcome,
            Outcome::Distance(_)
        ));
    }

    #[test]
    fn sensors_fire_one_after_another_with_a_10_us_trigger() {
        let mut r = rig(RangingParams::default());
        for _ in 0..8 {
            r.clear();
            r.ping(1, 300, Some(2_000));
        }
        // Collect every trigger pulse of every sensor: each 10 µs long, never overlapping with
        // another sensor's ping (trigger high → reading done), in order 0, 1, 2, 3, 0, …
        let mut pulses = Vec::new();
        for (i, e) in r.edges.iter().enumerate() {
            let e = e.borrow();
            assert_eq!(e.len() % 2, 0);
            for pair in e.chunks(2) {
                assert!(pair[0].0 && !pair[1].0);
                assert_eq!(pair[1].1 - pair[0].1, 10, "trigger width [µs]");
                pulses.push((pair[0].1, i));
            }
        }
        pulses.sort_unstable();
        let order: Vec<_> = pulses.iter().map(|p| p.1).collect();
        assert_eq!(order, vec![0, 1, 2, 3, 0, 1, 2, 3]);
        // Ping k ends at trigger + 10 + 300 + 2000; next trigger ≥ settle (10 ms) later.
        for w in pulses.windows(2) {
            assert!(w[1].0 - w[0].0 >= 10 + 300 + 2_000 + 10_000);
        }
    }

    #[test]
    fn busy_echo_is_not_measured() {
        let mut r = rig(RangingParams::default());
        r.windows[0].set(Some((0, 100_000)));
        let reading = r.ranger.poll(0).unwrap().unwrap();
        assert_eq!(reading.outcome, Outcome::Busy);
        assert!(
            r.edges[0].borrow().is_empty(),
            "a busy sensor must not be triggered"
        );
    }
}
