//! The three plans' machines behind one entry point: routes each message by its `mission_type`,
//! clears all three for MAV_MISSION_TYPE_ALL, and merges deadlines.

use crate::machine::{Machine, ProtocolConfig};
use crate::output::{Output, Severity, Stats};
use crate::plan::{Plan, Plans};
use crate::validate::Validator;
use crate::wire::{Ack, Incoming, MissionResult, MissionType, Outgoing, Peer};
use std::time::Duration;

/// The mission protocol for mission, fence and rally plans.
#[derive(Debug, Clone)]
pub struct Server {
    machines: [Machine; 3],
}

impl Server {
    /// A server holding `plans` (e.g. loaded from disk).
    #[must_use]
    pub fn new(plans: Plans, config: ProtocolConfig) -> Self {
        let Plans {
            mission,
            fence,
            rally,
        } = plans;
        Self {
            machines: [
                Machine::new(MissionType::Mission, mission, config),
                Machine::new(MissionType::Fence, fence, config),
                Machine::new(MissionType::Rally, rally, config),
            ],
        }
    }

    /// Handles a mission-protocol message from `from` at `now` (time since the caller's epoch).
    pub fn handle(
        &mut self,
        from: Peer,
        msg: Incoming,
        now: Duration,
        validator: &Validator<'_>,
    ) -> Vec<Output> {
        let raw = match msg {
            Incoming::Count(c) => c.mission_type,
            Incoming::Item(w) => w.mission_type,
            Incoming::RequestList(t) | Incoming::ClearAll(t) => t.mission_type,
            Incoming::RequestInt(r) | Incoming::Request(r) => r.mission_type,
            Incoming::Ack(a) => a.mission_type,
        };
        if let Some(t) = MissionType::from_u8(raw) {
            return self.machines[t.index()].handle(from, msg, now, validator);
        }
        if let (Incoming::ClearAll(_), MissionType::ALL) = (msg, raw) {
            return self.clear_all(from, now, validator);
        }
        if let Incoming::Ack(_) = msg {
            return Vec::new();
        }
        vec![
            Output::Send {
                to: from,
                msg: Outgoing::Ack(Ack {
                    result: MissionResult::Error,
                    mission_type: raw,
                    opaque_id: 0,
                }),
            },
            Output::StatusText {
                severity: Severity::Warning,
                text: format!("Mission: unknown mission type {raw}"),
            },
        ]
    }

    fn clear_all(&mut self, from: Peer, now: Duration, validator: &Validator<'_>) -> Vec<Output> {
        if let Some(busy) = self
            .machines
            .iter()
            .filter_map(Machine::uploading_from)
            .find(|p| *p != from)
        {
            return vec![
                Output::Send {
                    to: from,
                    msg: Outgoing::Ack(Ack {
                        result: MissionResult::Denied,
                        mission_type: MissionType::ALL,
                        opaque_id: 0,
                    }),
                },
                Output::StatusText {
                    severity: Severity::Warning,
                    text: format!(
                        "Mission: busy: upload from system {} component {} in progress",
                        busy.system, busy.component
                    ),
                },
            ];
        }
        let mut out = Vec::new();
        for t in MissionType::EACH {
            let msg = Incoming::ClearAll(crate::wire::TypeOnly {
                mission_type: t as u8,
            });
            // Keep the events, answer once for all three.
            out.extend(
                self.machines[t.index()]
                    .handle(from, msg, now, validator)
                    .into_iter()
                    .filter(|o| matches!(o, Output::PlanChanged { .. })),
            );
        }
        out.insert(
            0,
            Output::Send {
                to: from,
                msg: Outgoing::Ack(Ack {
                    result: MissionResult::Accepted,
                    mission_type: MissionType::ALL,
                    opaque_id: 0,
                }),
            },
        );
        out
    }

    /// Re-requests and timeouts of all three machines.
    pub fn poll(&mut self, now: Duration) -> Vec<Output> {
        self.machines.iter_mut().flat_map(|m| m.poll(now)).collect()
    }

    /// The earliest deadline of the three machines.
    #[must_use]
    pub fn poll_at(&self) -> Option<Duration> {
        self.machines.iter().filter_map(Machine::poll_at).min()
    }

    /// The stored plan of `mission_type`.
    #[must_use]
    pub fn plan(&self, mission_type: MissionType) -> &Plan {
        self.machines[mission_type.index()].plan()
    }

    /// A copy of all three plans (to persist).
    #[must_use]
    pub fn plans(&self) -> Plans {
        Plans {
            mission: self.plan(MissionType::Mission).clone(),
            fence: self.plan(MissionType::Fence).clone(),
            rally: self.plan(MissionType::Rally).clone(),
        }
    }

    /// The counters of `mission_type`'s machine.
    #[must_use]
    pub fn stats(&self, mission_type: MissionType) -> Stats {
        self.machines[mission_type.index()].stats()
    }

    /// The machine of `mission_type`.
    #[must_use]
    pub fn machine(&self, mission_type: MissionType) -> &Machine {
        &self.machines[mission_type.index()]
    }
}
