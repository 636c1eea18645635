//! Same seed, same report.json (minus the measured timing keys); another seed, another run.

use sim::report::Outcome;
use sim::runner;
use sim::scenario::Scenario;
use std::path::Path;

const OPEN_DOCK: &str = r#"
map = "open"
start = [10.0, 10.0, 0.0]
mode = "fixed"
seed = 11
time_limit_s = 90
[[items]]
kind = "dock"
position = [11.5, 10.5]
heading_deg = 90
"#;

#[test]
fn same_seed_gives_the_same_report() {
    let s = Scenario::parse(OPEN_DOCK, Path::new(".")).unwrap();
    let a = runner::run(&s, &mut |_| {}).unwrap().report;
    let b = runner::run(&s, &mut |_| {}).unwrap().report;
    assert_eq!(a.deterministic_json(), b.deterministic_json());
    // The run did something worth comparing: it docked, within 5 cm and 3°.
    assert_eq!(a.outcome, Outcome::Docked, "{}", a.reason);
    assert!(
        a.docks[0].position_error_m < 0.05 && a.docks[0].heading_error_deg < 3.0,
        "{:?}",
        a.docks
    );
    let mut s2 = s.clone();
    s2.seed = 12;
    let c = runner::run(&s2, &mut |_| {}).unwrap().report;
    assert_ne!(
        a.deterministic_json()["path_length_m"],
        c.deterministic_json()["path_length_m"],
        "another seed draws other sensor noise"
    );
}
