//! A dense primal-dual interior-point solver for the allocation's tiny convex problem: the fast
//! path in front of `clarabel`.
//!
//! ```text
//! min ½ xᵀP x + qᵀx   s.t.  aᵢᵀx ≤ bᵢ (linear rows),  ‖(x_k, x_k+1)‖ ≤ r (disks)
//! ```
//!
//! with at most [`N_MAX`] variables, [`LIN_MAX`] rows and [`DISK_MAX`] disks, P positive
//! definite. The disk is written as the smooth convex constraint (‖u‖² − r²)/(2r) ≤ 0 (≈ ‖u‖ − r
//! near its edge). The method is Mehrotra's predictor-corrector primal-dual interior-point method
//! with slacks, gᵢ(x) + sᵢ = 0, s, λ ≥ 0 (Nocedal & Wright, *Numerical Optimization*, 16.6 and
//! 19.3, the disk's curvature in the Hessian of the Lagrangian); the Newton system is reduced to
//! n × n and factorised once per iteration by a dense Cholesky, for both the predictor and the
//! corrector. It stops on a primal residual, dual residual and complementarity gap tighter than
//! the `clarabel` settings, so the two agree within their tolerances; anything else (a singular
//! system, no convergence) is an error and the caller falls back to `clarabel`.
//! No allocation, no panics: fixed-size arrays and bounded loops only.

// Index loops: the code follows the formulas' subscripts over fixed-size arrays.
#![allow(clippy::needless_range_loop)]
/// Largest number of variables (mode 1: bow + two stern units × (fx, fy)).
pub(crate) const N_MAX: usize = 5;
/// Largest number of linear rows (bow bounds + three half-planes per stern unit).
pub(crate) const LIN_MAX: usize = 8;
/// Largest number of disks (one per stern unit).
pub(crate) const DISK_MAX: usize = 2;
const M_MAX: usize = LIN_MAX + DISK_MAX;

/// Iteration cap; a typical piece takes 8-15.
const MAX_ITER: usize = 40;
/// Stopping: gap sᵀλ ≤ `GAP_REL`·(1 + |objective|), dual residual ≤ `RES_REL`·(1 + ‖q‖∞ +
/// ‖P‖∞) and primal residual ≤ `PRIMAL_TOL` (dimensionless, scaled units).
const GAP_REL: f64 = 1e-13;
const RES_REL: f64 = 1e-13;
const PRIMAL_TOL: f64 = 1e-12;
/// Fraction of the step to the boundary of s, λ ≥ 0 taken.
const STEP_FRACTION: f64 = 0.99;

/// The problem data, in the caller's scaled units.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DenseQp {
    /// Number of variables (≤ [`N_MAX`]).
    pub n: usize,
    /// Positive definite P (full, symmetric; only the leading n × n block is read).
    pub p: [[f64; N_MAX]; N_MAX],
    /// Linear term.
    pub q: [f64; N_MAX],
    /// Number of linear rows (≤ [`LIN_MAX`]).
    pub lin: usize,
    /// Rows aᵢ of A x ≤ b.
    pub a: [[f64; N_MAX]; LIN_MAX],
    /// Right-hand sides bᵢ.
    pub b: [f64; LIN_MAX],
    /// Number of disks (≤ [`DISK_MAX`]).
    pub disks: usize,
    /// Index of the first of the two variables each disk bounds.
    pub disk_at: [usize; DISK_MAX],
    /// Disk radii (> 0).
    pub disk_r: [f64; DISK_MAX],
}

/// The optimum found.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DenseSolution {
    /// Primal solution (leading n entries).
    pub x: [f64; N_MAX],
    /// ½ xᵀP x + qᵀx.
    pub obj: f64,
}

/// Why the fast path gave up (the caller then asks `clarabel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub(crate) enum DenseError {
    /// The start point is not strictly inside every constraint, or the sizes are too large.
    #[error("start point not strictly feasible")]
    NotInterior,
    /// The reduced Newton matrix was not positive definite.
    #[error("singular Newton system")]
    Singular,
    /// The iteration cap was reached, or a step could not keep strict feasibility.
    #[error("no convergence")]
    NoConvergence,
}

impl DenseQp {
    fn m(&self) -> usize {
        self.lin + self.disks
    }

    /// Constraint values gᵢ(x) (all < 0 strictly inside).
    fn g(&self, x: &[f64; N_MAX], out: &mut [f64; M_MAX]) {
        for (i, o) in out.iter_mut().enumerate().take(self.lin) {
            *o = dot(&self.a[i], x, self.n) - self.b[i];
        }
        for d in 0..self.disks {
            let k = self.disk_at[d];
            let (u, v, r) = (x[k], x[k + 1], self.disk_r[d]);
            out[self.lin + d] = 0.5 * (u * u + v * v - r * r) / r;
        }
    }

    /// ∇gᵢ(x) (row i).
    fn grad_g(&self, x: &[f64; N_MAX], out: &mut [[f64; N_MAX]; M_MAX]) {
        out[..self.lin].copy_from_slice(&self.a[..self.lin]);
        for d in 0..self.disks {
            let k = self.disk_at[d];
            let row = &mut out[self.lin + d];
            *row = [0.0; N_MAX];
            row[k] = x[k] / self.disk_r[d];
            row[k + 1] = x[k + 1] / self.disk_r[d];
        }
    }

    /// P x + q.
    fn grad_f(&self, x: &[f64; N_MAX]) -> [f64; N_MAX] {
        let mut out = [0.0; N_MAX];
        for (i, o) in out.iter_mut().enumerate().take(self.n) {
            *o = dot(&self.p[i], x, self.n) + self.q[i];
        }
        out
    }

    fn objective(&self, x: &[f64; N_MAX]) -> f64 {
        let px = self.grad_f(x);
        (0..self.n).map(|i| 0.5 * x[i] * (px[i] + self.q[i])).sum()
    }
}

/// Solves `qp`, starting from `x0` (strictly feasible: the slacks start positive). The caller
/// tries `feasible_steps = false` first and `true` if that gives up (it rescues most of the
/// pieces where the infeasible iterates oscillate across a disk's edge).
///
/// # Errors
/// [`DenseError`] when the fast path cannot vouch for its answer.
pub(crate) fn solve(
    qp: &DenseQp,
    x0: &[f64; N_MAX],
    feasible_steps: bool,
) -> Result<DenseSolution, DenseError> {
    let (n, m) = (qp.n, qp.m());
    if n > N_MAX || qp.lin > LIN_MAX || qp.disks > DISK_MAX || m == 0 {
        return Err(DenseError::NotInterior);
    }
    if qp.disk_at[..qp.disks].iter().any(|&k| k + 1 >= n)
        || qp.disk_r[..qp.disks]
            .iter()
            .any(|r| !(*r > 0.0 && r.is_finite()))
    {
        return Err(DenseError::NotInterior);
    }
    let mut x = *x0;
    let mut g = [0.0; M_MAX];
    qp.g(&x, &mut g);
    if g[..m].iter().any(|v| v.is_nan() || *v >= 0.0) {
        return Err(DenseError::NotInterior);
    }
    let data_scale = 1.0
        + qp.q[..n].iter().fold(0.0f64, |a, v| a.max(v.abs()))
        + (0..n)
            .map(|i| qp.p[i][..n].iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0f64, f64::max);
    let res_tol = RES_REL * data_scale;
    let mut s = [0.0; M_MAX];
    let mut lam = [0.0; M_MAX];
    for i in 0..m {
        s[i] = -g[i];
        lam[i] = 1.0;
    }
    let mut dg = [[0.0; N_MAX]; M_MAX];
    for _ in 0..MAX_ITER {
        qp.g(&x, &mut g);
        qp.grad_g(&x, &mut dg);
        let mut rd = qp.grad_f(&x);
        for i in 0..m {
            axpy(lam[i], &dg[i], &mut rd, n);
        }
        let mut rp = [0.0; M_MAX];
        for i in 0..m {
            rp[i] = g[i] + s[i];
        }
        let gap: f64 = (0..m).map(|i| s[i] * lam[i]).sum();
        let obj = qp.objective(&x);
        let rd_norm = rd[..n].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let rp_norm = rp[..m].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if !(gap.is_finite() && rd_norm.is_finite() && rp_norm.is_finite()) {
            return Err(DenseError::NoConvergence);
        }
        if rd_norm <= res_tol && rp_norm <= PRIMAL_TOL && gap <= GAP_REL * (1.0 + obj.abs()) {
            return Ok(DenseSolution { x, obj });
        }
        let mu = gap / m as f64;
        // K = P + Σ λ_d ∇²g_d + Jᵀ diag(λ/s) J.
        let mut k = qp.p;
        for d in 0..qp.disks {
            let j = qp.disk_at[d];
            let c = lam[qp.lin + d] / qp.disk_r[d];
            k[j][j] += c;
            k[j + 1][j + 1] += c;
        }
        for i in 0..m {
            let w = lam[i] / s[i];
            for r in 0..n {
                let ar = dg[i][r];
                if ar != 0.0 {
                    for c in 0..n {
                        k[r][c] += w * ar * dg[i][c];
                    }
                }
            }
        }
        // Late iterations can make K ill-conditioned (λ/s → ∞ on active constraints): retry
        // once with a tiny diagonal regularisation (it changes the direction, not the optimum).
        let l = match cholesky(&k, n) {
            Some(l) => l,
            None => {
                let big = (0..n).fold(0.0f64, |acc, i| acc.max(k[i][i].abs()));
                for i in 0..n {
                    k[i][i] += 1e-12 * (1.0 + big);
                }
                cholesky(&k, n).ok_or(DenseError::Singular)?
            }
        };
        // One Newton direction for the complementarity target rc = −s∘λ + (centring/correction).
        let direction = |rc: &[f64; M_MAX]| {
            let mut rhs = [0.0; N_MAX];
            for j in 0..n {
                rhs[j] = -rd[j];
            }
            for i in 0..m {
                axpy(-(rc[i] + lam[i] * rp[i]) / s[i], &dg[i], &mut rhs, n);
            }
            let dx = cholesky_solve(&l, &rhs, n);
            let (mut ds, mut dl) = ([0.0; M_MAX], [0.0; M_MAX]);
            for i in 0..m {
                ds[i] = -rp[i] - dot(&dg[i], &dx, n);
                dl[i] = (rc[i] - lam[i] * ds[i]) / s[i];
            }
            (dx, ds, dl)
        };
        let max_step = |ds: &[f64; M_MAX], dl: &[f64; M_MAX]| {
            let mut a = 1.0f64;
            for i in 0..m {
                if ds[i] < 0.0 {
                    a = a.min(-s[i] / ds[i]);
                }
                if dl[i] < 0.0 {
                    a = a.min(-lam[i] / dl[i]);
                }
            }
            a
        };
        // Predictor (affine scaling), then Mehrotra's centring σ = (μ_aff/μ)³ and corrector.
        let mut rc = [0.0; M_MAX];
        for i in 0..m {
            rc[i] = -s[i] * lam[i];
        }
        let (_, ds_a, dl_a) = direction(&rc);
        let a_aff = max_step(&ds_a, &dl_a);
        let mu_aff: f64 = (0..m)
            .map(|i| (s[i] + a_aff * ds_a[i]) * (lam[i] + a_aff * dl_a[i]))
            .sum::<f64>()
            / m as f64;
        let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
        for i in 0..m {
            rc[i] = -s[i] * lam[i] - ds_a[i] * dl_a[i] + sigma * mu;
        }
        let (dx, ds, dl) = direction(&rc);
        // Step: keep s, λ > 0. With `feasible_steps` also keep x strictly inside every
        // constraint (the disks are curved, so a step along the linearisation can leave them:
        // backtrack) and take the slacks from the constraints themselves, so the primal
        // residual stays zero; otherwise the slacks follow the linearisation (infeasible
        // method, usually fewer iterations).
        let mut a = (STEP_FRACTION * max_step(&ds, &dl)).min(1.0);
        if feasible_steps {
            let mut xn = x;
            let mut inside = false;
            for _ in 0..40 {
                xn = x;
                axpy(a, &dx, &mut xn, n);
                qp.g(&xn, &mut g);
                if g[..m].iter().all(|v| *v < 0.0) {
                    inside = true;
                    break;
                }
                a *= 0.5;
            }
            if !inside || a.is_nan() || a <= 0.0 {
                return Err(DenseError::NoConvergence);
            }
            x = xn;
            for i in 0..m {
                s[i] = -g[i];
            }
        } else {
            if a.is_nan() || a <= 0.0 {
                return Err(DenseError::NoConvergence);
            }
            axpy(a, &dx, &mut x, n);
            for i in 0..m {
                s[i] = (s[i] + a * ds[i]).max(f64::MIN_POSITIVE);
            }
        }
        for i in 0..m {
            lam[i] = (lam[i] + a * dl[i]).max(f64::MIN_POSITIVE);
        }
    }
    Err(DenseError::NoConvergence)
}

fn dot(a: &[f64; N_MAX], b: &[f64; N_MAX], n: usize) -> f64 {
    (0..n).map(|i| a[i] * b[i]).sum()
}

fn axpy(s: f64, x: &[f64; N_MAX], y: &mut [f64; N_MAX], n: usize) {
    for i in 0..n {
        y[i] += s * x[i];
    }
}

/// Lower Cholesky factor of the leading n × n block of a symmetric positive definite `h`.
fn cholesky(h: &[[f64; N_MAX]; N_MAX], n: usize) -> Option<[[f64; N_MAX]; N_MAX]> {
    let mut l = [[0.0; N_MAX]; N_MAX];
    for j in 0..n {
        let mut d = h[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        if d.is_nan() || d <= 0.0 || d.is_infinite() {
            return None;
        }
        let d = d.sqrt();
        l[j][j] = d;
        for i in j + 1..n {
            let mut s = h[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / d;
        }
    }
    Some(l)
}

/// Solves L Lᵀ x = b with the factor from [`cholesky`].
fn cholesky_solve(l: &[[f64; N_MAX]; N_MAX], b: &[f64; N_MAX], n: usize) -> [f64; N_MAX] {
    let mut y = [0.0; N_MAX];
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [0.0; N_MAX];
    for i in (0..n).rev() {
        let mut s = y[i];
        for k in i + 1..n {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn empty(n: usize) -> DenseQp {
        let mut p = [[0.0; N_MAX]; N_MAX];
        for (i, row) in p.iter_mut().enumerate().take(n) {
            row[i] = 1.0;
        }
        DenseQp {
            n,
            p,
            q: [0.0; N_MAX],
            lin: 0,
            a: [[0.0; N_MAX]; LIN_MAX],
            b: [0.0; LIN_MAX],
            disks: 0,
            disk_at: [0; DISK_MAX],
            disk_r: [1.0; DISK_MAX],
        }
    }

    #[test]
    fn projection_onto_a_disk_is_exact() {
        // min ½‖x − (3, 4)‖² over ‖x‖ ≤ 1: x* = (0.6, 0.8).
        let mut qp = empty(2);
        qp.q[0] = -3.0;
        qp.q[1] = -4.0;
        qp.disks = 1;
        for feasible_steps in [false, true] {
            let s = solve(&qp, &[0.0; N_MAX], feasible_steps).unwrap();
            assert!(
                (s.x[0] - 0.6).abs() < 1e-8 && (s.x[1] - 0.8).abs() < 1e-8,
                "{s:?}"
            );
        }
    }

    #[test]
    fn active_half_plane_and_inactive_disk() {
        // min ½‖x − (2, 0)‖² s.t. x₀ ≤ 0.5, ‖x‖ ≤ 1: x* = (0.5, 0).
        let mut qp = empty(2);
        qp.q[0] = -2.0;
        qp.lin = 1;
        qp.a[0][0] = 1.0;
        qp.b[0] = 0.5;
        qp.disks = 1;
        for feasible_steps in [false, true] {
            let s = solve(&qp, &[0.0; N_MAX], feasible_steps).unwrap();
            assert!((s.x[0] - 0.5).abs() < 1e-8 && s.x[1].abs() < 1e-8, "{s:?}");
        }
    }

    #[test]
    fn infeasible_start_is_refused() {
        let mut qp = empty(2);
        qp.disks = 1;
        assert_eq!(
            solve(&qp, &[2.0, 0.0, 0.0, 0.0, 0.0], false).unwrap_err(),
            DenseError::NotInterior
        );
    }
}
