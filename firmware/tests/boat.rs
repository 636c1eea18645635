//! The whole firmware on a mock HAL with mock time: commands in as MAVLink bytes, pulses and
//! telemetry out.
#![allow(clippy::unwrap_used, missing_docs)]

use core::convert::Infallible;
use firmware::battery::AdcChannel;
use firmware::boat::{Boat, Hardware, Params};
use firmware::command::WatchdogState;
use firmware::framing::{decode, encode, Framer};
use firmware::hcsr04::{InputPin, OutputPin};
use firmware::rpm::PulseCounter;
use firmware::time::CONTROL_PERIOD_US;
use mav_dialect::mavlink_core::MavHeader;
use mav_dialect::saucer::{MavMessage, SaucerWatchdogState, BOAT_THRUSTER_COMMAND_DATA};
use std::cell::Cell;
use std::rc::Rc;

/// A PWM channel with 1 µs per count in a 20 ms frame.
struct Pwm(Rc<Cell<u16>>);
impl embedded_hal::pwm::ErrorType for Pwm {
    type Error = Infallible;
}
impl embedded_hal::pwm::SetDutyCycle for Pwm {
    fn max_duty_cycle(&self) -> u16 {
        20_000
    }
    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Infallible> {
        self.0.set(duty);
        Ok(())
    }
}

struct Trig;
impl embedded_hal::digital::ErrorType for Trig {
    type Error = Infallible;
}
impl OutputPin for Trig {
    fn set_low(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
    fn set_high(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
}

/// Echo high during a window of mock time.
struct Echo(Rc<Cell<u64>>, Rc<Cell<(u64, u64)>>);
impl embedded_hal::digital::ErrorType for Echo {
    type Error = Infallible;
}
impl InputPin for Echo {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        let (r, f) = self.1.get();
        let t = self.0.get();
        Ok(t >= r && t < f)
    }
    fn is_low(&mut self) -> Result<bool, Infallible> {
        self.is_high().map(|h| !h)
    }
}

struct Adc(u16);
impl AdcChannel for Adc {
    type Error = Infallible;
    fn read_raw(&mut self) -> Result<u16, Infallible> {
        Ok(self.0)
    }
}

struct Tacho;
impl PulseCounter for Tacho {
    fn count(&mut self) -> u32 {
        0
    }
}

type Fw = Boat<Pwm, Pwm, Trig, Echo, Adc, Tacho>;

struct Rig {
    clock: Rc<Cell<u64>>,
    esc: Vec<Rc<Cell<u16>>>,
    echo_windows: Vec<Rc<Cell<(u64, u64)>>>,
    fw: Fw,
    framer: Framer,
    received: Vec<MavMessage>,
}

fn rig() -> Rig {
    let clock = Rc::new(Cell::new(0u64));
    let esc: Vec<_> = (0..3).map(|_| Rc::new(Cell::new(0))).collect();
    let servo: Vec<_> = (0..3).map(|_| Rc::new(Cell::new(0))).collect();
    let echo_windows: Vec<_> = (0..4).map(|_| Rc::new(Cell::new((0, 0)))).collect();
    let hw = Hardware {
        esc: core::array::from_fn(|i| Pwm(esc[i].clone())),
        servo: core::array::from_fn(|i| Pwm(servo[i].clone())),
        trigger: [Trig, Trig, Trig, Trig],
        echo: core::array::from_fn(|i| Echo(clock.clone(), echo_windows[i].clone())),
        battery: Adc(620), // 620/1023 · 5 V · 13.3/3.3 = 12.21 V
        tacho: [Tacho, Tacho, Tacho],
    };
    let fw = Boat::new(hw, Params::default(), 0).unwrap();
    Rig {
        clock,
        esc,
        echo_windows,
        fw,
        framer: Framer::new(),
        received: Vec::new(),
    }
}

fn command(seq: u16, thrust: f32) -> Vec<u8> {
    let msg = MavMessage::BOAT_THRUSTER_COMMAND(BOAT_THRUSTER_COMMAND_DATA {
        thrust: [thrust, -thrust, 0.0],
        angle: [0.0, 0.5, -0.5],
        seq,
        target_system: 1,
        target_component: 158,
        armed: 1,
    });
    let mut buf = [0u8; 280];
    let header = MavHeader {
        system_id: 1,
        component_id: 1,
        sequence: seq as u8,
    };
    let n = encode(header, &msg, &mut buf).unwrap();
    buf[..n].to_vec()
}

impl Rig {
    /// Advances mock time to `t` in 10 µs steps, polling and collecting transmitted frames.
    fn run_until(&mut self, t: u64) {
        while self.clock.get() < t {
            let now = self.clock.get();
            // Echo of whichever sensor listens: rises 100 µs after the trigger, lasts 5831 µs
            // (1.0012 m at 20 °C).
            if let Some(i) = self.fw.ranger().listening() {
                let w = &self.echo_windows[i];
                if w.get().1 < now.saturating_sub(20_000) || w.get() == (0, 0) {
                    w.set((now + 100, now + 100 + 5_831));
                }
            }
            self.fw.poll(now).unwrap();
            let mut out = [0u8; 64];
            let n = self.fw.transmit(&mut out);
            for &b in &out[..n] {
                let mut f = self.framer.push::<MavMessage>(b);
                while let Some(raw) = f {
                    self.received.push(decode::<MavMessage>(&raw).unwrap().1);
                    f = self.framer.drain::<MavMessage>();
                }
            }
            self.clock.set(now + 10);
        }
    }

    fn esc_us(&self) -> [u16; 3] {
        [self.esc[0].get(), self.esc[1].get(), self.esc[2].get()]
    }
}

#[test]
fn commands_drive_the_escs_and_the_watchdog_goes_neutral() {
    let mut r = rig();
    r.run_until(100_000);
    assert_eq!(r.esc_us(), [1500; 3], "neutral before any command");
    let mut last_cmd_at = 0;
    for k in 0..25u16 {
        let t = 100_000 + u64::from(k) * CONTROL_PERIOD_US;
        r.run_until(t);
        // Split every frame across two receive calls, with garbage in between frames.
        let bytes = command(k, 1.0);
        r.fw.receive(&bytes[..7], t);
        r.fw.receive(&bytes[7..], t);
        r.fw.receive(&[0x00, 0xFD, 0x13], t);
        last_cmd_at = t;
    }
    r.run_until(last_cmd_at + CONTROL_PERIOD_US);
    assert_eq!(
        r.esc_us(),
        [2000, 1000, 1500],
        "full ahead / full reverse / zero"
    );
    assert_eq!(r.fw.watchdog(), WatchdogState::Active);
    assert_eq!(r.fw.counters().gate.applied, 25);
    // Not neutral before the timeout…
    r.run_until(last_cmd_at + 500_000);
    assert_eq!(r.esc_us()[0], 2000);
    // …and neutral no later than one control period after it.
    r.run_until(last_cmd_at + 500_000 + CONTROL_PERIOD_US + 10);
    assert_eq!(r.esc_us(), [1500; 3]);
    assert_eq!(r.fw.watchdog(), WatchdogState::Tripped);
    assert_eq!(r.fw.receiver().lost_frames(), 0);
}

#[test]
fn telemetry_heartbeat_status_and_distance() {
    let mut r = rig();
    r.fw.receive(&command(7, 0.5), 0);
    r.run_until(1_050_000);
    let heartbeats = r
        .received
        .iter()
        .filter(|m| matches!(m, MavMessage::HEARTBEAT(_)))
        .count();
    let statuses: Vec<_> = r
        .received
        .iter()
        .filter_map(|m| {
            if let MavMessage::BOAT_STATUS(s) = m {
                Some(s.clone())
            } else {
                None
            }
        })
        .collect();
    assert_eq!(heartbeats, 2, "1 Hz: at 0 s and 1 s");
    assert_eq!(statuses.len(), 11, "10 Hz over 1.05 s");
    assert_eq!(statuses[0].last_seq, 7);
    // 12.21 V ± 0.01 V from the mock ADC.
    assert!(
        (statuses[0].battery_voltage - 12.212).abs() < 0.01,
        "{}",
        statuses[0].battery_voltage
    );
    assert_eq!(
        statuses[1].watchdog,
        SaucerWatchdogState::SAUCER_WATCHDOG_STATE_OK
    );
    assert_eq!(
        statuses.last().unwrap().watchdog,
        SaucerWatchdogState::SAUCER_WATCHDOG_STATE_TRIPPED
    );
    let distances: Vec<_> = r
        .received
        .iter()
        .filter_map(|m| {
            if let MavMessage::DISTANCE_SENSOR(d) = m {
                Some(d.clone())
            } else {
                None
            }
        })
        .collect();
    // One ping per ~16 ms (trigger + 100 µs + 5.8 ms echo + 10 ms settle): ≥ 50 in 1 s.
    assert!(distances.len() >= 50, "{} readings", distances.len());
    for d in &distances {
        assert_eq!(d.current_distance, 100, "1.0012 m → 100 cm");
        assert_eq!((d.min_distance, d.max_distance), (15, 206));
    }
    let ids: Vec<u8> = distances.iter().take(8).map(|d| d.id).collect();
    assert_eq!(ids, [0, 1, 2, 3, 0, 1, 2, 3]);
}
