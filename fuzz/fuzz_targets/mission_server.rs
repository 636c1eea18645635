//! Fuzzes the mission protocol (`mission::Server` and its three `Machine`s) with sequences of
//! arbitrary `mission::wire::Incoming` messages from three ground stations, `poll` calls and
//! arbitrary times (forwards, backwards, up to `Duration::MAX`), validated like the daemon does
//! against the bundled harbour (`TerrainQuery`) with an arbitrary geodetic origin or none.
//!
//! Invariants: it never panics, and each stored plan is always either the old one or a fully
//! validated new one:
//! - `poll` never changes a plan;
//! - a plan changes only together with a MAV_MISSION_ACCEPTED to the peer that caused it and a
//!   `PlanChanged` event (and a new generation);
//! - an empty new plan comes from MISSION_CLEAR_ALL or MISSION_COUNT 0, a non-empty one from that
//!   peer's MISSION_ITEM_INTs since its last MISSION_COUNT, item i from an item with seq i;
//! - every item of a new plan passes `Validator::check_item` given the items before it, the plan
//!   passes `Validator::check_plan`, holds at most `max_items`, and downloads as itself.
#![no_main]

use autopilot::gcs::terrain_query::TerrainQuery;
use autopilot::world::{bundled, TerrainGrid};
use libfuzzer_sys::arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use mission::wire::{
    cmd, Ack, Count, Incoming, ItemInt, MissionResult, MissionType, Outgoing, Peer, Request,
    TypeOnly,
};
use mission::{
    codec, FlatEarth, Item, Output, Plans, PointNed, ProtocolConfig, Server, ValidationConfig,
    Validator,
};
use std::collections::HashMap;
use std::sync::OnceLock;
use std::time::Duration;

const PEERS: [Peer; 3] = [
    Peer {
        system: 255,
        component: 190,
    },
    Peer {
        system: 254,
        component: 1,
    },
    Peer {
        system: 1,
        component: 0,
    },
];

/// The daemon's validation map: the bundled harbour, the thesis hull, from the map's start.
fn query() -> &'static TerrainQuery<'static> {
    static GRID: OnceLock<(TerrainGrid, PointNed)> = OnceLock::new();
    static QUERY: OnceLock<TerrainQuery<'static>> = OnceLock::new();
    QUERY.get_or_init(|| {
        let (grid, start) = GRID.get_or_init(|| {
            let m = bundled("harbour").expect("the bundled harbour loads");
            let start = PointNed::new(m.info.start.x_m, m.info.start.y_m);
            (m.grid, start)
        });
        TerrainQuery::new(grid, 0.274, *start)
    })
}

fn mission_type(u: &mut Unstructured) -> Result<u8> {
    Ok(match u.int_in_range(0..=9)? {
        0..=4 => 0,
        5 | 6 => 1,
        7 => 2,
        8 => MissionType::ALL,
        _ => u.arbitrary()?,
    })
}

fn param(u: &mut Unstructured) -> Result<f32> {
    Ok(match u.int_in_range(0..=7)? {
        0 => f32::NAN,
        1 => 0.0,
        2 => f32::from(u.int_in_range(0u8..=6)?),
        3 => -1.0,
        4 => f32::INFINITY,
        5 => f32::from(u.int_in_range(-180i16..=180)?),
        _ => u.arbitrary()?,
    })
}

/// x / y: metres × 1e4 inside the 25.6 m harbour, degE7 near the origin, or anything.
fn coordinate(u: &mut Unstructured) -> Result<i32> {
    Ok(match u.int_in_range(0..=3)? {
        0 => u.int_in_range(-10_000..=270_000)?,
        1 => u.int_in_range(-3_000..=3_000)?,
        _ => u.arbitrary()?,
    })
}

fn item(u: &mut Unstructured) -> Result<ItemInt> {
    let command = match u.int_in_range(0..=12)? {
        0 | 1 => cmd::NAV_WAYPOINT,
        2 | 3 => cmd::NAV_DOCK,
        4 => cmd::DO_JUMP,
        5 => cmd::NAV_FENCE_POLYGON_VERTEX_INCLUSION,
        6 => cmd::NAV_FENCE_POLYGON_VERTEX_EXCLUSION,
        7 => cmd::NAV_FENCE_CIRCLE_INCLUSION,
        8 => cmd::NAV_RALLY_POINT,
        9 => *u.choose(&[
            cmd::NAV_TAKEOFF,
            cmd::NAV_RETURN_TO_LAUNCH,
            cmd::DO_CHANGE_SPEED,
            cmd::NAV_DELAY,
            cmd::CONDITION_DELAY,
            cmd::NAV_FENCE_CIRCLE_EXCLUSION,
        ])?,
        _ => u.arbitrary()?,
    };
    let frame = match u.int_in_range(0..=7)? {
        0..=2 => 1,
        3 => 2,
        4 => 0,
        5 => *u.choose(&[3, 5, 6])?,
        _ => u.arbitrary()?,
    };
    Ok(ItemInt {
        seq: small(u)?,
        frame,
        command,
        current: u.arbitrary()?,
        autocontinue: u.arbitrary()?,
        param1: param(u)?,
        param2: param(u)?,
        param3: param(u)?,
        param4: param(u)?,
        x: coordinate(u)?,
        y: coordinate(u)?,
        z: param(u)?,
        mission_type: mission_type(u)?,
    })
}

fn small(u: &mut Unstructured) -> Result<u16> {
    if u.ratio(7, 8)? {
        u.int_in_range(0..=8)
    } else {
        u.arbitrary()
    }
}

fn message(u: &mut Unstructured) -> Result<Incoming> {
    Ok(match u.int_in_range(0..=11)? {
        0..=2 => Incoming::Count(Count {
            count: small(u)?,
            mission_type: mission_type(u)?,
            opaque_id: u.arbitrary()?,
        }),
        3..=7 => Incoming::Item(item(u)?),
        8 => Incoming::RequestList(TypeOnly {
            mission_type: mission_type(u)?,
        }),
        9 => {
            let r = Request {
                seq: small(u)?,
                mission_type: mission_type(u)?,
            };
            if u.arbitrary()? {
                Incoming::RequestInt(r)
            } else {
                Incoming::Request(r)
            }
        }
        10 => Incoming::Ack(Ack {
            result: MissionResult::from_u8(u.int_in_range(0..=15)?).unwrap_or(MissionResult::Error),
            mission_type: mission_type(u)?,
            opaque_id: u.arbitrary()?,
        }),
        _ => Incoming::ClearAll(TypeOnly {
            mission_type: mission_type(u)?,
        }),
    })
}

fn next_time(u: &mut Unstructured, now: Duration) -> Result<Duration> {
    Ok(match u.int_in_range(0..=15)? {
        0..=12 => now.saturating_add(Duration::from_millis(u.int_in_range(0..=2_500)?)),
        13 => now.saturating_sub(Duration::from_millis(u.arbitrary::<u16>()?.into())),
        14 => Duration::MAX - Duration::from_millis(u.int_in_range(0..=3_000)?),
        _ => Duration::new(u.arbitrary()?, u.int_in_range(0..=999_999_999)?),
    })
}

/// NaN-safe structural equality of plans (Debug prints NaN as `NaN`).
fn same(a: &Plans, b: &Plans) -> bool {
    format!("{a:?}") == format!("{b:?}")
}

fn check(u: &mut Unstructured) -> Result<()> {
    let config = ProtocolConfig {
        item_timeout: Duration::from_millis(u.int_in_range(0..=3_000)?),
        max_retries: u.int_in_range(0..=6)?,
    };
    let geo = FlatEarth::new(u.arbitrary()?, u.arbitrary()?);
    let v = Validator {
        config: ValidationConfig {
            dock_margin_m: *u.choose(&[0.1, 0.0, -1.0, 0.5])?,
            last_waypoint_with_yaw_is_dock: u.arbitrary()?,
            quay_search_m: *u.choose(&[1.0, 0.0, 3.0])?,
            max_items: *u.choose(&[1000, 3, 0, u16::MAX])?,
        },
        map: if u.ratio(3, 4)? { Some(query()) } else { None },
        geo: if u.arbitrary()? { Some(&geo) } else { None },
    };
    let mut s = Server::new(Plans::default(), config);
    // (peer, plan) → decoded items that peer sent since its last MISSION_COUNT, by seq.
    let mut sent: HashMap<(Peer, MissionType), Vec<Vec<Item>>> = HashMap::new();
    let mut now = Duration::ZERO;
    while !u.is_empty() {
        now = next_time(u, now)?;
        let before = s.plans();
        if u.ratio(1, 5)? {
            s.poll(now);
            assert!(same(&s.plans(), &before), "poll changed a plan");
            continue;
        }
        let peer = *u.choose(&PEERS)?;
        let msg = message(u)?;
        remember(&mut sent, peer, &msg);
        let out = s.handle(peer, msg, now, &v);
        for o in &out {
            if let Output::Send { to, .. } = o {
                assert_eq!(*to, peer, "a reply goes to the sender only");
            }
        }
        for t in MissionType::EACH {
            let (old, new) = (before.get(t), s.plan(t));
            if old.generation == new.generation {
                assert_eq!(
                    format!("{old:?}"),
                    format!("{new:?}"),
                    "{t:?} changed silently"
                );
                continue;
            }
            let acked = out.iter().any(|o| {
                matches!(o, Output::Send { msg: Outgoing::Ack(a), .. }
                    if a.result == MissionResult::Accepted
                        && (a.mission_type == t as u8 || a.mission_type == MissionType::ALL))
            });
            let event = out.iter().any(
                |o| matches!(o, Output::PlanChanged { mission_type, .. } if *mission_type == t),
            );
            assert!(
                acked && event,
                "{t:?} changed without ACK and event: {msg:?} → {out:?}"
            );
            validated(&v, t, &new.items);
            if new.items.is_empty() {
                let clears = match msg {
                    Incoming::ClearAll(_) => true,
                    Incoming::Count(c) => c.count == 0,
                    _ => false,
                };
                assert!(clears, "{t:?} emptied by {msg:?}");
            } else {
                assert!(matches!(msg, Incoming::Item(_)), "{t:?} filled by {msg:?}");
                let seen = sent.get(&(peer, t)).map_or(&[][..], Vec::as_slice);
                for (i, item) in new.items.iter().enumerate() {
                    let from_peer = seen.get(i).is_some_and(|c| c.contains(item));
                    assert!(from_peer, "{t:?} item {i} {item:?} was not sent as seq {i}");
                }
            }
        }
    }
    Ok(())
}

/// Records what an item message decodes to; a MISSION_COUNT starts the peer's list again.
fn remember(sent: &mut HashMap<(Peer, MissionType), Vec<Vec<Item>>>, peer: Peer, msg: &Incoming) {
    match *msg {
        Incoming::Count(c) => {
            if let Some(t) = MissionType::from_u8(c.mission_type) {
                sent.insert((peer, t), Vec::new());
            }
        }
        Incoming::Item(w) => {
            let Some(t) = MissionType::from_u8(w.mission_type) else {
                return;
            };
            let Ok(item) = codec::decode(&w, t) else {
                return;
            };
            let list = sent.entry((peer, t)).or_default();
            let seq = usize::from(w.seq);
            if list.len() <= seq {
                list.resize(seq + 1, Vec::new());
            }
            list[seq].push(item);
        }
        _ => {}
    }
}

/// The checks an upload must have passed, run again on the stored plan.
fn validated(v: &Validator<'_>, t: MissionType, items: &[Item]) {
    assert!(
        items.len() <= usize::from(v.config.max_items),
        "{t:?}: too many items"
    );
    let count = u16::try_from(items.len()).expect("at most max_items");
    for (i, item) in items.iter().enumerate() {
        let seq = u16::try_from(i).expect("fewer than count");
        if let Err(r) = v.check_item(t, seq, count, item, &items[..i]) {
            panic!("{t:?} item {i} stored but invalid: {r}: {item:?}");
        }
        let down = codec::decode(&codec::encode(item, seq, t), t);
        assert_eq!(
            down.as_ref().ok(),
            Some(item),
            "{t:?} item {i} downloads differently"
        );
    }
    if let Err(r) = v.check_plan(t, items) {
        panic!("{t:?} plan stored but invalid: {r}");
    }
}

fuzz_target!(|data: &[u8]| {
    let _ = check(&mut Unstructured::new(data));
});
