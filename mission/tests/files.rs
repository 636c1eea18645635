//! QGC `.plan` and `QGC WPL 110` files as other tools write them, and their error messages.

use mission::file::qgc_plan::{self, PlanError};
use mission::file::wpl::{self, HomeLine, WplError};
use mission::{Item, Position};

const MISSION_PLANNER_WPL: &str = "QGC WPL 110
0\t1\t0\t16\t0\t0\t0\t0\t63.4305\t10.3951\t12.5\t1
1\t0\t3\t16\t2\t0.5\t0\t0\t63.4306\t10.3952\t0\t1
2\t0\t3\t178\t1\t0.4\t-1\t0\t0\t0\t0\t1
3\t0\t3\t16\t0\t0\t0\t90\t63.4307\t10.3953\t0\t1
4\t0\t2\t177\t1\t2\t0\t0\t0\t0\t0\t1
";

#[test]
fn mission_planner_file_with_home_line() {
    let f = wpl::parse(MISSION_PLANNER_WPL, HomeLine::First).unwrap();
    let home = f.home.unwrap();
    // Tolerance 1e-9 rad (~6 mm).
    assert!((home.lat_rad - 63.4305_f64.to_radians()).abs() < 1e-9);
    assert_eq!(f.items.len(), 4);
    match f.items[0] {
        Item::Waypoint(w) => {
            assert_eq!(
                (w.hold_s, w.acceptance_radius_m, w.yaw_rad),
                (2.0, 0.5, Some(0.0))
            );
            assert!(matches!(w.position, Position::Global { .. }));
        }
        other => panic!("{other:?}"),
    }
    // DO_JUMP 1 (line index, home = 0) → the vehicle's item 0.
    assert_eq!(
        f.items[3],
        Item::Jump {
            target_seq: 0,
            repeat: 2
        }
    );
    // Written back with the same home, it reads the same.
    let again = wpl::parse(&wpl::emit(&f.items, f.home.as_ref()), HomeLine::First).unwrap();
    assert_eq!(again, f);
}

#[test]
fn wpl_errors_name_the_line_and_field() {
    let err = wpl::parse("QGC WPL 100\n", HomeLine::Absent).unwrap_err();
    assert!(matches!(err, WplError::Header { .. }), "{err}");
    let text = "QGC WPL 110\n0\t1\t3\t16\t0\t0\t0\t0\t63.4\t10.3\t0\n";
    let err = wpl::parse(text, HomeLine::Absent).unwrap_err();
    assert_eq!(
        err.to_string(),
        "line 2: expected 12 fields (INDEX CURRENT FRAME COMMAND P1..P7 AUTOCONTINUE), found 11"
    );
    let text = "QGC WPL 110\n0\t1\t3\t16\t0\tabc\t0\t0\t63.4\t10.3\t0\t1\n";
    let err = wpl::parse(text, HomeLine::Absent).unwrap_err();
    assert_eq!(
        err.to_string(),
        "line 2, field P2: \"abc\" is not a valid number"
    );
    let text = "QGC WPL 110\n0\t1\t3\t16\t0\t0\t0\t0\t63.4\t10.3\t0\t1\n2\t0\t3\t16\t0\t0\t0\t0\t63.4\t10.3\t0\t1\n";
    let err = wpl::parse(text, HomeLine::Absent).unwrap_err();
    assert_eq!(err.to_string(), "line 3: item index 2, expected 1");
    let text = "QGC WPL 110\n0\t1\t3\t16\t0\t0\t0\t0\t63.4\t10.3\t0\t1\n1\t0\t3\t17\t0\t0\t0\t0\t63.4\t10.3\t0\t1\n";
    let err = wpl::parse(text, HomeLine::Absent).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("line 3: command 17 is not supported"),
        "{err}"
    );
    assert!(err.to_string().contains("MAV_MISSION_UNSUPPORTED"), "{err}");
    let text = "QGC WPL 110\n0\t1\t3\t16\t0\t0\t0\tinf\t63.4\t10.3\t0\t1\n";
    let err = wpl::parse(text, HomeLine::Absent).unwrap_err();
    assert!(
        err.to_string().contains("MAV_MISSION_INVALID_PARAM4"),
        "{err}"
    );
}

const QGC_PLAN: &str = r#"{
    "fileType": "Plan",
    "geoFence": {
        "circles": [ { "circle": { "center": [63.4310, 10.3960], "radius": 5.5 }, "inclusion": false, "version": 1 } ],
        "polygons": [ { "inclusion": true, "polygon": [[63.43, 10.39], [63.44, 10.39], [63.44, 10.40]], "version": 1 } ],
        "version": 2
    },
    "groundStation": "QGroundControl",
    "mission": {
        "cruiseSpeed": 15,
        "firmwareType": 0,
        "hoverSpeed": 5,
        "items": [
            { "autoContinue": true, "command": 16, "doJumpId": 1, "frame": 3,
              "params": [0, 0, 0, null, 63.4305, 10.3951, 0], "type": "SimpleItem" },
            { "autoContinue": true, "command": 177, "doJumpId": 2, "frame": 2,
              "params": [1, 3, 0, 0, 0, 0, 0], "type": "SimpleItem" },
            { "autoContinue": true, "command": 16, "doJumpId": 3, "frame": 3,
              "params": [0, 0, 0, 90, 63.4307, 10.3953, 0], "type": "SimpleItem" }
        ],
        "plannedHomePosition": [63.4300, 10.3950, 12],
        "vehicleType": 11,
        "version": 2
    },
    "rallyPoints": { "points": [[63.4301, 10.3951, 0]], "version": 2 },
    "version": 1
}"#;

#[test]
fn qgc_plan_file_reads_all_three_plans() {
    let p = qgc_plan::parse(QGC_PLAN).unwrap();
    assert_eq!(p.mission.len(), 3);
    match p.mission[0] {
        Item::Waypoint(w) => assert_eq!(w.yaw_rad, None, "null yaw = free"),
        other => panic!("{other:?}"),
    }
    assert_eq!(
        p.mission[1],
        Item::Jump {
            target_seq: 0,
            repeat: 3
        },
        "doJumpId 1 is item 0"
    );
    assert_eq!(p.fence.len(), 4, "3 vertices + 1 circle");
    assert!(matches!(
        p.fence[0],
        Item::FenceVertex {
            inclusion: true,
            vertex_count: 3,
            ..
        }
    ));
    assert!(
        matches!(p.fence[3], Item::FenceCircle { inclusion: false, radius_m, .. } if radius_m == 5.5)
    );
    assert_eq!(p.rally.len(), 1);
    assert!(p.home.is_some());
    assert_eq!(qgc_plan::parse(&qgc_plan::emit(&p).unwrap()).unwrap(), p);
}

#[test]
fn plan_errors_name_the_field() {
    let err = qgc_plan::parse(
        &QGC_PLAN.replace("\"params\": [1, 3, 0, 0, 0, 0, 0]", "\"params\": [1, 3]"),
    )
    .unwrap_err();
    assert_eq!(
        err.to_string(),
        "mission.items[1].params: expected 7 values, found 2"
    );
    let err =
        qgc_plan::parse(&QGC_PLAN.replace("[0, 0, 0, null, 63.4305", "[0, 0, 0, \"x\", 63.4305"))
            .unwrap_err();
    assert_eq!(
        err.to_string(),
        "mission.items[0].params[3]: expected a number, found \"x\""
    );
    let err =
        qgc_plan::parse(&QGC_PLAN.replacen("\"SimpleItem\"", "\"ComplexItem\"", 1)).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("mission.items[0]: item type \"ComplexItem\" is not supported"),
        "{err}"
    );
    let err = qgc_plan::parse(&QGC_PLAN.replace("\"fileType\": \"Plan\",", "")).unwrap_err();
    assert_eq!(err.to_string(), "fileType: missing");
    let err = qgc_plan::parse(&QGC_PLAN.replace("\"radius\": 5.5", "\"radius\": -1")).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("geoFence.circles[0]: circle radius must be > 0 m"),
        "{err}"
    );
    let err = qgc_plan::parse(
        &QGC_PLAN
            .replace(
                "\"command\": 16, \"doJumpId\": 3",
                "\"command\": 16, \"doJumpId\": 3, \"x\": 1",
            )
            .replace("63.4307", "95.0"),
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .starts_with("mission.items[2]: latitude 95.0000000° is outside ±90°"),
        "{err}"
    );
    let err = qgc_plan::parse("{ \"fileType\": ").unwrap_err();
    assert!(matches!(err, PlanError::Json { line: 1, .. }), "{err}");
    // A local fence item cannot be written to a .plan.
    let mut p = qgc_plan::parse(QGC_PLAN).unwrap();
    p.rally[0] = Item::Rally {
        position: Position::LocalNed {
            north_m: 1.0,
            east_m: 1.0,
            down_m: 0.0,
        },
    };
    let err = qgc_plan::emit(&p).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("rally item 0: a LOCAL_NED position cannot be stored here"),
        "{err}"
    );
}
