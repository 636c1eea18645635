//! Property: MISSION_ITEM_INT → Item → MISSION_ITEM_INT is bit-exact for valid fence items
//! (polygon vertices and circles, inclusion and exclusion) and rally points in every accepted
//! frame, local NED included, which `.plan` files cannot hold (`roundtrip.rs` covers the mission
//! plan's items and the files).

use mission::wire::{cmd, ItemInt, MissionType};
use mission::{codec, Item};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn frame() -> impl Strategy<Value = u8> {
    prop::sample::select(vec![0u8, 1, 3, 5, 6])
}

/// (command, param1, param2) of a valid fence item; exclusion items carry group 0.
fn fence_params() -> impl Strategy<Value = (u16, f32, f32)> {
    let group = (0u8..=255).prop_map(f32::from);
    prop_oneof![
        (3u16..40, group.clone()).prop_map(|(n, g)| (
            cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION,
            f32::from(n),
            g
        )),
        (3u16..40).prop_map(|n| (cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION, f32::from(n), 0.0)),
        (0.01f32..500.0, group).prop_map(|(r, g)| (cmd::NAV_FENCE_CIRCLE_INCLUSION, r, g)),
        (0.01f32..500.0).prop_map(|r| (cmd::NAV_FENCE_CIRCLE_EXCLUSION, r, 0.0)),
    ]
}

fn wire(
    mission_type: MissionType,
    (command, param1, param2): (u16, f32, f32),
    frame: u8,
    (x, y, z): (i32, i32, f32),
    seq: u16,
) -> ItemInt {
    ItemInt {
        seq,
        frame,
        command,
        current: u8::from(seq == 0),
        autocontinue: 1,
        param1,
        param2,
        x,
        y,
        z,
        mission_type: mission_type as u8,
        ..ItemInt::default()
    }
}

fn xyz() -> impl Strategy<Value = (i32, i32, f32)> {
    (
        -900_000_000i32..=900_000_000,
        -1_800_000_000i32..=1_800_000_000,
        -100.0f32..100.0,
    )
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: RngSeed::Fixed(21),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn fence_items_decode_encode_exactly(p in fence_params(), f in frame(), xyz in xyz(), seq in 0u16..100) {
        let w = wire(MissionType::Fence, p, f, xyz, seq);
        let item = codec::decode(&w, MissionType::Fence).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let is_fence = matches!(item, Item::FenceVertex { .. } | Item::FenceCircle { .. });
        prop_assert!(is_fence, "{:?}", item);
        let back = codec::encode(&item, seq, MissionType::Fence);
        prop_assert!(back.same_bits(&w), "sent {:?}\ngot  {:?}", w, back);
    }

    #[test]
    fn rally_points_decode_encode_exactly(f in frame(), xyz in xyz(), seq in 0u16..100) {
        let w = wire(MissionType::Rally, (cmd::NAV_RALLY_POINT, 0.0, 0.0), f, xyz, seq);
        let item = codec::decode(&w, MissionType::Rally).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let is_rally = matches!(item, Item::Rally { .. });
        prop_assert!(is_rally, "{:?}", item);
        let back = codec::encode(&item, seq, MissionType::Rally);
        prop_assert!(back.same_bits(&w), "sent {:?}\ngot  {:?}", w, back);
    }
}
