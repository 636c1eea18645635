//! The upload / download / clear state machine: happy paths, retries, stalls, restarts,
//! duplicates, out-of-sequence items, wrong counts and busy peers.

mod common;

use common::*;
use mission::wire::{
    cmd, frame, Ack, Incoming, ItemInt, MissionResult, MissionType, Request, TypeOnly,
};
use mission::{Output, Plans, ProtocolConfig, Server, Validator};

fn server() -> Server {
    Server::new(Plans::default(), ProtocolConfig::default())
}

fn three_items() -> Vec<ItemInt> {
    vec![
        local_wp(0, 1.0, 1.0, f32::NAN),
        local_wp(1, 3.0, 6.0, f32::NAN),
        local_wp(2, 8.0, 9.0, 90.0),
    ]
}

#[test]
fn upload_then_download_is_identical() {
    let mut s = server();
    let v = Validator::new();
    let out = upload(&mut s, &three_items(), MissionType::Mission, &v);
    let ack = acks(&out);
    assert_eq!(ack.len(), 1, "{out:?}");
    assert_eq!(ack[0].result, MissionResult::Accepted);
    assert_eq!(ack[0].opaque_id, 1);
    assert!(out.contains(&Output::PlanChanged {
        mission_type: MissionType::Mission,
        opaque_id: 1
    }));
    let back = download(&mut s, MissionType::Mission, &v);
    for (a, b) in three_items().iter().zip(&back) {
        assert!(a.same_bits(b), "uploaded {a:?}\ndownloaded {b:?}");
    }
    assert_eq!(back.len(), 3);
    // The dock is the last waypoint with its heading.
    let dock = s.plan(MissionType::Mission).final_dock(true).unwrap();
    assert!(
        (dock.yaw_rad.unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "rad"
    );
}

#[test]
fn global_relative_alt_int_items_round_trip_exactly() {
    let mut s = server();
    let v = Validator::new();
    let items: Vec<ItemInt> = (0..3u16)
        .map(|seq| ItemInt {
            seq,
            frame: frame::GLOBAL_RELATIVE_ALT_INT,
            command: cmd::NAV_WAYPOINT,
            current: u8::from(seq == 0),
            autocontinue: 1,
            param1: 0.0,
            param2: 0.5,
            param3: 0.0,
            param4: if seq == 2 { 90.0 } else { f32::NAN },
            x: 634_305_123 + i32::from(seq) * 17,
            y: 104_012_345 - i32::from(seq) * 31,
            z: 0.0,
            mission_type: 0,
        })
        .collect();
    // No origin: global items are refused (they cannot be placed on the map)...
    let out = upload(&mut s, &items, MissionType::Mission, &v);
    assert_eq!(acks(&out)[0].result, MissionResult::UnsupportedFrame);
    assert!(
        texts(&out)[0].contains("no geodetic origin"),
        "{:?}",
        texts(&out)
    );
    // ...with one they are accepted and come back bit for bit.
    let geo = mission::FlatEarth::new(63.43_f64.to_radians(), 10.40_f64.to_radians());
    let v = Validator {
        geo: Some(&geo),
        ..Validator::new()
    };
    let out = upload(&mut s, &items, MissionType::Mission, &v);
    assert_eq!(
        acks(&out)[0].result,
        MissionResult::Accepted,
        "{:?}",
        texts(&out)
    );
    let back = download(&mut s, MissionType::Mission, &v);
    assert_eq!(back.len(), items.len());
    for (a, b) in items.iter().zip(&back) {
        assert!(a.same_bits(b), "uploaded {a:?}\ndownloaded {b:?}");
    }
}

#[test]
fn legacy_request_is_answered_with_item_int_and_bad_seq_with_invalid_sequence() {
    let mut s = server();
    let v = Validator::new();
    upload(&mut s, &three_items(), MissionType::Mission, &v);
    let out = s.handle(
        GCS,
        Incoming::Request(Request {
            seq: 1,
            mission_type: 0,
        }),
        ms(0),
        &v,
    );
    assert!(
        matches!(out.as_slice(), [Output::Send { msg: mission::wire::Outgoing::Item(w), .. }] if w.seq == 1)
    );
    let out = s.handle(
        GCS,
        Incoming::RequestInt(Request {
            seq: 3,
            mission_type: 0,
        }),
        ms(0),
        &v,
    );
    assert_eq!(acks(&out)[0].result, MissionResult::InvalidSequence);
    assert!(texts(&out)[0].contains("item 3 requested but the plan has 3 items"));
}

#[test]
fn lost_request_is_retried_then_stall_cancels_and_keeps_the_plan() {
    let mut s = server();
    let v = Validator::new();
    upload(&mut s, &three_items(), MissionType::Mission, &v);
    let before = s.plans();
    let out = s.handle(GCS, count(2, MissionType::Mission), ms(1_000), &v);
    assert_eq!(requests(&out), vec![0]);
    assert_eq!(s.poll_at(), Some(ms(2_000)));
    assert!(s.poll(ms(1_999)).is_empty(), "not due yet");
    for k in 1..=5u64 {
        let out = s.poll(ms(1_000 + 1_000 * k));
        assert_eq!(requests(&out), vec![0], "retry {k}");
    }
    let out = s.poll(ms(7_000));
    assert_eq!(acks(&out)[0].result, MissionResult::OperationCancelled);
    assert!(texts(&out)[0].contains("timed out"), "{:?}", texts(&out));
    assert_eq!(s.poll_at(), None);
    assert_eq!(s.plans(), before, "stored plan unchanged");
    assert_eq!(s.stats(MissionType::Mission).retries, 5);
    assert_eq!(s.stats(MissionType::Mission).timeouts, 1);
}

#[test]
fn duplicates_are_fine_and_a_new_count_restarts() {
    let mut s = server();
    let v = Validator::new();
    let items = three_items();
    s.handle(GCS, count(3, MissionType::Mission), ms(0), &v);
    let out = s.handle(GCS, Incoming::Item(items[0]), ms(1), &v);
    assert_eq!(requests(&out), vec![1]);
    let out = s.handle(GCS, Incoming::Item(items[0]), ms(2), &v);
    assert!(out.is_empty(), "duplicate ignored: {out:?}");
    assert_eq!(s.stats(MissionType::Mission).duplicates, 1);
    // Restart with a two-item mission mid-transfer.
    let out = s.handle(GCS, count(2, MissionType::Mission), ms(3), &v);
    assert_eq!(requests(&out), vec![0]);
    s.handle(GCS, Incoming::Item(items[0]), ms(4), &v);
    let out = s.handle(GCS, Incoming::Item(items[1]), ms(5), &v);
    assert_eq!(acks(&out)[0].result, MissionResult::Accepted);
    assert_eq!(s.plan(MissionType::Mission).items.len(), 2);
}

#[test]
fn out_of_sequence_item_is_refused_by_name_and_the_expected_one_re_requested() {
    let mut s = server();
    let v = Validator::new();
    let items = three_items();
    s.handle(GCS, count(3, MissionType::Mission), ms(0), &v);
    let out = s.handle(GCS, Incoming::Item(items[2]), ms(1), &v);
    assert_eq!(acks(&out)[0].result, MissionResult::InvalidSequence);
    assert!(
        texts(&out)[0].contains("item 2 out of sequence (expected 0 of 3)"),
        "{:?}",
        texts(&out)
    );
    assert_eq!(requests(&out), vec![0]);
    assert!(
        s.plan(MissionType::Mission).items.is_empty(),
        "nothing stored"
    );
    // Beyond the count, too.
    let out = s.handle(
        GCS,
        Incoming::Item(ItemInt { seq: 9, ..items[0] }),
        ms(2),
        &v,
    );
    assert_eq!(acks(&out)[0].result, MissionResult::InvalidSequence);
}

#[test]
fn too_many_items_get_no_space() {
    let mut s = server();
    let v = Validator::new();
    let out = s.handle(GCS, count(1001, MissionType::Mission), ms(0), &v);
    assert_eq!(acks(&out)[0].result, MissionResult::NoSpace);
    assert!(texts(&out)[0].contains("1001 items do not fit (at most 1000)"));
    assert!(requests(&out).is_empty());
}

#[test]
fn a_second_ground_station_is_denied_while_one_uploads() {
    let mut s = server();
    let v = Validator::new();
    s.handle(GCS, count(3, MissionType::Mission), ms(0), &v);
    let out = s.handle(OTHER, count(1, MissionType::Mission), ms(1), &v);
    assert_eq!(acks(&out)[0].result, MissionResult::Denied);
    assert!(texts(&out)[0].contains("system 255 component 190"));
    let out = s.handle(
        OTHER,
        Incoming::ClearAll(TypeOnly {
            mission_type: MissionType::ALL,
        }),
        ms(1),
        &v,
    );
    assert_eq!(acks(&out)[0].result, MissionResult::Denied);
    // Downloads are always answered.
    let out = s.handle(
        OTHER,
        Incoming::RequestList(TypeOnly { mission_type: 0 }),
        ms(1),
        &v,
    );
    assert!(matches!(out.as_slice(), [Output::Send { to, .. }] if *to == OTHER));
}

#[test]
fn clear_all_and_empty_upload_clear_and_bump_ids() {
    let mut s = server();
    let v = Validator::new();
    upload(&mut s, &three_items(), MissionType::Mission, &v);
    let rally = ItemInt {
        command: cmd::NAV_RALLY_POINT,
        param4: 0.0,
        ..local_wp(0, 2.0, 2.0, 0.0)
    };
    upload(&mut s, &[rally], MissionType::Rally, &v);
    assert_eq!(s.plan(MissionType::Rally).items.len(), 1);
    let out = s.handle(
        GCS,
        Incoming::ClearAll(TypeOnly {
            mission_type: MissionType::ALL,
        }),
        ms(0),
        &v,
    );
    assert_eq!(
        acks(&out),
        vec![Ack {
            result: MissionResult::Accepted,
            mission_type: 255,
            opaque_id: 0
        }]
    );
    assert_eq!(
        out.iter()
            .filter(|o| matches!(o, Output::PlanChanged { .. }))
            .count(),
        3
    );
    assert!(s.plans().mission.items.is_empty() && s.plans().rally.items.is_empty());
    assert_eq!(s.plan(MissionType::Mission).generation, 2);
    upload(&mut s, &three_items(), MissionType::Mission, &v);
    let out = s.handle(GCS, count(0, MissionType::Mission), ms(0), &v);
    assert_eq!(acks(&out)[0].result, MissionResult::Accepted);
    assert!(s.plan(MissionType::Mission).items.is_empty());
    assert_eq!(s.plan(MissionType::Mission).generation, 4);
}

#[test]
fn repeated_last_item_after_success_gets_the_ack_again() {
    let mut s = server();
    let v = Validator::new();
    let items = three_items();
    let first = acks(&upload(&mut s, &items, MissionType::Mission, &v));
    let out = s.handle(GCS, Incoming::Item(items[2]), ms(20), &v);
    assert_eq!(acks(&out), first);
    assert_eq!(
        s.plan(MissionType::Mission).generation,
        1,
        "not stored twice"
    );
}

#[test]
fn ground_station_cancel_ends_the_upload() {
    let mut s = server();
    let v = Validator::new();
    s.handle(GCS, count(3, MissionType::Mission), ms(0), &v);
    let cancel = Ack {
        result: MissionResult::OperationCancelled,
        mission_type: 0,
        opaque_id: 0,
    };
    let out = s.handle(GCS, Incoming::Ack(cancel), ms(1), &v);
    assert!(texts(&out)[0].contains("cancelled by the ground station"));
    assert_eq!(s.poll_at(), None);
}

#[test]
fn unknown_mission_type_is_an_error() {
    let mut s = server();
    let v = Validator::new();
    let out = s.handle(
        GCS,
        Incoming::Count(mission::wire::Count {
            count: 1,
            mission_type: 7,
            opaque_id: 0,
        }),
        ms(0),
        &v,
    );
    assert_eq!(acks(&out)[0].result, MissionResult::Error);
    assert!(texts(&out)[0].contains("unknown mission type 7"));
}

#[test]
fn fence_polygon_and_circle_upload_and_incomplete_polygon_is_refused() {
    let mut s = server();
    let v = Validator::new();
    let vertex = |seq: u16, n: f64, e: f64, count: f32| ItemInt {
        command: cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
        param1: count,
        param4: 0.0,
        ..local_wp(seq, n, e, 0.0)
    };
    let circle = ItemInt {
        command: cmd::NAV_FENCE_CIRCLE_INCLUSION,
        param1: 30.0,
        param4: 0.0,
        ..local_wp(3, 10.0, 10.0, 0.0)
    };
    let good = vec![
        vertex(0, 1.0, 1.0, 3.0),
        vertex(1, 2.0, 1.0, 3.0),
        vertex(2, 2.0, 2.0, 3.0),
        circle,
    ];
    let out = upload(&mut s, &good, MissionType::Fence, &v);
    assert_eq!(
        acks(&out)[0].result,
        MissionResult::Accepted,
        "{:?}",
        texts(&out)
    );
    let back = download(&mut s, MissionType::Fence, &v);
    for (a, b) in good.iter().zip(&back) {
        let a = ItemInt {
            mission_type: 1,
            ..*a
        };
        assert!(a.same_bits(b), "{a:?}\n{b:?}");
    }
    // A polygon that announces 4 vertices but the plan ends after 2.
    let bad = vec![vertex(0, 1.0, 1.0, 4.0), vertex(1, 2.0, 1.0, 4.0)];
    let out = upload(&mut s, &bad, MissionType::Fence, &v);
    assert_eq!(acks(&out)[0].result, MissionResult::InvalidParam1);
    assert!(
        texts(&out)[0].contains("needs 4 vertices but only 2 items remain"),
        "{:?}",
        texts(&out)
    );
    assert_eq!(s.plan(MissionType::Fence).items.len(), 4, "fence unchanged");
    // A mission command in a fence plan.
    let out = upload(
        &mut s,
        &[local_wp(0, 1.0, 1.0, f32::NAN)],
        MissionType::Fence,
        &v,
    );
    assert_eq!(acks(&out)[0].result, MissionResult::Unsupported);
    assert!(texts(&out)[0].contains("command 16 is not supported in a fence plan"));
}

#[test]
fn times_near_duration_max_saturate_instead_of_panicking() {
    // Found by fuzz/fuzz_targets/mission_server.rs (arbitrary times): `now + item_timeout`
    // overflowed and panicked.
    let mut s = server();
    let v = Validator::new();
    let late = std::time::Duration::MAX - ms(10);
    let out = s.handle(GCS, count(2, MissionType::Mission), late, &v);
    assert_eq!(requests(&out), vec![0]);
    assert_eq!(
        s.poll_at(),
        Some(std::time::Duration::MAX),
        "deadline saturates"
    );
    let item = three_items()[0];
    let out = s.handle(GCS, Incoming::Item(item), late, &v);
    assert_eq!(requests(&out), vec![1]);
    let out = s.poll(std::time::Duration::MAX);
    assert_eq!(
        requests(&out),
        vec![1],
        "re-requested at the saturated deadline"
    );
    assert!(s.plans().mission.items.is_empty(), "nothing stored yet");
}
