//! Pulse-width outputs: ESC thrust curves, servo angle ranges and the PWM channel driving them.
//!
//! Both ESCs and servos take a 1000-2000 µs pulse in a 20 ms frame (50 Hz, thesis sec. 2.1.4.2).
//! embedded-hal 1.0 has [`SetDutyCycle`] but no "pulse width" notion, so [`PulseChannel`]
//! converts a width into a duty cycle for the channel's frame period.

use embedded_hal::pwm::SetDutyCycle;

/// Number of knots in a curve shape.
pub const SHAPE_KNOTS: usize = 5;

/// Why a set of pulse parameters was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ParamError {
    /// A pulse bound lies outside [min_us, max_us] or the bounds are in the wrong order.
    PulseOutOfLimits,
    /// The curve shape does not start at 0, end at 1, or decreases somewhere.
    ShapeNotMonotonic,
    /// Deadband outside [0, 1) or not finite.
    BadDeadband,
    /// Angle limits not finite or not increasing.
    BadAngleRange,
}

/// One direction of an ESC curve: from the first pulse that spins the motor (`start_us`, at
/// the edge of the deadband) to full thrust (`end_us`), through a monotonic shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Branch {
    /// Pulse just outside the deadband [µs].
    pub start_us: u16,
    /// Pulse at full normalised thrust [µs].
    pub end_us: u16,
    /// Fraction of the way from `start_us` to `end_us` at equally spaced normalised thrust
    /// knots 0, 1/4, …, 1; non-decreasing from 0 to 1. Thrust grows roughly with RPM², and RPM
    /// with the pulse offset, so the default is √-shaped.
    pub shape: [f32; SHAPE_KNOTS],
}

impl Branch {
    /// The default √-like shape (thrust ∝ RPM²).
    pub const SQRT_SHAPE: [f32; SHAPE_KNOTS] =
        [0.0, 0.5, core::f32::consts::FRAC_1_SQRT_2, 0.866_025_4, 1.0];

    fn validate(&self, min_us: u16, max_us: u16) -> Result<(), ParamError> {
        for p in [self.start_us, self.end_us] {
            if p < min_us || p > max_us {
                return Err(ParamError::PulseOutOfLimits);
            }
        }
        let s = &self.shape;
        let ok_ends = s[0] == 0.0 && s[SHAPE_KNOTS - 1] == 1.0;
        let ok_mono = s.windows(2).all(|w| w[0].is_finite() && w[1] >= w[0]);
        if ok_ends && ok_mono {
            Ok(())
        } else {
            Err(ParamError::ShapeNotMonotonic)
        }
    }

    /// Pulse for `s` ∈ [0, 1] along this branch.
    fn pulse(&self, s: f32) -> f32 {
        let frac = interp(&self.shape, s);
        f32::from(self.start_us) + (f32::from(self.end_us) - f32::from(self.start_us)) * frac
    }

    /// Inverse of [`Self::pulse`]: `s` ∈ [0, 1] for a pulse between start and end.
    fn position(&self, pulse_us: f32) -> f32 {
        let span = f32::from(self.end_us) - f32::from(self.start_us);
        if span == 0.0 {
            return 1.0;
        }
        let frac = ((pulse_us - f32::from(self.start_us)) / span).clamp(0.0, 1.0);
        inverse_interp(&self.shape, frac)
    }
}

/// Piecewise-linear interpolation of equally spaced knots at `s` ∈ [0, 1].
fn interp(knots: &[f32; SHAPE_KNOTS], s: f32) -> f32 {
    let x = s.clamp(0.0, 1.0) * (SHAPE_KNOTS - 1) as f32;
    let mut i = x as usize; // floor, x ≥ 0
    if i >= SHAPE_KNOTS - 1 {
        i = SHAPE_KNOTS - 2;
    }
    let t = x - i as f32;
    knots[i] + (knots[i + 1] - knots[i]) * t
}

/// The smallest `s` with `interp(knots, s) == v` for a non-decreasing shape.
fn inverse_interp(knots: &[f32; SHAPE_KNOTS], v: f32) -> f32 {
    for i in 0..SHAPE_KNOTS - 1 {
        let (a, b) = (knots[i], knots[i + 1]);
        if v <= b {
            let t = if b > a {
                ((v - a) / (b - a)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            return (i as f32 + t) / (SHAPE_KNOTS - 1) as f32;
        }
    }
    1.0
}

/// ESC mapping from normalised thrust (−1 full reverse … +1 full forward) to a pulse width, with
/// separate forward and reverse curves, a deadband around neutral and hard limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EscCurve {
    /// Pulse meaning "stop" [µs].
    pub neutral_us: u16,
    /// Never output less than this [µs].
    pub min_us: u16,
    /// Never output more than this [µs].
    pub max_us: u16,
    /// |thrust| at or below this (normalised) gives neutral: the thesis found the lowest
    /// produced thrust too high for a clean stop (sec. 6.3), so small commands are not sent.
    pub deadband: f32,
    /// Forward branch (pulses above neutral).
    pub forward: Branch,
    /// Reverse branch (pulses below neutral, `end_us` < `start_us`).
    pub reverse: Branch,
}

impl Default for EscCurve {
    fn default() -> Self {
        Self {
            neutral_us: 1500,
            min_us: 1000,
            max_us: 2000,
            deadband: 0.02,
            forward: Branch {
                start_us: 1540,
                end_us: 2000,
                shape: Branch::SQRT_SHAPE,
            },
            reverse: Branch {
                start_us: 1460,
                end_us: 1000,
                shape: Branch::SQRT_SHAPE,
            },
        }
    }
}

impl EscCurve {
    /// Checks the curve is monotonic and inside its limits.
    ///
    /// # Errors
    /// The first [`ParamError`] found.
    pub fn validate(&self) -> Result<(), ParamError> {
        let n = self.neutral_us;
        if self.min_us > n || n > self.max_us {
            return Err(ParamError::PulseOutOfLimits);
        }
        if !(self.deadband.is_finite() && (0.0..1.0).contains(&self.deadband)) {
            return Err(ParamError::BadDeadband);
        }
        self.forward.validate(self.min_us, self.max_us)?;
        self.reverse.validate(self.min_us, self.max_us)?;
        if self.forward.start_us < n
            || self.forward.end_us < self.forward.start_us
            || self.reverse.start_us > n
            || self.reverse.end_us > self.reverse.start_us
        {
            return Err(ParamError::PulseOutOfLimits);
        }
        Ok(())
    }

    /// Pulse width [µs] for normalised thrust `u`; NaN gives neutral, |u| > 1 saturates.
    #[must_use]
    pub fn pulse_us(&self, u: f32) -> u16 {
        if u.is_nan() || (-self.deadband..=self.deadband).contains(&u) {
            return self.neutral_us;
        }
        let mag = if u > 0.0 { u } else { -u }.min(1.0);
        let s = (mag - self.deadband) / (1.0 - self.deadband);
        let branch = if u > 0.0 {
            &self.forward
        } else {
            &self.reverse
        };
        round_clamp(branch.pulse(s), self.min_us, self.max_us)
    }

    /// Normalised thrust the pulse `pulse_us` commands (the inverse of [`Self::pulse_us`] up to
    /// rounding; pulses inside the deadband gap give 0). Used by the simulator's HAL.
    #[must_use]
    pub fn thrust_of_pulse(&self, pulse_us: u16) -> f32 {
        let p = f32::from(pulse_us);
        let (branch, sign) = if pulse_us >= self.forward.start_us && pulse_us > self.neutral_us {
            (&self.forward, 1.0)
        } else if pulse_us <= self.reverse.start_us && pulse_us < self.neutral_us {
            (&self.reverse, -1.0)
        } else {
            return 0.0;
        };
        let s = branch.position(p);
        sign * (self.deadband + s * (1.0 - self.deadband))
    }
}

/// Servo mapping from an angle [rad] to a pulse width, linear inside the servo's mechanical range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoRange {
    /// Smallest reachable angle [rad].
    pub min_rad: f32,
    /// Largest reachable angle [rad].
    pub max_rad: f32,
    /// Pulse at `min_rad` [µs] (may exceed `max_us` for a reversed servo).
    pub min_us: u16,
    /// Pulse at `max_rad` [µs].
    pub max_us: u16,
}

impl Default for ServoRange {
    /// ±90° over 1000-2000 µs.
    fn default() -> Self {
        Self {
            min_rad: -core::f32::consts::FRAC_PI_2,
            max_rad: core::f32::consts::FRAC_PI_2,
            min_us: 1000,
            max_us: 2000,
        }
    }
}

impl ServoRange {
    /// Checks the range.
    ///
    /// # Errors
    /// [`ParamError::BadAngleRange`] unless `min_rad < max_rad`, both finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.min_rad.is_finite() && self.max_rad.is_finite() && self.min_rad < self.max_rad {
            Ok(())
        } else {
            Err(ParamError::BadAngleRange)
        }
    }

    /// Middle of the range [rad]: where a NaN angle sends the servo.
    #[must_use]
    pub fn centre_rad(&self) -> f32 {
        0.5 * (self.min_rad + self.max_rad)
    }

    /// Pulse [µs] for `angle_rad`, clamped to the range; NaN gives the centre.
    #[must_use]
    pub fn pulse_us(&self, angle_rad: f32) -> u16 {
        let a = if angle_rad.is_nan() {
            self.centre_rad()
        } else {
            angle_rad
        };
        let s = ((a - self.min_rad) / (self.max_rad - self.min_rad)).clamp(0.0, 1.0);
        let (lo, hi) = (self.min_us.min(self.max_us), self.min_us.max(self.max_us));
        let p = f32::from(self.min_us) + (f32::from(self.max_us) - f32::from(self.min_us)) * s;
        round_clamp(p, lo, hi)
    }

    /// Angle [rad] a pulse commands (inverse of [`Self::pulse_us`]); used by the simulator's HAL.
    #[must_use]
    pub fn angle_of_pulse(&self, pulse_us: u16) -> f32 {
        let span = f32::from(self.max_us) - f32::from(self.min_us);
        if span == 0.0 {
            return self.centre_rad();
        }
        let s = ((f32::from(pulse_us) - f32::from(self.min_us)) / span).clamp(0.0, 1.0);
        self.min_rad + (self.max_rad - self.min_rad) * s
    }
}

fn round_clamp(p: f32, lo: u16, hi: u16) -> u16 {
    // `as` saturates and maps NaN to 0; the clamp then restores the limits.
    ((p + 0.5) as u16).clamp(lo, hi)
}

/// A PWM channel driven by pulse width: wraps an embedded-hal [`SetDutyCycle`] whose counter
/// period is `period_us` (20 000 µs at 50 Hz).
#[derive(Debug)]
pub struct PulseChannel<P> {
    pwm: P,
    period_us: u32,
    last_us: Option<u16>,
}

impl<P: SetDutyCycle> PulseChannel<P> {
    /// Wraps `pwm`, whose frame lasts `period_us` (0 is treated as 20 ms).
    pub fn new(pwm: P, period_us: u32) -> Self {
        let period_us = if period_us == 0 { 20_000 } else { period_us };
        Self {
            pwm,
            period_us,
            last_us: None,
        }
    }

    /// Outputs a pulse of `width_us`.
    ///
    /// # Errors
    /// The HAL's error.
    pub fn set_pulse_us(&mut self, width_us: u16) -> Result<(), P::Error> {
        let max = u32::from(self.pwm.max_duty_cycle());
        let duty = (u32::from(width_us) * max + self.period_us / 2) / self.period_us;
        self.pwm
            .set_duty_cycle(u16::try_from(duty.min(max)).unwrap_or(u16::MAX))?;
        self.last_us = Some(width_us);
        Ok(())
    }

    /// The last pulse written [µs], if any.
    #[must_use]
    pub fn last_pulse_us(&self) -> Option<u16> {
        self.last_us
    }

    /// The wrapped channel (the simulator reads its duty back).
    #[must_use]
    pub fn inner(&self) -> &P {
        &self.pwm
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn any_input() -> impl Strategy<Value = f32> {
        prop_oneof![
            -2.0f32..2.0,
            Just(f32::NAN),
            Just(f32::INFINITY),
            Just(f32::NEG_INFINITY),
            Just(0.0),
            Just(-0.0),
            any::<f32>(),
        ]
    }

    #[test]
    fn default_curves_validate() {
        assert_eq!(EscCurve::default().validate(), Ok(()));
        assert_eq!(ServoRange::default().validate(), Ok(()));
        let mut bad = EscCurve::default();
        bad.forward.shape = [0.0, 0.6, 0.5, 0.9, 1.0];
        assert_eq!(bad.validate(), Err(ParamError::ShapeNotMonotonic));
        let mut bad = EscCurve::default();
        bad.reverse.end_us = 900;
        assert_eq!(bad.validate(), Err(ParamError::PulseOutOfLimits));
    }

    #[test]
    fn esc_deadband_and_ends() {
        let c = EscCurve::default();
        assert_eq!(c.pulse_us(0.01), 1500);
        assert_eq!(c.pulse_us(-0.02), 1500);
        assert_eq!(c.pulse_us(0.0201), 1540);
        assert_eq!(c.pulse_us(-0.0201), 1460);
        assert_eq!(c.pulse_us(1.0), 2000);
        assert_eq!(c.pulse_us(-1.0), 1000);
        assert_eq!(c.pulse_us(f32::INFINITY), 2000);
        assert_eq!(c.pulse_us(f32::NEG_INFINITY), 1000);
        // Halfway along the forward branch is the √ knot: 1540 + 460 · 0.7071 = 1865.3 µs.
        assert_eq!(c.pulse_us(0.02 + 0.5 * 0.98), 1865);
    }

    #[test]
    fn pulse_channel_duty() {
        struct Duty(u16);
        impl embedded_hal::pwm::ErrorType for Duty {
            type Error = core::convert::Infallible;
        }
        impl SetDutyCycle for Duty {
            fn max_duty_cycle(&self) -> u16 {
                40_000
            }
            fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Self::Error> {
                self.0 = duty;
                Ok(())
            }
        }
        let mut ch = PulseChannel::new(Duty(0), 20_000);
        ch.set_pulse_us(1500).unwrap();
        assert_eq!(ch.inner().0, 3000); // 0.5 µs per count
        ch.set_pulse_us(u16::MAX).unwrap();
        assert_eq!(ch.inner().0, 40_000); // saturates at 100 %
    }

    proptest! {
        #[test]
        fn esc_monotonic_and_inside_limits(a in any_input(), b in any_input()) {
            let c = EscCurve::default();
            for x in [a, b] {
                let p = c.pulse_us(x);
                prop_assert!((c.min_us..=c.max_us).contains(&p), "{x} -> {p}");
            }
            if !a.is_nan() && !b.is_nan() && a <= b {
                prop_assert!(c.pulse_us(a) <= c.pulse_us(b), "{a} -> {}, {b} -> {}", c.pulse_us(a), c.pulse_us(b));
            }
            if a.is_nan() {
                prop_assert_eq!(c.pulse_us(a), c.neutral_us);
            }
        }

        #[test]
        fn esc_inverse_round_trips(u in -1.0f32..1.0) {
            let c = EscCurve::default();
            let back = c.thrust_of_pulse(c.pulse_us(u));
            if u.abs() <= c.deadband {
                prop_assert_eq!(back, 0.0);
            } else {
                // One µs of rounding is at most ~0.01 of normalised thrust on the steepest
                // segment of the √ shape (4 · 0.98 / 460 / 0.5 per µs ≈ 0.017 incl. slope).
                prop_assert!((back - u).abs() < 0.02, "{u} -> {back}");
            }
        }

        #[test]
        fn servo_monotonic_and_inside_limits(
            a in any_input(), b in any_input(),
            lo in -3.0f32..0.0, width in 0.1f32..6.0,
            p0 in 500u16..1500, p1 in 1500u16..2500, reversed in any::<bool>(),
        ) {
            let (min_us, max_us) = if reversed { (p1, p0) } else { (p0, p1) };
            let s = ServoRange { min_rad: lo, max_rad: lo + width, min_us, max_us };
            prop_assert_eq!(s.validate(), Ok(()));
            for x in [a, b] {
                let p = s.pulse_us(x);
                prop_assert!((p0..=p1).contains(&p), "{x} -> {p}");
            }
            if !a.is_nan() && !b.is_nan() && a <= b {
                if reversed {
                    prop_assert!(s.pulse_us(a) >= s.pulse_us(b));
                } else {
                    prop_assert!(s.pulse_us(a) <= s.pulse_us(b));
                }
            }
        }

        #[test]
        fn servo_inverse_round_trips(a in -1.5f32..1.5) {
            let s = ServoRange::default();
            // 1 µs of rounding is π/1000 rad ≈ 3.1 mrad; allow half that plus float noise.
            prop_assert!((s.angle_of_pulse(s.pulse_us(a)) - a).abs() < 1.6e-3);
        }
    }
}
