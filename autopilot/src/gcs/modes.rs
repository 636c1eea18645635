//! The vehicle's modes and their MAVLink faces: HEARTBEAT.custom_mode (`SaucerMode`, 1-based),
//! the standard mode QGC understands without a firmware plugin (MAV_STANDARD_MODE), and the
//! AVAILABLE_MODES list of the standard modes protocol (PROTOCOL.md "Identity").

use mav_dialect::saucer::{MavStandardMode, SaucerMode};

/// What the boat is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    /// Thrusters follow manual input only.
    Manual,
    /// Station keeping.
    Hold,
    /// Frontier exploration.
    Explore,
    /// Following the mission.
    Auto,
    /// Going to a point given by DO_REPOSITION.
    Guided,
    /// Docking.
    Dock,
    /// Returning home.
    Return,
}

impl Mode {
    /// Every mode, in AVAILABLE_MODES order (index = position + 1).
    pub const ALL: [Mode; 7] = [
        Mode::Manual,
        Mode::Hold,
        Mode::Explore,
        Mode::Auto,
        Mode::Guided,
        Mode::Dock,
        Mode::Return,
    ];

    /// HEARTBEAT.custom_mode.
    #[must_use]
    pub fn custom_mode(self) -> u32 {
        self.saucer() as u32
    }

    /// The dialect enum value.
    #[must_use]
    pub fn saucer(self) -> SaucerMode {
        match self {
            Mode::Manual => SaucerMode::SAUCER_MODE_MANUAL,
            Mode::Hold => SaucerMode::SAUCER_MODE_HOLD,
            Mode::Explore => SaucerMode::SAUCER_MODE_EXPLORE,
            Mode::Auto => SaucerMode::SAUCER_MODE_AUTO,
            Mode::Guided => SaucerMode::SAUCER_MODE_GUIDED,
            Mode::Dock => SaucerMode::SAUCER_MODE_DOCK,
            Mode::Return => SaucerMode::SAUCER_MODE_RETURN,
        }
    }

    /// The mode of a custom_mode value.
    #[must_use]
    pub fn from_custom_mode(custom_mode: u32) -> Option<Mode> {
        Mode::ALL
            .into_iter()
            .find(|m| m.custom_mode() == custom_mode)
    }

    /// The standard mode this mode is, if any (QGC shows these with its own names and
    /// offers them in its fly view: Hold = position hold, Auto = mission, Return = safe recovery).
    #[must_use]
    pub fn standard(self) -> MavStandardMode {
        match self {
            Mode::Hold => MavStandardMode::MAV_STANDARD_MODE_POSITION_HOLD,
            Mode::Auto => MavStandardMode::MAV_STANDARD_MODE_MISSION,
            Mode::Return => MavStandardMode::MAV_STANDARD_MODE_SAFE_RECOVERY,
            _ => MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD,
        }
    }

    /// The mode for MAV_CMD_DO_SET_STANDARD_MODE's standard mode value.
    #[must_use]
    pub fn from_standard(value: u32) -> Option<Mode> {
        Mode::ALL.into_iter().find(|m| {
            m.standard() != MavStandardMode::MAV_STANDARD_MODE_NON_STANDARD
                && m.standard() as u32 == value
        })
    }

    /// The name shown in QGC (AVAILABLE_MODES.mode_name).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Mode::Manual => "Manual",
            Mode::Hold => "Hold",
            Mode::Explore => "Explore",
            Mode::Auto => "Auto",
            Mode::Guided => "Guided",
            Mode::Dock => "Dock",
            Mode::Return => "Return",
        }
    }

    /// 1-based AVAILABLE_MODES index.
    #[must_use]
    pub fn index(self) -> u8 {
        Mode::ALL
            .iter()
            .position(|m| *m == self)
            .map_or(0, |i| i as u8 + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn custom_modes_roundtrip_and_start_at_one() {
        for m in Mode::ALL {
            assert_eq!(Mode::from_custom_mode(m.custom_mode()), Some(m));
            assert!(m.custom_mode() >= 1);
        }
        assert_eq!(Mode::from_custom_mode(0), None);
        assert_eq!(Mode::Manual.index(), 1);
        assert_eq!(Mode::Return.index(), 7);
    }

    #[test]
    fn standard_modes_map_back() {
        assert_eq!(Mode::from_standard(6), Some(Mode::Auto)); // MAV_STANDARD_MODE_MISSION
        assert_eq!(Mode::from_standard(1), Some(Mode::Hold));
        assert_eq!(Mode::from_standard(0), None);
    }
}
