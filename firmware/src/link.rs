//! The boat-link protocol, firmware side (PROTOCOL.md "Boat link"): decode
//! BOAT_THRUSTER_COMMAND, encode HEARTBEAT, DISTANCE_SENSOR and BOAT_STATUS. MAVLink 2 only;
//! encoding and payload parsing are `mavlink-core`'s and the generated dialect's.

use crate::command::{Setpoint, WatchdogState};
use crate::framing::{self, Framer, FramerStats};
use crate::hcsr04::{Outcome, RangingParams, Reading};
use mav_dialect::saucer::{
    MavAutopilot, MavDistanceSensor, MavMessage, MavModeFlag, MavSensorOrientation, MavState,
    MavType, SaucerWatchdogState, BOAT_STATUS_DATA, DISTANCE_SENSOR_DATA, HEARTBEAT_DATA,
};
use mav_dialect::units::m_to_cm_u16;
use mavlink_core::MavHeader;

/// Component id of the firmware (MAV_COMP_ID_PERIPHERAL).
pub const COMPONENT_ID: u8 = 158;

/// HC-SR04 opening angle, full cone [rad] (Table 2.2: ±15°).
const SONAR_FOV_RAD: f32 = 30.0 * core::f32::consts::PI / 180.0;

/// A thruster command as received.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Command sequence number.
    pub seq: u16,
    /// What to apply (already neutral if the daemon sent `armed = 0`).
    pub setpoint: Setpoint,
}

/// What a received frame meant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inbound {
    /// A thruster command addressed to us.
    Command(Command),
    /// A valid frame not for us, or a message we do not handle.
    Ignored,
}

/// Receive side: framer + decoder + MAVLink sequence tracking.
#[derive(Debug, Clone, Default)]
pub struct Receiver {
    framer: Framer,
    seq: framing::SequenceTracker,
    undecodable: u32,
}

impl Receiver {
    /// Feeds bytes; calls `on` for every decoded inbound message.
    pub fn receive(&mut self, bytes: &[u8], system_id: u8, mut on: impl FnMut(Inbound)) {
        for &b in bytes {
            let mut next = self.framer.push::<MavMessage>(b);
            while let Some(raw) = next {
                match framing::decode::<MavMessage>(&raw) {
                    Ok((header, msg)) => {
                        self.seq.record(header.sequence);
                        on(interpret(&msg, system_id));
                    }
                    Err(_) => self.undecodable += 1,
                }
                next = self.framer.drain::<MavMessage>();
            }
        }
    }

    /// Framer counters.
    #[must_use]
    pub fn framer_stats(&self) -> FramerStats {
        self.framer.stats()
    }

    /// Frames that passed the CRC but did not parse, plus bad CRCs and flags (BOAT_STATUS
    /// `rx_errors`).
    #[must_use]
    pub fn rx_errors(&self) -> u32 {
        let s = self.framer.stats();
        self.undecodable + s.bad_crc + s.bad_flags
    }

    /// Frames missing according to the daemon's MAVLink sequence numbers.
    #[must_use]
    pub fn lost_frames(&self) -> u32 {
        self.seq.lost()
    }
}

fn interpret(msg: &MavMessage, system_id: u8) -> Inbound {
    match msg {
        MavMessage::BOAT_THRUSTER_COMMAND(c)
            if (c.target_system == 0 || c.target_system == system_id)
                && (c.target_component == 0 || c.target_component == COMPONENT_ID) =>
        {
            let mut setpoint = Setpoint {
                thrust: c.thrust,
                angle_rad: c.angle,
            };
            if c.armed == 0 {
                setpoint.thrust = [0.0; 3];
            }
            // NaN thrust means "neutral" on the wire; the gate rejects non-finite values, so
            // map it here to keep the command (and the watchdog) alive.
            for t in &mut setpoint.thrust {
                if t.is_nan() {
                    *t = 0.0;
                }
            }
            Inbound::Command(Command {
                seq: c.seq,
                setpoint,
            })
        }
        _ => Inbound::Ignored,
    }
}

/// Transmit side: builds frames with our header and a running MAVLink sequence.
#[derive(Debug, Clone)]
pub struct Transmitter {
    system_id: u8,
    sequence: u8,
}

/// What goes into BOAT_STATUS.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Status {
    /// Firmware time [µs].
    pub now_us: u64,
    /// Battery voltage [V] (NaN if not measured).
    pub battery_v: f32,
    /// Motor speeds [rpm], signed by the commanded direction.
    pub rpm: [f32; 3],
    /// Last applied command sequence (0 before the first).
    pub last_seq: u16,
    /// Receive errors since boot.
    pub rx_errors: u32,
    /// Watchdog state.
    pub watchdog: WatchdogState,
}

impl Transmitter {
    /// Frames from system `system_id`, component [`COMPONENT_ID`].
    #[must_use]
    pub fn new(system_id: u8) -> Self {
        Self {
            system_id,
            sequence: 0,
        }
    }

    fn frame(&mut self, msg: &MavMessage, out: &mut [u8]) -> Option<usize> {
        let header = MavHeader {
            system_id: u32::from(self.system_id),
            component_id: COMPONENT_ID,
            sequence: self.sequence,
        };
        let n = framing::encode(header, msg, out)?;
        self.sequence = self.sequence.wrapping_add(1);
        Some(n)
    }

    /// HEARTBEAT (1 Hz): a peripheral, active while commands are applied.
    pub fn heartbeat(&mut self, watchdog: WatchdogState, out: &mut [u8]) -> Option<usize> {
        let msg = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            custom_mode: 0,
            mavtype: MavType::MAV_TYPE_ONBOARD_CONTROLLER,
            autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
            base_mode: MavModeFlag::empty(),
            system_status: match watchdog {
                WatchdogState::Active => MavState::MAV_STATE_ACTIVE,
                WatchdogState::Waiting | WatchdogState::Tripped => MavState::MAV_STATE_STANDBY,
            },
            mavlink_version: 3,
        });
        self.frame(&msg, out)
    }

    /// BOAT_STATUS.
    pub fn status(&mut self, s: &Status, out: &mut [u8]) -> Option<usize> {
        let msg = MavMessage::BOAT_STATUS(BOAT_STATUS_DATA {
            time_boot_ms: (s.now_us / 1000) as u32,
            battery_voltage: s.battery_v,
            rpm: s.rpm,
            last_seq: s.last_seq,
            rx_errors: (s.rx_errors & 0xFFFF) as u16,
            watchdog: match s.watchdog {
                WatchdogState::Waiting => SaucerWatchdogState::SAUCER_WATCHDOG_STATE_WAITING,
                WatchdogState::Active => SaucerWatchdogState::SAUCER_WATCHDOG_STATE_OK,
                WatchdogState::Tripped => SaucerWatchdogState::SAUCER_WATCHDOG_STATE_TRIPPED,
            },
        });
        self.frame(&msg, out)
    }

    /// DISTANCE_SENSOR for a reading of sensor 0 bow, 1 starboard, 2 stern, 3 port; `None`
    /// for readings that are not published (below the truncation, or busy).
    ///
    /// No echo is reported as `max_distance + 1` (the MAVLink convention for "nothing in
    /// range").
    pub fn distance(
        &mut self,
        r: &Reading,
        params: &RangingParams,
        out: &mut [u8],
    ) -> Option<usize> {
        let min_cm = m_to_cm_u16(f64::from(params.min_range_m));
        let max_cm = m_to_cm_u16(f64::from(params.max_range_m()));
        let current = match r.outcome {
            Outcome::Distance(d) => m_to_cm_u16(f64::from(d)).min(max_cm),
            Outcome::NoEcho => max_cm.saturating_add(1),
            Outcome::TooClose(_) | Outcome::Busy => return None,
        };
        let orientation = match r.sensor {
            0 => MavSensorOrientation::MAV_SENSOR_ROTATION_NONE,
            1 => MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_90,
            2 => MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_180,
            _ => MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_270,
        };
        let msg = MavMessage::DISTANCE_SENSOR(DISTANCE_SENSOR_DATA {
            time_boot_ms: (r.at_us / 1000) as u32,
            min_distance: min_cm,
            max_distance: max_cm,
            current_distance: current,
            mavtype: MavDistanceSensor::MAV_DISTANCE_SENSOR_ULTRASOUND,
            id: r.sensor as u8,
            orientation,
            covariance: u8::MAX,
            horizontal_fov: SONAR_FOV_RAD,
            vertical_fov: SONAR_FOV_RAD,
            quaternion: [0.0; 4],
            signal_quality: 0,
        });
        self.frame(&msg, out)
    }
}
