//! The bundled `sim/scenarios/harbour_dock.toml`: a berth on pier1-north seen past the moored
//! boat from the start, its way in (round the moored boat's far side) not yet seen. Known water
//! has no way there, so the planner goes through the unknown water
//! (`PlannerParams::unknown_when_unreachable`) and replans as it fills in; before 2026-12-22
//! the run ended "no path to the goal".

use sim::report::Outcome;
use sim::runner;
use sim::scenario::Scenario;
use std::path::Path;

#[test]
fn a_berth_whose_way_in_is_unseen_is_reached_through_unknown_water() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/harbour_dock.toml");
    let s = Scenario::load(&path).unwrap();
    let r = runner::run(&s, &mut |_| {}).unwrap().report;
    assert_eq!(r.outcome, Outcome::Docked, "{}: {:?}", r.reason, r.events);
    let d = &r.docks[0];
    // The benchmark's tolerance: 5 cm and 3°, no contact.
    assert!(d.settled && d.position_error_m < 0.05, "{d:?}");
    assert!(d.heading_error_deg < 3.0, "{d:?}");
    assert_eq!(r.contacts, 0, "{:?}", r.events);
}
