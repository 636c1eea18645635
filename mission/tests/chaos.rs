//! Random message sequences from two ground stations (seeded): the server never panics, a plan
//! changes only together with an accepted MISSION_ACK and a PlanChanged event, and every ACK
//! goes to the peer that caused it.

mod common;

use common::*;
use mission::wire::{
    cmd, Ack, Count, Incoming, ItemInt, MissionResult, Outgoing, Request, TypeOnly,
};
use mission::{Output, Plans, ProtocolConfig, Server, Validator};
use proptest::prelude::*;

fn mission_type() -> impl Strategy<Value = u8> {
    prop_oneof![8 => 0u8..3, 1 => Just(255u8), 1 => any::<u8>()]
}

fn item() -> impl Strategy<Value = ItemInt> {
    (
        0u16..6,
        prop::sample::select(vec![0u8, 1, 2, 3, 5, 6, 8]),
        prop::sample::select(vec![
            cmd::NAV_WAYPOINT,
            cmd::NAV_DOCK,
            cmd::DO_JUMP,
            cmd::NAV_RALLY_POINT,
            5001,
            17,
        ]),
        prop_oneof![Just(f32::NAN), Just(f32::INFINITY), -10.0f32..200.0],
        0i32..200_000,
        0i32..200_000,
        mission_type(),
    )
        .prop_map(|(seq, frame, command, p, x, y, mission_type)| ItemInt {
            seq,
            frame,
            command,
            param1: p.abs().min(4.0).floor(),
            param4: p,
            x,
            y,
            mission_type,
            ..ItemInt::default()
        })
}

fn message() -> impl Strategy<Value = Incoming> {
    prop_oneof![
        2 => (0u16..6, mission_type()).prop_map(|(count, mission_type)| Incoming::Count(Count { count, mission_type, opaque_id: 0 })),
        5 => item().prop_map(Incoming::Item),
        1 => mission_type().prop_map(|mission_type| Incoming::RequestList(TypeOnly { mission_type })),
        1 => (0u16..8, mission_type()).prop_map(|(seq, mission_type)| Incoming::RequestInt(Request { seq, mission_type })),
        1 => (0u16..8, mission_type()).prop_map(|(seq, mission_type)| Incoming::Request(Request { seq, mission_type })),
        1 => (0u8..16, mission_type()).prop_map(|(r, mission_type)| Incoming::Ack(Ack {
            result: MissionResult::from_u8(r).unwrap_or(MissionResult::Error), mission_type, opaque_id: 0 })),
        1 => mission_type().prop_map(|mission_type| Incoming::ClearAll(TypeOnly { mission_type })),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, rng_seed: proptest::test_runner::RngSeed::Fixed(11), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn plans_change_only_with_an_accepted_ack(steps in prop::collection::vec((any::<bool>(), message(), 0u64..1500), 1..60)) {
        let map = Harbour;
        let v = Validator { map: Some(&map), ..Validator::new() };
        let mut s = Server::new(Plans::default(), ProtocolConfig::default());
        let mut now = 0u64;
        for (other, msg, dt) in steps {
            now += dt;
            let peer = if other { OTHER } else { GCS };
            let before = s.plans();
            let polled = s.poll(ms(now));
            prop_assert_eq!(s.plans(), before.clone(), "poll never changes a plan");
            let poll_events = polled.iter().filter(|o| matches!(o, Output::PlanChanged { .. })).count();
            prop_assert_eq!(poll_events, 0, "poll emits no PlanChanged");
            let out = s.handle(peer, msg, ms(now), &v);
            let changed = s.plans() != before;
            let events = out.iter().filter(|o| matches!(o, Output::PlanChanged { .. })).count();
            let accepted = out.iter().any(|o| matches!(o,
                Output::Send { to, msg: Outgoing::Ack(a) } if a.result == MissionResult::Accepted && *to == peer));
            if changed {
                prop_assert!(events > 0 && accepted, "plan changed silently: {:?} -> {:?}", msg, out);
            }
            if events > 0 {
                prop_assert!(accepted, "PlanChanged without ACK: {:?}", out);
            }
            for o in &out {
                if let Output::Send { to, .. } = o {
                    prop_assert_eq!(*to, peer, "reply to the sender only");
                }
            }
            if let Some(t) = s.poll_at() {
                prop_assert!(t > ms(now), "deadline in the future");
            }
        }
    }
}
