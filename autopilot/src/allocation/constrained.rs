//! Modes 1-4 (thesis 4.2.1-4.2.4): bow thruster fixed, stern azimuths in their bow-tie sectors.
//!
//! Each call solves the convex piece for the forward/reverse half each stern unit is in; a unit
//! whose previous thrust is close enough to zero to change sign within this step (or every unit,
//! for a static allocation) also tries its other half, and the cheapest piece wins — switching
//! away from the current half only for a cost advantage of `switch_hysteresis`. Without a previous
//! command every combination is solved, so the static result is the exact optimum over the
//! non-convex set. If no piece is solved, a feasible fallback is returned and reported.

use super::problem::{Problem, Solution, Unit};
use super::sector::{canonical, combine, reach, window, SternPrev, Window};
use super::{
    Allocation, Allocator, Capabilities, Config, Error, FallbackReason, Mode, Outcome, Previous,
    RejectReason,
};
use crate::actuation::ThrusterCommand;
use crate::frames::{wrap_pi, ForceBody};
use nalgebra::{Matrix3, Vector3};

/// The constrained allocator for one of modes 1-4.
pub struct Constrained {
    mode: Mode,
    config: Config,
    problem: Problem,
    /// Half (+1 forward, −1 reverse) each stern unit was last allocated in.
    halves: [f64; 2],
}

impl Constrained {
    /// Builds the allocator for `mode` (one of [`Mode::Mode1`]..[`Mode::Mode4`];
    /// [`Mode::Fixed`] is treated as mode 1).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for bad parameters, [`Error::Solver`] if `clarabel` refuses
    /// the problem.
    pub fn new(mode: Mode, config: Config) -> Result<Self, Error> {
        config.validate()?;
        let mode = if mode == Mode::Fixed {
            Mode::Mode1
        } else {
            mode
        };
        let units = stern_units(mode, &config);
        let problem = Problem::new(&config, has_bow(mode), &units)?;
        Ok(Self {
            mode,
            config,
            problem,
            halves: [1.0; 2],
        })
    }

    fn units(&self) -> usize {
        if combined(self.mode) {
            1
        } else {
            2
        }
    }

    /// The idle command: zero thrust, bow at its fixed angle, stern servos centred.
    fn idle(&self) -> ThrusterCommand {
        ThrusterCommand {
            thrust_n: [0.0; 3],
            angle_body_rad: [self.config.limits.bow_angle_rad, 0.0, 0.0],
        }
    }

    fn finish(&self, command: ThrusterCommand, outcome: Outcome, pieces: (u8, u8)) -> Allocation {
        Allocation {
            tau_achieved: self.config.layout.force_of(&command),
            command,
            outcome,
            solver_calls: pieces.0,
            clarabel_calls: pieces.1,
        }
    }

    /// Physical window of stern thruster `i` (1 or 2) in half `sigma`.
    fn phys_window(&self, i: usize, sigma: f64, st: &Step) -> Option<Window> {
        window(sigma, st.stern[i - 1], st.reach, &self.config.limits)
    }

    /// Window of stern unit `u` in half `sigma`, or `None` if that half is unreachable.
    fn unit_window(&self, u: usize, sigma: f64, st: &Step) -> Option<Window> {
        if combined(self.mode) {
            Some(combine(
                self.phys_window(1, sigma, st)?,
                self.phys_window(2, sigma, st)?,
            ))
        } else {
            self.phys_window(u + 1, sigma, st)
        }
    }

    /// Half each unit is in now: the sign of its previous thrust, or the remembered half.
    fn current_half(&self, u: usize, st: &Step) -> f64 {
        let f = if combined(self.mode) {
            st.stern[0].map_or(0.0, |p| p.thrust_n) + st.stern[1].map_or(0.0, |p| p.thrust_n)
        } else {
            st.stern[u].map_or(0.0, |p| p.thrust_n)
        };
        if f.abs() > self.config.zero_thrust_n {
            f.signum()
        } else {
            self.halves[u]
        }
    }

    /// Builds the command from a solved piece (or a fallback force), projecting every physical
    /// thruster into its own limits so the output is feasible whatever the solver returned.
    fn command_from(&self, sol: &Solution, sigmas: [f64; 2], st: &Step) -> ThrusterCommand {
        let mut cmd = self.idle();
        let z = self.config.zero_thrust_n;
        cmd.thrust_n[0] = if has_bow(self.mode) {
            sol.bow_n.clamp(st.bow_bounds.0, st.bow_bounds.1)
        } else {
            st.bow_residual_n
        };
        for i in 1..3 {
            let (u, share) = if combined(self.mode) {
                (0, 0.5)
            } else {
                (i - 1, 1.0)
            };
            let (fx, fy) = sol.units_n[u];
            let w = self
                .phys_window(i, sigmas[u], st)
                .or_else(|| self.phys_window(i, -sigmas[u], st));
            if let Some(w) = w {
                let (f, a) = w.project(share * fx, share * fy, z);
                cmd.thrust_n[i] = f;
                cmd.angle_body_rad[i] = a;
            }
        }
        cmd
    }

    /// Unconstrained weighted least squares with slack (the QP without inequalities),
    /// f = W⁻¹Tᵀ(T W⁻¹Tᵀ + (kQ)⁻¹)⁻¹ τ, as a fallback force per unit.
    fn least_squares(&self, tau: [f64; 3]) -> Solution {
        let cfg = &self.config;
        let layout = &cfg.layout;
        let mut cols: Vec<(Vector3<f64>, f64)> = Vec::new();
        if has_bow(self.mode) {
            let (lx, ly) = layout.position_body_m(0);
            let (s, c) = cfg.limits.bow_angle_rad.sin_cos();
            cols.push((Vector3::new(c, s, lx * s - ly * c), 1.0));
        }
        let stern: Vec<(f64, f64, f64)> = if combined(self.mode) {
            let (a, b) = (layout.position_body_m(1), layout.position_body_m(2));
            vec![(0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1), 2.0)]
        } else {
            vec![
                (
                    layout.position_body_m(1).0,
                    layout.position_body_m(1).1,
                    1.0,
                ),
                (
                    layout.position_body_m(2).0,
                    layout.position_body_m(2).1,
                    1.0,
                ),
            ]
        };
        for &(lx, ly, inv_cost) in &stern {
            cols.push((Vector3::new(1.0, 0.0, -ly), inv_cost));
            cols.push((Vector3::new(0.0, 1.0, lx), inv_cost));
        }
        let r2 = layout.radius_m.powi(2);
        let mut w = cfg.weights.priority;
        if !has_bow(self.mode) && combined(self.mode) {
            w[1] = cfg.weights.underactuated_sway;
        }
        // Same scaling as the solver: yaw in units of force at the rim.
        let mut m = Matrix3::from_diagonal(&Vector3::new(
            1.0 / (cfg.weights.slack * w[0]),
            1.0 / (cfg.weights.slack * w[1]),
            r2 / (cfg.weights.slack * w[2]),
        ));
        for (c, inv_cost) in &cols {
            m += c * c.transpose() * *inv_cost;
        }
        let lambda = m
            .try_inverse()
            .map_or_else(Vector3::zeros, |inv| inv * Vector3::from(tau));
        let f: Vec<f64> = cols.iter().map(|(c, ic)| ic * c.dot(&lambda)).collect();
        let nb = usize::from(has_bow(self.mode));
        let mut units_n = [(0.0, 0.0); 2];
        for (u, out) in units_n.iter_mut().enumerate().take(stern.len()) {
            *out = (
                f.get(nb + 2 * u).copied().unwrap_or(0.0),
                f.get(nb + 2 * u + 1).copied().unwrap_or(0.0),
            );
        }
        Solution {
            bow_n: if nb == 1 {
                f.first().copied().unwrap_or(0.0)
            } else {
                0.0
            },
            units_n,
            cost: f64::INFINITY,
            by_clarabel: false,
        }
    }

    fn solved_outcome(&self, prev_ignored: bool, scale: f64) -> Outcome {
        if prev_ignored {
            Outcome::Fallback {
                reason: FallbackReason::PreviousIgnored,
            }
        } else if scale < 1.0 {
            Outcome::Clamped
        } else {
            Outcome::Solved
        }
    }

    /// Weighted squared error of a command's τ against the target (for choosing a fallback).
    fn tau_error(&self, cmd: &ThrusterCommand, tau: [f64; 3]) -> f64 {
        let t = self.config.layout.force_of(cmd).to_vector();
        let w = self.config.weights.priority;
        let r = self.config.layout.radius_m;
        w[0] * (t[0] - tau[0]).powi(2)
            + w[1] * (t[1] - tau[1]).powi(2)
            + w[2] * ((t[2] - tau[2]) / r).powi(2)
    }
}

/// The stern units of `mode`: two independent azimuths, or the combined pair (modes 3-4).
pub(crate) fn stern_units(mode: Mode, config: &Config) -> Vec<Unit> {
    let p2 = config.layout.position_body_m(1);
    let p3 = config.layout.position_body_m(2);
    if combined(mode) {
        // Superposed stern thruster on the mid-point (thesis 4.2.3: on the x-axis).
        vec![Unit {
            lx_m: 0.5 * (p2.0 + p3.0),
            ly_m: 0.5 * (p2.1 + p3.1),
            cost: 0.5,
        }]
    } else {
        vec![
            Unit {
                lx_m: p2.0,
                ly_m: p2.1,
                cost: 1.0,
            },
            Unit {
                lx_m: p3.0,
                ly_m: p3.1,
                cost: 1.0,
            },
        ]
    }
}

/// Per-call data derived from the previous command.
struct Step {
    stern: [Option<SternPrev>; 2],
    reach: Option<(f64, f64)>,
    bow_bounds: (f64, f64),
    /// Modes 2 and 4: what is left of the bow thrust while it ramps down to zero.
    bow_residual_n: f64,
}

/// Whether the force (fx, fy) [N] lies in the piece `w` (1e-9 N of slack for rounding).
fn inside(w: &Window, (fx, fy): (f64, f64)) -> bool {
    let eps = 1e-9;
    let s = w.sigma;
    let (slo, clo) = w.lo_rad.sin_cos();
    let (shi, chi) = w.hi_rad.sin_cos();
    let (sp, cp) = w.alpha_prev_rad.sin_cos();
    s * (clo * fy - slo * fx) >= -eps
        && s * (fx * shi - fy * chi) >= -eps
        && s * (cp * fx + sp * fy) >= w.mag_lo_n - eps
        && fx.hypot(fy) <= w.mag_hi_n + eps
}

pub(crate) fn combined(mode: Mode) -> bool {
    matches!(mode, Mode::Mode3 | Mode::Mode4)
}

pub(crate) fn has_bow(mode: Mode) -> bool {
    matches!(mode, Mode::Mode1 | Mode::Mode3)
}

fn usable(p: &Previous) -> bool {
    p.dt_s.is_finite()
        && p.dt_s > 0.0
        && p.command.thrust_n.iter().all(|f| f.is_finite())
        && p.command.angle_body_rad.iter().all(|a| a.is_finite())
}

impl Allocator for Constrained {
    fn mode(&self) -> Mode {
        self.mode
    }

    fn capabilities(&self) -> Capabilities {
        match self.mode {
            Mode::Mode2 => Capabilities {
                fully_actuated: false,
                can_sway: false,
                can_yaw_in_place: true,
                has_bow_thruster: false,
            },
            Mode::Mode3 => Capabilities {
                fully_actuated: false,
                can_sway: false,
                can_yaw_in_place: false,
                has_bow_thruster: true,
            },
            Mode::Mode4 => Capabilities {
                fully_actuated: false,
                can_sway: false,
                can_yaw_in_place: false,
                has_bow_thruster: false,
            },
            _ => Capabilities {
                fully_actuated: true,
                can_sway: true,
                can_yaw_in_place: true,
                has_bow_thruster: true,
            },
        }
    }

    fn allocate(&mut self, tau_desired: ForceBody, previous: Option<&Previous>) -> Allocation {
        let valid_prev = previous.filter(|p| usable(p));
        if !tau_desired.is_finite() {
            let cmd = valid_prev.map_or_else(|| self.idle(), |p| p.command);
            let outcome = Outcome::Rejected {
                reason: RejectReason::NonFiniteTau,
            };
            return self.finish(cmd, outcome, (0, 0));
        }
        let prev_ignored = previous.is_some() && valid_prev.is_none();
        let previous = valid_prev;
        let cfg = self.config;
        let lim = &cfg.limits;
        // Clamp absurd demands, keeping the direction (clarabel reports |τ| ≳ 1e4 infeasible).
        let f_cap = cfg.tau_limit_factor * 3.0 * lim.thrust_max_n;
        let t = tau_desired.to_vector();
        let ratio = (t[0].abs() / f_cap)
            .max(t[1].abs() / f_cap)
            .max(t[2].abs() / (f_cap * cfg.layout.radius_m));
        let scale = if ratio > 1.0 { 1.0 / ratio } else { 1.0 };
        let mut tau = [t[0] * scale, t[1] * scale, t[2] * scale];

        let reach = reach(lim, previous);
        let stern = [1, 2].map(|i| {
            previous.map(|p| canonical(p.command.thrust_n[i], p.command.angle_body_rad[i], lim))
        });
        let bow_prev = previous.map_or(0.0, |p| {
            // Bow thrust in the direction of the fixed bow angle.
            p.command.thrust_n[0] * wrap_pi(p.command.angle_body_rad[0] - lim.bow_angle_rad).cos()
        });
        let f = lim.thrust_max_n;
        let (bow_bounds, bow_residual_n) = match reach {
            Some((df, _)) => {
                let lo = (bow_prev - df).clamp(-f, f);
                let hi = (bow_prev + df).clamp(-f, f);
                (
                    (lo, hi.max(lo)),
                    bow_prev.signum() * (bow_prev.abs() - df).max(0.0),
                )
            }
            None => ((-f, f), 0.0),
        };
        let st = Step {
            stern,
            reach,
            bow_bounds,
            bow_residual_n: if has_bow(self.mode) {
                0.0
            } else {
                bow_residual_n
            },
        };
        if st.bow_residual_n != 0.0 {
            // Modes 2/4: a bow thrust left from another mode is still ramping down; allocate
            // the rest of τ around it.
            let (lx, ly) = cfg.layout.position_body_m(0);
            let (s, c) = lim.bow_angle_rad.sin_cos();
            tau[0] -= c * st.bow_residual_n;
            tau[1] -= s * st.bow_residual_n;
            tau[2] -= (lx * s - ly * c) * st.bow_residual_n;
        }

        // Candidate halves per unit: the current one first, the other if reachable.
        let units = self.units();
        let mut options: [[Option<(f64, Window)>; 2]; 2] = [[None; 2]; 2];
        for (u, opt) in options.iter_mut().enumerate().take(units) {
            let cur = self.current_half(u, &st);
            opt[0] = self.unit_window(u, cur, &st).map(|w| (cur, w));
            opt[1] = self.unit_window(u, -cur, &st).map(|w| (-cur, w));
            if opt[0].is_none() {
                opt.swap(0, 1);
            }
        }
        // The unconstrained optimum (closed form) inside a piece is that piece's optimum, and
        // the global one: no solver call needed. Checked for the current piece only when
        // hysteresis applies, for every piece in a static allocation.
        let ls = self.least_squares(tau);
        let combos: &[(usize, usize)] = match (units, previous.is_some()) {
            (_, true) => &[(0, 0)],
            (1, false) => &[(0, 0), (1, 0)],
            _ => &[(0, 0), (0, 1), (1, 0), (1, 1)],
        };
        for &(a, b) in combos {
            let (Some((sa, wa)), wb) = (options[0][a], options[1][b]) else {
                continue;
            };
            let wb = if units == 2 { wb } else { Some((1.0, wa)) };
            let Some((sb, wb)) = wb else { continue };
            let inside_bow = !has_bow(self.mode)
                || (ls.bow_n >= bow_bounds.0 - 1e-9 && ls.bow_n <= bow_bounds.1 + 1e-9);
            if inside_bow
                && inside(&wa, ls.units_n[0])
                && (units == 1 || inside(&wb, ls.units_n[1]))
            {
                let cmd = self.command_from(&ls, [sa, sb], &st);
                self.halves = [sa, sb];
                let outcome = self.solved_outcome(prev_ignored, scale);
                return self.finish(cmd, outcome, (0, 0));
            }
        }
        let margin = if previous.is_some() {
            cfg.switch_hysteresis
        } else {
            0.0
        };
        let mut best: Option<(Solution, [f64; 2], bool)> = None;
        let mut first_error = None;
        let mut pieces = 0u8;
        let mut by_clarabel = 0u8;
        let second = if units == 2 { 2 } else { 1 };
        for a in 0..2 {
            for b in 0..second {
                let (Some((sa, wa)), wb) = (options[0][a], options[1][b]) else {
                    continue;
                };
                if units == 2 && wb.is_none() {
                    continue;
                }
                let (sb, wb) = wb.unwrap_or((1.0, wa));
                let is_current = a == 0 && b == 0;
                match self
                    .problem
                    .solve(&[wa.for_solver(), wb.for_solver()], bow_bounds, tau)
                {
                    Ok(sol) => {
                        pieces += 1;
                        by_clarabel += u8::from(sol.by_clarabel);
                        let better = match &best {
                            None => true,
                            Some((old, _, old_current)) => {
                                let need = if *old_current { 1.0 - margin } else { 1.0 };
                                sol.cost < old.cost * need - 1e-12
                            }
                        };
                        if better {
                            best = Some((sol, [sa, sb], is_current));
                        }
                    }
                    Err(kind) => {
                        by_clarabel += 1;
                        first_error.get_or_insert(kind);
                    }
                }
            }
        }
        if let Some((sol, sigmas, _)) = best {
            let cmd = self.command_from(&sol, sigmas, &st);
            self.halves = sigmas;
            let outcome = self.solved_outcome(prev_ignored, scale);
            return self.finish(cmd, outcome, (pieces, by_clarabel));
        }
        // No piece solved: the better of the previous command and the projected least squares.
        let sigmas = [0, 1].map(|u| options[u][0].map_or(1.0, |(s, _)| s));
        let ls = self.command_from(&ls, sigmas, &st);
        let cmd = match previous {
            Some(p) => {
                let held = Solution {
                    bow_n: p.command.thrust_n[0],
                    units_n: [(0.0, 0.0); 2],
                    cost: 0.0,
                    by_clarabel: false,
                };
                let mut keep = self.command_from(&held, sigmas, &st);
                for i in 1..3 {
                    let sp = st.stern[i - 1].unwrap_or(SternPrev {
                        thrust_n: 0.0,
                        alpha_rad: 0.0,
                    });
                    keep.thrust_n[i] = sp.thrust_n;
                    keep.angle_body_rad[i] = sp.alpha_rad;
                }
                if self.tau_error(&keep, tau) < self.tau_error(&ls, tau) {
                    keep
                } else {
                    ls
                }
            }
            None => ls,
        };
        let reason = first_error.map_or(FallbackReason::Setup, FallbackReason::Solver);
        self.finish(cmd, Outcome::Fallback { reason }, (0, by_clarabel))
    }
}
