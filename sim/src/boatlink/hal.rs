//! The simulated HAL the firmware runs on: PWM channels whose duty the simulator reads back,
//! trigger/echo pins driven by the ultrasonic model, an ADC for the battery and tachometer
//! counters. All share one [`HalState`] (single-threaded, like a microcontroller).

use firmware::battery::AdcChannel;
use firmware::hcsr04::{InputPin, OutputPin};
use firmware::rpm::PulseCounter;
use std::cell::{Cell, RefCell};
use std::convert::Infallible;
use std::rc::Rc;

/// Counts per 20 ms frame: 1 µs per count, so the duty *is* the pulse width in µs.
pub const PWM_MAX_DUTY: u16 = 20_000;

/// Echo window of one sensor [µs of firmware time]: high in `[rise, fall)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EchoWindow {
    /// Rising edge.
    pub rise_us: u64,
    /// Falling edge.
    pub fall_us: u64,
}

/// Everything the simulated peripherals share.
#[derive(Debug, Default)]
pub struct HalState {
    /// Firmware time [µs].
    pub now_us: Cell<u64>,
    /// Duty (= pulse width [µs]) of the ESC channels.
    pub esc_us: [Cell<u16>; 3],
    /// Duty of the servo channels.
    pub servo_us: [Cell<u16>; 3],
    /// Trigger levels.
    pub trigger_high: [Cell<bool>; 4],
    /// Echo windows, one per sensor.
    pub echo: [Cell<Option<EchoWindow>>; 4],
    /// Raw battery ADC reading.
    pub battery_raw: Cell<u16>,
    /// Tachometer pulse counts (fractional part kept in `tacho_frac`).
    pub tacho: [Cell<u32>; 3],
    /// Fractional tachometer pulses not yet counted.
    pub tacho_frac: RefCell<[f64; 3]>,
}

/// Shared handle.
pub type Hal = Rc<HalState>;

/// A PWM channel.
#[derive(Debug)]
pub struct SimPwm {
    hal: Hal,
    esc: bool,
    index: usize,
}

impl SimPwm {
    /// ESC channel `index`.
    #[must_use]
    pub fn esc(hal: &Hal, index: usize) -> Self {
        Self {
            hal: hal.clone(),
            esc: true,
            index,
        }
    }

    /// Servo channel `index`.
    #[must_use]
    pub fn servo(hal: &Hal, index: usize) -> Self {
        Self {
            hal: hal.clone(),
            esc: false,
            index,
        }
    }
}

impl embedded_hal::pwm::ErrorType for SimPwm {
    type Error = Infallible;
}

impl embedded_hal::pwm::SetDutyCycle for SimPwm {
    fn max_duty_cycle(&self) -> u16 {
        PWM_MAX_DUTY
    }

    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Infallible> {
        let bank = if self.esc {
            &self.hal.esc_us
        } else {
            &self.hal.servo_us
        };
        if let Some(c) = bank.get(self.index) {
            c.set(duty);
        }
        Ok(())
    }
}

/// An HC-SR04 trigger pin.
#[derive(Debug)]
pub struct SimTrigger {
    hal: Hal,
    index: usize,
}

impl SimTrigger {
    /// Trigger of sensor `index`.
    #[must_use]
    pub fn new(hal: &Hal, index: usize) -> Self {
        Self {
            hal: hal.clone(),
            index,
        }
    }
}

impl embedded_hal::digital::ErrorType for SimTrigger {
    type Error = Infallible;
}

impl OutputPin for SimTrigger {
    fn set_low(&mut self) -> Result<(), Infallible> {
        if let Some(c) = self.hal.trigger_high.get(self.index) {
            c.set(false);
        }
        Ok(())
    }

    fn set_high(&mut self) -> Result<(), Infallible> {
        if let Some(c) = self.hal.trigger_high.get(self.index) {
            c.set(true);
        }
        Ok(())
    }
}

/// An HC-SR04 echo pin.
#[derive(Debug)]
pub struct SimEcho {
    hal: Hal,
    index: usize,
}

impl SimEcho {
    /// Echo of sensor `index`.
    #[must_use]
    pub fn new(hal: &Hal, index: usize) -> Self {
        Self {
            hal: hal.clone(),
            index,
        }
    }
}

impl embedded_hal::digital::ErrorType for SimEcho {
    type Error = Infallible;
}

impl InputPin for SimEcho {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        let t = self.hal.now_us.get();
        let w = self.hal.echo.get(self.index).and_then(Cell::get);
        Ok(w.is_some_and(|w| t >= w.rise_us && t < w.fall_us))
    }

    fn is_low(&mut self) -> Result<bool, Infallible> {
        self.is_high().map(|h| !h)
    }
}

/// The battery ADC.
#[derive(Debug)]
pub struct SimAdc(pub Hal);

impl AdcChannel for SimAdc {
    type Error = Infallible;
    fn read_raw(&mut self) -> Result<u16, Infallible> {
        Ok(self.0.battery_raw.get())
    }
}

/// A tachometer counter.
#[derive(Debug)]
pub struct SimTacho {
    hal: Hal,
    index: usize,
}

impl SimTacho {
    /// Counter of motor `index`.
    #[must_use]
    pub fn new(hal: &Hal, index: usize) -> Self {
        Self {
            hal: hal.clone(),
            index,
        }
    }
}

impl PulseCounter for SimTacho {
    fn count(&mut self) -> u32 {
        self.hal.tacho.get(self.index).map_or(0, Cell::get)
    }
}
