//! `autopilot allocate --bench N --seed S`: per mode, N random τ in two scenarios, timed per call
//! by the caller, printed beside the closed-form fixed mode measured in the same run.
//!
//! - *tracking*: each call gets the previous output as `--prev` at 50 Hz (rate limits and
//!   forward/reverse hysteresis active), as in the control loop — but with a new random τ every
//!   call, which is harsher than a controller's smooth demand;
//! - *static*: no previous command, every forward/reverse combination is considered.
//!
//! Each constrained piece goes to the dense interior-point fast path first and to `clarabel`
//! only if that gives up (`clarabel` column: pieces per call it handled); with
//! `--clarabel-rows` every constrained mode is measured a second time with `clarabel` alone
//! (solver `clarabel`), in the same run, for the before/after ratio on a shared machine.
//!
//! τ is drawn uniformly from |X|, |Y| ≤ 3 N and |N| ≤ 0.4 N·m, which covers attainable and
//! unattainable demands (4 N is the largest surge of two stern thrusters at 2 N each).

use anyhow::Context;
use autopilot::allocation::{allocator_for, violation, Config, Mode, Outcome, Previous};
use autopilot::frames::ForceBody;
use mav_dialect::units::rad_to_deg;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

#[derive(Clone)]
struct Stats {
    median_us: f64,
    p99_us: f64,
    solved_pct: f64,
    fallbacks: usize,
    rejected: usize,
    max_thrust_violation_n: f64,
    max_angle_violation_deg: f64,
    mean_solver_calls: f64,
    mean_clarabel_calls: f64,
}

fn measure(
    mode: Mode,
    n: usize,
    seed: u64,
    tracking: bool,
    fast_path: bool,
) -> anyhow::Result<Stats> {
    let config = Config {
        fast_path,
        ..Config::default()
    };
    let mut alloc = allocator_for(mode, config).context("building the allocator")?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut times = Vec::with_capacity(n);
    let (mut solved, mut fallbacks, mut rejected, mut calls) = (0usize, 0usize, 0usize, 0usize);
    let mut clarabel_calls = 0usize;
    let (mut vt, mut va) = (0.0f64, 0.0f64);
    let mut prev: Option<Previous> = None;
    for _ in 0..n {
        let tau = ForceBody::new(
            rng.random_range(-3.0..3.0),
            rng.random_range(-3.0..3.0),
            rng.random_range(-0.4..0.4),
        );
        let p = if tracking { prev.as_ref() } else { None };
        let start = Instant::now();
        let out = alloc.allocate(tau, p);
        times.push(start.elapsed().as_secs_f64() * 1e6);
        match out.outcome {
            Outcome::Solved | Outcome::Clamped => solved += 1,
            Outcome::Rejected { .. } => rejected += 1,
            _ => fallbacks += 1,
        }
        calls += usize::from(out.solver_calls);
        clarabel_calls += usize::from(out.clarabel_calls);
        let v = violation(mode, &config, &out.command, p);
        vt = vt.max(v.thrust_n);
        va = va.max(v.angle_rad);
        prev = Some(Previous {
            command: out.command,
            dt_s: 0.02,
        });
    }
    times.sort_by(f64::total_cmp);
    let pick = |q: f64| {
        let i = ((times.len() as f64 - 1.0) * q).round() as usize;
        times.get(i).copied().unwrap_or(f64::NAN)
    };
    Ok(Stats {
        median_us: pick(0.5),
        p99_us: pick(0.99),
        solved_pct: 100.0 * solved as f64 / n as f64,
        fallbacks,
        rejected,
        max_thrust_violation_n: vt,
        max_angle_violation_deg: rad_to_deg(va),
        mean_solver_calls: calls as f64 / n as f64,
        mean_clarabel_calls: clarabel_calls as f64 / n as f64,
    })
}

/// Runs the benchmark and prints one line per mode, scenario and solver; with `clarabel_rows`
/// the constrained modes are measured once more with `clarabel` alone.
///
/// # Errors
/// When an allocator cannot be built.
pub fn run(n: usize, seed: u64, clarabel_rows: bool) -> anyhow::Result<()> {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_else(|_| "unknown".into());
    println!(
        "allocation benchmark: {n} random τ per line, seed {seed}, load average {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!(
        "{:<6} {:<9} {:<9} {:>10} {:>9} {:>8} {:>9} {:>8} {:>12} {:>12} {:>7} {:>9} {:>9}",
        "mode",
        "scenario",
        "solver",
        "median_us",
        "p99_us",
        "solved%",
        "fallback",
        "rejected",
        "max_dF_N",
        "max_dA_deg",
        "calls",
        "clarabel",
        "x_fixed"
    );
    let solvers: &[bool] = if clarabel_rows {
        &[true, false]
    } else {
        &[true]
    };
    for tracking in [true, false] {
        let scenario = if tracking { "tracking" } else { "static" };
        let baseline = measure(Mode::Fixed, n, seed, tracking, true)?;
        for mode in Mode::ALL {
            for &fast in solvers {
                if mode == Mode::Fixed && !fast {
                    continue;
                }
                let s = if mode == Mode::Fixed {
                    baseline.clone()
                } else {
                    measure(mode, n, seed, tracking, fast)?
                };
                let solver = match (mode, fast) {
                    (Mode::Fixed, _) => "closed",
                    (_, true) => "dense",
                    (_, false) => "clarabel",
                };
                println!(
                    "{:<6} {:<9} {:<9} {:>10.2} {:>9.2} {:>8.3} {:>9} {:>8} {:>12.2e} {:>12.2e} {:>7.2} {:>9.3} {:>9.1}",
                    mode.name(),
                    scenario,
                    solver,
                    s.median_us,
                    s.p99_us,
                    s.solved_pct,
                    s.fallbacks,
                    s.rejected,
                    s.max_thrust_violation_n,
                    s.max_angle_violation_deg,
                    s.mean_solver_calls,
                    s.mean_clarabel_calls,
                    s.median_us / baseline.median_us.max(1e-3),
                );
            }
        }
    }
    println!(
        "goal: modes 1-4 median <= 60 us, p99 <= 150 us, 100 % feasible (max_dF = max_dA = 0)"
    );
    Ok(())
}
