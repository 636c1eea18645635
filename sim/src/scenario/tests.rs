//! Scenario parsing tests: the issue's example parses, every bad field is named.

use super::*;

const EXAMPLE: &str = r#"
map = "harbour"
resolution = 0.1
origin = [0.0, 0.0]
start = [5.0, 3.0, 0.0]
mode = "fixed"
seed = 7
explore_first = false
time_limit_s = 600
[[items]]
kind = "dock"
position = [12.0, 4.5]
heading_deg = 90
[[items]]
kind = "takeoff"
[[items]]
kind = "dock"
position = [2.0, 8.0]
side = "port"
"#;

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse(text, Path::new("/scen"))
}

fn field_of(text: &str) -> String {
    match parse(text) {
        Err(ScenarioError::Field { field, .. }) => field,
        other => panic!("expected a field error, got {other:?}"),
    }
}

#[test]
fn the_issue_example_parses() {
    let s = parse(EXAMPLE).unwrap();
    assert_eq!(s.map, MapSource::Bundled("harbour".into()));
    assert_eq!(s.mode, Mode::Fixed);
    assert_eq!(s.seed, 7);
    assert_eq!(s.items.len(), 3);
    let start = s.start.unwrap();
    assert!((start.x_m - 5.0).abs() < 1e-12 && (start.y_m - 3.0).abs() < 1e-12);
    match &s.items[0] {
        Item::Dock {
            place: Place::Position(p),
            attitude: Some(Attitude::Heading(h)),
        } => {
            assert_eq!(*p, [12.0, 4.5]);
            // 90° within 1e-12 rad.
            assert!((h - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(s.items[1], Item::TakeOff);
    assert!(matches!(
        s.items[2],
        Item::Dock {
            attitude: Some(Attitude::Side(Side::Port)),
            ..
        }
    ));
}

#[test]
fn defaults_and_relative_paths() {
    let s = parse("map = \"maps/pier.png\"\nexplore_first = true\nmode = 3\n").unwrap();
    assert_eq!(s.map, MapSource::File(PathBuf::from("/scen/maps/pier.png")));
    assert_eq!(s.mode, Mode::Mode3);
    assert_eq!(s.start, None);
    assert_eq!(s.resolution_m, None);
    assert_eq!(s.origin_ned, None);
    assert!((s.time_limit_s - 600.0).abs() < 1e-12);
    assert!(s.noise.enabled);
    assert_eq!(s.pose, PoseSource::Truth);
    let slam = parse("map = \"basin\"\nexplore_first = true\npose = \"slam\"\n").unwrap();
    assert_eq!(slam.pose, PoseSource::Slam);
    let off = parse("map = \"open\"\nexplore_first = true\nnoise = false\n").unwrap();
    assert!(!off.noise.enabled);
}

#[test]
fn every_bad_field_is_named() {
    let cases: &[(&str, &str)] = &[
        ("explore_first = true", "map"),
        ("map = 3\nexplore_first = true", "map"),
        ("map = \"open\"\nexplore_first = true\nresolution = -1", "resolution"),
        ("map = \"open\"\nexplore_first = true\nresolution = nan", "resolution"),
        ("map = \"open\"\nexplore_first = true\norigin = [1.0]", "origin"),
        ("map = \"open\"\nexplore_first = true\nstart = [1.0, 2.0, \"x\"]", "start[2]"),
        ("map = \"open\"\nexplore_first = true\nmode = \"5\"", "mode"),
        ("map = \"open\"\nexplore_first = true\nseed = -1", "seed"),
        ("map = \"open\"\nexplore_first = \"yes\"", "explore_first"),
        ("map = \"open\"\nexplore_first = true\ntime_limit_s = 0", "time_limit_s"),
        ("map = \"open\"\nexplore_first = true\nstrat = [0, 0, 0]", "strat"),
        ("map = \"open\"\nexplore_first = true\n[noise]\nlidar_dropout = 2", "noise.lidar_dropout"),
        ("map = \"open\"\nexplore_first = true\n[noise]\nsigma = 2", "noise.sigma"),
        ("map = \"open\"", "items"),
        ("map = \"open\"\n[[items]]\nkind = \"dock\"\nposition = [1, 2]", "items[0].heading_deg"),
        ("map = \"open\"\n[[items]]\nkind = \"dock\"\nheading_deg = 3", "items[0].position"),
        ("map = \"open\"\n[[items]]\nkind = \"fly\"", "items[0].kind"),
        ("map = \"open\"\n[[items]]\nkind = \"takeoff\"\n[[items]]\nkind = \"dock\"\nposition = [1, 2]\nside = \"top\"", "items[1].side"),
        ("map = \"open\"\n[[items]]\nkind = \"dock\"\nposition = [1, 2]\nside = \"port\"\nheading_deg = 1", "items[0].side"),
        ("map = \"open\"\n[[items]]\nkind = \"hold\"", "items[0].seconds"),
        ("map = \"open\"\n[[items]]\nkind = \"waypoint\"\nposition = [1, 2]\nspeed = 3", "items[0].speed"),
        ("map = \"open\"\nmission = \"dock.plan\"", "mission"),
        ("map = \"open\"\nexplore_first = true\ncurrent = [0.1, 0]", "current"),
        ("map = \"open\"\nexplore_first = true\npose = \"gps\"", "pose"),
        ("map = \"open\"\nexplore_first = true\npose = true", "pose"),
    ];
    for (text, field) in cases {
        assert_eq!(field_of(text), *field, "for:\n{text}");
    }
}

#[test]
fn toml_syntax_errors_are_reported_as_such() {
    assert!(matches!(parse("map = "), Err(ScenarioError::Toml(_))));
}
