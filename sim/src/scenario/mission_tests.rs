//! `mission = "FILE"` parsing: a `.plan`, a `.waypoints` file, and every way a file can be
//! wrong, each naming the field and the file.

use super::*;
use mission::Position;

/// A scratch folder holding `files`, removed on drop.
struct Dir(PathBuf);

impl Dir {
    fn new(name: &str, files: &[(&str, &str)]) -> Self {
        let d = std::env::temp_dir().join(format!("sim-mission-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        for (f, text) in files {
            std::fs::write(d.join(f), text).unwrap();
        }
        Self(d)
    }

    fn parse(&self, toml: &str) -> Result<Scenario, ScenarioError> {
        Scenario::parse(toml, &self.0)
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn field_error(r: Result<Scenario, ScenarioError>) -> (String, String) {
    match r {
        Err(ScenarioError::Field { field, reason }) => (field, reason),
        other => panic!("expected a field error, got {other:?}"),
    }
}

/// A QGC plan: a global waypoint (QGC's extra keys included) and a local dock by heading.
const PLAN: &str = r#"{
  "fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
  "geoFence": {"circles": [], "polygons": [], "version": 2},
  "rallyPoints": {"points": [[63.439, 10.3997, 0]], "version": 2},
  "mission": {"version": 2, "firmwareType": 0, "vehicleType": 11, "cruiseSpeed": 0.5,
    "hoverSpeed": 0.5, "plannedHomePosition": [63.4389, 10.3996, 0],
    "items": [
      {"AMSLAltAboveTerrain": null, "Altitude": 0, "AltitudeMode": 1, "autoContinue": true,
       "command": 16, "doJumpId": 1, "frame": 3, "params": [0, 0, 0, null, 63.439, 10.3997, 0],
       "type": "SimpleItem"},
      {"autoContinue": true, "command": 45100, "doJumpId": 2, "frame": 1,
       "params": [0, null, null, 90, 17.42, 9.3, 0], "type": "SimpleItem"}
    ]}
}"#;

/// Mission Planner's layout: line 0 is home, then a global waypoint and a delay.
const WPL: &str = "QGC WPL 110\n\
0\t1\t0\t16\t0\t0\t0\t0\t63.4389\t10.3996\t0\t1\n\
1\t0\t3\t16\t0\t0\t0\t0\t63.439\t10.3997\t0\t1\n\
2\t0\t3\t93\t4\t0\t0\t0\t0\t0\t0\t1\n";

#[test]
fn a_qgc_plan_is_read_relative_to_the_scenario_with_the_default_origin() {
    let d = Dir::new("plan", &[("dock.plan", PLAN)]);
    let s = d
        .parse("map = \"harbour\"\nmission = \"dock.plan\"")
        .unwrap();
    assert!(s.items.is_empty(), "no inline items");
    let f = s.mission_file.unwrap();
    assert_eq!(f.path, d.0.join("dock.plan"));
    assert_eq!(f.format, MissionFormat::Plan);
    assert_eq!(f.items.len(), 2);
    assert!(matches!(
        f.items[0],
        mission::Item::Waypoint(w) if matches!(w.position, Position::Global { .. })
    ));
    match f.items[1] {
        mission::Item::Dock(dock) => {
            // 90° within 1e-6 rad (f32 param4).
            assert!((dock.yaw_rad.unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
            assert_eq!(dock.side, None);
        }
        other => panic!("{other:?}"),
    }
    // The daemon's ORIGIN_LAT / ORIGIN_LON defaults, within 1e-12 rad.
    let [lat, lon] = DEFAULT_GEO_ORIGIN_DEG;
    assert!((f.geo_origin.origin_lat_rad - lat.to_radians()).abs() < 1e-12);
    assert!((f.geo_origin.origin_lon_rad - lon.to_radians()).abs() < 1e-12);
    assert!(f.home_rad.is_some());
    // The rally point is not used: said so, not dropped silently.
    assert_eq!(f.notes.len(), 1, "{:?}", f.notes);
    assert!(f.notes[0].contains("rallyPoints"), "{:?}", f.notes);
    // An explicit origin replaces the default.
    let s = d
        .parse("map = \"harbour\"\nmission = \"dock.plan\"\ngeo_origin = [59.9, 10.7]")
        .unwrap();
    let g = s.mission_file.unwrap().geo_origin;
    assert!((g.origin_lat_rad - 59.9f64.to_radians()).abs() < 1e-12);
}

#[test]
fn the_default_origin_is_the_daemons() {
    let default = |name: &str| {
        autopilot::gcs::PARAMS
            .iter()
            .find(|p| p.name == name)
            .map(|p| p.default)
    };
    assert_eq!(default("ORIGIN_LAT"), Some(DEFAULT_GEO_ORIGIN_DEG[0]));
    assert_eq!(default("ORIGIN_LON"), Some(DEFAULT_GEO_ORIGIN_DEG[1]));
}

#[test]
fn a_waypoints_file_reads_with_or_without_a_home_line() {
    let d = Dir::new("wpl", &[("route.waypoints", WPL), ("route.txt", WPL)]);
    let s = d
        .parse("map = \"harbour\"\nmission = \"route.waypoints\"")
        .unwrap();
    let f = s.mission_file.unwrap();
    assert_eq!(f.format, MissionFormat::Wpl);
    assert_eq!(f.items.len(), 2, "line 0 is home by default");
    assert!(matches!(f.items[1], mission::Item::Delay { delay_s, .. } if delay_s == 4.0));
    // Home at the origin within 1e-9 rad.
    let [hl, _] = f.home_rad.unwrap();
    assert!((hl - 63.4389f64.to_radians()).abs() < 1e-9);
    // Another extension: recognised by its header. Without a home line every line is an item.
    let s = d
        .parse("map = \"harbour\"\nmission = \"route.txt\"\nwpl_home_line = false")
        .unwrap();
    let f = s.mission_file.unwrap();
    assert_eq!(
        (f.format, f.items.len(), f.home_rad),
        (MissionFormat::Wpl, 3, None)
    );
}

#[test]
fn a_missing_file_names_the_field_and_the_file() {
    let d = Dir::new("missing", &[]);
    let (field, reason) = field_error(d.parse("map = \"harbour\"\nmission = \"nope.plan\""));
    assert_eq!(field, "mission");
    assert!(reason.starts_with("cannot read "), "{reason}");
    assert!(reason.contains("nope.plan"), "{reason}");
}

#[test]
fn bad_files_name_the_field_the_file_and_the_reason() {
    let unsupported = PLAN.replacen("\"command\": 16", "\"command\": 17", 1);
    let complex = PLAN.replacen("\"SimpleItem\"", "\"ComplexItem\"", 1);
    let short_params = PLAN.replacen("[0, 0, 0, null, 63.439", "[0, 0, null, 63.439", 1);
    let d = Dir::new(
        "bad",
        &[
            ("broken.plan", "{ \"fileType\": \"Plan\", "),
            ("unsupported.plan", &unsupported),
            ("complex.plan", &complex),
            ("short.plan", &short_params),
            ("bad.waypoints", "QGC WPL 110\n0\t1\t3\t16\t0\t0\n"),
            ("notes.txt", "buy milk\n"),
            (
                "empty.plan",
                r#"{"fileType": "Plan", "version": 1, "mission": {"items": []}}"#,
            ),
        ],
    );
    let cases: &[(&str, &[&str])] = &[
        ("broken.plan", &["broken.plan: line 1, column"]),
        (
            "unsupported.plan",
            &["mission.items[0]", "command 17", "MAV_MISSION_UNSUPPORTED"],
        ),
        (
            "complex.plan",
            &["mission.items[0]", "\"ComplexItem\" is not supported"],
        ),
        (
            "short.plan",
            &["mission.items[0].params", "expected 7 values"],
        ),
        (
            "bad.waypoints",
            &["bad.waypoints: line 2", "expected 12 fields"],
        ),
        (
            "notes.txt",
            &["neither a QGC .plan (JSON) nor a QGC WPL 110 file"],
        ),
        ("empty.plan", &["no mission items"]),
    ];
    for (file, words) in cases {
        let (field, reason) =
            field_error(d.parse(&format!("map = \"harbour\"\nmission = \"{file}\"")));
        assert_eq!(field, "mission", "{file}");
        for w in *words {
            assert!(reason.contains(w), "{file}: {reason:?} lacks {w:?}");
        }
    }
}

#[test]
fn mission_and_inline_items_together_are_refused() {
    let d = Dir::new("both", &[("dock.plan", PLAN)]);
    let (field, reason) = field_error(
        d.parse("map = \"harbour\"\nmission = \"dock.plan\"\n[[items]]\nkind = \"takeoff\""),
    );
    assert_eq!(field, "items");
    assert!(reason.contains("not both"), "{reason}");
}

#[test]
fn origin_and_home_line_keys_are_checked() {
    let d = Dir::new("keys", &[("dock.plan", PLAN)]);
    let cases: &[(&str, &str)] = &[
        (
            "geo_origin = [63.0, 10.0]\nexplore_first = true",
            "geo_origin",
        ),
        (
            "wpl_home_line = true\nexplore_first = true",
            "wpl_home_line",
        ),
        (
            "mission = \"dock.plan\"\nwpl_home_line = false",
            "wpl_home_line",
        ),
        (
            "mission = \"dock.plan\"\ngeo_origin = [91.0, 10.0]",
            "geo_origin[0]",
        ),
        (
            "mission = \"dock.plan\"\ngeo_origin = [63.0, 181.0]",
            "geo_origin[1]",
        ),
        ("mission = \"dock.plan\"\ngeo_origin = [63.0]", "geo_origin"),
        ("mission = 3", "mission"),
        ("mission = \"\"", "mission"),
    ];
    for (text, want) in cases {
        let (field, _) = field_error(d.parse(&format!("map = \"harbour\"\n{text}")));
        assert_eq!(field, *want, "for:\n{text}");
    }
}
