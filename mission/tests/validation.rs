//! Every bad input of the Acceptance list → the specific MAV_MISSION_* result, a STATUSTEXT in
//! words, and the stored mission unchanged; and the berth cases of the dock margin.

mod common;

use common::*;
use mission::wire::{cmd, frame, ItemInt, MissionResult, MissionType};
use mission::{Plans, ProtocolConfig, Server, Validator};

/// Uploads a good mission, then `bad` (a two-item mission whose last item is `bad`), and
/// checks the result, the words and that the first mission survived.
fn refused(bad: ItemInt, result: MissionResult, words: &str) {
    let map = Harbour;
    let v = Validator {
        map: Some(&map),
        ..Validator::new()
    };
    let mut s = Server::new(Plans::default(), ProtocolConfig::default());
    let good = [
        local_wp(0, 1.0, 1.0, f32::NAN),
        local_wp(1, 2.0, 2.0, f32::NAN),
    ];
    let out = upload(&mut s, &good, MissionType::Mission, &v);
    assert_eq!(
        acks(&out)[0].result,
        MissionResult::Accepted,
        "{:?}",
        texts(&out)
    );
    let before = s.plans();
    let items = [local_wp(0, 1.5, 1.5, f32::NAN), ItemInt { seq: 1, ..bad }];
    let out = upload(&mut s, &items, MissionType::Mission, &v);
    let a = acks(&out);
    assert_eq!(a.len(), 1, "{out:?}");
    assert_eq!(a[0].result, result, "{:?}", texts(&out));
    let t = texts(&out);
    assert!(
        t.iter()
            .any(|t| t.contains(words) && t.contains("plan unchanged")),
        "{t:?} lacks {words:?}"
    );
    assert_eq!(s.plans(), before, "stored mission unchanged");
}

#[test]
fn outside_the_map() {
    refused(
        local_wp(1, 25.0, 3.0, f32::NAN),
        MissionResult::InvalidParam5X,
        "waypoint is outside the map",
    );
}

#[test]
fn inside_an_obstacle() {
    refused(
        local_wp(1, 6.0, 3.0, f32::NAN),
        MissionResult::InvalidParam5X,
        "inside an obstacle",
    );
}

#[test]
fn inside_the_inflation_without_a_heading() {
    // 9.7 m east is in the quay's inflation; a waypoint without heading is not a dock.
    refused(
        local_wp(1, 6.0, 9.7, f32::NAN),
        MissionResult::InvalidParam5X,
        "inside an obstacle or its safety inflation",
    );
}

#[test]
fn unreachable() {
    refused(
        local_wp(1, 17.0, 2.0, f32::NAN),
        MissionResult::InvalidParam5X,
        "unreachable",
    );
}

#[test]
fn nan_and_infinite_numbers() {
    let inf_yaw = local_wp(1, 2.0, 2.0, f32::INFINITY);
    refused(
        inf_yaw,
        MissionResult::InvalidParam4,
        "heading (param4) must be a finite number",
    );
    let nan_z = ItemInt {
        z: f32::NAN,
        ..local_wp(1, 2.0, 2.0, f32::NAN)
    };
    refused(
        nan_z,
        MissionResult::InvalidParam7,
        "altitude / z must be a finite number",
    );
    let nan_hold = ItemInt {
        param1: f32::NAN,
        ..local_wp(1, 2.0, 2.0, f32::NAN)
    };
    refused(
        nan_hold,
        MissionResult::InvalidParam1,
        "hold time must be a finite number",
    );
    let neg_radius = ItemInt {
        param2: -1.0,
        ..local_wp(1, 2.0, 2.0, f32::NAN)
    };
    refused(
        neg_radius,
        MissionResult::InvalidParam2,
        "acceptance radius must be ≥ 0",
    );
    let bad_lat = ItemInt {
        frame: frame::GLOBAL_INT,
        x: 950_000_000,
        ..local_wp(1, 0.0, 0.0, f32::NAN)
    };
    refused(
        bad_lat,
        MissionResult::InvalidParam5X,
        "latitude 95.0000000° is outside ±90°",
    );
}

#[test]
fn unsupported_frame_and_command() {
    let body = ItemInt {
        frame: 8,
        ..local_wp(1, 2.0, 2.0, f32::NAN)
    };
    refused(
        body,
        MissionResult::UnsupportedFrame,
        "frame 8 is not supported",
    );
    let mission_frame = ItemInt {
        frame: frame::MISSION,
        ..local_wp(1, 2.0, 2.0, f32::NAN)
    };
    refused(
        mission_frame,
        MissionResult::UnsupportedFrame,
        "frame 2 is not supported",
    );
    let loiter = ItemInt {
        command: 17,
        ..local_wp(1, 2.0, 2.0, f32::NAN)
    };
    refused(
        loiter,
        MissionResult::Unsupported,
        "command 17 is not supported in a mission plan",
    );
}

#[test]
fn jump_out_of_range() {
    let jump = ItemInt {
        frame: frame::MISSION,
        command: cmd::DO_JUMP,
        param1: 5.0,
        param2: 1.0,
        ..ItemInt::default()
    };
    refused(
        jump,
        MissionResult::InvalidParam1,
        "jump target 5 is past the last item 1",
    );
}

fn dock(east_m: f64, side: f32, yaw_deg: f32) -> ItemInt {
    ItemInt {
        command: cmd::NAV_DOCK,
        param1: side,
        param2: f32::NAN,
        param3: f32::NAN,
        ..local_wp(1, 6.0, east_m, yaw_deg)
    }
}

fn accepted(last: ItemInt) {
    let map = Harbour;
    let v = Validator {
        map: Some(&map),
        ..Validator::new()
    };
    let mut s = Server::new(Plans::default(), ProtocolConfig::default());
    let out = upload(
        &mut s,
        &[local_wp(0, 1.0, 1.0, f32::NAN), last],
        MissionType::Mission,
        &v,
    );
    assert_eq!(
        acks(&out)[0].result,
        MissionResult::Accepted,
        "{:?}",
        texts(&out)
    );
}

#[test]
fn berth_15_cm_off_the_quay_is_valid_inside_the_inflation() {
    // Hull edge 0.15 m from the quay face: centre at 10 - 0.3 - 0.15 = 9.55 m east, which is
    // inside the 0.5 m inflation band.
    let east = QUAY_EAST_M - HULL_RADIUS_M - 0.15;
    accepted(local_wp(1, 6.0, east, 180.0)); // final waypoint with heading = dock
    accepted(dock(east, 0.0, 180.0)); // dock by heading, port side to the quay
    accepted(dock(east, 3.0, f32::NAN)); // port side to the quay, heading from the quay
}

#[test]
fn berth_too_close_for_the_hull_margin() {
    let east = QUAY_EAST_M - HULL_RADIUS_M - 0.05;
    refused(
        local_wp(1, 6.0, east, 180.0),
        MissionResult::InvalidParam5X,
        "clearance 0.05 m < dock margin 0.10 m",
    );
    refused(
        dock(east, 0.0, 180.0),
        MissionResult::InvalidParam5X,
        "the hull does not fit at the berth",
    );
    // Bow to the quay needs the half-length (0.5 m): 15 cm of margin beside it is too little.
    let east = QUAY_EAST_M - HULL_RADIUS_M - 0.15;
    refused(
        dock(east, 0.0, 90.0),
        MissionResult::InvalidParam5X,
        "clearance -0.05 m < dock margin 0.10 m",
    );
}

#[test]
fn side_dock_needs_a_quay() {
    refused(
        dock(4.5, 4.0, f32::NAN),
        MissionResult::InvalidParam1,
        "no quay within 1.0 m of the berth for a starboard-side dock",
    );
}

#[test]
fn dock_by_heading_needs_a_heading_and_side_must_be_known() {
    refused(
        dock(9.55, 0.0, f32::NAN),
        MissionResult::InvalidParam4,
        "needs a finite heading in param4",
    );
    refused(
        dock(9.55, 7.0, 90.0),
        MissionResult::InvalidParam1,
        "dock side must be a whole number in 0..=4",
    );
}

#[test]
fn waypoint_with_heading_mid_mission_is_not_a_dock() {
    // A heading waypoint that is not last must be traversable.
    let map = Harbour;
    let v = Validator {
        map: Some(&map),
        ..Validator::new()
    };
    let mut s = Server::new(Plans::default(), ProtocolConfig::default());
    let items = [
        local_wp(0, 6.0, 9.55, 90.0),
        local_wp(1, 1.0, 1.0, f32::NAN),
    ];
    let out = upload(&mut s, &items, MissionType::Mission, &v);
    assert_eq!(
        acks(&out)[0].result,
        MissionResult::InvalidParam5X,
        "{:?}",
        texts(&out)
    );
}

#[test]
fn guided_dock_goes_through_the_same_checks() {
    let map = Harbour;
    let v = Validator {
        map: Some(&map),
        ..Validator::new()
    };
    assert!(v.check_command(&dock(9.55, 0.0, 180.0)).is_ok());
    let err = v.check_command(&dock(9.8, 0.0, 90.0)).unwrap_err();
    assert_eq!(err.result, MissionResult::InvalidParam5X);
    assert!(
        err.to_string().contains("MAV_MISSION_INVALID_PARAM5_X"),
        "{err}"
    );
}

#[test]
fn bad_delay_speed_and_time_of_day() {
    let delay = |p1: f32| ItemInt {
        frame: frame::MISSION,
        command: cmd::NAV_DELAY,
        param1: p1,
        ..ItemInt::default()
    };
    refused(
        delay(-1.0),
        MissionResult::InvalidParam1,
        "time of day (param1 = -1) is not supported",
    );
    refused(
        delay(f32::NAN),
        MissionResult::InvalidParam1,
        "delay must be a finite number",
    );
    let speed = ItemInt {
        frame: frame::MISSION,
        command: cmd::DO_CHANGE_SPEED,
        param1: 1.0,
        param2: -5.0,
        param3: -1.0,
        ..ItemInt::default()
    };
    refused(
        speed,
        MissionResult::InvalidParam2,
        "speed must be -1 (unchanged), -2 (default) or",
    );
}

#[test]
fn side_dock_heading_follows_the_quay_not_param4() {
    // Port side to a quay to the east: heading 180° from the quay. Were param4 (90°, bow to the
    // quay) used, the hull would not fit (see above).
    accepted(dock(QUAY_EAST_M - HULL_RADIUS_M - 0.15, 3.0, 90.0));
}
