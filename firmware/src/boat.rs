//! The whole firmware: thruster outputs, command gate, ranging, battery, RPM and the boat
//! link, driven by one `poll(now)` (sans-IO for the serial port: bytes in via
//! [`Boat::receive`], out via [`Boat::transmit`]).

use crate::battery::{AdcChannel, BatteryParams};
use crate::command::{CommandGate, GateCounters, Setpoint, WatchdogState, THRUSTERS};
use crate::hcsr04::{InputPin, OutputPin, Ranger, RangingParams, Reading};
use crate::link::{Inbound, Receiver, Status, Transmitter};
use crate::pulse::{EscCurve, ParamError, PulseChannel, ServoRange};
use crate::rpm::{PulseCounter, RpmMeter};
use crate::time::CONTROL_PERIOD_US;
use embedded_hal::pwm::SetDutyCycle;

/// Number of ultrasonic sensors (bow, starboard, stern, port).
pub const SONARS: usize = 4;

/// Transmit queue size [bytes]: a few frames; at 115 200 baud it drains in < 0.1 s.
const TX_QUEUE: usize = 1024;

/// The peripherals, as embedded-hal objects.
#[derive(Debug)]
pub struct Hardware<Esc, Servo, Trig, Echo, Adc, Tacho> {
    /// ESC channel per thruster.
    pub esc: [Esc; THRUSTERS],
    /// Servo channel per thruster.
    pub servo: [Servo; THRUSTERS],
    /// HC-SR04 trigger pins.
    pub trigger: [Trig; SONARS],
    /// HC-SR04 echo pins.
    pub echo: [Echo; SONARS],
    /// Battery divider ADC input.
    pub battery: Adc,
    /// Tachometer counter per motor.
    pub tacho: [Tacho; THRUSTERS],
}

/// Firmware parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// ESC curve per thruster.
    pub esc: [EscCurve; THRUSTERS],
    /// Servo range per thruster.
    pub servo: [ServoRange; THRUSTERS],
    /// PWM frame period of the channels [µs] (50 Hz: 20 000).
    pub pwm_period_us: u32,
    /// Neutral after this long without a valid command [µs] (PROTOCOL.md: 0.5 s).
    pub watchdog_timeout_us: u64,
    /// HC-SR04 ranging.
    pub ranging: RangingParams,
    /// Battery divider.
    pub battery: BatteryParams,
    /// Tachometer pulses per motor revolution.
    pub tacho_pulses_per_rev: u32,
    /// Our MAVLink system id (the boat's).
    pub system_id: u8,
    /// BOAT_STATUS period [µs] (10 Hz).
    pub status_period_us: u64,
    /// HEARTBEAT period [µs] (1 Hz).
    pub heartbeat_period_us: u64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            esc: [EscCurve::default(); THRUSTERS],
            servo: [ServoRange::default(); THRUSTERS],
            pwm_period_us: 20_000,
            watchdog_timeout_us: 500_000,
            ranging: RangingParams::default(),
            battery: BatteryParams::default(),
            tacho_pulses_per_rev: 1,
            system_id: 1,
            status_period_us: 100_000,
            heartbeat_period_us: 1_000_000,
        }
    }
}

/// A peripheral that failed (the firmware carries on with the others).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// ESC channel of thruster `i`.
    Esc(usize),
    /// Servo channel of thruster `i`.
    Servo(usize),
    /// A trigger or echo pin.
    Sonar,
    /// The battery ADC.
    Battery,
}

/// Counters for diagnostics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Counters {
    /// Command gate verdicts.
    pub gate: GateCounters,
    /// Peripheral faults.
    pub faults: u32,
    /// Frames dropped because the transmit queue was full.
    pub tx_dropped: u32,
    /// Frames queued for transmission.
    pub tx_frames: u32,
    /// Ranging readings completed.
    pub readings: u32,
}

/// A fixed-size byte FIFO holding whole frames.
#[derive(Debug)]
struct TxQueue {
    buf: [u8; TX_QUEUE],
    head: usize,
    len: usize,
}

impl TxQueue {
    fn push(&mut self, frame: &[u8]) -> bool {
        if frame.len() > TX_QUEUE - self.len {
            return false;
        }
        for &b in frame {
            let at = (self.head + self.len) % TX_QUEUE;
            self.buf[at] = b;
            self.len += 1;
        }
        true
    }

    fn pop(&mut self, out: &mut [u8]) -> usize {
        let n = out.len().min(self.len);
        for slot in out.iter_mut().take(n) {
            *slot = self.buf[self.head];
            self.head = (self.head + 1) % TX_QUEUE;
        }
        self.len -= n;
        n
    }
}

/// The firmware.
#[derive(Debug)]
pub struct Boat<Esc, Servo, Trig, Echo, Adc, Tacho> {
    esc: [PulseChannel<Esc>; THRUSTERS],
    servo: [PulseChannel<Servo>; THRUSTERS],
    ranger: Ranger<Trig, Echo, SONARS>,
    battery: Adc,
    tacho: [Tacho; THRUSTERS],
    rpm: [RpmMeter; THRUSTERS],
    gate: CommandGate,
    rx: Receiver,
    tx: Transmitter,
    queue: TxQueue,
    params: Params,
    next_control_us: u64,
    next_status_us: u64,
    next_heartbeat_us: u64,
    battery_v: f32,
    counters: Counters,
}

impl<Esc, Servo, Trig, Echo, Adc, Tacho> Boat<Esc, Servo, Trig, Echo, Adc, Tacho>
where
    Esc: SetDutyCycle,
    Servo: SetDutyCycle,
    Trig: OutputPin,
    Echo: InputPin,
    Adc: AdcChannel,
    Tacho: PulseCounter,
{
    /// Starts the firmware at `now_us`: outputs go neutral on the first [`Self::poll`].
    ///
    /// # Errors
    /// A curve or range that is not monotonic or not inside its limits.
    pub fn new(
        hw: Hardware<Esc, Servo, Trig, Echo, Adc, Tacho>,
        params: Params,
        now_us: u64,
    ) -> Result<Self, ParamError> {
        for c in &params.esc {
            c.validate()?;
        }
        for s in &params.servo {
            s.validate()?;
        }
        let period = params.pwm_period_us;
        let [e0, e1, e2] = hw.esc;
        let [s0, s1, s2] = hw.servo;
        Ok(Self {
            esc: [
                PulseChannel::new(e0, period),
                PulseChannel::new(e1, period),
                PulseChannel::new(e2, period),
            ],
            servo: [
                PulseChannel::new(s0, period),
                PulseChannel::new(s1, period),
                PulseChannel::new(s2, period),
            ],
            ranger: Ranger::new(hw.trigger, hw.echo, params.ranging, now_us),
            battery: hw.battery,
            tacho: hw.tacho,
            rpm: [RpmMeter::new(params.tacho_pulses_per_rev, 100_000); THRUSTERS],
            gate: CommandGate::new(params.watchdog_timeout_us),
            rx: Receiver::default(),
            tx: Transmitter::new(params.system_id),
            queue: TxQueue {
                buf: [0; TX_QUEUE],
                head: 0,
                len: 0,
            },
            params,
            next_control_us: now_us,
            next_status_us: now_us,
            next_heartbeat_us: now_us,
            battery_v: f32::NAN,
            counters: Counters::default(),
        })
    }

    /// Bytes from the serial port, received at `now_us`.
    pub fn receive(&mut self, bytes: &[u8], now_us: u64) {
        let gate = &mut self.gate;
        self.rx.receive(bytes, self.params.system_id, |inbound| {
            if let Inbound::Command(c) = inbound {
                gate.offer(c.seq, c.setpoint, now_us);
            }
        });
    }

    /// Bytes to send on the serial port; returns how many were written into `out`.
    pub fn transmit(&mut self, out: &mut [u8]) -> usize {
        self.queue.pop(out)
    }

    /// Bytes waiting to be transmitted.
    #[must_use]
    pub fn pending_tx(&self) -> usize {
        self.queue.len
    }

    /// Runs everything that is due at `now_us`.
    ///
    /// # Errors
    /// The first peripheral that failed in this call (the others still ran).
    pub fn poll(&mut self, now_us: u64) -> Result<Option<Reading>, Fault> {
        let mut fault = None;
        self.gate.update(now_us);
        if now_us >= self.next_control_us {
            if let Err(f) = self.write_outputs() {
                fault.get_or_insert(f);
            }
            self.next_control_us = next_deadline(self.next_control_us, CONTROL_PERIOD_US, now_us);
        }
        let reading = match self.ranger.poll(now_us) {
            Ok(r) => r,
            Err(_) => {
                fault.get_or_insert(Fault::Sonar);
                None
            }
        };
        if let Some(r) = reading {
            self.counters.readings += 1;
            let mut frame = [0u8; 280];
            if let Some(n) = self.tx.distance(&r, &self.params.ranging, &mut frame) {
                self.enqueue(&frame[..n]);
            }
        }
        if now_us >= self.next_status_us {
            if let Err(f) = self.sample(now_us) {
                fault.get_or_insert(f);
            }
            self.queue_status(now_us);
            self.next_status_us =
                next_deadline(self.next_status_us, self.params.status_period_us, now_us);
        }
        if now_us >= self.next_heartbeat_us {
            let mut frame = [0u8; 280];
            if let Some(n) = self.tx.heartbeat(self.gate.state(), &mut frame) {
                self.enqueue(&frame[..n]);
            }
            self.next_heartbeat_us = next_deadline(
                self.next_heartbeat_us,
                self.params.heartbeat_period_us,
                now_us,
            );
        }
        if fault.is_some() {
            self.counters.faults += 1;
        }
        fault.map_or(Ok(reading), Err)
    }

    /// The latest time [µs] by which [`Self::poll`] must run again (echo edges aside).
    #[must_use]
    pub fn poll_at(&self) -> u64 {
        let mut t = self.next_control_us.min(self.ranger.poll_at());
        t = t.min(self.next_status_us).min(self.next_heartbeat_us);
        self.gate.deadline_us().map_or(t, |d| t.min(d))
    }

    fn write_outputs(&mut self) -> Result<(), Fault> {
        let sp: Setpoint = self.gate.output();
        let mut fault = None;
        for i in 0..THRUSTERS {
            let esc = self.params.esc[i].pulse_us(sp.thrust[i]);
            if self.esc[i].set_pulse_us(esc).is_err() {
                fault.get_or_insert(Fault::Esc(i));
            }
            let servo = self.params.servo[i].pulse_us(sp.angle_rad[i]);
            if self.servo[i].set_pulse_us(servo).is_err() {
                fault.get_or_insert(Fault::Servo(i));
            }
        }
        fault.map_or(Ok(()), Err)
    }

    fn sample(&mut self, now_us: u64) -> Result<(), Fault> {
        for i in 0..THRUSTERS {
            let c = self.tacho[i].count();
            self.rpm[i].update(c, now_us);
        }
        match self.battery.read_raw() {
            Ok(raw) => {
                self.battery_v = self.params.battery.voltage_v(raw);
                Ok(())
            }
            Err(_) => {
                self.battery_v = f32::NAN;
                Err(Fault::Battery)
            }
        }
    }

    fn queue_status(&mut self, now_us: u64) {
        let out = self.gate.output();
        let mut rpm = [0f32; THRUSTERS];
        for (i, r) in rpm.iter_mut().enumerate() {
            // A tachometer does not see the direction: sign it by the applied thrust.
            let m = self.rpm[i].rpm();
            *r = if out.thrust[i] < 0.0 { -m } else { m };
        }
        let status = Status {
            now_us,
            battery_v: self.battery_v,
            rpm,
            last_seq: self.gate.last_applied_seq().unwrap_or(0),
            rx_errors: self.rx.rx_errors(),
            watchdog: self.gate.state(),
        };
        let mut frame = [0u8; 280];
        if let Some(n) = self.tx.status(&status, &mut frame) {
            self.enqueue(&frame[..n]);
        }
    }

    fn enqueue(&mut self, frame: &[u8]) {
        if self.queue.push(frame) {
            self.counters.tx_frames += 1;
        } else {
            self.counters.tx_dropped += 1;
        }
    }

    /// Watchdog state.
    #[must_use]
    pub fn watchdog(&self) -> WatchdogState {
        self.gate.state()
    }

    /// What the thrusters are doing now.
    #[must_use]
    pub fn output(&self) -> Setpoint {
        self.gate.output()
    }

    /// Counters.
    #[must_use]
    pub fn counters(&self) -> Counters {
        Counters {
            gate: self.gate.counters(),
            ..self.counters
        }
    }

    /// The receive side (framer counters, lost frames).
    #[must_use]
    pub fn receiver(&self) -> &Receiver {
        &self.rx
    }

    /// Parameters.
    #[must_use]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The ESC channels (the simulator reads their pulse widths).
    #[must_use]
    pub fn esc(&self) -> &[PulseChannel<Esc>; THRUSTERS] {
        &self.esc
    }

    /// The servo channels.
    #[must_use]
    pub fn servo(&self) -> &[PulseChannel<Servo>; THRUSTERS] {
        &self.servo
    }

    /// The ranging machine (the simulator watches which sensor listens).
    #[must_use]
    pub fn ranger(&self) -> &Ranger<Trig, Echo, SONARS> {
        &self.ranger
    }
}

/// The next periodic deadline after `now`, skipping missed periods instead of bursting.
fn next_deadline(prev: u64, period: u64, now: u64) -> u64 {
    let next = prev.saturating_add(period.max(1));
    if next <= now {
        now + period.max(1)
    } else {
        next
    }
}
