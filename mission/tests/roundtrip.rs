//! Properties: MISSION_ITEM_INT → Item → MISSION_ITEM_INT is bit-exact for positional items
//! (a download returns what was uploaded); `parse(emit(x)) == x` for `QGC WPL 110` and `.plan`.
#![allow(clippy::unwrap_used)] // test generators

mod common;

use mission::file::qgc_plan::{self, PlanFile};
use mission::file::wpl::{self, Home, HomeLine};
use mission::wire::{cmd, ItemInt, MissionType};
use mission::{codec, Item};
use proptest::prelude::*;

fn param() -> impl Strategy<Value = f32> {
    prop_oneof![
        Just(f32::NAN),
        Just(0.0f32),
        Just(-1.0f32),
        Just(-2.0f32),
        (0u8..5).prop_map(f32::from),
        0.0f32..500.0,
        -180.0f32..180.0,
    ]
}

/// Any MISSION_ITEM_INT of the mission plan's commands, in any accepted frame.
fn wire_item() -> impl Strategy<Value = ItemInt> {
    let commands = prop::sample::select(vec![
        cmd::NAV_WAYPOINT,
        cmd::NAV_DOCK,
        cmd::NAV_TAKEOFF,
        cmd::NAV_RETURN_TO_LAUNCH,
        cmd::DO_CHANGE_SPEED,
        cmd::NAV_DELAY,
        cmd::CONDITION_DELAY,
        cmd::DO_JUMP,
    ]);
    let frames = prop::sample::select(vec![0u8, 1, 2, 3, 5, 6]);
    (
        commands,
        frames,
        (param(), param(), param(), param()),
        -900_000_000i32..=900_000_000,
        -1_800_000_000i32..=1_800_000_000,
        -100.0f32..100.0,
    )
        .prop_map(|(command, frame, (p1, p2, p3, p4), x, y, z)| ItemInt {
            command,
            frame,
            param1: p1,
            param2: p2,
            param3: p3,
            param4: p4,
            x,
            y,
            z,
            autocontinue: 1,
            ..ItemInt::default()
        })
}

/// Valid waypoints and docks with every wire field meaningful.
fn positional_wire() -> impl Strategy<Value = ItemInt> {
    let frames = prop::sample::select(vec![0u8, 1, 3, 5, 6]);
    let yaw = prop_oneof![Just(f32::NAN), -180.0f32..180.0];
    let optional = |max: f32| prop_oneof![Just(f32::NAN), 0.0f32..max];
    let waypoint = (0.0f32..1000.0, 0.0f32..50.0, -50.0f32..50.0, yaw.clone())
        .prop_map(|(p1, p2, p3, p4)| (cmd::NAV_WAYPOINT, p1, p2, p3, p4));
    let dock = (1u8..5, optional(20.0), optional(2.0), yaw)
        .prop_map(|(side, p2, p3, p4)| (cmd::NAV_DOCK, f32::from(side), p2, p3, p4));
    let dock_by_heading = (optional(20.0), optional(2.0), -180.0f32..180.0)
        .prop_map(|(p2, p3, p4)| (cmd::NAV_DOCK, 0.0, p2, p3, p4));
    (
        prop_oneof![waypoint, dock, dock_by_heading],
        frames,
        -900_000_000i32..=900_000_000,
        -1_800_000_000i32..=1_800_000_000,
        -100.0f32..100.0,
    )
        .prop_map(
            |((command, param1, param2, param3, param4), frame, x, y, z)| ItemInt {
                command,
                frame,
                param1,
                param2,
                param3,
                param4,
                x,
                y,
                z,
                autocontinue: 1,
                ..ItemInt::default()
            },
        )
}

/// Valid mission items (those [`codec::decode`] accepts).
fn items() -> impl Strategy<Value = Vec<Item>> {
    prop::collection::vec(
        wire_item().prop_filter_map("refused by decode", |w| {
            codec::decode(&w, MissionType::Mission).ok()
        }),
        0..8,
    )
}

fn home() -> impl Strategy<Value = Option<Home>> {
    prop::option::of(
        (
            -900_000_000i32..=900_000_000,
            -1_800_000_000i32..=1_800_000_000,
            -50.0f64..50.0,
        )
            .prop_map(|(x, y, alt_m)| Home {
                lat_rad: mav_dialect::units::deg_e7_to_rad(x),
                lon_rad: mav_dialect::units::deg_e7_to_rad(y),
                alt_m,
            }),
    )
}

fn global(cmd_id: u16, frame: u8, param1: f32, x: i32, y: i32, z: f32, t: MissionType) -> Item {
    let w = ItemInt {
        command: cmd_id,
        frame,
        param1,
        x,
        y,
        z,
        ..ItemInt::default()
    };
    codec::decode(&w, t).unwrap()
}

/// Fence items as a `.plan` holds them: polygons (MAV_FRAME_GLOBAL, group 0), then circles.
fn fence() -> impl Strategy<Value = Vec<Item>> {
    let vertex = (
        -900_000_000i32..=900_000_000,
        -1_800_000_000i32..=1_800_000_000,
    );
    let polygon = (any::<bool>(), prop::collection::vec(vertex.clone(), 3..6));
    let circle = (any::<bool>(), vertex, 1.0f32..500.0);
    (
        prop::collection::vec(polygon, 0..3),
        prop::collection::vec(circle, 0..3),
    )
        .prop_map(|(polys, circles)| {
            let mut out = Vec::new();
            for (inclusion, vs) in polys {
                let c = if inclusion {
                    cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION
                } else {
                    cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION
                };
                for (x, y) in &vs {
                    out.push(global(
                        c,
                        0,
                        vs.len() as f32,
                        *x,
                        *y,
                        0.0,
                        MissionType::Fence,
                    ));
                }
            }
            for (inclusion, (x, y), r) in circles {
                let c = if inclusion {
                    cmd::NAV_FENCE_CIRCLE_INCLUSION
                } else {
                    cmd::NAV_FENCE_CIRCLE_EXCLUSION
                };
                out.push(global(c, 0, r, x, y, 0.0, MissionType::Fence));
            }
            out
        })
}

fn rally() -> impl Strategy<Value = Vec<Item>> {
    prop::collection::vec(
        (
            -900_000_000i32..=900_000_000,
            -1_800_000_000i32..=1_800_000_000,
            -50.0f32..50.0,
        )
            .prop_map(|(x, y, z)| {
                global(cmd::NAV_RALLY_POINT, 3, 0.0, x, y, z, MissionType::Rally)
            }),
        0..4,
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(5), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn decode_encode_is_exact_for_waypoints_and_docks(w in positional_wire(), seq in 0u16..100) {
        let w = ItemInt { seq, current: u8::from(seq == 0), ..w };
        let item = codec::decode(&w, MissionType::Mission).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let back = codec::encode(&item, seq, MissionType::Mission);
        prop_assert!(back.same_bits(&w), "sent {:?}\ngot  {:?}", w, back);
    }

    #[test]
    fn decode_encode_decode_is_identity(w in wire_item(), seq in 0u16..100) {
        if let Ok(item) = codec::decode(&w, MissionType::Mission) {
            let back = codec::encode(&item, seq, MissionType::Mission);
            prop_assert_eq!(codec::decode(&back, MissionType::Mission).ok(), Some(item));
        }
    }

    #[test]
    fn wpl_parse_emit_round_trips(items in items(), home in home()) {
        let text = wpl::emit(&items, home.as_ref());
        let mode = if home.is_some() { HomeLine::First } else { HomeLine::Absent };
        let back = wpl::parse(&text, mode).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(back.items, items);
        prop_assert_eq!(back.home, home);
    }

    #[test]
    fn plan_parse_emit_round_trips(mission in items(), fence in fence(), rally in rally(), home in home()) {
        let plan = PlanFile { mission, fence, rally, home };
        let text = qgc_plan::emit(&plan).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let back = qgc_plan::parse(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(back, plan);
    }
}
