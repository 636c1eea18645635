//! What the protocol machine asks of its caller (messages to send, STATUSTEXTs, plan changes)
//! and the counters it keeps.

use crate::wire::{MissionType, Outgoing, Peer};

/// `MAV_SEVERITY` of a STATUSTEXT, with MAVLink's numeric values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Severity {
    /// MAV_SEVERITY_ERROR (3).
    Error = 3,
    /// MAV_SEVERITY_WARNING (4).
    Warning = 4,
    /// MAV_SEVERITY_INFO (6).
    Info = 6,
}

/// What the caller must do after a call.
#[derive(Debug, Clone, PartialEq)]
pub enum Output {
    /// Send `msg` to `to` (target_system / target_component of the reply).
    Send {
        /// The addressee.
        to: Peer,
        /// The message.
        msg: Outgoing,
    },
    /// Broadcast a STATUSTEXT.
    StatusText {
        /// Severity.
        severity: Severity,
        /// The words (may need chunking beyond 50 characters).
        text: String,
    },
    /// A plan changed: persist it and tell the sequencer; MISSION_CURRENT carries the new id.
    PlanChanged {
        /// Which plan.
        mission_type: MissionType,
        /// Its new id.
        opaque_id: u32,
    },
}

/// Counters of what was dropped or repaired, for reporting (nothing is swallowed silently).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Items received again after they were stored (harmless).
    pub duplicates: u64,
    /// Messages that belonged to no transfer.
    pub ignored: u64,
    /// Item re-requests after a timeout.
    pub retries: u64,
    /// Uploads refused (bad item, bad count, busy, out of sequence).
    pub rejected: u64,
    /// Uploads cancelled because the ground station stalled.
    pub timeouts: u64,
}
