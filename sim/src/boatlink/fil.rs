//! Firmware in the loop: the `firmware` crate on the simulated HAL, its PWM outputs driving the
//! simulator's thruster model and its echo pins fed by the ultrasonic model.
//!
//! The simulator advances in physics steps (10 ms); inside a step the firmware runs event by
//! event at microsecond resolution (its `poll_at` deadlines and the echo edges), so its
//! ranging is exact and its watchdog sees the same timing as on the board.

use super::hal::{EchoWindow, Hal, HalState, SimAdc, SimEcho, SimPwm, SimTacho, SimTrigger};
use crate::ultrasonic::{self, UltrasonicConfig};
use crate::Boat;
use autopilot::actuation::ThrusterCommand;
use autopilot::boatlink::WireScaling;
use autopilot::sensors::UltrasonicMount;
use autopilot::time::Instant;
use firmware::boat::{Boat as Firmware, Hardware, Params};
use firmware::pulse::ParamError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::rc::Rc;

/// The firmware type on the simulated HAL.
pub type SimFirmware = Firmware<SimPwm, SimPwm, SimTrigger, SimEcho, SimAdc, SimTacho>;

/// Delay between the trigger and the echo's rising edge [µs] (the HC-SR04 sends its 8-cycle
/// 40 kHz burst first: about 8 × 25 µs).
const ECHO_DELAY_US: u64 = 200;
/// How long a HC-SR04 holds its echo high when nothing answers [µs].
const NO_ECHO_HOLD_US: u64 = 38_000;

/// Model parameters of the boat's electrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Electrics {
    /// Battery voltage at the start [V] (3S LiPo, thesis sec. 2.1.4.7).
    pub battery_v: f64,
    /// How fast the battery voltage sags [V/s] (0: a steady pack). A linear sag, not a
    /// discharge model: it exists to drive the battery failsafes in SITL.
    pub battery_drain_v_per_s: f64,
    /// Motor speed at full normalised thrust [rev/min]; RPM grows with √thrust.
    pub max_rpm: f64,
}

impl Default for Electrics {
    fn default() -> Self {
        Self {
            battery_v: 12.2,
            battery_drain_v_per_s: 0.0,
            max_rpm: 6000.0,
        }
    }
}

/// The firmware inside the simulated boat.
pub struct FirmwareInLoop {
    hal: Hal,
    firmware: SimFirmware,
    boat: Boat,
    scaling: WireScaling,
    mounts: [UltrasonicMount; 4],
    ultrasonic: UltrasonicConfig,
    electrics: Electrics,
    rng: ChaCha8Rng,
    pinging: Option<usize>,
    /// Firmware time at sim time zero [µs] (the firmware's clock starts at "power-up").
    now_us: u64,
}

impl std::fmt::Debug for FirmwareInLoop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FirmwareInLoop")
            .field("now_us", &self.now_us)
            .finish_non_exhaustive()
    }
}

impl FirmwareInLoop {
    /// The firmware with `params` inside `boat`; ultrasonic readings use `ultrasonic` (the
    /// echo time comes from the firmware's own speed of sound, so an ideal sensor is measured
    /// exactly) and a seeded RNG.
    ///
    /// # Errors
    /// Invalid firmware parameters.
    pub fn new(
        boat: Boat,
        params: Params,
        ultrasonic: UltrasonicConfig,
        electrics: Electrics,
        seed: u64,
    ) -> Result<Self, ParamError> {
        let hal: Hal = Rc::new(HalState::default());
        hal.battery_raw
            .set(params.battery.raw_of_voltage(electrics.battery_v as f32));
        let hw = Hardware {
            esc: [0, 1, 2].map(|i| SimPwm::esc(&hal, i)),
            servo: [0, 1, 2].map(|i| SimPwm::servo(&hal, i)),
            trigger: [0, 1, 2, 3].map(|i| SimTrigger::new(&hal, i)),
            echo: [0, 1, 2, 3].map(|i| SimEcho::new(&hal, i)),
            battery: SimAdc(hal.clone()),
            tacho: [0, 1, 2].map(|i| SimTacho::new(&hal, i)),
        };
        let firmware = Firmware::new(hw, params, 0)?;
        let scaling = WireScaling::from_limits(&boat.vessel().limits);
        let mounts = crate::ultrasonic::thesis_mounts(boat.vessel().hull_radius_m);
        Ok(Self {
            hal,
            firmware,
            boat,
            scaling: WireScaling {
                servo_min_rad: f64::from(params.servo[0].min_rad),
                servo_max_rad: f64::from(params.servo[0].max_rad),
                ..scaling
            },
            mounts,
            ultrasonic,
            electrics,
            rng: ChaCha8Rng::seed_from_u64(seed),
            pinging: None,
            now_us: 0,
        })
    }

    /// Bytes from the boat link arrive at the firmware now.
    pub fn receive(&mut self, bytes: &[u8]) {
        self.hal.now_us.set(self.now_us);
        self.firmware.receive(bytes, self.now_us);
    }

    /// Bytes the firmware wants to send (appended to `out`).
    pub fn transmit(&mut self, out: &mut Vec<u8>) {
        let mut buf = [0u8; 256];
        loop {
            let n = self.firmware.transmit(&mut buf);
            if n == 0 {
                break;
            }
            out.extend_from_slice(&buf[..n]);
        }
    }

    /// Advances by one physics step of the boat.
    pub fn step(&mut self) {
        let dt_us = (self.boat.dt_s() * 1e6).round() as u64;
        let end = self.now_us + dt_us;
        self.run_firmware_until(end);
        let cmd = self.applied_command();
        self.spin_tachometers(&cmd, dt_us);
        self.boat.step(&cmd);
        if self.electrics.battery_drain_v_per_s > 0.0 {
            self.electrics.battery_v = (self.electrics.battery_v
                - self.electrics.battery_drain_v_per_s * self.boat.dt_s())
            .max(0.0);
            let raw = self
                .firmware
                .params()
                .battery
                .raw_of_voltage(self.electrics.battery_v as f32);
            self.hal.battery_raw.set(raw);
        }
    }

    /// The battery voltage now [V].
    #[must_use]
    pub fn battery_v(&self) -> f64 {
        self.electrics.battery_v
    }

    /// Advances by `duration_s` (whole physics steps).
    pub fn run(&mut self, duration_s: f64) {
        let steps = (duration_s / self.boat.dt_s()).round().max(0.0) as u64;
        for _ in 0..steps {
            self.step();
        }
    }

    fn run_firmware_until(&mut self, end: u64) {
        let mut t = self.now_us;
        while t < end {
            self.hal.now_us.set(t);
            // A peripheral fault is counted by the firmware itself; the sim carries on.
            let _counted_by_firmware = self.firmware.poll(t);
            self.start_echo_if_pinged(t);
            let mut next = self.firmware.poll_at().max(t + 1);
            for w in self.hal.echo.iter().filter_map(std::cell::Cell::get) {
                for edge in [w.rise_us, w.fall_us] {
                    if edge > t && edge < next {
                        next = edge;
                    }
                }
            }
            t = next.min(end);
        }
        self.now_us = end;
        self.hal.now_us.set(end);
    }

    /// When the firmware starts listening on a sensor, the ultrasonic model decides the echo.
    fn start_echo_if_pinged(&mut self, t: u64) {
        let listening = self.firmware.ranger().listening();
        if listening == self.pinging {
            return;
        }
        self.pinging = listening;
        let Some(i) = listening else { return };
        let Some(mount) = self.mounts.get(i) else {
            return;
        };
        let stamp = Instant::from_micros(self.boat.time().as_micros());
        let reading = ultrasonic::measure(
            self.boat.world(),
            self.boat.pose(),
            mount,
            &self.ultrasonic,
            stamp,
            &mut self.rng,
        );
        let v = f64::from(self.firmware.params().ranging.speed_of_sound_m_s());
        let rise = t + ECHO_DELAY_US;
        let width = match reading.distance_m {
            Some(d) => (2.0 * d / v * 1e6).round() as u64,
            None => NO_ECHO_HOLD_US,
        };
        if let Some(c) = self.hal.echo.get(i) {
            c.set(Some(EchoWindow {
                rise_us: rise,
                fall_us: rise + width,
            }));
        }
    }

    /// The pulse widths on the PWM pins, converted back to a thruster command through the
    /// firmware's own curves.
    #[must_use]
    pub fn applied_command(&self) -> ThrusterCommand {
        let p = self.firmware.params();
        let mut thrust = [0f32; 3];
        let mut angle = [0f32; 3];
        for i in 0..3 {
            let esc = self.hal.esc_us[i].get();
            let servo = self.hal.servo_us[i].get();
            // A channel never written yet outputs nothing: the ESC sees no signal (stopped).
            thrust[i] = if esc == 0 {
                0.0
            } else {
                p.esc[i].thrust_of_pulse(esc)
            };
            angle[i] = if servo == 0 {
                p.servo[i].centre_rad()
            } else {
                p.servo[i].angle_of_pulse(servo)
            };
        }
        self.scaling.from_wire(thrust, angle)
    }

    fn spin_tachometers(&mut self, cmd: &ThrusterCommand, dt_us: u64) {
        let mut frac = self.hal.tacho_frac.borrow_mut();
        for i in 0..3 {
            let max = if cmd.thrust_n[i] >= 0.0 {
                self.scaling.max_forward_n
            } else {
                self.scaling.max_reverse_n
            };
            let u = (cmd.thrust_n[i].abs() / max).min(1.0);
            let rpm = self.electrics.max_rpm * u.sqrt();
            frac[i] += rpm / 60.0
                * dt_us as f64
                * 1e-6
                * f64::from(self.firmware.params().tacho_pulses_per_rev);
            let whole = frac[i].floor();
            frac[i] -= whole;
            self.hal.tacho[i].set(self.hal.tacho[i].get().wrapping_add(whole as u32));
        }
    }

    /// ESC pulse widths [µs] now (1500 = neutral with the default curve).
    #[must_use]
    pub fn esc_pulses_us(&self) -> [u16; 3] {
        [0, 1, 2].map(|i| self.hal.esc_us[i].get())
    }

    /// The firmware.
    #[must_use]
    pub fn firmware(&self) -> &SimFirmware {
        &self.firmware
    }

    /// The simulated boat.
    #[must_use]
    pub fn boat(&self) -> &Boat {
        &self.boat
    }

    /// Simulated time.
    #[must_use]
    pub fn time(&self) -> Instant {
        Instant::from_micros(self.now_us)
    }
}
