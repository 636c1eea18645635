//! Thesis Fig. 6.2: docking with a 90° heading. The heading setpoint switches to 90° near the
//! berth (here blended over the last metre before the staging pose, not a step) and the boat
//! settles at the berth within the docking tolerance.

use sim::report::Outcome;
use sim::runner;
use sim::scenario::Scenario;
use std::path::Path;

#[test]
fn heading_setpoint_turns_to_ninety_degrees_near_the_berth_and_the_boat_settles() {
    let s = Scenario::parse(
        "map = \"open\"\nstart = [10.0, 10.0, 0.0]\nseed = 2\ntime_limit_s = 150\n\
         [[items]]\nkind = \"dock\"\nposition = [13.0, 11.0]\nheading_deg = 90\n",
        Path::new("."),
    )
    .unwrap();
    let out = runner::run(&s, &mut |_| {}).unwrap();
    let r = &out.report;
    assert_eq!(r.outcome, Outcome::Docked, "{}", r.reason);
    // Settled within 5 cm and 3° (the benchmark's tolerance), no contact.
    assert!(r.docks[0].position_error_m < 0.05, "{:?}", r.docks);
    assert!(r.docks[0].heading_error_deg < 3.0, "{:?}", r.docks);
    assert_eq!(r.contacts, 0);
    let berth = (13.0, 11.0);
    let psi_d = |s: &sim::report::Sample| s.eta_d.map(|e| e.psi_rad.to_degrees());
    let far: Vec<f64> = out
        .trace
        .samples
        .iter()
        .filter(|s| (s.eta.x_m - berth.0).hypot(s.eta.y_m - berth.1) > 2.5)
        .filter_map(psi_d)
        .collect();
    let near: Vec<f64> = out
        .trace
        .samples
        .iter()
        .filter(|s| (s.eta.x_m - berth.0).hypot(s.eta.y_m - berth.1) < 1.0)
        .filter_map(psi_d)
        .collect();
    assert!(!far.is_empty() && !near.is_empty());
    // Far from the berth the boat heads along its path (north-ish, LOS): ψ_d within 30° of 0°.
    assert!(far.iter().all(|p| p.abs() < 30.0), "far: {far:?}");
    // Near the berth the setpoint is the dock heading, 90° within 0.01°.
    assert!(
        near.iter().all(|p| (p - 90.0).abs() < 0.01),
        "near: {near:?}"
    );
}
