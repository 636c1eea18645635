//! The bundled QGroundControl plan (`sim/scenarios/harbour_plan.toml` + `.plan`): its one global
//! dock item lands on berth pier1-north through the default geo origin, and the boat docks there
//! lock-step.

use sim::report::Outcome;
use sim::runner;
use sim::scenario::{MissionFormat, Scenario};
use std::path::Path;

#[test]
fn the_bundled_qgc_plan_docks_at_pier1_north() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/harbour_plan.toml");
    let s = Scenario::load(&path).unwrap();
    assert_eq!(s.name, "harbour_plan");
    let f = s.mission_file.as_ref().unwrap();
    assert_eq!((f.format, f.items.len()), (MissionFormat::Plan, 1));
    let out = runner::run(&s, &mut |_| {}).unwrap();
    let r = &out.report;
    assert_eq!(r.outcome, Outcome::Docked, "{}: {:?}", r.reason, r.events);
    assert!(r.notes.is_empty(), "nothing left undone: {:?}", r.notes);
    let d = &r.docks[0];
    // The lat / lon of the .plan (1e-7 deg) place the berth on pier1-north within 1 cm.
    assert!(
        (d.berth[0] - 17.42).abs() < 0.01 && (d.berth[1] - 9.3).abs() < 0.01,
        "{:?}",
        d.berth
    );
    assert!((d.heading_deg - 90.0).abs() < 1e-4, "{}", d.heading_deg);
    // Settled within the benchmark's tolerance: 5 cm and 3°.
    assert!(d.settled && d.position_error_m < 0.05, "{d:?}");
    assert!(d.heading_error_deg < 3.0, "{d:?}");
    // No contact: until 2026-12-22 the approach touched the low boat west of the berth (near
    // (17.45, 8.17) m, turning at the staging pose); the proximity margin keeps it clear now.
    assert_eq!(r.contacts, 0, "{:?}", r.events);
    // The notes reach report.json (an empty array here).
    assert_eq!(
        serde_json::to_value(r).unwrap()["notes"],
        serde_json::json!([])
    );
}
