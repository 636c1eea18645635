//! The map view's pure parts: browser-input validation (hostile input included), the WebSocket
//! codec, the page state rebuilt from tiles, and the commands the view sends.

use autopilot::gcs::tiles::{TerrainTiles, TileSource, TileSync};
use autopilot::view::link::{command_int, ViewLink};
use autopilot::view::model::{inflate, ViewModel, INFLATED_BIT, MAP_HEADER};
use autopilot::view::request::{parse, Berth, Bounds, Request, RequestError, Side};
use autopilot::view::ws;
use mav_dialect::saucer::*;
use proptest::prelude::*;
use std::time::Duration;

const B: Bounds = Bounds {
    min_ned_m: [0.0, 0.0],
    max_ned_m: [25.6, 25.6],
};

#[test]
fn valid_requests_parse() {
    let r = parse(
        r#"{"type":"dock","x":17.4,"y":9.3,"heading_deg":90}"#,
        Some(&B),
    )
    .unwrap();
    let Request::Dock {
        x_ned_m,
        y_ned_m,
        berth: Berth::Heading(h),
    } = r
    else {
        panic!("{r:?}")
    };
    assert!((x_ned_m - 17.4).abs() < 1e-12 && (y_ned_m - 9.3).abs() < 1e-12);
    assert!(
        (h - std::f64::consts::FRAC_PI_2).abs() < 1e-12,
        "90 deg = pi/2 rad, tol 1e-12"
    );
    assert_eq!(
        parse(r#"{"type":"dock","x":1,"y":2,"side":"port"}"#, Some(&B)).unwrap(),
        Request::Dock {
            x_ned_m: 1.0,
            y_ned_m: 2.0,
            berth: Berth::Side(Side::Port)
        }
    );
    assert_eq!(
        parse(r#"{"y":2,"type":"goto","x":1}"#, Some(&B)).unwrap(),
        Request::GoTo {
            x_ned_m: 1.0,
            y_ned_m: 2.0
        }
    );
}

#[test]
fn hostile_requests_are_refused() {
    let cases: &[(&str, RequestError)] = &[
        (
            r#"{"type":"dock","x":1e999,"y":0,"heading_deg":0}"#,
            RequestError::NotObject,
        ),
        (
            r#"{"type":"dock","x":"1","y":0,"heading_deg":0}"#,
            RequestError::BadField("x"),
        ),
        (
            r#"{"type":"dock","x":1,"y":0,"heading_deg":360}"#,
            RequestError::OutOfRange("heading_deg"),
        ),
        (
            r#"{"type":"dock","x":1,"y":0,"heading_deg":-0.1}"#,
            RequestError::OutOfRange("heading_deg"),
        ),
        (
            r#"{"type":"dock","x":1,"y":0,"heading_deg":1,"side":"bow"}"#,
            RequestError::BadField("heading_deg"),
        ),
        (
            r#"{"type":"dock","x":1,"y":0,"side":"keel"}"#,
            RequestError::BadField("side"),
        ),
        (
            r#"{"type":"dock","x":1,"y":0}"#,
            RequestError::BadField("heading_deg"),
        ),
        (
            r#"{"type":"dock","x":27,"y":0,"heading_deg":0}"#,
            RequestError::OutOfRange("x"),
        ),
        (
            r#"{"type":"goto","x":1,"y":-1.5}"#,
            RequestError::OutOfRange("y"),
        ),
        (
            r#"{"type":"goto","x":1,"y":1,"cmd":400}"#,
            RequestError::UnexpectedKey("cmd".into()),
        ),
        (r#"{"type":"arm"}"#, RequestError::UnknownType),
        (r#"{"type":["dock"]}"#, RequestError::UnknownType),
        (r#"[{"type":"goto","x":1,"y":1}]"#, RequestError::NotObject),
        ("goto 1 1", RequestError::NotObject),
        ("", RequestError::NotObject),
    ];
    for (text, want) in cases {
        assert_eq!(parse(text, Some(&B)).as_ref(), Err(want), "{text}");
    }
    let long = format!(
        r#"{{"type":"goto","x":1,"y":1,"pad":"{}"}}"#,
        "a".repeat(600)
    );
    assert_eq!(parse(&long, Some(&B)), Err(RequestError::TooLong));
    assert_eq!(
        parse(r#"{"type":"goto","x":1,"y":1}"#, None),
        Err(RequestError::NoMap)
    );
}

proptest! {
    /// Arbitrary text never panics and only the schema's shapes come out, with finite values
    /// inside the bounds.
    #[test]
    fn random_text_never_escapes(s in ".{0,200}") {
        if let Ok(r) = parse(&s, Some(&B)) {
            let (x, y) = match r { Request::Dock { x_ned_m, y_ned_m, .. } | Request::GoTo { x_ned_m, y_ned_m } => (x_ned_m, y_ned_m) };
            prop_assert!(x.is_finite() && y.is_finite() && (-1.0..=26.6).contains(&x) && (-1.0..=26.6).contains(&y));
        }
    }

    #[test]
    fn random_json_numbers_stay_in_range(x in proptest::num::f64::ANY, h in proptest::num::f64::ANY) {
        let text = format!(r#"{{"type":"dock","x":{x:e},"y":3,"heading_deg":{h:e}}}"#);
        if let Ok(Request::Dock { x_ned_m, berth: Berth::Heading(hr), .. }) = parse(&text, Some(&B)) {
            prop_assert!(x_ned_m.is_finite() && (0.0..std::f64::consts::TAU).contains(&hr));
        }
    }

    #[test]
    fn ws_decode_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = ws::decode(&bytes);
    }
}

fn masked(opcode: u8, payload: &[u8]) -> Vec<u8> {
    let mask = [0x37, 0xfa, 0x21, 0x3d];
    let mut f = vec![0x80 | opcode];
    if payload.len() < 126 {
        f.push(0x80 | payload.len() as u8);
    } else {
        f.push(0x80 | 126);
        f.extend_from_slice(&(payload.len() as u16).to_be_bytes());
    }
    f.extend_from_slice(&mask);
    f.extend(payload.iter().enumerate().map(|(i, b)| b ^ mask[i % 4]));
    f
}

#[test]
fn websocket_handshake_and_frames() {
    // RFC 6455 sec. 1.3 example.
    assert_eq!(
        ws::accept_key("dGhlIHNhbXBsZSBub25jZQ=="),
        "s3pPLMBiTxaQ9kYGzzhZRbK+xOo="
    );
    assert_eq!(ws::base64(b"foob"), "Zm9vYg==");
    let f = masked(1, b"Hello");
    assert_eq!(
        ws::decode(&f).unwrap(),
        Some((ws::Incoming::Text(b"Hello".to_vec()), f.len()))
    );
    assert_eq!(
        ws::decode(&f[..f.len() - 1]).unwrap(),
        None,
        "incomplete waits"
    );
    let mut unmasked = f.clone();
    unmasked[1] &= 0x7f;
    assert_eq!(ws::decode(&unmasked), Err(ws::WsError::Unmasked));
    let fragment = [0x01, 0x80, 0, 0, 0, 0];
    assert_eq!(ws::decode(&fragment), Err(ws::WsError::Unsupported(1)));
    let huge = [0x81, 0x80 | 127, 0, 0, 0, 1, 0, 0, 0, 0];
    assert_eq!(ws::decode(&huge), Err(ws::WsError::TooLong(1 << 32)));
    let long = masked(1, &[b'a'; 300]);
    assert!(matches!(ws::decode(&long), Ok(Some((ws::Incoming::Text(t), _))) if t.len() == 300));
    assert_eq!(ws::encode(1, b"hi"), vec![0x81, 2, b'h', b'i']);
    assert_eq!(&ws::encode(2, &[0; 300])[..4], &[0x82, 126, 1, 44]);
}

#[test]
fn mirror_from_tiles_becomes_page_state() {
    let map = autopilot::world::bundled("harbour").unwrap();
    let src = TerrainTiles(&map.grid);
    let mut sync = TileSync::default();
    let mut view = ViewModel::default();
    assert!(view.map_frame(0.0).is_none(), "no frame before MAP_INFO");
    let mut t = Duration::ZERO;
    while t < Duration::from_secs(30) {
        for m in sync.poll(&src, t, 1e6, Duration::from_secs(3600)) {
            view.apply(&m);
        }
        if !sync.busy() && view.mirror.tiles_applied > 0 {
            break;
        }
        t += Duration::from_millis(50);
    }
    assert!(view.take_map_dirty());
    assert!(!view.take_map_dirty(), "dirty is taken once");
    let (rows, cols, res, _) = src.geometry();
    let frame = view.map_frame(0.0).unwrap();
    assert_eq!(&frame[..4], b"MAP1");
    assert_eq!(u16::from_le_bytes([frame[4], frame[5]]) as usize, rows);
    assert_eq!(u16::from_le_bytes([frame[6], frame[7]]) as usize, cols);
    assert_eq!(frame.len(), MAP_HEADER + rows * cols);
    for r in 0..rows {
        for c in 0..cols {
            assert_eq!(
                frame[MAP_HEADER + r * cols + c] & 0x0F,
                src.cell(r, c),
                "cell {r},{c}"
            );
        }
    }
    let b = view.bounds().unwrap();
    assert!(
        (b.max_ned_m[0] - rows as f64 * res).abs() < 1e-4,
        "bounds [m], tol 1e-4"
    );
    // With inflation every occupied cell is marked and some free ones near it too.
    let inflated = view.map_frame(0.3).unwrap();
    let n_inf = inflated[MAP_HEADER..]
        .iter()
        .filter(|v| *v & INFLATED_BIT != 0)
        .count();
    let n_occ = frame[MAP_HEADER..]
        .iter()
        .filter(|&&v| autopilot::view::model::occupied(v))
        .count();
    assert!(
        n_inf > n_occ && n_occ > 0,
        "inflated {n_inf} occupied {n_occ}"
    );
}

#[test]
fn inflation_radius_is_euclidean() {
    let mut cells = vec![0u8; 7 * 7];
    cells[3 * 7 + 3] = 2; // lidar occupied in the centre
    let m = inflate(&cells, 7, 7, 2.0);
    assert_eq!(
        m.iter().filter(|b| **b).count(),
        13,
        "cells within 2 cells: 1+4+4+4"
    );
    assert!(m[3 * 7 + 5] && !m[7 + 1]);
    assert!(
        inflate(&cells, 7, 6, 2.0).iter().all(|b| !b),
        "size mismatch gives nothing"
    );
}

fn text(sev: MavSeverity, s: &str) -> MavMessage {
    let mut a = [0u8; 50];
    a[..s.len()].copy_from_slice(s.as_bytes());
    MavMessage::STATUSTEXT(STATUSTEXT_DATA {
        severity: sev,
        text: a.into(),
        id: 0,
        chunk_seq: 0,
    })
}

#[test]
fn rejection_reason_and_telemetry() {
    let mut v = ViewModel::default();
    v.apply(&MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 6,
        ..HEARTBEAT_DATA::default()
    }));
    v.apply(&text(
        MavSeverity::MAV_SEVERITY_WARNING,
        "Dock: berth is inside an obstacle",
    ));
    // A status line between the refusal and its ACK is not the reason.
    v.apply(&text(
        MavSeverity::MAV_SEVERITY_WARNING,
        "Control: 5 cycles over 20 ms (worst 31 ms)",
    ));
    v.apply(&MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
        command: MavCmd::MAV_CMD_SAUCER_NAV_DOCK,
        result: MavResult::MAV_RESULT_DENIED,
        ..COMMAND_ACK_DATA::default()
    }));
    for i in 0..50 {
        v.apply(&MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
            x: i as f32 * 0.02,
            y: 2.0,
            ..Default::default()
        }));
    }
    v.apply(&MavMessage::ATTITUDE(ATTITUDE_DATA {
        yaw: -std::f32::consts::FRAC_PI_2,
        ..Default::default()
    }));
    let t = v.telemetry();
    assert_eq!(t.mode, "Dock");
    let a = t.answer.unwrap();
    assert!(!a.accepted && a.command == 45100);
    assert_eq!(a.reason, "Dock: berth is inside an obstacle");
    assert_eq!(t.log.len(), 2);
    // 0.98 m in 0.02 m samples, a point once 0.05 m from the last: every third sample, 17.
    assert_eq!(t.trail.len(), 17, "{:?}", t.trail);
    let p = t.pose.unwrap();
    assert!(
        (p[2] - 270.0).abs() < 1e-3,
        "yaw -90 deg shown as 270, tol 1e-3 deg: {}",
        p[2]
    );
}

#[test]
fn commands_are_local_ned_command_int() {
    let r = Request::Dock {
        x_ned_m: 17.42,
        y_ned_m: 9.3,
        berth: Berth::Heading(std::f64::consts::PI),
    };
    let Some(MavMessage::COMMAND_INT(c)) = command_int(1, 1, &r) else {
        panic!()
    };
    assert_eq!(c.command, MavCmd::MAV_CMD_SAUCER_NAV_DOCK);
    assert_eq!(c.frame, MavFrame::MAV_FRAME_LOCAL_NED);
    assert_eq!((c.x, c.y), (174_200, 93_000), "m * 1e4");
    assert_eq!(c.param1, 0.0, "SAUCER_DOCK_SIDE_HEADING");
    assert!((c.param4 - 180.0).abs() < 1e-4, "heading deg, tol 1e-4");
    let side = Request::Dock {
        x_ned_m: 1.0,
        y_ned_m: 1.0,
        berth: Berth::Side(Side::Starboard),
    };
    let Some(MavMessage::COMMAND_INT(c)) = command_int(1, 1, &side) else {
        panic!()
    };
    assert_eq!(c.param1, 4.0);
    let g = Request::GoTo {
        x_ned_m: 2.0,
        y_ned_m: 3.0,
    };
    let Some(MavMessage::COMMAND_INT(c)) = command_int(1, 1, &g) else {
        panic!()
    };
    assert_eq!(c.command, MavCmd::MAV_CMD_DO_REPOSITION);
    assert!(c.param4.is_nan(), "free yaw");

    let mut link = ViewLink::default();
    assert!(
        link.command(&g).is_none(),
        "no command before the daemon is heard"
    );
    let out = link.poll(Duration::ZERO, false);
    assert!(matches!(&out[..], [MavMessage::HEARTBEAT(h)] if h.mavtype == MavType::MAV_TYPE_GCS));
    link.heard(
        &MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            mavtype: MavType::MAV_TYPE_SURFACE_BOAT,
            ..Default::default()
        }),
        1,
        1,
        Duration::from_millis(10),
    );
    let out = link.poll(Duration::from_millis(20), false);
    assert!(
        matches!(&out[..], [MavMessage::COMMAND_LONG(c)] if c.command == MavCmd::MAV_CMD_REQUEST_MESSAGE && c.param1 == 53001.0)
    );
    assert!(
        link.poll(Duration::from_millis(500), false).is_empty(),
        "no resync before 3 s"
    );
    assert!(link.command(&g).is_some());
}
