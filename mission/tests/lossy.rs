//! Uploads over a lossy link (seeded drop patterns both ways) with a QGC-like client that re-sends
//! MISSION_COUNT when the vehicle stays silent: the plan is either exactly the uploaded one (and
//! the server said MAV_MISSION_ACCEPTED) or unchanged.

mod common;

use common::*;
use mission::wire::{Incoming, ItemInt, MissionResult, MissionType, Outgoing};
use mission::{Output, Plans, ProtocolConfig, Server, Validator};
use proptest::prelude::*;

/// Runs one upload of `items`; `drop` says, message by message, whether the link loses it.
/// Returns (server accepted, client saw the ACK).
fn run(s: &mut Server, items: &[ItemInt], drop: &[bool]) -> (bool, bool) {
    let v = Validator::new();
    let mut k = 0usize;
    let mut lost = || {
        k += 1;
        drop.get(k - 1).copied().unwrap_or(false)
    };
    let n = u16::try_from(items.len()).expect("few items");
    let (mut accepted, mut client_done) = (false, false);
    // Like MAVSDK / QGC: 1.5 s without an answer → re-send (5 times): the last item if it was
    // sent (its ACK may be lost), else MISSION_COUNT.
    let mut client_deadline = 0u64;
    let mut retries = 0;
    let mut last_sent: Option<u16> = None;
    let mut started = false;
    for step in 0..400u64 {
        let now = step * 100;
        let mut to_client = Vec::new();
        if !started || (!client_done && now >= client_deadline && retries < 5) {
            if started {
                retries += 1;
            }
            started = true;
            client_deadline = now + 1_500;
            let msg = match last_sent {
                Some(seq) if seq + 1 == n => Incoming::Item(items[usize::from(seq)]),
                _ => count(n, MissionType::Mission),
            };
            if !lost() {
                to_client.extend(s.handle(GCS, msg, ms(now), &v));
            }
        }
        if s.poll_at().is_some_and(|t| t <= ms(now)) {
            to_client.extend(s.poll(ms(now)));
        }
        // Deliver the server's messages; the client answers requests at once.
        while let Some(o) = to_client.pop() {
            let Output::Send { msg, .. } = o else {
                continue;
            };
            if lost() {
                continue;
            }
            match msg {
                Outgoing::RequestInt(r) => {
                    client_deadline = now + 1_500;
                    retries = 0;
                    if let Some(item) = items.get(usize::from(r.seq)) {
                        last_sent = Some(r.seq);
                        if !lost() {
                            to_client.extend(s.handle(GCS, Incoming::Item(*item), ms(now), &v));
                        }
                    }
                }
                Outgoing::Ack(a) if a.result == MissionResult::Accepted => client_done = true,
                _ => {}
            }
        }
        accepted = s.plan(MissionType::Mission).items.len() == items.len();
        if client_done {
            break;
        }
    }
    (accepted, client_done)
}

fn items() -> Vec<ItemInt> {
    (0..6u16)
        .map(|i| local_wp(i, f64::from(i), 2.0 * f64::from(i), f32::NAN))
        .collect()
}

#[test]
fn every_third_message_lost_still_uploads_exactly() {
    let mut s = Server::new(Plans::default(), ProtocolConfig::default());
    let drop: Vec<bool> = (0..1000).map(|i| i % 3 == 2).collect();
    let (accepted, client_done) = run(&mut s, &items(), &drop);
    assert!(accepted && client_done);
    let v = Validator::new();
    let back = download(&mut s, MissionType::Mission, &v);
    assert!(items().iter().zip(&back).all(|(a, b)| a.same_bits(b)));
    assert!(
        s.stats(MissionType::Mission).retries > 0,
        "losses were repaired by re-requests"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(3), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn lossy_upload_is_all_or_nothing(drop in prop::collection::vec(prop::bool::weighted(0.3), 600)) {
        let mut s = Server::new(Plans::default(), ProtocolConfig::default());
        let v = Validator::new();
        // An earlier mission that must survive a failed upload untouched.
        upload(&mut s, &items()[..2], MissionType::Mission, &v);
        let before = s.plans();
        let (_, client_done) = run(&mut s, &items(), &drop);
        let now = s.plans();
        if now != before {
            prop_assert_eq!(now.mission.items.len(), 6);
            let back = download(&mut s, MissionType::Mission, &v);
            prop_assert!(items().iter().zip(&back).all(|(a, b)| a.same_bits(b)));
        }
        if client_done {
            prop_assert!(now != before, "the client saw ACCEPTED, so the plan is the new one");
        }
    }
}
