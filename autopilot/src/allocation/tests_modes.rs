//! Tests of modes 1-4 against the thesis (Fig. 4.4) and property tests over seeded random τ.
//! The limit checks here are written independently of `sector::violation`.

use super::*;
use crate::actuation::ThrusterCommand;
use crate::frames::{wrap_pi, ForceBody};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

const CONSTRAINED: [Mode; 4] = [Mode::Mode1, Mode::Mode2, Mode::Mode3, Mode::Mode4];
const DT: f64 = 0.02;
/// Tolerance on an attainable τ [N or N·m]: the slack weight k = 1e4 leaves ~1e-4 of |f|.
const TAU_TOL: f64 = 2e-3;
/// Numerical slack on limits [N or rad].
const LIM_TOL: f64 = 1e-9;

fn servo(angle: f64) -> (f64, f64) {
    // (servo angle in ±90°, sign flip) of a stern azimuth.
    let a = wrap_pi(angle);
    if a.abs() > FRAC_PI_2 {
        (wrap_pi(a + PI), -1.0)
    } else {
        (a, 1.0)
    }
}

/// Independent check of every limit of `mode`; returns a description of the first violation.
fn check(mode: Mode, cmd: &ThrusterCommand, prev: Option<&Previous>) -> Result<(), String> {
    let l = Limits::default();
    for i in 0..3 {
        let f = cmd.thrust_n[i];
        if !f.is_finite() || f.abs() > l.thrust_max_n + LIM_TOL {
            return Err(format!("thrust {i} = {f}"));
        }
    }
    if matches!(mode, Mode::Mode2 | Mode::Mode4) && cmd.thrust_n[0] != 0.0 {
        return Err("bow thruster used".into());
    }
    if wrap_pi(cmd.angle_body_rad[0] - l.bow_angle_rad).abs() > LIM_TOL {
        return Err("bow angle moved".into());
    }
    for i in 1..3 {
        let (a, _) = servo(cmd.angle_body_rad[i]);
        if a.abs() > l.stern_sector_half_rad + LIM_TOL {
            return Err(format!("stern {i} outside sector: {}°", a.to_degrees()));
        }
    }
    if matches!(mode, Mode::Mode3 | Mode::Mode4)
        && ((cmd.thrust_n[1] - cmd.thrust_n[2]).abs() > LIM_TOL
            || (cmd.angle_body_rad[1] - cmd.angle_body_rad[2]).abs() > LIM_TOL)
    {
        return Err("combined stern thrusters differ".into());
    }
    if let Some(p) = prev {
        let df = l.thrust_rate_n_per_s * p.dt_s;
        let da = l.angle_rate_rad_per_s * p.dt_s;
        for i in 0..3 {
            let (a0, s0) = servo(p.command.angle_body_rad[i]);
            let (a1, s1) = servo(cmd.angle_body_rad[i]);
            let (f0, f1) = (s0 * p.command.thrust_n[i], s1 * cmd.thrust_n[i]);
            if (f1 - f0).abs() > df + LIM_TOL {
                return Err(format!("thrust rate {i}: {f0} -> {f1}"));
            }
            if i > 0 && (a1 - a0).abs() > da + LIM_TOL {
                return Err(format!("angle rate {i}: {a0} -> {a1}"));
            }
        }
    }
    Ok(())
}

fn force(cmd: &ThrusterCommand) -> ForceBody {
    crate::actuation::ThrusterLayout::default().force_of(cmd)
}

fn close(a: ForceBody, b: ForceBody, tol: f64) -> bool {
    (a.to_vector() - b.to_vector()).amax() <= tol
}

/// A feasible command of `mode` from unit-interval draws: |f| ≤ 0.9 f_max, angles in the sector.
fn feasible(mode: Mode, u: [f64; 5]) -> ThrusterCommand {
    let l = Limits::default();
    let s = l.stern_sector_half_rad;
    let fm = 0.9 * l.thrust_max_n;
    let mut c = ThrusterCommand {
        thrust_n: [0.0, (2.0 * u[1] - 1.0) * fm, (2.0 * u[2] - 1.0) * fm],
        angle_body_rad: [
            l.bow_angle_rad,
            (2.0 * u[3] - 1.0) * s,
            (2.0 * u[4] - 1.0) * s,
        ],
    };
    if matches!(mode, Mode::Mode1 | Mode::Mode3) {
        c.thrust_n[0] = (2.0 * u[0] - 1.0) * fm;
    }
    if matches!(mode, Mode::Mode3 | Mode::Mode4) {
        c.thrust_n[2] = c.thrust_n[1];
        c.angle_body_rad[2] = c.angle_body_rad[1];
    }
    c
}

#[test]
fn thesis_figure_4_4_pure_surge_from_deflected_sterns() {
    for mode in CONSTRAINED {
        let mut alloc = allocator_for(mode, Config::default()).unwrap();
        let a3 = 5f64.to_radians();
        // Thesis 4.3: α₂ = 8°, α₃ = 5° (α₂₃ = 5° in modes 3-4), thrusters at rest.
        let a2 = if matches!(mode, Mode::Mode3 | Mode::Mode4) {
            a3
        } else {
            8f64.to_radians()
        };
        let mut prev = Previous {
            command: ThrusterCommand {
                thrust_n: [0.0; 3],
                angle_body_rad: [FRAC_PI_2, a2, a3],
            },
            dt_s: DT,
        };
        let mut bow_peak = 0.0f64;
        for _ in 0..150 {
            let out = alloc.allocate(ForceBody::new(1.0, 0.0, 0.0), Some(&prev));
            assert_eq!(out.outcome, Outcome::Solved, "{mode}");
            check(mode, &out.command, Some(&prev)).unwrap();
            bow_peak = bow_peak.max(out.command.thrust_n[0].abs());
            prev.command = out.command;
        }
        let c = prev.command;
        // f₂ = f₃ → 0.5 N (f₂₃ → 1 N) within 1 mN; stern angles → 0° within 0.01°.
        assert!((c.thrust_n[1] - 0.5).abs() < 1e-3, "{mode}: {c:?}");
        assert!((c.thrust_n[2] - 0.5).abs() < 1e-3, "{mode}: {c:?}");
        if matches!(mode, Mode::Mode3 | Mode::Mode4) {
            assert!((c.thrust_n[1] + c.thrust_n[2] - 1.0).abs() < 1e-3);
        }
        assert!(
            c.angle_body_rad[1].to_degrees().abs() < 0.01,
            "{mode}: {c:?}"
        );
        assert!(
            c.angle_body_rad[2].to_degrees().abs() < 0.01,
            "{mode}: {c:?}"
        );
        // Bow "not used": nothing at the end (1 mN), under 10 mN during the transient.
        assert!(c.thrust_n[0].abs() < 1e-3, "{mode}: {c:?}");
        assert!(bow_peak < 0.01, "{mode}: bow peaked at {bow_peak} N");
    }
}

#[test]
fn nan_tau_repeats_previous_command_and_reports() {
    for mode in Mode::ALL {
        let mut alloc = allocator_for(mode, Config::default()).unwrap();
        let first = alloc.allocate(ForceBody::new(0.4, 0.1, 0.0), None);
        let prev = Previous {
            command: first.command,
            dt_s: DT,
        };
        let out = alloc.allocate(ForceBody::new(0.1, f64::NAN, 0.0), Some(&prev));
        assert_eq!(
            out.outcome,
            Outcome::Rejected {
                reason: RejectReason::NonFiniteTau
            },
            "{mode}"
        );
        assert_eq!(out.command, prev.command, "{mode}");
        let out = alloc.allocate(ForceBody::new(f64::INFINITY, 0.0, 0.0), None);
        assert!(matches!(out.outcome, Outcome::Rejected { .. }));
        assert!(out.command.thrust_n.iter().all(|f| *f == 0.0));
    }
}

#[test]
fn absurd_tau_is_clamped_and_still_pushes_the_right_way() {
    for mode in CONSTRAINED {
        let mut alloc = allocator_for(mode, Config::default()).unwrap();
        let out = alloc.allocate(ForceBody::new(1e7, 0.0, 0.0), None);
        assert_eq!(out.outcome, Outcome::Clamped, "{mode}");
        check(mode, &out.command, None).unwrap();
        // Full surge: 2 × f_max within 1 mN.
        assert!((out.tau_achieved.x_n - 4.0).abs() < 1e-3, "{mode}: {out:?}");
    }
}

#[test]
fn mode4_lets_sway_go_and_keeps_surge_and_yaw() {
    let mut alloc = allocator_for(Mode::Mode4, Config::default()).unwrap();
    assert!(!alloc.capabilities().can_sway && !alloc.capabilities().can_yaw_in_place);
    // Yaw −0.02 N·m needs f₂₃y = 0.29 N at l_x23 = −0.069 m, inside the sector for X = 0.5 N.
    let out = alloc.allocate(ForceBody::new(0.5, 0.3, -0.02), None);
    let t = out.tau_achieved;
    assert!(
        (t.x_n - 0.5).abs() < TAU_TOL && (t.n_nm + 0.02).abs() < TAU_TOL,
        "{t:?}"
    );
    // Sway follows from yaw: Y = −N / l_x23 = 0.29 N, not the 0.3 N asked for.
    assert!((t.y_n - 0.02 / 0.069).abs() < 1e-2, "{t:?}");
}

#[test]
fn capabilities_match_the_thesis_actuation_count() {
    let caps: Vec<Capabilities> = Mode::ALL
        .iter()
        .map(|m| allocator_for(*m, Config::default()).unwrap().capabilities())
        .collect();
    assert!(caps[0].fully_actuated && caps[1].fully_actuated);
    assert!(!caps[2].can_sway && caps[2].can_yaw_in_place);
    assert!(caps[3].has_bow_thruster && !caps[3].can_yaw_in_place);
    assert!(!caps[4].can_sway && !caps[4].has_bow_thruster);
}

#[test]
fn reversing_demand_changes_sign_only_through_zero() {
    let mut alloc = allocator_for(Mode::Mode4, Config::default()).unwrap();
    let mut prev = Previous {
        command: alloc.allocate(ForceBody::new(1.0, 0.0, 0.0), None).command,
        dt_s: DT,
    };
    let df = Limits::default().thrust_rate_n_per_s * DT;
    let mut flips = 0;
    for _ in 0..100 {
        let out = alloc.allocate(ForceBody::new(-1.0, 0.0, 0.0), Some(&prev));
        check(Mode::Mode4, &out.command, Some(&prev)).unwrap();
        let (before, now) = (prev.command.thrust_n[1], out.command.thrust_n[1]);
        if before * now < 0.0 {
            flips += 1;
            // The previous thrust was within one rate step of zero.
            assert!(before.abs() <= df + LIM_TOL, "flip from {before} N");
        }
        prev.command = out.command;
    }
    assert_eq!(flips, 1, "one clean reversal");
    // Full reverse surge reached: −1 N within 1 mN.
    assert!((force(&prev.command).x_n + 1.0).abs() < 1e-3);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, rng_seed: proptest::test_runner::RngSeed::Fixed(4), ..ProptestConfig::default() })]

    #[test]
    fn static_attainable_tau_is_met(m in 0usize..4, u in proptest::array::uniform5(0.0f64..1.0)) {
        let mode = CONSTRAINED[m];
        let target = feasible(mode, u);
        let tau = force(&target);
        let mut alloc = allocator_for(mode, Config::default()).unwrap();
        let out = alloc.allocate(tau, None);
        prop_assert_eq!(out.outcome, Outcome::Solved);
        check(mode, &out.command, None).map_err(TestCaseError::fail)?;
        prop_assert!(close(out.tau_achieved, tau, TAU_TOL), "{:?} vs {:?}", out.tau_achieved, tau);
        if tau.to_vector().norm() > 1e-2 {
            prop_assert!(out.command.thrust_n.iter().any(|f| f.abs() > 1e-4), "zero output");
        }
    }

    #[test]
    fn rate_limited_attainable_tau_is_met(
        m in 0usize..4,
        u in proptest::array::uniform5(0.0f64..1.0),
        v in proptest::array::uniform5(-1.0f64..1.0),
    ) {
        let mode = CONSTRAINED[m];
        let l = Limits::default();
        let prev = Previous { command: feasible(mode, u), dt_s: DT };
        let (df, da) = (l.thrust_rate_n_per_s * DT, l.angle_rate_rad_per_s * DT);
        // A next command inside this step's reach, in the same half (thrust keeps its sign),
        // and inside the conservative inner bound: |f|·cos Δα ≥ |f_prev| − Δf.
        let mut next = prev.command;
        for i in 0..3 {
            let f0 = prev.command.thrust_n[i];
            let room = 0.9 * df;
            let f1 = (f0 + v[i] * room).clamp(-0.9 * l.thrust_max_n, 0.9 * l.thrust_max_n);
            next.thrust_n[i] = if f0 * f1 < 0.0 { 0.0 } else { f1 };
            if i > 0 {
                let a = prev.command.angle_body_rad[i] + v[i + 2] * 0.3 * da;
                next.angle_body_rad[i] = a.clamp(-l.stern_sector_half_rad, l.stern_sector_half_rad);
            }
        }
        if !matches!(mode, Mode::Mode1 | Mode::Mode3) {
            next.thrust_n[0] = 0.0;
        }
        if matches!(mode, Mode::Mode3 | Mode::Mode4) {
            next.thrust_n[2] = next.thrust_n[1];
            next.angle_body_rad[2] = next.angle_body_rad[1];
        }
        let tau = force(&next);
        let mut alloc = allocator_for(mode, Config::default()).unwrap();
        let out = alloc.allocate(tau, Some(&prev));
        prop_assert_eq!(out.outcome, Outcome::Solved);
        check(mode, &out.command, Some(&prev)).map_err(TestCaseError::fail)?;
        prop_assert!(close(out.tau_achieved, tau, TAU_TOL), "{:?} vs {:?}", out.tau_achieved, tau);
    }

    #[test]
    fn any_tau_gives_a_feasible_command(
        m in 0usize..5,
        u in proptest::array::uniform5(0.0f64..1.0),
        t in proptest::array::uniform3(-50.0f64..50.0),
        with_prev in any::<bool>(),
    ) {
        let mode = Mode::ALL[m];
        let prev = Previous { command: feasible(if m == 0 { Mode::Mode1 } else { mode }, u), dt_s: DT };
        let prev = (with_prev && m > 0).then_some(prev);
        let mut alloc = allocator_for(mode, Config::default()).unwrap();
        let tau = ForceBody::new(t[0], t[1], t[2] * 0.138);
        let out = alloc.allocate(tau, prev.as_ref());
        let rejected = matches!(out.outcome, Outcome::Rejected { .. });
        prop_assert!(!rejected);
        if mode != Mode::Fixed {
            check(mode, &out.command, prev.as_ref()).map_err(TestCaseError::fail)?;
        }
        // From rest the result is never worse than doing nothing (weighted τ error, yaw per
        // r_t, sway weight of mode 4), so a demand that can be helped is not answered with zero.
        if prev.is_none() {
            let w = [1.0, if mode == Mode::Mode4 { 1e-3 } else { 1.0 }, 1.0 / 0.138f64.powi(2)];
            let err = |a: [f64; 3]| (0..3).map(|j| w[j] * (a[j] - [tau.x_n, tau.y_n, tau.n_nm][j]).powi(2)).sum::<f64>();
            let got = out.tau_achieved;
            prop_assert!(err([got.x_n, got.y_n, got.n_nm]) <= err([0.0; 3]) * (1.0 + 1e-6), "{:?}", out);
        }
    }
}
