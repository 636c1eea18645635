//! What the ground station does to the daemon (uploads, clears, refused uploads, parameter
//! sets), step by step, stopping at a kill point, and what it may then expect on disk.
//!
//! The guarantee tested, per plan and per parameter:
//! - before the last item of an upload went out, the stored plan is exactly the old one (the
//!   daemon commits only a complete, validated plan);
//! - after the last item (or an empty COUNT, i.e. a clear) went out and before the ACK came
//!   back, it is the old or the new one;
//! - once MAV_MISSION_ACCEPTED came back, it is the new one (the daemon writes before it
//!   acknowledges); a refused upload never changes it;
//! - a parameter is its old value or the value of a PARAM_SET in flight, and the new value
//!   once the PARAM_VALUE echo came back.

#![allow(deprecated)] // MISSION_REQUEST: QGC still uses the deprecated names

use crate::plans::{self, PARAMS};
use anyhow::{bail, ensure};
use autopilot::gcs::frame::Outbound;
use autopilot::gcs::raw;
use mav_dialect::saucer::*;
use mission::wire::ItemInt;
use saucer_tests::GroundStation;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// How long to wait for one answer of a healthy daemon.
const STEP: Duration = Duration::from_secs(2);

/// Where in an operation the daemon is killed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KillAt {
    /// After MISSION_COUNT went out (and `delay_us` more).
    Count {
        /// Busy wait after the send [µs].
        delay_us: u32,
    },
    /// After item `seq`, not the last, went out.
    Item {
        /// The item.
        seq: u16,
        /// Busy wait after the send [µs].
        delay_us: u32,
    },
    /// After the last item went out: the daemon may be validating, committing or writing.
    LastItem {
        /// Busy wait after the send [µs].
        delay_us: u32,
    },
    /// Right after the MISSION_ACK arrived.
    Ack,
    /// After PARAM_SET number `index` of a burst went out.
    ParamSet {
        /// Which set of the burst.
        index: usize,
        /// Busy wait after the send [µs].
        delay_us: u32,
    },
    /// Right after the PARAM_VALUE echo of set number `index` arrived.
    ParamEcho {
        /// Which set of the burst.
        index: usize,
    },
}

/// One thing the ground station does.
#[derive(Debug, Clone)]
pub enum Op {
    /// Upload a valid plan (empty: clear it).
    Upload {
        /// MAV_MISSION_TYPE.
        mission_type: u8,
        /// The items.
        items: Vec<ItemInt>,
    },
    /// Upload a plan whose item `bad` the daemon refuses.
    Refused {
        /// MAV_MISSION_TYPE.
        mission_type: u8,
        /// The items.
        items: Vec<ItemInt>,
        /// The refused item.
        bad: usize,
    },
    /// PARAM_SET one after the other: (index into [`PARAMS`], value).
    Params(Vec<(usize, f32)>),
}

impl Op {
    /// In a few words, for a failure message.
    pub fn describe(&self) -> String {
        match self {
            Op::Upload {
                mission_type,
                items,
            } if items.is_empty() => format!("clear of the {}", plans::noun(*mission_type)),
            Op::Upload {
                mission_type,
                items,
            } => format!(
                "upload of a {}-item {}",
                items.len(),
                plans::noun(*mission_type)
            ),
            Op::Refused {
                mission_type,
                items,
                bad,
            } => format!(
                "upload of a {}-item {} with item {bad} bad",
                items.len(),
                plans::noun(*mission_type)
            ),
            Op::Params(sets) => format!(
                "PARAM_SETs {:?}",
                sets.iter()
                    .map(|&(p, v)| (PARAMS[p % PARAMS.len()].0, v))
                    .collect::<Vec<_>>()
            ),
        }
    }
}

/// How an operation ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// Done and acknowledged as expected.
    Done,
    /// The kill point was reached: kill the daemon now.
    Kill,
}

/// What the daemon has acknowledged, and what it may have stored without acknowledging yet.
#[derive(Debug, Clone, Default)]
pub struct Model {
    /// Last acknowledged plan of each type.
    pub acked: [Vec<ItemInt>; 3],
    /// A plan whose upload was complete (or a clear) but not yet acknowledged.
    pub in_flight: [Option<Vec<ItemInt>>; 3],
    /// Acknowledged parameter values (only those the test set).
    pub params: BTreeMap<&'static str, f32>,
    /// Values sent, echo not yet seen.
    pub params_in_flight: BTreeMap<&'static str, f32>,
}

/// Counters for the summary.
#[derive(Debug, Clone, Copy, Default)]
pub struct Tally {
    /// Uploads acknowledged (clears included).
    pub accepted: u32,
    /// Uploads refused as expected.
    pub refused: u32,
    /// PARAM_SETs echoed.
    pub params_set: u32,
}

fn spin(delay_us: u32) {
    let end = Instant::now() + Duration::from_micros(u64::from(delay_us));
    while Instant::now() < end {
        std::hint::spin_loop();
    }
}

/// Runs `op`, stopping at `kill` if it is reached.
///
/// # Errors
/// The daemon answered other than it must, or not at all.
pub fn run(
    gs: &mut GroundStation,
    op: &Op,
    kill: Option<KillAt>,
    model: &mut Model,
    tally: &mut Tally,
) -> anyhow::Result<End> {
    match op {
        Op::Upload {
            mission_type,
            items,
        } => upload(gs, *mission_type, items, None, kill, model, tally),
        Op::Refused {
            mission_type,
            items,
            bad,
        } => upload(gs, *mission_type, items, Some(*bad), kill, model, tally),
        Op::Params(sets) => params(gs, sets, kill, model, tally),
    }
}

fn mav_type(t: u8) -> MavMissionType {
    match t {
        1 => MavMissionType::MAV_MISSION_TYPE_FENCE,
        2 => MavMissionType::MAV_MISSION_TYPE_RALLY,
        _ => MavMissionType::MAV_MISSION_TYPE_MISSION,
    }
}

/// Upload in QGC's order (COUNT, answer each MISSION_REQUEST_INT, the final ACK).
fn upload(
    gs: &mut GroundStation,
    t: u8,
    items: &[ItemInt],
    bad: Option<usize>,
    kill: Option<KillAt>,
    model: &mut Model,
    tally: &mut Tally,
) -> anyhow::Result<End> {
    let mt = mav_type(t);
    let slot = usize::from(t);
    gs.send(MavMessage::MISSION_COUNT(MISSION_COUNT_DATA {
        count: items.len() as u16,
        target_system: gs.target,
        target_component: 1,
        mission_type: mt,
        opaque_id: 0,
    }))?;
    if items.is_empty() {
        // An empty upload is a clear: committed on the COUNT itself.
        model.in_flight[slot] = Some(Vec::new());
    }
    if let Some(KillAt::Count { delay_us }) = kill {
        spin(delay_us);
        return Ok(End::Kill);
    }
    loop {
        let next = gs.expect("MISSION_REQUEST_INT or MISSION_ACK", STEP, |f| {
            match &f.message {
                Some(MavMessage::MISSION_REQUEST_INT(r)) if r.mission_type == mt => {
                    Some(Err(r.seq))
                }
                Some(MavMessage::MISSION_ACK(a)) if a.mission_type == mt => {
                    Some(Ok(a.mavtype as u8))
                }
                _ => None,
            }
        })?;
        let seq = match next {
            Ok(result) => {
                match bad {
                    None => {
                        ensure!(
                            result == 0,
                            "{} upload of {} items refused with result {result}",
                            plans::noun(t),
                            items.len()
                        );
                        model.acked[slot] = items.to_vec();
                        model.in_flight[slot] = None;
                        tally.accepted += 1;
                    }
                    Some(b) => {
                        ensure!(
                            result != 0,
                            "{} upload with a bad item {b} was accepted",
                            plans::noun(t)
                        );
                        tally.refused += 1;
                    }
                }
                if kill == Some(KillAt::Ack) {
                    return Ok(End::Kill);
                }
                return Ok(End::Done);
            }
            Err(seq) => seq,
        };
        let Some(w) = items.get(usize::from(seq)) else {
            bail!("daemon requested item {seq} of {}", items.len());
        };
        if let Some(b) = bad {
            ensure!(
                usize::from(seq) <= b,
                "daemon requested item {seq} after refusing item {b}"
            );
        }
        gs.send_out(&Outbound::Raw {
            msg_id: raw::MISSION_ITEM_INT_ID,
            payload: raw::item_to_payload(w, (gs.target, 1)),
        })?;
        let last = usize::from(seq) + 1 == items.len();
        if last && bad.is_none() {
            model.in_flight[slot] = Some(items.to_vec());
        }
        match kill {
            Some(KillAt::Item { seq: s, delay_us }) if s == seq => {
                spin(delay_us);
                return Ok(End::Kill);
            }
            Some(KillAt::LastItem { delay_us }) if last => {
                spin(delay_us);
                return Ok(End::Kill);
            }
            _ => {}
        }
    }
}

fn params(
    gs: &mut GroundStation,
    sets: &[(usize, f32)],
    kill: Option<KillAt>,
    model: &mut Model,
    tally: &mut Tally,
) -> anyhow::Result<End> {
    for (index, &(p, value)) in sets.iter().enumerate() {
        let name = PARAMS[p % PARAMS.len()].0;
        gs.send(MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: value,
            target_system: gs.target,
            target_component: 1,
            param_id: name.into(),
            param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
        }))?;
        model.params_in_flight.insert(name, value);
        if let Some(KillAt::ParamSet { index: i, delay_us }) = kill {
            if i == index {
                spin(delay_us);
                return Ok(End::Kill);
            }
        }
        let echo = gs.expect("PARAM_VALUE echo", STEP, |f| match &f.message {
            Some(MavMessage::PARAM_VALUE(v)) if v.param_id.to_str().unwrap_or("") == name => {
                Some(v.param_value)
            }
            _ => None,
        })?;
        // Quarter steps are exact in f32: the echo is the value, bit for bit.
        ensure!(
            echo.to_bits() == value.to_bits(),
            "{name} set to {value} echoed {echo}"
        );
        model.params.insert(name, value);
        model.params_in_flight.remove(name);
        tally.params_set += 1;
        if kill == Some(KillAt::ParamEcho { index }) {
            return Ok(End::Kill);
        }
    }
    Ok(End::Done)
}
