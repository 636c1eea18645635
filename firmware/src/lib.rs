//! # firmware
//!
//! The boat-side microcontroller logic, `#![no_std]` without an allocator: it receives
//! thruster commands from the daemon over the boat link (MAVLink 2, PROTOCOL.md "Boat link"),
//! checks their sequence, runs the watchdog, maps thrust and angle to ESC and servo pulse
//! widths, times the four HC-SR04 ultrasonic sensors one after another, and reports
//! HEARTBEAT, DISTANCE_SENSOR and BOAT_STATUS (battery voltage, motor RPM, last applied
//! command, watchdog state).
//!
//! Layer: pure cores generic over `embedded-hal` 1.0 traits and a [`time::TimeSource`]; the
//! chip bindings are described in [`board`]. The `std` feature exists only so the simulator
//! can run this crate on its simulated HAL (firmware in the loop); the firmware itself never
//! uses `std`, and CI proves it with `cargo tree -p firmware -e normal,features
//! --no-default-features`.
//!
//! It does not do control, allocation or mapping (that is the daemon's `autopilot` crate).
//!
//! ```
//! use firmware::pulse::EscCurve;
//! let esc = EscCurve::default();
//! assert_eq!(esc.pulse_us(0.0), 1500); // neutral
//! assert_eq!(esc.pulse_us(f32::NAN), 1500); // never a silent full throttle
//! assert_eq!(esc.pulse_us(1.0), 2000);
//! ```
#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod battery;
pub mod board;
pub mod boat;
pub mod command;
pub mod framing;
pub mod hcsr04;
pub mod link;
pub mod pulse;
pub mod rpm;
pub mod time;
