//! An emulated RPLidar A1 for SITL: the protocol core ([`device`]) fed by the simulator's lidar
//! model, served on a pseudo-terminal (`crate::boatlink::PtyPort`) so the daemon's real driver
//! (`autopilot::lidar`) and `autopilot lidar` cannot tell it from the device.

pub mod device;

pub use device::{nodes_of, Emulator, EmulatorStats, ScanSource};
