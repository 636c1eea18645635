//! The boat link's sans-IO codec, daemon side: [`ThrusterCommand`] → BOAT_THRUSTER_COMMAND
//! frames; bytes → HEARTBEAT / BOAT_STATUS / DISTANCE_SENSOR. Frame boundaries come from the
//! firmware crate's [`Framer`] (the same code runs on both ends of the link).

use super::command::WireScaling;
use super::health::FirmwareWatchdog;
use crate::actuation::ThrusterCommand;
use crate::sensors::UltrasonicPosition;
use firmware::framing::{decode, encode, Framer, FramerStats, SequenceTracker};
use firmware::link::COMPONENT_ID as FIRMWARE_COMPONENT;
use mav_dialect::mavlink_core::MavHeader;
use mav_dialect::saucer::{
    MavMessage, MavSensorOrientation, SaucerWatchdogState, BOAT_THRUSTER_COMMAND_DATA,
};
use mav_dialect::units::cm_to_m;

/// BOAT_STATUS in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoatStatus {
    /// Firmware time since boot [s].
    pub firmware_time_s: f64,
    /// Battery voltage [V] (NaN if not measured).
    pub battery_v: f64,
    /// Motor speeds [rev/min], negative in reverse.
    pub rpm: [f64; 3],
    /// Last command the firmware applied.
    pub last_seq: u16,
    /// Frames the firmware could not use (wraps at 65 536).
    pub rx_errors: u16,
    /// The firmware's watchdog.
    pub watchdog: FirmwareWatchdog,
}

/// One DISTANCE_SENSOR from the firmware.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distance {
    /// Which sensor (from the orientation).
    pub position: UltrasonicPosition,
    /// Distance [m]; `None` when nothing was in range (current > max).
    pub distance_m: Option<f64>,
    /// Firmware time of the reading [s].
    pub firmware_time_s: f64,
}

/// A decoded message from the firmware.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inbound {
    /// HEARTBEAT.
    Heartbeat,
    /// BOAT_STATUS.
    Status(BoatStatus),
    /// DISTANCE_SENSOR.
    Distance(Distance),
    /// Any other valid message.
    Other,
}

/// What the codec counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CodecStats {
    /// Framer counters (frames, CRC errors, garbage, truncations).
    pub framer: FramerStats,
    /// Frames missing by the firmware's MAVLink sequence numbers.
    pub lost: u32,
    /// Frames with a valid CRC that did not parse.
    pub undecodable: u32,
    /// Commands encoded and sent.
    pub commands: u32,
}

/// The codec.
#[derive(Debug, Clone)]
pub struct Codec {
    framer: Framer,
    scaling: WireScaling,
    system_id: u8,
    tx_sequence: u8,
    command_seq: u16,
    rx: SequenceTracker,
    undecodable: u32,
    commands: u32,
}

impl Codec {
    /// A codec for the boat with MAVLink system id `system_id` (the firmware shares the boat's
    /// system id; the daemon talks as component 1).
    #[must_use]
    pub fn new(system_id: u8, scaling: WireScaling) -> Self {
        Self {
            framer: Framer::new(),
            scaling,
            system_id,
            tx_sequence: 0,
            command_seq: 0,
            rx: SequenceTracker::default(),
            undecodable: 0,
            commands: 0,
        }
    }

    /// The thrust/angle scaling.
    #[must_use]
    pub fn scaling(&self) -> &WireScaling {
        &self.scaling
    }

    /// Encodes the next command (sequence-numbered) and appends the frame to `out`; returns
    /// its sequence number. `armed = false` asks for neutral thrust.
    pub fn encode_command(&mut self, cmd: &ThrusterCommand, armed: bool, out: &mut Vec<u8>) -> u16 {
        let (thrust, angle) = self.scaling.to_wire(cmd);
        self.command_seq = self.command_seq.wrapping_add(1);
        let msg = MavMessage::BOAT_THRUSTER_COMMAND(BOAT_THRUSTER_COMMAND_DATA {
            thrust,
            angle,
            seq: self.command_seq,
            target_system: self.system_id,
            target_component: FIRMWARE_COMPONENT,
            armed: u8::from(armed),
        });
        let header = MavHeader {
            system_id: u32::from(self.system_id),
            component_id: 1,
            sequence: self.tx_sequence,
        };
        self.tx_sequence = self.tx_sequence.wrapping_add(1);
        let mut buf = [0u8; 280];
        if let Some(n) = encode(header, &msg, &mut buf) {
            out.extend_from_slice(&buf[..n]);
            self.commands += 1;
        }
        self.command_seq
    }

    /// The last encoded frame never reached the wire (the link was down): give its MAVLink
    /// sequence number back so the firmware does not count a frame as lost that was never
    /// sent. The command sequence keeps counting (the firmware only needs it to increase).
    pub fn frame_not_sent(&mut self) {
        self.tx_sequence = self.tx_sequence.wrapping_sub(1);
        self.commands = self.commands.saturating_sub(1);
    }

    /// Decodes bytes of a stream (or one datagram, followed by [`Self::end_datagram`]).
    pub fn decode(&mut self, bytes: &[u8], out: &mut Vec<Inbound>) {
        for &b in bytes {
            let mut next = self.framer.push::<MavMessage>(b);
            while let Some(raw) = next {
                match decode::<MavMessage>(&raw) {
                    Ok((header, msg)) => {
                        if header.component_id == FIRMWARE_COMPONENT {
                            self.rx.record(header.sequence);
                        }
                        out.push(inbound(&msg));
                    }
                    Err(_) => self.undecodable += 1,
                }
                next = self.framer.drain::<MavMessage>();
            }
        }
    }

    /// A datagram ended: a partial frame in it is dropped, never joined with the next one.
    pub fn end_datagram(&mut self) {
        self.framer.reset();
    }

    /// The link reconnected: the firmware may have rebooted, so forget its sequence.
    pub fn restart(&mut self) {
        self.framer.reset();
        self.rx.restart();
    }

    /// Counters.
    #[must_use]
    pub fn stats(&self) -> CodecStats {
        CodecStats {
            framer: self.framer.stats(),
            lost: self.rx.lost(),
            undecodable: self.undecodable,
            commands: self.commands,
        }
    }
}

fn inbound(msg: &MavMessage) -> Inbound {
    match msg {
        MavMessage::HEARTBEAT(_) => Inbound::Heartbeat,
        MavMessage::BOAT_STATUS(s) => Inbound::Status(BoatStatus {
            firmware_time_s: f64::from(s.time_boot_ms) * 1e-3,
            battery_v: f64::from(s.battery_voltage),
            rpm: s.rpm.map(f64::from),
            last_seq: s.last_seq,
            rx_errors: s.rx_errors,
            watchdog: match s.watchdog {
                SaucerWatchdogState::SAUCER_WATCHDOG_STATE_OK => FirmwareWatchdog::Active,
                SaucerWatchdogState::SAUCER_WATCHDOG_STATE_TRIPPED => FirmwareWatchdog::Tripped,
                _ => FirmwareWatchdog::Waiting,
            },
        }),
        MavMessage::DISTANCE_SENSOR(d) => {
            let position = match d.orientation {
                MavSensorOrientation::MAV_SENSOR_ROTATION_NONE => UltrasonicPosition::Bow,
                MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_90 => UltrasonicPosition::Starboard,
                MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_180 => UltrasonicPosition::Stern,
                MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_270 => UltrasonicPosition::Port,
                _ => return Inbound::Other,
            };
            let in_range =
                d.current_distance <= d.max_distance && d.current_distance >= d.min_distance;
            Inbound::Distance(Distance {
                position,
                distance_m: in_range.then(|| cm_to_m(f64::from(d.current_distance))),
                firmware_time_s: f64::from(d.time_boot_ms) * 1e-3,
            })
        }
        _ => Inbound::Other,
    }
}
