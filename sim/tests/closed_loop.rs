//! Closed loop in the lock-step simulator: PD (eq. 5.4) → allocation → simulated boat, true
//! pose and velocity fed back (no observer yet), 50 Hz control, 100 Hz physics, open water.
//! Task: from rest to a pose 2 m away with a 90° heading change. Mode 4 reaches it with the
//! heading-aware manoeuvre of `autopilot::guidance::manoeuvre` instead of PD.
#![allow(clippy::unwrap_used)]

use autopilot::allocation::{allocator_for, Config, Limits, Mode, Previous};
use autopilot::control::{Gains, Pd};
use autopilot::frames::{wrap_pi, PoseNed};
use autopilot::guidance::manoeuvre::{ManoeuvreParams, PoseManoeuvre};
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
    // ≤ 0.6 m (measured 0.24 m; 0.46 m before the PD scaled τ as a whole), no contact. Mode 4
    // does not settle with plain PD (measured 7.8 m off after 90 s): it uses the heading-aware
    // manoeuvre below.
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

struct ManoeuvreRun {
    final_error_m: f64,
    final_heading_error_rad: f64,
    /// Largest distance past the goal along its heading once within 0.3 m of it [m].
    overshoot_m: f64,
    /// Largest distance from the start the hull centre went [m].
    excursion_m: f64,
    /// First time the boat was within the tolerances and stayed there to the end [s].
    settled_s: Option<f64>,
    contacts: u64,
}

/// The heading-aware manoeuvre ([`PoseManoeuvre`]: Dubins path to a staging pose behind the goal,
/// LOS heading, surge-only speed control, no sway demand) → allocation → boat, from `start` to
/// the pose 2 m away at 45° to the start heading, turned 90° to starboard.
fn run_manoeuvre(
    mode: Mode,
    start: PoseNed,
    seconds: f64,
    tol: (f64, f64),
    params: ManoeuvreParams,
) -> ManoeuvreRun {
    let (world, _info) = World::bundled("open").unwrap();
    let vessel = VesselParams::default();
    let d = 2.0 / 2f64.sqrt();
    let (c, s) = (start.psi_rad.cos(), start.psi_rad.sin());
    let goal = PoseNed::new(
        start.x_m + d * (c - s),
        start.y_m + d * (s + c),
        wrap_pi(start.psi_rad + FRAC_PI_2),
    );
    let mut boat = Boat::new(world, vessel, start).unwrap();
    let config = Config {
        layout: vessel.layout,
        limits: Limits::from_vessel(&vessel.limits),
        ..Config::default()
    };
    let mut alloc = allocator_for(mode, config).unwrap();
    assert!(!alloc.capabilities().can_sway && !alloc.capabilities().can_yaw_in_place);
    let mut m = PoseManoeuvre::plan(start, goal, params, &vessel).unwrap();
    let mut prev: Option<Previous> = None;
    let mut cmd = Default::default();
    let (mut overshoot, mut excursion) = (0.0f64, 0.0f64);
    let mut settled: Option<f64> = None;
    let mut near = false;
    let steps = (seconds / boat.dt_s()).round() as u64;
    for k in 0..steps {
        if k % 2 == 0 {
            let out = m.step(boat.pose(), boat.velocity(), 0.02);
            let a = alloc.allocate(out.tau, prev.as_ref());
            cmd = a.command;
            prev = Some(Previous {
                command: cmd,
                dt_s: 0.02,
            });
        }
        boat.step(&cmd);
        let p = boat.pose();
        near |= p.distance_m(goal) <= 0.3;
        if near {
            overshoot = overshoot.max(
                (p.x_m - goal.x_m) * goal.psi_rad.cos() + (p.y_m - goal.y_m) * goal.psi_rad.sin(),
            );
        }
        excursion = excursion.max(p.distance_m(start));
        let inside =
            p.distance_m(goal) <= tol.0 && wrap_pi(p.psi_rad - goal.psi_rad).abs() <= tol.1;
        settled = match (inside, settled) {
            (true, None) => Some((k + 1) as f64 * boat.dt_s()),
            (true, s) => s,
            (false, _) => None,
        };
    }
    let p = boat.pose();
    ManoeuvreRun {
        final_error_m: p.distance_m(goal),
        final_heading_error_rad: wrap_pi(p.psi_rad - goal.psi_rad).abs(),
        overshoot_m: overshoot,
        excursion_m: excursion,
        settled_s: settled,
        contacts: boat.contacts(),
    }
}

/// Issue 4's acceptance for mode 4: the heading-aware manoeuvre ([`PoseManoeuvre`], no sway
/// demand) reaches the pose 2 m away turned 90°. Stated limits: within 10 cm and 2° of the goal
/// from at most 400 s on, staying there to 600 s; overshoot past the goal along its heading
/// ≤ 15 cm once within 0.3 m of it; the loop stays within 26 m of the start (planned at a
/// turning radius of 8.5 m: mode 4 turns no tighter than ≈ 7 m); no contact. Measured
/// (both start headings): 7.6-7.7 cm and 0.3° off, settled from 369 s, overshoot 4 mm,
/// excursion 24.2 m. Two start headings, so the limits are not those of one orientation.
/// Mode 3 with the same manoeuvre: 7.8 cm / 0.04° from 345 s, worse than its plain PD above
/// (5 cm / 2° within 90 s), so mode 3 keeps PD.
#[test]
fn mode_4_reaches_the_pose_by_a_heading_aware_manoeuvre() {
    let (tol_m, tol_rad) = (0.10, 2f64.to_radians());
    for psi in [0.0, 2.0] {
        let r = run_manoeuvre(
            Mode::Mode4,
            PoseNed::new(10.0, 10.0, psi),
            600.0,
            (tol_m, tol_rad),
            ManoeuvreParams::default(),
        );
        eprintln!(
            "mode 4, start heading {psi} rad: error {:.3} m, heading {:.2}°, overshoot {:.3} m, \
             excursion {:.2} m, settled from {:?} s",
            r.final_error_m,
            r.final_heading_error_rad.to_degrees(),
            r.overshoot_m,
            r.excursion_m,
            r.settled_s
        );
        assert!(
            r.settled_s.is_some_and(|t| t <= 400.0),
            "not within {tol_m} m and 2° from 400 s on: {:?} s, {:.3} m, {:.2}°",
            r.settled_s,
            r.final_error_m,
            r.final_heading_error_rad.to_degrees()
        );
        assert!(r.overshoot_m <= 0.15, "overshoot {:.3} m", r.overshoot_m);
        assert!(r.excursion_m <= 26.0, "excursion {:.2} m", r.excursion_m);
        assert_eq!(r.contacts, 0);
    }
}
