//! The vehicle side of the MAVLink mission protocol for one plan type, sans-IO: messages and the
//! time come in, messages and events go out. Upload: COUNT → REQUEST_INT per seq (re-sent on
//! timeout) → ITEM_INT → ACK; download: REQUEST_LIST → COUNT → REQUEST(_INT) → ITEM_INT; clear:
//! CLEAR_ALL → ACK. The stored plan changes only when an upload completes and validates.

use crate::codec;
use crate::output::{Output, Severity, Stats};
use crate::plan::Plan;
use crate::rejection::Rejection;
use crate::validate::Validator;
use crate::wire::{
    Ack, Count, Incoming, ItemInt, MissionResult, MissionType, Outgoing, Peer, Request,
};
use std::time::Duration;

/// Timing of uploads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ProtocolConfig {
    /// How long to wait for a requested item before asking again (default 1 s: between the
    /// mavlink.io recommendation of 250 ms and ArduPilot's practice, for 57 600-baud radios).
    pub item_timeout: Duration,
    /// Re-requests of one item before the upload is cancelled (default 5, as QGC and mavlink.io).
    pub max_retries: u8,
}

impl Default for ProtocolConfig {
    fn default() -> Self {
        Self {
            item_timeout: Duration::from_secs(1),
            max_retries: 5,
        }
    }
}

/// `timeout` after `now`, saturating at [`Duration::MAX`]: the caller's epoch is its own, so any
/// `now` is valid and must not overflow (`+` on `Duration` panics).
fn deadline_after(now: Duration, timeout: Duration) -> Duration {
    now.saturating_add(timeout)
}

#[derive(Debug, Clone)]
struct Upload {
    peer: Peer,
    count: u16,
    items: Vec<crate::item::Item>,
    deadline: Duration,
    retries: u8,
}

/// One mission-protocol state machine, parameterised by its mission type.
#[derive(Debug, Clone)]
pub struct Machine {
    mission_type: MissionType,
    config: ProtocolConfig,
    plan: Plan,
    upload: Option<Upload>,
    /// The final ACK of the last accepted upload, re-sent if its last item arrives again.
    last_ack: Option<(Peer, u16, Ack)>,
    stats: Stats,
}

impl Machine {
    /// A machine for `mission_type` holding `plan` (e.g. loaded from disk).
    #[must_use]
    pub fn new(mission_type: MissionType, plan: Plan, config: ProtocolConfig) -> Self {
        Self {
            mission_type,
            config,
            plan,
            upload: None,
            last_ack: None,
            stats: Stats::default(),
        }
    }

    /// The stored plan.
    #[must_use]
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The counters.
    #[must_use]
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// The peer an upload is in progress with, if any.
    #[must_use]
    pub fn uploading_from(&self) -> Option<Peer> {
        self.upload.as_ref().map(|u| u.peer)
    }

    /// The next deadline at which [`Machine::poll`] has work (an item re-request or a stall).
    #[must_use]
    pub fn poll_at(&self) -> Option<Duration> {
        self.upload.as_ref().map(|u| u.deadline)
    }

    /// Handles one message of this machine's mission type from `from` at `now` (time since the
    /// caller's epoch), checking received items with `validator`.
    pub fn handle(
        &mut self,
        from: Peer,
        msg: Incoming,
        now: Duration,
        validator: &Validator<'_>,
    ) -> Vec<Output> {
        let mut out = Vec::new();
        match msg {
            Incoming::Count(c) => self.on_count(from, c.count, now, validator, &mut out),
            Incoming::Item(w) => self.on_item(from, &w, now, validator, &mut out),
            Incoming::RequestList(_) => {
                let count = Count {
                    count: u16::try_from(self.plan.items.len()).unwrap_or(u16::MAX),
                    mission_type: self.mission_type as u8,
                    opaque_id: self.plan.opaque_id(),
                };
                out.push(Output::Send {
                    to: from,
                    msg: Outgoing::Count(count),
                });
            }
            Incoming::RequestInt(r) | Incoming::Request(r) => {
                self.on_request(from, r.seq, &mut out)
            }
            Incoming::Ack(a) => {
                let cancels = self.upload.as_ref().is_some_and(|u| u.peer == from)
                    && a.result != MissionResult::Accepted;
                if cancels {
                    self.upload = None;
                    self.text(
                        &mut out,
                        Severity::Warning,
                        format!(
                            "upload cancelled by the ground station ({})",
                            a.result.mavlink_name()
                        ),
                    );
                }
                // Otherwise the end of a download: nothing to do.
            }
            Incoming::ClearAll(_) => {
                if let Some(busy) = self.busy_with_other(from) {
                    self.deny(from, busy, &mut out);
                } else {
                    self.upload = None;
                    self.commit(from, None, Vec::new(), &mut out);
                }
            }
        }
        out
    }

    /// Re-requests overdue items and cancels stalled uploads; call at [`Machine::poll_at`].
    pub fn poll(&mut self, now: Duration) -> Vec<Output> {
        let mut out = Vec::new();
        let Some(up) = self.upload.as_mut() else {
            return out;
        };
        if now < up.deadline {
            return out;
        }
        let seq = u16::try_from(up.items.len()).unwrap_or(u16::MAX);
        if up.retries < self.config.max_retries {
            up.retries += 1;
            up.deadline = deadline_after(now, self.config.item_timeout);
            self.stats.retries += 1;
            let to = up.peer;
            out.push(self.request(to, seq));
        } else {
            let (peer, count) = (up.peer, up.count);
            self.upload = None;
            self.stats.timeouts += 1;
            out.push(self.ack(peer, MissionResult::OperationCancelled, 0));
            self.text(
                &mut out,
                Severity::Error,
                format!(
                    "upload timed out: no item {seq} of {count} after {} requests; plan unchanged",
                    u16::from(self.config.max_retries) + 1
                ),
            );
        }
        out
    }

    fn on_count(
        &mut self,
        from: Peer,
        count: u16,
        now: Duration,
        v: &Validator<'_>,
        out: &mut Vec<Output>,
    ) {
        if let Some(busy) = self.busy_with_other(from) {
            return self.deny(from, busy, out);
        }
        // A new COUNT from the same peer restarts its transfer.
        self.upload = None;
        if count > v.config.max_items {
            self.stats.rejected += 1;
            out.push(self.ack(from, MissionResult::NoSpace, 0));
            return self.text(
                out,
                Severity::Error,
                format!(
                    "{count} items do not fit (at most {}); plan unchanged",
                    v.config.max_items
                ),
            );
        }
        if count == 0 {
            // mavlink.io: uploading an empty plan is the same as clearing it.
            return self.commit(from, None, Vec::new(), out);
        }
        self.upload = Some(Upload {
            peer: from,
            count,
            items: Vec::with_capacity(usize::from(count)),
            deadline: deadline_after(now, self.config.item_timeout),
            retries: 0,
        });
        out.push(self.request(from, 0));
    }

    fn on_item(
        &mut self,
        from: Peer,
        w: &ItemInt,
        now: Duration,
        v: &Validator<'_>,
        out: &mut Vec<Output>,
    ) {
        let Some(up) = self.upload.as_mut().filter(|u| u.peer == from) else {
            match self.last_ack {
                // Our final ACK was lost and the ground station repeats the last item.
                Some((peer, seq, ack)) if peer == from && seq == w.seq => {
                    out.push(Output::Send {
                        to: from,
                        msg: Outgoing::Ack(ack),
                    });
                }
                _ => self.stats.ignored += 1,
            }
            return;
        };
        let expected = u16::try_from(up.items.len()).unwrap_or(u16::MAX);
        if w.seq < expected {
            self.stats.duplicates += 1;
            return;
        }
        if w.seq != expected {
            // mavlink.io: an out-of-sequence item is dropped and the expected one re-requested;
            // like ArduPilot we also say so with MAV_MISSION_INVALID_SEQUENCE.
            let count = up.count;
            up.deadline = deadline_after(now, self.config.item_timeout);
            self.stats.rejected += 1;
            out.push(self.ack(from, MissionResult::InvalidSequence, 0));
            self.text(
                out,
                Severity::Warning,
                format!(
                    "item {} out of sequence (expected {expected} of {count}); re-requesting",
                    w.seq
                ),
            );
            out.push(self.request(from, expected));
            return;
        }
        let count = up.count;
        let checked = codec::decode(w, self.mission_type).and_then(|item| {
            v.check_item(self.mission_type, w.seq, count, &item, &up.items)
                .map(|()| item)
        });
        let item = match checked {
            Ok(item) => item,
            Err(rej) => return self.reject(from, Some(w.seq), &rej, out),
        };
        up.items.push(item);
        up.retries = 0;
        up.deadline = deadline_after(now, self.config.item_timeout);
        if w.seq + 1 < count {
            out.push(self.request(from, w.seq + 1));
            return;
        }
        let Some(done) = self.upload.take() else {
            return;
        };
        if let Err(rej) = v.check_plan(self.mission_type, &done.items) {
            return self.reject(from, None, &rej, out);
        }
        self.commit(from, Some(w.seq), done.items, out);
    }

    fn on_request(&mut self, from: Peer, seq: u16, out: &mut Vec<Output>) {
        match self.plan.items.get(usize::from(seq)) {
            Some(item) => {
                let w = codec::encode(item, seq, self.mission_type);
                out.push(Output::Send {
                    to: from,
                    msg: Outgoing::Item(w),
                });
            }
            None => {
                out.push(self.ack(from, MissionResult::InvalidSequence, 0));
                let n = self.plan.items.len();
                self.text(
                    out,
                    Severity::Warning,
                    format!("item {seq} requested but the plan has {n} items"),
                );
            }
        }
    }

    fn reject(&mut self, from: Peer, seq: Option<u16>, rej: &Rejection, out: &mut Vec<Output>) {
        self.upload = None;
        self.stats.rejected += 1;
        out.push(self.ack(from, rej.result, 0));
        let what = seq.map_or_else(|| "plan".to_string(), |s| format!("item {s}"));
        self.text(
            out,
            Severity::Error,
            format!("{what} rejected: {}; plan unchanged", rej.reason),
        );
    }

    fn commit(
        &mut self,
        from: Peer,
        last_seq: Option<u16>,
        items: Vec<crate::item::Item>,
        out: &mut Vec<Output>,
    ) {
        self.plan.replace(items);
        let id = self.plan.opaque_id();
        let ack = Ack {
            result: MissionResult::Accepted,
            mission_type: self.mission_type as u8,
            opaque_id: id,
        };
        self.last_ack = last_seq.map(|s| (from, s, ack));
        out.push(Output::Send {
            to: from,
            msg: Outgoing::Ack(ack),
        });
        out.push(Output::PlanChanged {
            mission_type: self.mission_type,
            opaque_id: id,
        });
        let n = self.plan.items.len();
        let words = if n == 0 {
            "cleared".to_string()
        } else {
            format!("{n} items accepted")
        };
        self.text(out, Severity::Info, words);
    }

    fn busy_with_other(&self, from: Peer) -> Option<Peer> {
        self.upload.as_ref().map(|u| u.peer).filter(|p| *p != from)
    }

    fn deny(&mut self, from: Peer, busy: Peer, out: &mut Vec<Output>) {
        self.stats.rejected += 1;
        out.push(self.ack(from, MissionResult::Denied, 0));
        self.text(
            out,
            Severity::Warning,
            format!(
                "busy: upload from system {} component {} in progress",
                busy.system, busy.component
            ),
        );
    }

    fn request(&self, to: Peer, seq: u16) -> Output {
        Output::Send {
            to,
            msg: Outgoing::RequestInt(Request {
                seq,
                mission_type: self.mission_type as u8,
            }),
        }
    }

    fn ack(&self, to: Peer, result: MissionResult, opaque_id: u32) -> Output {
        Output::Send {
            to,
            msg: Outgoing::Ack(Ack {
                result,
                mission_type: self.mission_type as u8,
                opaque_id,
            }),
        }
    }

    fn text(&self, out: &mut Vec<Output>, severity: Severity, words: String) {
        let noun = match self.mission_type {
            MissionType::Mission => "Mission",
            MissionType::Fence => "Fence",
            MissionType::Rally => "Rally",
        };
        out.push(Output::StatusText {
            severity,
            text: format!("{noun}: {words}"),
        });
    }
}
