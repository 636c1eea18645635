//! Firmware in the loop and the simulator's end of the boat link.
//!
//! [`FirmwareInLoop`] runs the `firmware` crate on a simulated HAL ([`hal`]) inside a
//! [`crate::Boat`]: its ESC/servo pulses become the thruster command (through the firmware's
//! own curves, inverted), the ultrasonic model drives its echo pins. [`PtyPort`] exposes the
//! firmware's serial port as a pseudo-terminal at a stable path; UDP is the other option for
//! SITL (`autopilot::boatlink::UdpLink` on both ends).

pub mod fil;
pub mod hal;
pub mod port;

pub use fil::{Electrics, FirmwareInLoop, SimFirmware};
pub use port::PtyPort;
