//! Golden byte vectors for every message of our dialect, built by hand from the MAVLink 2
//! serialisation spec (https://mavlink.io/en/guide/serialization.html): header, payload in wire
//! order (fields sorted by type size, largest first), trailing zeros truncated, then the
//! X.25 CRC over header (without STX) + payload + crc_extra. crc_extra itself is computed here
//! from the XML field list (message name, then each non-extension field's type and name in
//! wire order, plus the array length), independently of the generated code.

use crate::saucer::{
    MavMessage, SaucerTileEncoding, SaucerWatchdogState, BOAT_STATUS_DATA,
    BOAT_THRUSTER_COMMAND_DATA, MAP_INFO_DATA, MAP_PATH_DATA, MAP_TILE_DATA,
};
use mavlink_core::{MAVLinkV2MessageRaw, MavHeader, MavlinkVersion, Message, MessageData};

/// X.25 / MCRF4XX accumulate, as in the MAVLink spec.
fn crc_accumulate(crc: u16, byte: u8) -> u16 {
    let mut tmp = byte ^ (crc & 0xFF) as u8;
    tmp ^= tmp << 4;
    (crc >> 8) ^ (u16::from(tmp) << 8) ^ (u16::from(tmp) << 3) ^ (u16::from(tmp) >> 4)
}

fn crc(bytes: &[u8]) -> u16 {
    bytes.iter().fold(0xFFFF, |c, &b| crc_accumulate(c, b))
}

/// crc_extra from (type, name, array length) in wire order.
fn crc_extra(name: &str, fields_wire_order: &[(&str, &str, u8)]) -> u8 {
    let mut c = crc(format!("{name} ").as_bytes());
    for (ty, field, len) in fields_wire_order {
        for b in format!("{ty} {field} ").bytes() {
            c = crc_accumulate(c, b);
        }
        if *len > 0 {
            c = crc_accumulate(c, *len);
        }
    }
    ((c & 0xFF) ^ (c >> 8)) as u8
}

/// A MAVLink 2 frame: seq 0x2A, system 1, component 1 (the daemon's identity).
fn frame(msg_id: u32, payload: &[u8], extra: u8) -> Vec<u8> {
    let mut p = payload.to_vec();
    while p.len() > 1 && p.last() == Some(&0) {
        p.pop();
    }
    let id = msg_id.to_le_bytes();
    let mut f = vec![0xFD, p.len() as u8, 0, 0, 0x2A, 1, 1, id[0], id[1], id[2]];
    f.extend_from_slice(&p);
    let mut c = crc(&f[1..]);
    c = crc_accumulate(c, extra);
    f.extend_from_slice(&c.to_le_bytes());
    f
}

fn header() -> MavHeader {
    MavHeader {
        system_id: 1,
        component_id: 1,
        sequence: 0x2A,
    }
}

fn serialize(msg: &MavMessage) -> Vec<u8> {
    let mut raw = MAVLinkV2MessageRaw::new();
    raw.serialize_message(header(), msg);
    raw.raw_bytes().to_vec()
}

/// `pinned_crc`: the frame's checksum bytes, computed once by hand from the spec and pinned, so
/// a change of field order, type or name in the XML is caught here.
fn check(msg: &MavMessage, golden: &[u8], extra: u8, generated_extra: u8, pinned: (u8, [u8; 2])) {
    assert_eq!(extra, pinned.0, "crc_extra pinned");
    assert_eq!(&golden[golden.len() - 2..], &pinned.1, "checksum pinned");
    assert_eq!(
        extra, generated_extra,
        "crc_extra from the spec vs generated"
    );
    assert_eq!(serialize(msg), golden, "serialised frame vs golden bytes");
    let (h, back) = mavlink_core::MavlinkReader::new(golden)
        .read_message::<MavMessage>(MavlinkVersion::V2)
        .expect("golden frame parses");
    assert_eq!(h, header());
    assert_eq!(&back, msg);
    let parsed = MavMessage::parse(
        MavlinkVersion::V2,
        msg.message_id(),
        &golden[10..golden.len() - 2],
    )
    .expect("payload parses");
    assert_eq!(&parsed, msg);
}

#[test]
fn map_info() {
    let msg = MavMessage::MAP_INFO(MAP_INFO_DATA {
        origin_x: -12.5,
        origin_y: 0.25,
        resolution: 0.1,
        revision: 0x0102_0304,
        rows: 256,
        cols: 300,
        tile_size: 16,
    });
    let extra = crc_extra(
        "MAP_INFO",
        &[
            ("float", "origin_x", 0),
            ("float", "origin_y", 0),
            ("float", "resolution", 0),
            ("uint32_t", "revision", 0),
            ("uint16_t", "rows", 0),
            ("uint16_t", "cols", 0),
            ("uint8_t", "tile_size", 0),
        ],
    );
    let mut payload = Vec::new();
    payload.extend((-12.5f32).to_le_bytes()); // 00 00 48 c1
    payload.extend(0.25f32.to_le_bytes()); // 00 00 80 3e
    payload.extend(0.1f32.to_le_bytes()); // cd cc cc 3d
    payload.extend([0x04, 0x03, 0x02, 0x01, 0x00, 0x01, 0x2C, 0x01, 16]);
    let golden = frame(53000, &payload, extra);
    assert_eq!(
        &golden[..10],
        &[0xFD, 21, 0, 0, 0x2A, 1, 1, 0x08, 0xCF, 0x00],
        "header: len 21, id 53000 = 0x00CF08"
    );
    check(
        &msg,
        &golden,
        extra,
        MAP_INFO_DATA::EXTRA_CRC,
        (60, [0x1A, 0x4D]),
    );
}

#[test]
fn map_tile_is_truncated() {
    let mut data = [0u8; 240];
    data[0] = 0x5F;
    data[1] = 240;
    let msg = MavMessage::MAP_TILE(MAP_TILE_DATA {
        revision: 7,
        tile_row: 3,
        tile_col: 0x0102,
        encoding: SaucerTileEncoding::SAUCER_TILE_ENCODING_RLE,
        len: 2,
        data,
    });
    let extra = crc_extra(
        "MAP_TILE",
        &[
            ("uint32_t", "revision", 0),
            ("uint16_t", "tile_row", 0),
            ("uint16_t", "tile_col", 0),
            ("uint8_t", "encoding", 0),
            ("uint8_t", "len", 0),
            ("uint8_t", "data", 240),
        ],
    );
    let payload = [7, 0, 0, 0, 3, 0, 0x02, 0x01, 0, 2, 0x5F, 240];
    let golden = frame(53001, &payload, extra);
    assert_eq!(
        golden.len(),
        10 + 12 + 2,
        "a uniform tile costs 24 bytes on the wire"
    );
    check(
        &msg,
        &golden,
        extra,
        MAP_TILE_DATA::EXTRA_CRC,
        (226, [0x53, 0x10]),
    );
}

#[test]
fn boat_thruster_command() {
    let msg = MavMessage::BOAT_THRUSTER_COMMAND(BOAT_THRUSTER_COMMAND_DATA {
        thrust: [0.5, -0.25, 0.0],
        angle: [0.0, 1.0, -1.0],
        seq: 0xBEEF,
        target_system: 1,
        target_component: 1,
        armed: 1,
    });
    let extra = crc_extra(
        "BOAT_THRUSTER_COMMAND",
        &[
            ("float", "thrust", 3),
            ("float", "angle", 3),
            ("uint16_t", "seq", 0),
            ("uint8_t", "target_system", 0),
            ("uint8_t", "target_component", 0),
            ("uint8_t", "armed", 0),
        ],
    );
    #[rustfmt::skip]
    let payload = [
        0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x80, 0xBE, 0x00, 0x00, 0x00, 0x00, // thrust
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x80, 0xBF, // angle
        0xEF, 0xBE, 1, 1, 1,
    ];
    let golden = frame(53002, &payload, extra);
    check(
        &msg,
        &golden,
        extra,
        BOAT_THRUSTER_COMMAND_DATA::EXTRA_CRC,
        (116, [0xBC, 0xEE]),
    );
}

#[test]
fn boat_status() {
    let msg = MavMessage::BOAT_STATUS(BOAT_STATUS_DATA {
        time_boot_ms: 1000,
        battery_voltage: 12.0,
        rpm: [1500.0, -750.0, 0.0],
        last_seq: 42,
        rx_errors: 3,
        watchdog: SaucerWatchdogState::SAUCER_WATCHDOG_STATE_TRIPPED,
    });
    let extra = crc_extra(
        "BOAT_STATUS",
        &[
            ("uint32_t", "time_boot_ms", 0),
            ("float", "battery_voltage", 0),
            ("float", "rpm", 3),
            ("uint16_t", "last_seq", 0),
            ("uint16_t", "rx_errors", 0),
            ("uint8_t", "watchdog", 0),
        ],
    );
    #[rustfmt::skip]
    let payload = [
        0xE8, 0x03, 0x00, 0x00, // 1000 ms
        0x00, 0x00, 0x40, 0x41, // 12.0 V
        0x00, 0x80, 0xBB, 0x44, 0x00, 0x80, 0x3B, 0xC4, 0x00, 0x00, 0x00, 0x00, // rpm
        42, 0, 3, 0, 2,
    ];
    let golden = frame(53003, &payload, extra);
    check(
        &msg,
        &golden,
        extra,
        BOAT_STATUS_DATA::EXTRA_CRC,
        (76, [0xDE, 0x7A]),
    );
}

#[test]
fn map_path() {
    // Unused entries are NaN on the wire; zeros here, because NaN != NaN would fail the
    // round-trip comparison (the daemon's NaN padding is tested in gcs::telemetry).
    let mut x = [0.0f32; 16];
    let mut y = [0.0f32; 16];
    (x[0], y[0], x[1], y[1]) = (8.0, 10.0, 8.5, 12.25);
    let msg = MavMessage::MAP_PATH(MAP_PATH_DATA {
        time_boot_ms: 1000,
        x,
        y,
        count: 2,
    });
    let extra = crc_extra(
        "MAP_PATH",
        &[
            ("uint32_t", "time_boot_ms", 0),
            ("float", "x", 16),
            ("float", "y", 16),
            ("uint8_t", "count", 0),
        ],
    );
    // Wire order: time_boot_ms, x[16], y[16], count; f32 little-endian.
    let mut payload = vec![0xE8, 0x03, 0x00, 0x00];
    for v in x.iter().chain(&y) {
        payload.extend_from_slice(&v.to_le_bytes());
    }
    payload.push(2);
    assert_eq!(&payload[4..8], &[0x00, 0x00, 0x00, 0x41], "8.0");
    let golden = frame(53004, &payload, extra);
    check(
        &msg,
        &golden,
        extra,
        MAP_PATH_DATA::EXTRA_CRC,
        (224, [0x90, 0x9A]),
    );
}

#[test]
fn crc_matches_spec_check_value() {
    // CRC-16/MCRF4XX check value of "123456789" is 0x6F91.
    assert_eq!(crc(b"123456789"), 0x6F91);
    // HEARTBEAT's crc_extra is 50 in every MAVLink implementation.
    let hb = crc_extra(
        "HEARTBEAT",
        &[
            ("uint32_t", "custom_mode", 0),
            ("uint8_t", "type", 0),
            ("uint8_t", "autopilot", 0),
            ("uint8_t", "base_mode", 0),
            ("uint8_t", "system_status", 0),
            ("uint8_t", "mavlink_version", 0),
        ],
    );
    assert_eq!(hb, 50);
}

#[test]
fn dock_command_id_is_the_mission_crates() {
    // mission::wire::cmd::NAV_DOCK decodes 45 100; both must agree.
    assert_eq!(
        crate::saucer::MavCmd::MAV_CMD_SAUCER_NAV_DOCK as u32,
        45_100
    );
    assert_eq!(crate::saucer::SaucerMode::SAUCER_MODE_MANUAL as u32, 1);
}
