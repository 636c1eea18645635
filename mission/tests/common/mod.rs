//! A small harbour for tests: a 20 m × 20 m map, a quay face along east = 10 m (inflated by
//! 0.5 m), a block obstacle and an enclosed pocket; a hull 0.3 m half-beam, 0.5 m half-length.
#![allow(dead_code, clippy::unwrap_used)]

use mission::wire::{cmd, frame, Count, Incoming, ItemInt, MissionType, Outgoing, Peer, Request};
use mission::{MapQuery, Output, PointNed, QuayEdge, Reachability, Server};
use std::time::Duration;

pub const GCS: Peer = Peer {
    system: 255,
    component: 190,
};
pub const OTHER: Peer = Peer {
    system: 254,
    component: 1,
};
pub const QUAY_EAST_M: f64 = 10.0;
pub const INFLATION_M: f64 = 0.5;
pub const HULL_RADIUS_M: f64 = 0.3;

pub struct Harbour;

fn in_block(p: PointNed) -> bool {
    (5.0..7.0).contains(&p.north_m) && (2.0..4.0).contains(&p.east_m)
}

fn in_pocket(p: PointNed) -> bool {
    p.north_m >= 15.0 && p.east_m < 5.0
}

impl MapQuery for Harbour {
    fn contains(&self, p: PointNed) -> bool {
        (0.0..20.0).contains(&p.north_m) && (0.0..20.0).contains(&p.east_m)
    }
    fn traversable(&self, p: PointNed) -> bool {
        p.east_m < QUAY_EAST_M - INFLATION_M && !in_block(p)
    }
    fn hull_clearance_m(&self, p: PointNed, heading_rad: f64) -> f64 {
        // A hull 0.6 m wide and 1.0 m long: its eastward extent grows as it turns east.
        QUAY_EAST_M - p.east_m - HULL_RADIUS_M - 0.2 * heading_rad.sin().abs()
    }
    fn reachability(&self, p: PointNed, _berth: bool) -> Reachability {
        if in_pocket(p) {
            Reachability::Unreachable
        } else {
            Reachability::Reachable
        }
    }
    fn nearest_quay(&self, p: PointNed, max_distance_m: f64) -> Option<QuayEdge> {
        let d = QUAY_EAST_M - p.east_m;
        (d >= 0.0 && d <= max_distance_m).then_some(QuayEdge {
            point: PointNed::new(p.north_m, QUAY_EAST_M),
            normal_rad: std::f64::consts::FRAC_PI_2,
        })
    }
}

pub fn ms(t: u64) -> Duration {
    Duration::from_millis(t)
}

/// A LOCAL_NED waypoint at `north_m`, `east_m` with `yaw_deg` (NaN = free).
pub fn local_wp(seq: u16, north_m: f64, east_m: f64, yaw_deg: f32) -> ItemInt {
    ItemInt {
        seq,
        frame: frame::LOCAL_NED,
        command: cmd::NAV_WAYPOINT,
        current: u8::from(seq == 0),
        autocontinue: 1,
        param4: yaw_deg,
        x: (north_m * 1e4).round() as i32,
        y: (east_m * 1e4).round() as i32,
        ..ItemInt::default()
    }
}

pub fn count(n: u16, t: MissionType) -> Incoming {
    Incoming::Count(Count {
        count: n,
        mission_type: t as u8,
        opaque_id: 0,
    })
}

pub fn requests(out: &[Output]) -> Vec<u16> {
    out.iter()
        .filter_map(|o| match o {
            Output::Send {
                msg: Outgoing::RequestInt(Request { seq, .. }),
                ..
            } => Some(*seq),
            _ => None,
        })
        .collect()
}

pub fn acks(out: &[Output]) -> Vec<mission::wire::Ack> {
    out.iter()
        .filter_map(|o| match o {
            Output::Send {
                msg: Outgoing::Ack(a),
                ..
            } => Some(*a),
            _ => None,
        })
        .collect()
}

pub fn texts(out: &[Output]) -> Vec<String> {
    out.iter()
        .filter_map(|o| match o {
            Output::StatusText { text, .. } => Some(text.clone()),
            _ => None,
        })
        .collect()
}

/// Uploads `items` answering every request in order; returns everything the server said.
pub fn upload(
    server: &mut Server,
    items: &[ItemInt],
    t: MissionType,
    v: &mission::Validator<'_>,
) -> Vec<Output> {
    let n = u16::try_from(items.len()).unwrap();
    let mut all = server.handle(GCS, count(n, t), ms(0), v);
    let mut pending = requests(&all);
    while let Some(seq) = pending.pop() {
        let item = ItemInt {
            mission_type: t as u8,
            ..items[usize::from(seq)]
        };
        let out = server.handle(GCS, Incoming::Item(item), ms(10), v);
        pending.extend(requests(&out));
        all.extend(out);
    }
    all
}

/// Downloads a plan the way QGC does (REQUEST_LIST, REQUEST_INT per seq).
pub fn download(server: &mut Server, t: MissionType, v: &mission::Validator<'_>) -> Vec<ItemInt> {
    let out = server.handle(
        GCS,
        Incoming::RequestList(mission::wire::TypeOnly {
            mission_type: t as u8,
        }),
        ms(0),
        v,
    );
    let n = match out.as_slice() {
        [Output::Send {
            msg: Outgoing::Count(c),
            ..
        }] => c.count,
        other => panic!("expected one MISSION_COUNT, got {other:?}"),
    };
    (0..n)
        .map(|seq| {
            let out = server.handle(
                GCS,
                Incoming::RequestInt(Request {
                    seq,
                    mission_type: t as u8,
                }),
                ms(0),
                v,
            );
            match out.as_slice() {
                [Output::Send {
                    msg: Outgoing::Item(w),
                    ..
                }] => *w,
                other => panic!("expected one MISSION_ITEM_INT, got {other:?}"),
            }
        })
        .collect()
}
