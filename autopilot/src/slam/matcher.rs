//! Gauss–Newton scan matching on one grid level (Kohlbrecher et al. 2011, eq. 7-13):
//! minimise Σᵢ (1 − M(Sᵢ(ξ)))² over ξ = (x, y, ψ), where Sᵢ(ξ) puts body point i into the
//! world frame at pose ξ and M is the bilinearly interpolated occupancy, free cells read as
//! unknown ([`OccupancyGrid::interpolate_occupied`]: so that a wall's face pulls the endpoints
//! alike from the free water in front and the unknown behind).

use super::grid::OccupancyGrid;
use crate::frames::PoseNed;
use nalgebra::{Matrix3, Vector3};

/// The normal equations at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Normal {
    /// H = Σ Jᵢᵀ Jᵢ (Hector eq. 13).
    pub hessian: Matrix3<f64>,
    /// Σ Jᵢᵀ (1 − M(Sᵢ)).
    pub gradient: Vector3<f64>,
    /// Σ (1 − M(Sᵢ))².
    pub residual_sq: f64,
    /// Σ max(0, 2·M(Sᵢ) − 1): how many endpoints land on known-occupied cells.
    pub occupied_sum: f64,
    /// Points that could be evaluated.
    pub count: usize,
}

/// Builds the normal equations for `points_body` at `pose`.
pub(crate) fn normal_equations(
    grid: &OccupancyGrid,
    points_body: &[[f64; 2]],
    pose: PoseNed,
) -> Normal {
    let (s, c) = pose.psi_rad.sin_cos();
    let mut n = Normal {
        hessian: Matrix3::zeros(),
        gradient: Vector3::zeros(),
        residual_sq: 0.0,
        occupied_sum: 0.0,
        count: 0,
    };
    for &[bx, by] in points_body {
        let (x, y) = (pose.x_m + c * bx - s * by, pose.y_m + s * bx + c * by);
        let Some((m, [gx, gy])) = grid.interpolate_occupied(x, y) else {
            continue;
        };
        // ∂S/∂ψ for S = R(ψ)·b + t.
        let (dx_dpsi, dy_dpsi) = (-s * bx - c * by, c * bx - s * by);
        let j = Vector3::new(gx, gy, gx * dx_dpsi + gy * dy_dpsi);
        let r = 1.0 - m;
        n.hessian += j * j.transpose();
        n.gradient += j * r;
        n.residual_sq += r * r;
        n.occupied_sum += (2.0 * m - 1.0).max(0.0);
        n.count += 1;
    }
    n
}

/// Runs up to `iterations` Gauss–Newton steps from `start`; stops early when a step is
/// below 1e-5 m and 1e-5 rad. `None` when the Hessian is singular (nothing to match) or the
/// step is not finite.
///
/// `weak`: orthonormal directions in [x, y, ψ·1 m] that the scan does not constrain
/// ([`super::degeneracy`]); the step is solved in their orthogonal complement, so the pose does
/// not move from `start` (the prediction) along them: with P the projector onto the
/// complement and Q = Σ vvᵀ, (PHP + sQ)δ = Pg, s = tr H / 3 for the conditioning.
pub(crate) fn gauss_newton(
    grid: &OccupancyGrid,
    points_body: &[[f64; 2]],
    start: PoseNed,
    iterations: usize,
    weak: &[Vector3<f64>],
) -> Option<PoseNed> {
    let projection = WeakProjection::new(weak);
    let mut pose = start;
    for _ in 0..iterations {
        let n = normal_equations(grid, points_body, pose);
        let (next, converged) = projection.step(pose, n.hessian, n.gradient)?;
        pose = next;
        if converged {
            break;
        }
    }
    Some(pose)
}

/// One Gauss–Newton step that does not move along given weak directions (shared by the grid
/// match and the point-to-line finish, `super::surfels`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct WeakProjection {
    /// Q = Σ vvᵀ over the weak directions.
    q: Matrix3<f64>,
    /// P = I − Q.
    p: Matrix3<f64>,
    none: bool,
}

impl WeakProjection {
    /// For orthonormal `weak` directions in [x, y, ψ·1 m].
    pub fn new(weak: &[Vector3<f64>]) -> Self {
        let q: Matrix3<f64> = weak.iter().map(|v| v * v.transpose()).sum();
        Self {
            q,
            p: Matrix3::identity() - q,
            none: weak.is_empty(),
        }
    }

    /// The pose after the step δ solving Hδ = g in the weak directions' complement
    /// ((PHP + sQ)δ = Pg, s = tr H / 3), and whether the step was below 1e-5 m and 1e-5 rad;
    /// `None` when H is singular there or the step is not finite.
    pub fn step(&self, pose: PoseNed, h: Matrix3<f64>, g: Vector3<f64>) -> Option<(PoseNed, bool)> {
        let (h, g) = if self.none {
            (h, g)
        } else {
            let scale = h.trace() / 3.0;
            (self.p * h * self.p + self.q * scale, self.p * g)
        };
        let step = h.cholesky()?.solve(&g);
        if !step.iter().all(|v| v.is_finite()) {
            return None;
        }
        let next = PoseNed::new(
            pose.x_m + step[0],
            pose.y_m + step[1],
            pose.psi_rad + step[2],
        );
        Some((next, step[0].hypot(step[1]) < 1e-5 && step[2].abs() < 1e-5))
    }
}
