//! One convex piece of the constrained allocation as a `clarabel` problem with a fixed sparsity.
//!
//! Variables f = [f₁ (bow, if present), (fx, fy) per stern unit] in units of f_max, the yaw row
//! divided by r_t so every entry is of order one. The thesis's problem (eq. 4.5-4.11)
//!
//! ```text
//! min ½ fᵀW f + ½ k Σ wⱼ sⱼ²   s.t.  T_e f − s = τ,  f in the piece
//! ```
//!
//! is solved with the slack substituted (s = T_e f − τ), which leaves a smaller problem:
//! P = W + T_eᵀ K T_e, q = −T_eᵀ K τ, and only the inequalities: the bow bounds (magnitude and
//! rate), per stern unit two half-planes (servo-angle window of the chosen half), one half-plane
//! (thrust-rate lower bound) and ‖(fx, fy)‖ ≤ r (a second-order cone).
//!
//! Each piece is first handed to the dense interior-point fast path ([`super::dense`]) from a
//! strictly feasible start built from the windows; only if that gives up is `clarabel` asked.
//! The `clarabel` solver is built once and reused with `update_q` / `update_A` / `update_b`
//! (presolve off, explicit zeros kept, the same triplet pattern every call), so each call only
//! re-solves.

use super::dense::{self, DenseQp, DISK_MAX, LIN_MAX, N_MAX};
use super::sector::Window;
use super::{Config, Error, SolverStatusKind};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use std::f64::consts::FRAC_PI_2;

/// `clarabel`'s gap and feasibility tolerances in service (scaled units, relative).
const CLARABEL_TOL: f64 = 1e-7;

/// Geometry of one stern unit: position [m] and cost weight.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Unit {
    /// Body-frame x of the point the force acts at [m].
    pub lx_m: f64,
    /// Body-frame y [m].
    pub ly_m: f64,
    /// Thrust cost per unit force squared (½ for the combined pair: two thrusters, half each).
    pub cost: f64,
}

/// Result of solving one piece, in SI units.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Solution {
    /// Bow thrust [N] (0 when absent).
    pub bow_n: f64,
    /// (fx, fy) [N] per stern unit (second unused with one unit).
    pub units_n: [(f64, f64); 2],
    /// Objective value including the constant ½ τᵀKτ (dimensionless, ≥ 0).
    pub cost: f64,
    /// Whether `clarabel` found it (the dense fast path gave up).
    pub by_clarabel: bool,
}

/// The fixed shape of one mode's problem: which thrusters, where, in which units.
struct Geometry {
    has_bow: bool,
    units: usize,
    /// Columns of the scaled T_e, one per variable.
    cols: Vec<[f64; 3]>,
    /// k·wⱼ per DOF.
    k_w: [f64; 3],
    f_scale: f64,
    r_t: f64,
    /// P = W + T_eᵀ K T_e, dense (the fast path's copy of the matrix given to `clarabel`).
    p: [[f64; N_MAX]; N_MAX],
}

/// A reusable solver for one mode.
pub(crate) struct Problem {
    solver: DefaultSolver<f64>,
    fast_path: bool,
    geom: Geometry,
    perm: Vec<usize>,
    vals: Vec<f64>,
    a_nz: Vec<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
}

impl Problem {
    /// Builds the solver for a bow thruster (when `bow`) and the given stern units.
    pub(crate) fn new(config: &Config, bow: bool, units: &[Unit]) -> Result<Self, Error> {
        Self::with_tolerance(config, bow, units, CLARABEL_TOL)
    }

    /// As [`Problem::new`] with `clarabel`'s gap and feasibility tolerances set to `tol`
    /// (tests compare the fast path with a tighter `clarabel` than the one in service).
    pub(crate) fn with_tolerance(
        config: &Config,
        bow: bool,
        units: &[Unit],
        tol: f64,
    ) -> Result<Self, Error> {
        let layout = &config.layout;
        let r_t = layout.radius_m;
        let mut cols = Vec::new();
        let mut cost = Vec::new();
        if bow {
            let (lx, ly) = layout.position_body_m(0);
            let (s, c) = config.limits.bow_angle_rad.sin_cos();
            cols.push([c, s, (lx * s - ly * c) / r_t]);
            cost.push(1.0);
        }
        for u in units {
            cols.push([1.0, 0.0, -u.ly_m / r_t]);
            cols.push([0.0, 1.0, u.lx_m / r_t]);
            cost.extend([u.cost, u.cost]);
        }
        let mut w = config.weights.priority;
        if !bow && units.len() == 1 {
            w[1] = config.weights.underactuated_sway;
        }
        let geom = Geometry {
            has_bow: bow,
            units: units.len(),
            cols,
            k_w: w.map(|wj| config.weights.slack * wj),
            f_scale: config.limits.thrust_max_n,
            r_t,
            p: [[0.0; N_MAX]; N_MAX],
        };
        let n = geom.cols.len();
        if n > N_MAX || 2 * usize::from(bow) + 3 * geom.units > LIN_MAX || geom.units > DISK_MAX {
            return Err(Error::Solver(format!(
                "{n} variables exceed the fast path's {N_MAX}"
            )));
        }
        let mut geom = geom;
        let free = Window {
            sigma: 1.0,
            lo_rad: -config.limits.stern_sector_half_rad,
            hi_rad: config.limits.stern_sector_half_rad,
            mag_lo_n: 0.0,
            mag_hi_n: config.limits.thrust_max_n,
            alpha_prev_rad: 0.0,
        };
        let f = config.limits.thrust_max_n;
        let (rows, cols, vals, b, m_lin) = geom.assemble(&[free, free], (-f, f));
        let m = b.len();
        // Tag each triplet with its index to learn where it lands in CSC order.
        let tags: Vec<f64> = (0..vals.len()).map(|i| i as f64).collect();
        let tagged = CscMatrix::new_from_triplets(m, n, rows.clone(), cols.clone(), tags);
        let perm: Vec<usize> = tagged.nzval.iter().map(|t| *t as usize).collect();
        let a = CscMatrix::new_from_triplets(m, n, rows, cols, vals.clone());
        // P = W + Tᵀ K T, dense upper triangle (explicit zeros kept).
        let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
        for (j, cj) in geom.cols.iter().enumerate() {
            for (i, (ci, wi)) in geom.cols.iter().zip(&cost).enumerate().take(j + 1) {
                let mut v: f64 = (0..3).map(|d| geom.k_w[d] * ci[d] * cj[d]).sum();
                if i == j {
                    v += wi;
                }
                geom.p[i][j] = v;
                geom.p[j][i] = v;
                pi.push(i);
                pj.push(j);
                pv.push(v);
            }
        }
        let pm = CscMatrix::new_from_triplets(n, n, pi, pj, pv);
        let mut cones = vec![SupportedConeT::NonnegativeConeT(m_lin)];
        cones.extend((0..geom.units).map(|_| SupportedConeT::SecondOrderConeT(3)));
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            // The variables are already scaled to order one; equilibration only costs
            // iterations here (8 → 5 on a typical piece).
            .equilibrate_enable(false)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .max_iter(60 + if tol < CLARABEL_TOL { 40 } else { 0 })
            .build()
            .map_err(|e| Error::Solver(e.to_string()))?;
        let q = vec![0.0; n];
        let solver = DefaultSolver::new(&pm, &q, &a, &b, &cones, settings)
            .map_err(|e| Error::Solver(e.to_string()))?;
        Ok(Problem {
            solver,
            fast_path: config.fast_path,
            geom,
            a_nz: vec![0.0; perm.len()],
            perm,
            vals,
            b,
            q,
        })
    }

    /// Solves one piece for τ [N, N, N·m], bow bounds [N] and stern windows: the dense fast
    /// path first, `clarabel` if it gives up. `Err` carries `clarabel`'s status when it is not
    /// *solved*.
    pub(crate) fn solve(
        &mut self,
        windows: &[Window; 2],
        bow_n: (f64, f64),
        tau: [f64; 3],
    ) -> Result<Solution, SolverStatusKind> {
        let fast = if self.fast_path {
            self.solve_dense(windows, bow_n, tau)
        } else {
            None
        };
        match fast {
            Some(sol) => Ok(sol),
            None => self.solve_clarabel(windows, bow_n, tau),
        }
    }

    /// τ in the solver's units and the constant ½ τᵀKτ of the objective.
    fn scaled_tau(&self, tau: [f64; 3]) -> ([f64; 3], f64) {
        let g = &self.geom;
        let fs = g.f_scale;
        let t = [tau[0] / fs, tau[1] / fs, tau[2] / (fs * g.r_t)];
        let constant = 0.5 * (0..3).map(|d| g.k_w[d] * t[d] * t[d]).sum::<f64>();
        (t, constant)
    }

    /// The linear term q = −T_eᵀ K τ (scaled τ).
    fn linear_term(&self, t: [f64; 3], q: &mut [f64]) {
        let g = &self.geom;
        for (qi, col) in q.iter_mut().zip(&g.cols) {
            *qi = -(0..3).map(|d| g.k_w[d] * t[d] * col[d]).sum::<f64>();
        }
    }

    /// The scaled solution vector `x` as a [`Solution`] in newtons.
    fn solution(&self, x: &[f64], obj: f64, constant: f64, by_clarabel: bool) -> Solution {
        let g = &self.geom;
        let get = |i: usize| x.get(i).copied().unwrap_or(0.0) * g.f_scale;
        let nb = usize::from(g.has_bow);
        let mut units_n = [(0.0, 0.0); 2];
        for (u, out) in units_n.iter_mut().enumerate().take(g.units) {
            *out = (get(nb + 2 * u), get(nb + 2 * u + 1));
        }
        Solution {
            bow_n: if g.has_bow { get(0) } else { 0.0 },
            units_n,
            cost: (obj + constant).max(0.0),
            by_clarabel,
        }
    }

    /// The dense interior-point fast path; `None` when it cannot vouch for an optimum (no
    /// strictly feasible start, or no convergence).
    pub(crate) fn solve_dense(
        &self,
        windows: &[Window; 2],
        bow_n: (f64, f64),
        tau: [f64; 3],
    ) -> Option<Solution> {
        let g = &self.geom;
        let (t, constant) = self.scaled_tau(tau);
        let n = g.cols.len();
        let mut qp = DenseQp {
            n,
            p: g.p,
            q: [0.0; N_MAX],
            lin: 0,
            a: [[0.0; N_MAX]; LIN_MAX],
            b: [0.0; LIN_MAX],
            disks: g.units,
            disk_at: [0; DISK_MAX],
            disk_r: [0.0; DISK_MAX],
        };
        self.linear_term(t, &mut qp.q[..n]);
        g.dense_constraints(windows, bow_n, &mut qp);
        let x0 = g.interior(windows, bow_n)?;
        let sol = dense::solve(&qp, &x0, false)
            .or_else(|_| dense::solve(&qp, &x0, true))
            .ok()?;
        Some(self.solution(&sol.x[..n], sol.obj, constant, false))
    }

    /// The piece solved by `clarabel` alone.
    pub(crate) fn solve_clarabel(
        &mut self,
        windows: &[Window; 2],
        bow_n: (f64, f64),
        tau: [f64; 3],
    ) -> Result<Solution, SolverStatusKind> {
        let (_, _, vals, b, _) = self.geom.assemble(windows, bow_n);
        self.vals = vals;
        for (k, &t) in self.perm.iter().enumerate() {
            self.a_nz[k] = self.vals.get(t).copied().unwrap_or(0.0);
        }
        self.b = b;
        let (t, constant) = self.scaled_tau(tau);
        let mut q = std::mem::take(&mut self.q);
        self.linear_term(t, &mut q);
        self.q = q;
        if self.solver.update_A(&self.a_nz).is_err()
            || self.solver.update_b(&self.b).is_err()
            || self.solver.update_q(&self.q).is_err()
        {
            return Err(SolverStatusKind::Other);
        }
        self.solver.solve();
        let sol = &self.solver.solution;
        if sol.status != SolverStatus::Solved {
            return Err(kind(sol.status));
        }
        let (x, obj) = (sol.x.clone(), sol.obj_val);
        Ok(self.solution(&x, obj, constant, true))
    }
}

impl Geometry {
    /// The piece's constraints for the fast path, the same as [`Geometry::assemble`] gives
    /// `clarabel` except that the thrust-rate half-plane is left out where the angle window
    /// already implies it (lower bound 0 and the window within ±90° of the previous angle): a
    /// redundant row through the apex of the cone makes the optimum at zero thrust degenerate.
    fn dense_constraints(&self, windows: &[Window; 2], bow_n: (f64, f64), qp: &mut DenseQp) {
        let fs = self.f_scale;
        let nb = usize::from(self.has_bow);
        let mut row = 0;
        let mut push = |qp: &mut DenseQp, coeffs: [(usize, f64); 2], b: f64| {
            if row < LIN_MAX {
                qp.a[row] = [0.0; N_MAX];
                for (c, v) in coeffs {
                    qp.a[row][c] += v;
                }
                qp.b[row] = b;
                row += 1;
            }
        };
        if self.has_bow {
            push(qp, [(0, 1.0), (0, 0.0)], bow_n.1 / fs);
            push(qp, [(0, -1.0), (0, 0.0)], -bow_n.0 / fs);
        }
        for (u, w) in windows.iter().take(self.units).enumerate() {
            let (cx, cy) = (nb + 2 * u, nb + 2 * u + 1);
            let s = w.sigma;
            let (slo, clo) = w.lo_rad.sin_cos();
            let (shi, chi) = w.hi_rad.sin_cos();
            let (sp, cp) = w.alpha_prev_rad.sin_cos();
            push(qp, [(cx, s * slo), (cy, -s * clo)], 0.0);
            push(qp, [(cx, -s * shi), (cy, s * chi)], 0.0);
            let implied = w.mag_lo_n <= 0.0
                && w.lo_rad >= w.alpha_prev_rad - FRAC_PI_2
                && w.hi_rad <= w.alpha_prev_rad + FRAC_PI_2;
            if !implied {
                push(qp, [(cx, -s * cp), (cy, -s * sp)], -w.mag_lo_n / fs);
            }
            qp.disk_at[u] = cx;
            qp.disk_r[u] = w.mag_hi_n / fs;
        }
        qp.lin = row;
        qp.disks = self.units;
    }

    /// A point strictly inside every constraint of the piece (scaled units), or `None` when
    /// the piece has no interior the simple construction finds (then `clarabel` decides).
    fn interior(&self, windows: &[Window; 2], bow_n: (f64, f64)) -> Option<[f64; N_MAX]> {
        let fs = self.f_scale;
        let mut x = [0.0; N_MAX];
        let nb = usize::from(self.has_bow);
        if self.has_bow {
            if (bow_n.1 - bow_n.0).is_nan() || bow_n.1 - bow_n.0 <= 1e-9 * fs {
                return None;
            }
            x[0] = 0.5 * (bow_n.0 + bow_n.1) / fs;
        }
        for (u, w) in windows.iter().take(self.units).enumerate() {
            let width = w.hi_rad - w.lo_rad;
            if width.is_nan() || width <= 0.0 {
                return None;
            }
            let (lo_in, hi_in) = (w.lo_rad + 0.25 * width, w.hi_rad - 0.25 * width);
            let (ml, r) = (w.mag_lo_n / fs, w.mag_hi_n / fs);
            // Mid-angle first, then the angle nearest the previous one (the lower bound on
            // thrust is a half-plane along it).
            let pick = [
                0.5 * (w.lo_rad + w.hi_rad),
                w.alpha_prev_rad.clamp(lo_in, hi_in),
            ]
            .into_iter()
            .find_map(|theta| {
                let c = (theta - w.alpha_prev_rad).cos();
                let rho_lo = if ml > 0.0 { ml / c } else { 0.0 };
                (c > 0.0 && rho_lo < r).then_some((theta, 0.5 * (rho_lo + r)))
            })?;
            let (theta, rho) = pick;
            x[nb + 2 * u] = w.sigma * rho * theta.cos();
            x[nb + 2 * u + 1] = w.sigma * rho * theta.sin();
        }
        Some(x)
    }

    /// A's triplets (rows, columns, values), b and the number of linear rows, always in the
    /// same order, for the given stern windows and bow bounds [N].
    #[allow(clippy::type_complexity)]
    fn assemble(
        &self,
        windows: &[Window; 2],
        bow_n: (f64, f64),
    ) -> (Vec<usize>, Vec<usize>, Vec<f64>, Vec<f64>, usize) {
        let cap = 12 * self.units + 2;
        let (mut r, mut c, mut v) = (
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
            Vec::with_capacity(cap),
        );
        let mut push = |row: usize, col: usize, val: f64| {
            r.push(row);
            c.push(col);
            v.push(val);
        };
        let fs = self.f_scale;
        let mut b = Vec::with_capacity(2 + 6 * self.units);
        let nb = usize::from(self.has_bow);
        // Linear inequalities A x ≤ b.
        let mut row = 0;
        if self.has_bow {
            push(row, 0, 1.0);
            b.push(bow_n.1 / fs);
            push(row + 1, 0, -1.0);
            b.push(-bow_n.0 / fs);
            row += 2;
        }
        for (u, w) in windows.iter().take(self.units).enumerate() {
            let (cx, cy) = (nb + 2 * u, nb + 2 * u + 1);
            let s = w.sigma;
            let (slo, clo) = w.lo_rad.sin_cos();
            let (shi, chi) = w.hi_rad.sin_cos();
            let (sp, cp) = w.alpha_prev_rad.sin_cos();
            // Direction no lower than lo: cross(σ e(lo), f) ≥ 0.
            push(row, cx, s * slo);
            push(row, cy, -s * clo);
            // Direction no higher than hi: cross(f, σ e(hi)) ≥ 0.
            push(row + 1, cx, -s * shi);
            push(row + 1, cy, s * chi);
            // Thrust-rate lower bound: σ e(α_prev)·f ≥ mag_lo.
            push(row + 2, cx, -s * cp);
            push(row + 2, cy, -s * sp);
            b.extend([0.0, 0.0, -w.mag_lo_n / fs]);
            row += 3;
        }
        let m_lin = row;
        // Second-order cones (r, fx, fy): s = b − A x.
        for (u, w) in windows.iter().take(self.units).enumerate() {
            let (cx, cy) = (nb + 2 * u, nb + 2 * u + 1);
            push(row + 1, cx, -1.0);
            push(row + 2, cy, -1.0);
            b.extend([w.mag_hi_n / fs, 0.0, 0.0]);
            row += 3;
        }
        (r, c, v, b, m_lin)
    }
}

fn kind(s: SolverStatus) -> SolverStatusKind {
    match s {
        SolverStatus::AlmostSolved => SolverStatusKind::AlmostSolved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            SolverStatusKind::PrimalInfeasible
        }
        SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
            SolverStatusKind::DualInfeasible
        }
        SolverStatus::MaxIterations | SolverStatus::MaxTime => SolverStatusKind::Limit,
        SolverStatus::NumericalError | SolverStatus::InsufficientProgress => {
            SolverStatusKind::Numerical
        }
        _ => SolverStatusKind::Other,
    }
}
