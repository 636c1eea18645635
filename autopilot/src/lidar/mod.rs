//! RPLidar A1/A2 driver: the serial protocol as a pure core ([`protocol`], [`decoder`],
//! [`revolution`]) and a thin blocking shell ([`device`]) for a serial port or pseudo-terminal.
//!
//! Revolutions become [`crate::sensors::Scan`]s (body frame, clockwise — the RPLidar's own
//! angles are clockwise already, so only the mounting yaw is added).

pub mod decoder;
pub mod device;
pub mod protocol;
pub mod revolution;

pub use decoder::{Decoder, DecoderStats, Event};
pub use device::{Device, DeviceError};
pub use protocol::{Descriptor, DeviceInfo, Health, HealthStatus, Node, Request};
pub use revolution::{Assembler, LidarMount, Revolution};
