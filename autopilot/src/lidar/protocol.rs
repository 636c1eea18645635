//! RPLidar A1/A2 serial protocol, wire level: requests, response descriptors, device info,
//! health and the 5-byte measurement node (Slamtec "RPLIDAR Interface Protocol").
//!
//! Requests are `0xA5 cmd` (the commands used here carry no payload). Every answer starts with
//! a 7-byte descriptor `0xA5 0x5A` + 32-bit little-endian word (low 30 bits: answer length,
//! top 2 bits: send mode, 0 = single answer, 1 = a stream of answers) + a data-type byte.

/// First byte of every request and descriptor.
pub const SYNC_1: u8 = 0xA5;
/// Second byte of a response descriptor.
pub const SYNC_2: u8 = 0x5A;
/// Descriptor length [bytes].
pub const DESCRIPTOR_LEN: usize = 7;
/// Measurement node length [bytes].
pub const NODE_LEN: usize = 5;
/// Data type of a GET_INFO answer.
pub const TYPE_INFO: u8 = 0x04;
/// Data type of a GET_HEALTH answer.
pub const TYPE_HEALTH: u8 = 0x06;
/// Data type of SCAN measurement nodes.
pub const TYPE_MEASUREMENT: u8 = 0x81;
/// Length of a GET_INFO answer.
pub const INFO_LEN: u32 = 20;
/// Length of a GET_HEALTH answer.
pub const HEALTH_LEN: u32 = 3;

/// A request to the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Request {
    /// Stop scanning (no answer; the device needs ≥ 1 ms before the next request).
    Stop,
    /// Reboot the core (no answer; ≥ 2 ms before the next request).
    Reset,
    /// Start scanning: a stream of measurement nodes.
    Scan,
    /// Model, firmware, hardware and serial number.
    GetInfo,
    /// Health status and error code.
    GetHealth,
}

impl Request {
    /// The command byte.
    #[must_use]
    pub fn command(self) -> u8 {
        match self {
            Self::Stop => 0x25,
            Self::Reset => 0x40,
            Self::Scan => 0x20,
            Self::GetInfo => 0x50,
            Self::GetHealth => 0x52,
        }
    }

    /// The bytes on the wire.
    #[must_use]
    pub fn encode(self) -> [u8; 2] {
        [SYNC_1, self.command()]
    }

    /// Parses a request's command byte (what an emulated device receives).
    #[must_use]
    pub fn from_command(byte: u8) -> Option<Self> {
        [
            Self::Stop,
            Self::Reset,
            Self::Scan,
            Self::GetInfo,
            Self::GetHealth,
        ]
        .into_iter()
        .find(|r| r.command() == byte)
    }

    /// The descriptor the device answers with, if any.
    #[must_use]
    pub fn answer(self) -> Option<Descriptor> {
        match self {
            Self::Stop | Self::Reset => None,
            Self::Scan => Some(Descriptor {
                len: NODE_LEN as u32,
                mode: SendMode::Multiple,
                data_type: TYPE_MEASUREMENT,
            }),
            Self::GetInfo => Some(Descriptor {
                len: INFO_LEN,
                mode: SendMode::Single,
                data_type: TYPE_INFO,
            }),
            Self::GetHealth => Some(Descriptor {
                len: HEALTH_LEN,
                mode: SendMode::Single,
                data_type: TYPE_HEALTH,
            }),
        }
    }
}

/// How many answers follow a descriptor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SendMode {
    /// One answer.
    Single,
    /// Answers until stopped.
    Multiple,
    /// A mode the protocol reserves (2 or 3).
    Reserved(u8),
}

/// A response descriptor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Descriptor {
    /// Length of each answer [bytes] (30 bits).
    pub len: u32,
    /// Single or multiple answers.
    pub mode: SendMode,
    /// What the answer holds.
    pub data_type: u8,
}

impl Descriptor {
    /// Parses 7 bytes; `None` unless they start with `A5 5A`.
    #[must_use]
    pub fn parse(b: &[u8; DESCRIPTOR_LEN]) -> Option<Self> {
        if b[0] != SYNC_1 || b[1] != SYNC_2 {
            return None;
        }
        let word = u32::from_le_bytes([b[2], b[3], b[4], b[5]]);
        let mode = match (word >> 30) as u8 {
            0 => SendMode::Single,
            1 => SendMode::Multiple,
            m => SendMode::Reserved(m),
        };
        Some(Self {
            len: word & 0x3FFF_FFFF,
            mode,
            data_type: b[6],
        })
    }

    /// The 7 bytes on the wire.
    #[must_use]
    pub fn encode(&self) -> [u8; DESCRIPTOR_LEN] {
        let mode = match self.mode {
            SendMode::Single => 0u32,
            SendMode::Multiple => 1,
            SendMode::Reserved(m) => u32::from(m & 3),
        };
        let w = ((self.len & 0x3FFF_FFFF) | (mode << 30)).to_le_bytes();
        [SYNC_1, SYNC_2, w[0], w[1], w[2], w[3], self.data_type]
    }
}

/// GET_INFO answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DeviceInfo {
    /// Model id.
    pub model: u8,
    /// Firmware major version.
    pub firmware_major: u8,
    /// Firmware minor version.
    pub firmware_minor: u8,
    /// Hardware version.
    pub hardware: u8,
    /// Serial number.
    pub serial: [u8; 16],
}

impl DeviceInfo {
    /// Parses the 20-byte answer (firmware version is a u16 LE, minor in the low byte).
    #[must_use]
    pub fn parse(b: &[u8]) -> Option<Self> {
        let b: &[u8; 20] = b.get(..20)?.try_into().ok()?;
        let mut serial = [0; 16];
        serial.copy_from_slice(&b[4..20]);
        Some(Self {
            model: b[0],
            firmware_minor: b[1],
            firmware_major: b[2],
            hardware: b[3],
            serial,
        })
    }

    /// The 20 bytes on the wire.
    #[must_use]
    pub fn encode(&self) -> [u8; 20] {
        let mut b = [0; 20];
        b[..4].copy_from_slice(&[
            self.model,
            self.firmware_minor,
            self.firmware_major,
            self.hardware,
        ]);
        b[4..].copy_from_slice(&self.serial);
        b
    }

    /// Serial number as upper-case hex.
    #[must_use]
    pub fn serial_hex(&self) -> String {
        self.serial.iter().map(|b| format!("{b:02X}")).collect()
    }
}

/// Health status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HealthStatus {
    /// Working.
    Good,
    /// Working, but something is off.
    Warning,
    /// Protection stop: the device needs a RESET.
    Error,
    /// A value the protocol does not define.
    Unknown(u8),
}

/// GET_HEALTH answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Health {
    /// Status.
    pub status: HealthStatus,
    /// Device-specific error code.
    pub error_code: u16,
}

impl Health {
    /// Parses the 3-byte answer.
    #[must_use]
    pub fn parse(b: &[u8]) -> Option<Self> {
        let b: &[u8; 3] = b.get(..3)?.try_into().ok()?;
        let status = match b[0] {
            0 => HealthStatus::Good,
            1 => HealthStatus::Warning,
            2 => HealthStatus::Error,
            s => HealthStatus::Unknown(s),
        };
        Some(Self {
            status,
            error_code: u16::from_le_bytes([b[1], b[2]]),
        })
    }

    /// The 3 bytes on the wire.
    #[must_use]
    pub fn encode(&self) -> [u8; 3] {
        let s = match self.status {
            HealthStatus::Good => 0,
            HealthStatus::Warning => 1,
            HealthStatus::Error => 2,
            HealthStatus::Unknown(s) => s,
        };
        let e = self.error_code.to_le_bytes();
        [s, e[0], e[1]]
    }
}

/// One measurement as the device reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Node {
    /// First node of a new revolution.
    pub start: bool,
    /// Signal quality (6 bits; 0 = no return).
    pub quality: u8,
    /// Angle, clockwise from the device's front [1/64 °] (15 bits).
    pub angle_q6: u16,
    /// Distance [1/4 mm]; 0 = no valid measurement.
    pub distance_q2: u16,
}

impl Node {
    /// Largest valid `angle_q6` (360° excluded).
    pub const ANGLE_Q6_LIMIT: u16 = 360 * 64;

    /// Parses 5 bytes, checking the start flag against its inverse, the constant check bit
    /// and the angle range; `None` for anything else (the stream is out of step).
    ///
    /// Byte 0: quality(6) | !S | S; byte 1-2: angle_q6(15) << 1 | C (C = 1); byte 3-4: distance_q2.
    #[must_use]
    pub fn parse(b: &[u8; NODE_LEN]) -> Option<Self> {
        let start = b[0] & 1 != 0;
        let inverse = b[0] & 2 != 0;
        if start == inverse || b[1] & 1 != 1 {
            return None;
        }
        let angle_q6 = u16::from_le_bytes([b[1], b[2]]) >> 1;
        if angle_q6 >= Self::ANGLE_Q6_LIMIT {
            return None;
        }
        Some(Self {
            start,
            quality: b[0] >> 2,
            angle_q6,
            distance_q2: u16::from_le_bytes([b[3], b[4]]),
        })
    }

    /// The 5 bytes on the wire (quality truncated to 6 bits, angle to 15).
    #[must_use]
    pub fn encode(&self) -> [u8; NODE_LEN] {
        let s = u8::from(self.start);
        let b0 = (self.quality << 2) | ((1 - s) << 1) | s;
        let a = ((self.angle_q6 & 0x7FFF) << 1 | 1).to_le_bytes();
        let d = self.distance_q2.to_le_bytes();
        [b0, a[0], a[1], d[0], d[1]]
    }

    /// Angle, clockwise from the device's front [rad].
    #[must_use]
    pub fn angle_rad(&self) -> f64 {
        (f64::from(self.angle_q6) / 64.0).to_radians()
    }

    /// Distance [m] (0 = no valid measurement).
    #[must_use]
    pub fn range_m(&self) -> f64 {
        f64::from(self.distance_q2) / 4.0 / 1000.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Golden bytes written from the protocol description.
    #[test]
    fn requests_are_two_bytes() {
        assert_eq!(Request::Stop.encode(), [0xA5, 0x25]);
        assert_eq!(Request::Reset.encode(), [0xA5, 0x40]);
        assert_eq!(Request::Scan.encode(), [0xA5, 0x20]);
        assert_eq!(Request::GetInfo.encode(), [0xA5, 0x50]);
        assert_eq!(Request::GetHealth.encode(), [0xA5, 0x52]);
        assert_eq!(Request::from_command(0x52), Some(Request::GetHealth));
        assert_eq!(Request::from_command(0x99), None);
    }

    #[test]
    fn descriptors_golden() {
        let scan = Request::Scan.answer().unwrap();
        // Length 5, mode 1 → 0x40000005 LE.
        assert_eq!(scan.encode(), [0xA5, 0x5A, 0x05, 0x00, 0x00, 0x40, 0x81]);
        assert_eq!(
            Request::GetInfo.answer().unwrap().encode(),
            [0xA5, 0x5A, 0x14, 0, 0, 0, 0x04]
        );
        assert_eq!(
            Request::GetHealth.answer().unwrap().encode(),
            [0xA5, 0x5A, 0x03, 0, 0, 0, 0x06]
        );
        assert_eq!(
            Descriptor::parse(&[0xA5, 0x5A, 0x05, 0x00, 0x00, 0x40, 0x81]),
            Some(scan)
        );
        assert_eq!(
            Descriptor::parse(&[0xA5, 0x5B, 0x05, 0x00, 0x00, 0x40, 0x81]),
            None
        );
    }

    #[test]
    fn info_and_health_golden() {
        let raw: [u8; 20] = [
            0x18, 0x1D, 0x01, 0x07, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16,
        ];
        let info = DeviceInfo::parse(&raw).unwrap();
        assert_eq!(
            (
                info.model,
                info.firmware_major,
                info.firmware_minor,
                info.hardware
            ),
            (0x18, 1, 29, 7)
        );
        assert_eq!(info.encode(), raw);
        assert_eq!(&info.serial_hex()[..6], "010203");
        let h = Health::parse(&[0x02, 0x34, 0x12]).unwrap();
        assert_eq!(
            h,
            Health {
                status: HealthStatus::Error,
                error_code: 0x1234
            }
        );
        assert_eq!(h.encode(), [0x02, 0x34, 0x12]);
    }

    #[test]
    fn node_golden() {
        // Start node, quality 47, angle 90.0° = 5760 q6, distance 1234.5 mm = 4938 q2.
        // b0 = 47 << 2 | 0 << 1 | 1 = 0xBD; angle field = 5760 << 1 | 1 = 0x2D01 → 01 2D;
        // distance 4938 = 0x134A → 4A 13.
        let bytes = [0xBD, 0x01, 0x2D, 0x4A, 0x13];
        let n = Node::parse(&bytes).unwrap();
        assert_eq!(
            n,
            Node {
                start: true,
                quality: 47,
                angle_q6: 5760,
                distance_q2: 4938
            }
        );
        assert_eq!(n.encode(), bytes);
        assert!((n.angle_rad() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((n.range_m() - 1.2345).abs() < 1e-12);
        // Non-start node: b0 bit 1 set instead.
        let m = Node {
            start: false,
            quality: 10,
            angle_q6: 64,
            distance_q2: 0,
        };
        assert_eq!(m.encode(), [0x2A, 0x81, 0x00, 0x00, 0x00]);
    }

    #[test]
    fn node_check_bits_reject() {
        assert!(
            Node::parse(&[0xBF, 0x01, 0x2D, 0, 0]).is_none(),
            "S and !S both set"
        );
        assert!(
            Node::parse(&[0xBC, 0x01, 0x2D, 0, 0]).is_none(),
            "S and !S both clear"
        );
        assert!(
            Node::parse(&[0xBD, 0x00, 0x2D, 0, 0]).is_none(),
            "check bit clear"
        );
        // 360° = 23040 q6 → field 46081 = 0xB401.
        assert!(
            Node::parse(&[0xBD, 0x01, 0xB4, 0, 0]).is_none(),
            "angle ≥ 360°"
        );
    }
}
