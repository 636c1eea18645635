//! Why an item, a plan or a transfer was refused: the MAV_MISSION_* result for MISSION_ACK and
//! the words for STATUSTEXT.

use crate::wire::MissionResult;
use std::fmt;

/// A refusal: the specific MISSION_ACK result and a human-readable reason.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Rejection {
    /// The MISSION_ACK `type` to send.
    pub result: MissionResult,
    /// Why, in words (for STATUSTEXT; may exceed one 50-char STATUSTEXT chunk).
    pub reason: String,
}

impl Rejection {
    /// A refusal with `result` and `reason`.
    pub fn new(result: MissionResult, reason: impl Into<String>) -> Self {
        Self {
            result,
            reason: reason.into(),
        }
    }
}

impl fmt::Display for Rejection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({})", self.reason, self.result.mavlink_name())
    }
}

impl std::error::Error for Rejection {}
