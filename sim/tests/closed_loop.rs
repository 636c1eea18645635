//! Closed loop in the lock-step simulator: PD (eq. 5.4) → allocation → simulated boat, true
//! pose and velocity fed back (no observer yet), 50 Hz control, 100 Hz physics, open water.
//! Task: from rest to a pose 2 m away with a 90° heading change.
#![allow(clippy::unwrap_used)]

use autopilot::allocation::{allocator_for, Config, Limits, Mode, Previous};
use autopilot::control::{Gains, Pd};
use autopilot::frames::{wrap_pi, PoseNed};
use autopilot::vessel::VesselParams;
use sim::{Boat, World};
use std::f64::consts::FRAC_PI_2;

struct Run {
    final_error_m: f64,
    final_heading_error_rad: f64,
    overshoot_m: f64,
    contacts: u64,
}

fn run(mode: Mode, seconds: f64) -> Run {
    let (world, _info) = World::bundled("open").unwrap();
    let vessel = VesselParams::default();
    let start = PoseNed::new(10.0, 10.0, 0.0);
    let goal = PoseNed::new(10.0 + 2f64.sqrt(), 10.0 + 2f64.sqrt(), FRAC_PI_2);
    let mut boat = Boat::new(world, vessel, start).unwrap();
    let config = Config {
        layout: vessel.layout,
        limits: Limits::from_vessel(&vessel.limits),
        ..Config::default()
    };
    let mut alloc = allocator_for(mode, config).unwrap();
    let pd = Pd::new(Gains::default());
    let dir = ((goal.x_m - start.x_m) / 2.0, (goal.y_m - start.y_m) / 2.0);
    let mut prev: Option<Previous> = None;
    let mut cmd = Default::default();
    let mut overshoot = 0.0f64;
    let steps = (seconds / boat.dt_s()).round() as u64;
    for k in 0..steps {
        if k % 2 == 0 {
            let tau = pd.tau(goal, boat.pose(), boat.velocity());
            let out = alloc.allocate(tau, prev.as_ref());
            cmd = out.command;
            prev = Some(Previous {
                command: cmd,
                dt_s: 0.02,
            });
        }
        boat.step(&cmd);
        let p = boat.pose();
        overshoot = overshoot.max((p.x_m - goal.x_m) * dir.0 + (p.y_m - goal.y_m) * dir.1);
    }
    let p = boat.pose();
    Run {
        final_error_m: p.distance_m(goal),
        final_heading_error_rad: wrap_pi(p.psi_rad - goal.psi_rad).abs(),
        overshoot_m: overshoot,
        contacts: boat.contacts(),
    }
}

#[test]
fn fixed_and_modes_1_2_settle_at_a_pose_two_metres_away() {
    for mode in [Mode::Fixed, Mode::Mode1, Mode::Mode2] {
        let r = run(mode, 60.0);
        eprintln!(
            "mode {mode}: error {:.3} m, heading {:.2}°, overshoot {:.3} m",
            r.final_error_m,
            r.final_heading_error_rad.to_degrees(),
            r.overshoot_m
        );
        // Acceptance: settled within 5 cm and 2°, overshoot ≤ 10 cm, no contact.
        assert!(
            r.final_error_m <= 0.05,
            "mode {mode}: {:.3} m",
            r.final_error_m
        );
        assert!(r.final_heading_error_rad.to_degrees() <= 2.0, "mode {mode}");
        assert!(
            r.overshoot_m <= 0.10,
            "mode {mode}: overshoot {:.3} m",
            r.overshoot_m
        );
        assert_eq!(r.contacts, 0);
    }
}

#[test]
fn mode_3_settles_with_plain_pd_within_stated_limits() {
    // Mode 3 cannot sway or turn on the spot without surge, yet PD alone gets there by
    // combining surge with the bow thruster. Stated limits: 5 cm and 2° after 90 s, overshoot
    // ≤ 0.6 m (measured 0.24 m; 0.46 m before the PD scaled τ as a whole), no contact. Mode 4 does not settle with plain PD (measured
    // 7.8 m off after 90 s): it needs the heading-aware manoeuvre of the sequencer.
    let r = run(Mode::Mode3, 90.0);
    eprintln!(
        "mode 3: error {:.3} m, heading {:.2}°, overshoot {:.3} m",
        r.final_error_m,
        r.final_heading_error_rad.to_degrees(),
        r.overshoot_m
    );
    assert!(r.final_error_m <= 0.05, "{:.3} m", r.final_error_m);
    assert!(r.final_heading_error_rad.to_degrees() <= 2.0);
    assert!(r.overshoot_m <= 0.6, "overshoot {:.3} m", r.overshoot_m);
    assert_eq!(r.contacts, 0);
}
