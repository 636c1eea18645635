//! The dense fast path against `clarabel` on the same pieces: seeded random windows (built by the
//! allocator's own `window`/`combine` from random previous states and rate budgets, or from rest)
//! and random τ, in every constrained mode.

use super::constrained::{combined, has_bow, stern_units};
use super::problem::{Problem, Solution};
use super::sector::{combine, window, SternPrev, Window};
use super::{Config, Mode};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `clarabel`'s tolerances for the reference solution (in service: 1e-7, which leaves its forces
/// up to ~1e-4 N from the optimum when the objective's constant term is large).
const REFERENCE_TOL: f64 = 1e-10;
/// Difference of any force component between the two solvers [N] that 99 % of the pieces stay
/// within: 10 µN.
const FORCE_TOL_N: f64 = 1e-5;
/// Largest difference of any force component in any case [N]: 1 mN.
const FORCE_LOOSE_N: f64 = 1e-3;
/// The fast path's cost is at most the reference's plus this, relative (plus 1e-9 absolute;
/// dimensionless): never a worse optimum beyond the reference's own accuracy (its constraints
/// hold to 1e-10 only, which the large slack weight turns into ~1e-9 of cost).
const COST_TOL_REL: f64 = 1e-8;
/// Largest excess of a fast-path force over its piece's limits [N or, for angles, N at the rim].
const LIMIT_TOL_N: f64 = 1e-9;
/// Pieces per mode.
const PIECES: usize = 3000;

fn random_piece(mode: Mode, rng: &mut ChaCha8Rng) -> ([Window; 2], (f64, f64), [f64; 3]) {
    let cfg = Config::default();
    let l = cfg.limits;
    let fm = l.thrust_max_n;
    let sigma = |rng: &mut ChaCha8Rng| if rng.random_bool(0.5) { 1.0 } else { -1.0 };
    let from_rest = rng.random_bool(0.2);
    let dt = [0.005, 0.02, 0.1][rng.random_range(0..3)];
    let reach = (!from_rest).then_some((l.thrust_rate_n_per_s * dt, l.angle_rate_rad_per_s * dt));
    let mut prev = || SternPrev {
        // A third of the previous states idle near zero thrust, where halves switch.
        thrust_n: if rng.random_bool(0.3) {
            rng.random_range(-0.05..0.05)
        } else {
            rng.random_range(-fm..fm)
        },
        alpha_rad: rng.random_range(-l.stern_sector_half_rad..l.stern_sector_half_rad),
    };
    let (p1, p2) = (prev(), prev());
    let (s1, s2) = (sigma(rng), sigma(rng));
    let pick = |s: f64, p: SternPrev| {
        // The other half is unreachable when the previous thrust is far from zero: use the
        // window from rest in that half instead (a wider piece, still a valid problem).
        window(s, (!from_rest).then_some(p), reach, &l).unwrap_or(Window {
            sigma: s,
            lo_rad: -l.stern_sector_half_rad,
            hi_rad: l.stern_sector_half_rad,
            mag_lo_n: 0.0,
            mag_hi_n: fm,
            alpha_prev_rad: 0.0,
        })
    };
    let (w1, w2) = (pick(s1, p1), pick(s2, p2));
    let windows = if combined(mode) {
        let c = combine(w1, pick(w1.sigma, p2));
        [c.for_solver(), c.for_solver()]
    } else {
        [w1.for_solver(), w2.for_solver()]
    };
    let bow = match reach {
        Some((df, _)) => {
            let b: f64 = rng.random_range(-fm..fm);
            let (lo, hi) = ((b - df).clamp(-fm, fm), (b + df).clamp(-fm, fm));
            (lo, hi.max(lo))
        }
        None => (-fm, fm),
    };
    let tau = if rng.random_bool(0.5) {
        [
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-0.4..0.4),
        ]
    } else {
        // Small demands: optimum often strictly inside, or on one constraint.
        [
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.04..0.04),
        ]
    };
    (windows, bow, tau)
}

/// Largest excess of a solution over the piece's limits [N].
fn excess(sol: &Solution, windows: &[Window; 2], bow: (f64, f64), mode: Mode) -> f64 {
    let mut e = 0.0f64;
    if has_bow(mode) {
        e = e.max(bow.0 - sol.bow_n).max(sol.bow_n - bow.1);
    }
    let units = if combined(mode) { 1 } else { 2 };
    for (w, &(fx, fy)) in windows.iter().zip(&sol.units_n).take(units) {
        let s = w.sigma;
        let (slo, clo) = w.lo_rad.sin_cos();
        let (shi, chi) = w.hi_rad.sin_cos();
        let (sp, cp) = w.alpha_prev_rad.sin_cos();
        e = e
            .max(-s * (clo * fy - slo * fx))
            .max(-s * (fx * shi - fy * chi))
            .max(w.mag_lo_n - s * (cp * fx + sp * fy))
            .max(fx.hypot(fy) - w.mag_hi_n);
    }
    e
}

fn max_force_diff(a: &Solution, b: &Solution) -> f64 {
    let mut d = (a.bow_n - b.bow_n).abs();
    for (p, q) in a.units_n.iter().zip(&b.units_n) {
        d = d.max((p.0 - q.0).abs()).max((p.1 - q.1).abs());
    }
    d
}

#[test]
fn dense_fast_path_matches_clarabel_on_random_pieces() {
    let mut rng = ChaCha8Rng::seed_from_u64(44);
    for mode in [Mode::Mode1, Mode::Mode2, Mode::Mode3, Mode::Mode4] {
        let cfg = Config::default();
        let mut problem =
            Problem::with_tolerance(&cfg, has_bow(mode), &stern_units(mode, &cfg), REFERENCE_TOL)
                .unwrap();
        let (mut both, mut only_clarabel, mut only_dense, mut worst) = (0, 0, 0, 0.0f64);
        let mut worst_cost = 0.0f64;
        let mut off_reference = 0;
        for k in 0..PIECES {
            let (windows, bow, tau) = random_piece(mode, &mut rng);
            let dense = problem.solve_dense(&windows, bow, tau);
            let reference = problem.solve_clarabel(&windows, bow, tau);
            if let Some(d) = &dense {
                let e = excess(d, &windows, bow, mode);
                assert!(e <= LIMIT_TOL_N, "{mode} piece {k}: {e} N outside, {d:?}");
            }
            match (dense, reference) {
                (Some(d), Ok(c)) => {
                    both += 1;
                    let diff = max_force_diff(&d, &c);
                    worst = worst.max(diff);
                    // Where they differ by more than FORCE_TOL_N it is the reference that is
                    // off (its cost is not lower, see below): `clarabel` converges slowly to a
                    // degenerate optimum, zero thrust at the apex of a cone where three of its
                    // constraints meet, and its constraints hold to 1e-10 only.
                    assert!(
                        diff <= FORCE_LOOSE_N,
                        "{mode} piece {k}: forces differ by {diff} N\n dense {d:?}\n clarabel {c:?}\n {windows:?} {bow:?} {tau:?}"
                    );
                    if diff > FORCE_TOL_N {
                        off_reference += 1;
                    }
                    worst_cost = worst_cost.max((d.cost - c.cost) / (1.0 + c.cost));
                    assert!(
                        d.cost <= c.cost * (1.0 + COST_TOL_REL) + 1e-9,
                        "{mode} piece {k}: cost {} vs {}",
                        d.cost,
                        c.cost
                    );
                    // Each answer says which solver produced it.
                    assert!(!d.by_clarabel && c.by_clarabel);
                }
                (None, Ok(_)) => only_clarabel += 1,
                (Some(_), Err(_)) => only_dense += 1,
                (None, Err(_)) => {}
            }
        }
        eprintln!(
            "{mode}: both {both}, clarabel only {only_clarabel}, dense only {only_dense}, \
             largest force difference {worst:.2e} N ({off_reference} above {FORCE_TOL_N} N), \
             largest cost excess {worst_cost:.2e} (relative)"
        );
        // The fast path must carry the load: at most 1 % of the pieces go to clarabel in
        // modes 1-2, 10 % in modes 3-4 (random previous states give the combined pair narrow,
        // nearly empty windows there that the allocator's real previous commands do not).
        let share = if combined(mode) { 10 } else { 100 };
        assert!(
            only_clarabel * share <= both,
            "{mode}: fast path gave up on {only_clarabel} of {} pieces",
            both + only_clarabel
        );
        // The tight reference itself gives up on some narrow combined windows (modes 3-4),
        // where the fast path's answers are checked against the limits above.
        assert!(both >= PIECES / 2, "{mode}: only {both} pieces compared");
        assert!(
            off_reference * 100 <= both,
            "{mode}: {off_reference} of {both} pieces differ by more than {FORCE_TOL_N} N"
        );
    }
}
