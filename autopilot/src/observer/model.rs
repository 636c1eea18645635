//! The filter's process model: the vessel's 3-DOF model (thesis eq. 3.3-3.6, from
//! [`VesselParams`]) augmented with a bias force in the NED frame,
//!
//! η̇ = R(ψ) ν,  M ν̇ + C(ν)ν + D(ν)ν = τ + Rᵀ(ψ) b,  ḃ = 0 (+ random walk),
//!
//! its integration (RK4 for the mean) and its linearisation (for the covariance).
//! State layout x = [x, y, ψ, u, v, r, b_x, b_y, b_N]: NED pose [m, m, rad], body velocity
//! [m/s, m/s, rad/s], NED bias [N north, N east, N·m].

use crate::frames::{rotation_body_to_ned, wrap_pi, ForceBody, PoseNed, VelocityBody};
use crate::vessel::VesselParams;
use nalgebra::{SMatrix, SVector};

/// Number of states.
pub(super) const N: usize = 9;
/// The state vector.
pub(super) type State = SVector<f64, N>;
/// A state covariance.
pub(super) type Cov = SMatrix<f64, N, N>;
/// Index of ψ in the state.
pub(super) const PSI: usize = 2;

/// η̂ of a state.
pub(super) fn pose(x: &State) -> PoseNed {
    PoseNed::new(x[0], x[1], x[2])
}

/// ν̂ of a state.
pub(super) fn velocity(x: &State) -> VelocityBody {
    VelocityBody {
        u_mps: x[3],
        v_mps: x[4],
        r_radps: x[5],
    }
}

/// The NED bias of a state rotated into the body frame: Rᵀ(ψ) b.
fn bias_body(x: &State) -> ForceBody {
    let (s, c) = x[PSI].sin_cos();
    ForceBody::new(c * x[6] + s * x[7], -s * x[6] + c * x[7], x[8])
}

/// ẋ for a constant applied τ (body frame).
pub(super) fn derivative(vessel: &VesselParams, x: &State, tau: ForceBody) -> State {
    let nu = velocity(x);
    let b = bias_body(x);
    let eta_dot = rotation_body_to_ned(x[PSI]) * nu.to_vector();
    let nu_dot = vessel.nu_dot(
        nu,
        ForceBody::new(tau.x_n + b.x_n, tau.y_n + b.y_n, tau.n_nm + b.n_nm),
    );
    let mut d = State::zeros();
    d[0] = eta_dot[0];
    d[1] = eta_dot[1];
    d[2] = eta_dot[2];
    d[3] = nu_dot.u_mps;
    d[4] = nu_dot.v_mps;
    d[5] = nu_dot.r_radps;
    d
}

/// ∂ẋ/∂x by central differences of [`derivative`], so the linearisation follows the vessel
/// model exactly (the |u|-type damping terms are not differentiable at zero; the central
/// difference takes the mean slope there).
pub(super) fn jacobian(vessel: &VesselParams, x: &State, tau: ForceBody) -> Cov {
    let mut a = Cov::zeros();
    for j in 0..N {
        let h = 1e-6 * x[j].abs().max(1.0);
        let mut xp = *x;
        let mut xm = *x;
        xp[j] += h;
        xm[j] -= h;
        let col = (derivative(vessel, &xp, tau) - derivative(vessel, &xm, tau)) / (2.0 * h);
        a.set_column(j, &col);
    }
    a
}

/// One RK4 step of length `h` with τ held; ψ wrapped afterwards.
fn rk4(vessel: &VesselParams, x: &State, tau: ForceBody, h: f64) -> State {
    let k1 = derivative(vessel, x, tau);
    let k2 = derivative(vessel, &(x + k1 * (h / 2.0)), tau);
    let k3 = derivative(vessel, &(x + k2 * (h / 2.0)), tau);
    let k4 = derivative(vessel, &(x + k3 * h), tau);
    let mut next = x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    next[PSI] = wrap_pi(next[PSI]);
    next
}

/// Mean and covariance propagated over `dt_s` with τ held, in steps of at most `max_step_s`:
/// x by RK4, P ← Φ P Φᵀ + Q_c h with Φ = I + A h + (A h)²/2 (A the Jacobian at the step's
/// start) and `q_c` the diagonal of the continuous process-noise density.
pub(super) fn propagate(
    vessel: &VesselParams,
    x: &State,
    p: &Cov,
    tau: ForceBody,
    dt_s: f64,
    max_step_s: f64,
    q_c: &State,
) -> (State, Cov) {
    let (mut x, mut p) = (*x, *p);
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return (x, p);
    }
    // At most 10 000 steps, whatever the gap (a long gap is still integrated, only coarser).
    let n = (dt_s / max_step_s).ceil().clamp(1.0, 1e4);
    let h = dt_s / n;
    for _ in 0..n as u32 {
        let ah = jacobian(vessel, &x, tau) * h;
        let phi = Cov::identity() + ah + ah * ah * 0.5;
        x = rk4(vessel, &x, tau, h);
        p = phi * p * phi.transpose() + Cov::from_diagonal(&(q_c * h));
        p = (p + p.transpose()) * 0.5;
    }
    (x, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_has_the_kinematic_and_bias_entries() {
        let v = VesselParams::default();
        let psi = 0.7f64;
        let x = State::from_column_slice(&[1.0, 2.0, psi, 0.3, -0.1, 0.2, 0.4, -0.2, 0.01]);
        let a = jacobian(&v, &x, ForceBody::new(0.5, 0.1, 0.0));
        let (s, c) = psi.sin_cos();
        let m = v.mass_matrix();
        // ∂ẋ/∂u = cos ψ, ∂ẏ/∂v = cos ψ, ∂ψ̇/∂r = 1 (central differences: within 1e-6).
        assert!((a[(0, 3)] - c).abs() < 1e-6 && (a[(1, 4)] - c).abs() < 1e-6);
        assert!((a[(2, 5)] - 1.0).abs() < 1e-6);
        // ∂ẋ/∂ψ = −u sin ψ − v cos ψ.
        assert!((a[(0, 2)] - (-0.3 * s + 0.1 * c)).abs() < 1e-6);
        // ∂u̇/∂b_x = cos ψ / m11, ∂v̇/∂b_x = −sin ψ / m22, ∂ṙ/∂b_N = 1 / m33.
        assert!((a[(3, 6)] - c / m[(0, 0)]).abs() < 1e-6);
        assert!((a[(4, 6)] + s / m[(1, 1)]).abs() < 1e-6);
        assert!((a[(5, 8)] - 1.0 / m[(2, 2)]).abs() < 1e-6);
        // ∂u̇/∂u = (X_u + 2 X_u|u| |u|) / m11 at u = 0.3.
        let want = (v.x_u_kgps + 2.0 * v.x_uu_kgpm * 0.3) / m[(0, 0)];
        assert!((a[(3, 3)] - want).abs() < 1e-6, "{} vs {want}", a[(3, 3)]);
        // The bias has no dynamics of its own.
        assert!(a.fixed_rows::<3>(6).iter().all(|e| *e == 0.0));
    }

    #[test]
    fn propagation_agrees_with_fine_steps_and_wraps_heading() {
        let v = VesselParams::default();
        let x0 = State::from_column_slice(&[0.0, 0.0, 3.1, 0.2, 0.0, 0.5, 0.0, 0.0, 0.0]);
        let tau = ForceBody::new(1.0, 0.0, 0.05);
        let q = State::zeros();
        let (coarse, _) = propagate(&v, &x0, &Cov::identity(), tau, 2.0, 0.01, &q);
        let (fine, _) = propagate(&v, &x0, &Cov::identity(), tau, 2.0, 0.001, &q);
        // 2 s: the 10 ms (default) and 1 ms steps agree to 1e-6 m / rad.
        let d = pose(&coarse);
        assert!(d.distance_m(pose(&fine)) < 1e-6);
        assert!(wrap_pi(d.psi_rad - pose(&fine).psi_rad).abs() < 1e-6);
        // Turned through ±π: ψ stays wrapped into (−π, π].
        assert!(
            d.psi_rad < 0.0 && d.psi_rad > -std::f64::consts::PI,
            "{d:?}"
        );
    }
}
