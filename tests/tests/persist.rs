//! Persistence regressions (in-process daemon, test ground station): the daemon acknowledges a
//! plan or a parameter only once it is on disk, torn temporary files from a kill do not break
//! a restart, and a state file that cannot be read stops the start instead of being replaced.
//! The SIGKILL test (`tests/sigkill/`) covers the same guarantees at random kill points.
#![allow(clippy::unwrap_used, missing_docs)]

use mission::wire::{cmd, frame, ItemInt};
use saucer_tests::daemon::{temp_dir, Daemon, Options};
use saucer_tests::GroundStation;
use std::time::Duration;

fn options(gs: &GroundStation, name: &str) -> Options {
    Options {
        gcs: vec![format!("udpout:127.0.0.1:{}", gs.port().unwrap())],
        state_dir: temp_dir(name),
        ..Options::default()
    }
}

/// A waypoint in open water of the bundled harbour, `north_m` north of the origin.
fn mission(north_m: f64) -> Vec<ItemInt> {
    let origin = mission::FlatEarth::new(
        mav_dialect::units::deg_to_rad(63.4389),
        mav_dialect::units::deg_to_rad(10.3996),
    );
    let (lat, lon) = origin.to_geodetic(mission::PointNed::new(north_m, 10.0));
    vec![ItemInt {
        seq: 0,
        current: 1,
        frame: frame::GLOBAL_RELATIVE_ALT_INT,
        command: cmd::NAV_WAYPOINT,
        autocontinue: 1,
        param2: 0.5,
        param4: f32::NAN,
        x: mav_dialect::units::rad_to_deg_e7(lat).unwrap(),
        y: mav_dialect::units::rad_to_deg_e7(lon).unwrap(),
        ..ItemInt::default()
    }]
}

fn same(a: &[ItemInt], b: &[ItemInt]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.same_bits(y))
}

#[test]
fn a_plan_that_cannot_be_written_is_never_acknowledged() {
    let mut gs = GroundStation::bind().unwrap();
    let opts = options(&gs, "unwritable-plans");
    // The temporary file cannot be created: every write of plans.json fails.
    std::fs::create_dir(opts.state_dir.join("plans.tmp")).unwrap();
    let d = Daemon::start(&opts);
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    let r = gs.upload(0, &mission(10.0));
    assert!(
        r.is_err(),
        "no MISSION_ACK for a plan that is not on disk, got {r:?}"
    );
    let e = d.stop().unwrap_err();
    assert!(format!("{e:#}").contains("plans.json"), "{e:#}");
    std::fs::remove_dir_all(&opts.state_dir).unwrap();
}

#[test]
fn a_parameter_that_cannot_be_written_is_never_echoed() {
    let mut gs = GroundStation::bind().unwrap();
    let opts = options(&gs, "unwritable-params");
    std::fs::create_dir(opts.state_dir.join("params.tmp")).unwrap();
    let d = Daemon::start(&opts);
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    let r = gs.param_set("FS_GCS_TIMEOUT", 7.0);
    assert!(
        r.is_err(),
        "no PARAM_VALUE echo before the write, got {r:?}"
    );
    let e = d.stop().unwrap_err();
    assert!(format!("{e:#}").contains("params.json"), "{e:#}");
    std::fs::remove_dir_all(&opts.state_dir).unwrap();
}

#[test]
fn torn_temp_files_left_by_a_kill_do_not_break_a_restart() {
    let mut gs = GroundStation::bind().unwrap();
    let opts = options(&gs, "torn-temp");
    let d = Daemon::start(&opts);
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    assert_eq!(gs.upload(0, &mission(10.0)).unwrap(), 0);
    assert_eq!(gs.param_set("FS_GCS_TIMEOUT", 7.0).unwrap(), 7.0);
    d.stop().unwrap();
    // What a kill inside write_atomic leaves: half-written temporary files.
    let dir = &opts.state_dir;
    std::fs::write(dir.join("plans.tmp"), b"{\"mission\": {\"items\": [{").unwrap();
    std::fs::write(dir.join("params.tmp"), b"{\"FS_GCS_TIM").unwrap();

    gs.pump(Duration::from_millis(50));
    gs.forget();
    let d = Daemon::start(&opts);
    gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    assert!(
        same(&gs.download(0).unwrap(), &mission(10.0)),
        "stored plan"
    );
    // Exact: 7 is exact in f32.
    assert_eq!(gs.param_read("FS_GCS_TIMEOUT").unwrap(), 7.0);
    // The next writes go through and replace the torn files.
    assert_eq!(gs.upload(0, &mission(12.0)).unwrap(), 0);
    assert_eq!(gs.param_set("FS_GCS_TIMEOUT", 9.0).unwrap(), 9.0);
    d.stop().unwrap();
    assert!(!dir.join("plans.tmp").exists() && !dir.join("params.tmp").exists());
    let text = std::fs::read_to_string(dir.join("plans.json")).unwrap();
    let plans: mission::Plans = serde_json::from_str(&text).unwrap();
    assert_eq!(plans.mission.items.len(), 1);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn an_unreadable_state_file_stops_the_start_instead_of_being_replaced() {
    for name in ["plans.json", "params.json"] {
        let gs = GroundStation::bind().unwrap();
        let opts = options(&gs, &format!("unreadable-{name}"));
        // A directory: reading it fails with something other than "not found".
        std::fs::create_dir(opts.state_dir.join(name)).unwrap();
        let e = Daemon::start(&opts).stop().unwrap_err();
        assert!(format!("{e:#}").contains(name), "{name}: {e:#}");
        std::fs::remove_dir_all(&opts.state_dir).unwrap();
    }
}
