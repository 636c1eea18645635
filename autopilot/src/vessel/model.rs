//! The 3-DOF maneuvering model of thesis eq. 3.5-3.6:
//! M ν̇ + C(ν)ν + (D + Dₙ(ν))ν = τ, with η̇ = R(ψ)ν (eq. 3.3).
//!
//! Current is zero (ν_r = ν) and there are no restoring forces (g(η) = 0), as in the thesis.

use super::VesselParams;
use crate::frames::{rotation_body_to_ned, ForceBody, PoseNed, VelocityBody};
use nalgebra::{Matrix3, Vector3};

impl VesselParams {
    /// M = M_RB + M_A (eq. 3.6a): diag(m − X_u̇, m − Y_v̇, I_z − N_ṙ).
    #[must_use]
    pub fn mass_matrix(&self) -> Matrix3<f64> {
        let m = self.mass_kg();
        Matrix3::from_diagonal(&Vector3::new(
            m - self.x_udot_kg,
            m - self.y_vdot_kg,
            self.i_z_kgm2 - self.n_rdot_kgm2,
        ))
    }

    /// C(ν) = C_RB + C_A (eq. 3.6b): the only entries are ∓1.5·m·r coupling surge and sway.
    /// It is skew-symmetric, so νᵀC(ν)ν = 0: it moves energy between surge and sway but
    /// neither adds nor removes it.
    #[must_use]
    pub fn coriolis(&self, nu: VelocityBody) -> Matrix3<f64> {
        let c = 1.5 * self.mass_kg() * nu.r_radps;
        Matrix3::new(0.0, -c, 0.0, c, 0.0, 0.0, 0.0, 0.0, 0.0)
    }

    /// D + Dₙ(ν) (eq. 3.6c-d): −diag(X_u + X_u|u||u|, Y_v + Y_v|v||v|, N_r + N_r|r||r|).
    /// Positive semi-definite for the thesis' (negative) coefficients.
    #[must_use]
    pub fn damping(&self, nu: VelocityBody) -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::new(
            -(self.x_u_kgps + self.x_uu_kgpm * nu.u_mps.abs()),
            -(self.y_v_kgps + self.y_vv_kgpm * nu.v_mps.abs()),
            -(self.n_r_kgm2ps + self.n_rr_kgm2 * nu.r_radps.abs()),
        ))
    }

    /// ν̇ = M⁻¹(τ − C(ν)ν − (D + Dₙ(ν))ν) (eq. 3.5 solved for ν̇). M is diagonal, so the
    /// inverse is exact and cheap.
    #[must_use]
    pub fn nu_dot(&self, nu: VelocityBody, tau: ForceBody) -> VelocityBody {
        let v = nu.to_vector();
        let rhs = tau.to_vector() - self.coriolis(nu) * v - self.damping(nu) * v;
        let m = self.mass_matrix();
        VelocityBody {
            u_mps: rhs[0] / m[(0, 0)],
            v_mps: rhs[1] / m[(1, 1)],
            r_radps: rhs[2] / m[(2, 2)],
        }
    }

    /// η̇ = R(ψ)ν (eq. 3.3): [ẋ, ẏ, ψ̇] in the NED frame (m/s, m/s, rad/s).
    #[must_use]
    pub fn eta_dot(&self, pose: PoseNed, nu: VelocityBody) -> Vector3<f64> {
        rotation_body_to_ned(pose.psi_rad) * nu.to_vector()
    }

    /// Kinetic energy ½νᵀMν [J] (including added mass).
    #[must_use]
    pub fn kinetic_energy_j(&self, nu: VelocityBody) -> f64 {
        let v = nu.to_vector();
        0.5 * v.dot(&(self.mass_matrix() * v))
    }

    /// Steady surge speed under a constant surge force X [m/s]: the root of
    /// X + X_u·u + X_u|u|·u|u| = 0 with the sign of X (sway and yaw at rest).
    #[must_use]
    pub fn steady_surge_mps(&self, x_n: f64) -> f64 {
        let a = -self.x_uu_kgpm;
        let b = -self.x_u_kgps;
        let f = x_n.abs();
        let u = if a > 0.0 {
            (-b + (b * b + 4.0 * a * f).sqrt()) / (2.0 * a)
        } else if b > 0.0 {
            f / b
        } else {
            f64::INFINITY
        };
        u.copysign(x_n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Classical RK4 on ν only (the dynamics do not depend on η).
    fn rk4(v: &VesselParams, nu: VelocityBody, tau: ForceBody, dt: f64) -> VelocityBody {
        let add = |a: VelocityBody, k: VelocityBody, h: f64| {
            VelocityBody::from_vector(&(a.to_vector() + k.to_vector() * h))
        };
        let k1 = v.nu_dot(nu, tau);
        let k2 = v.nu_dot(add(nu, k1, dt / 2.0), tau);
        let k3 = v.nu_dot(add(nu, k2, dt / 2.0), tau);
        let k4 = v.nu_dot(add(nu, k3, dt), tau);
        let s = k1.to_vector() + 2.0 * k2.to_vector() + 2.0 * k3.to_vector() + k4.to_vector();
        VelocityBody::from_vector(&(nu.to_vector() + s * (dt / 6.0)))
    }

    #[test]
    fn constant_surge_force_reaches_analytic_steady_state() {
        let v = VesselParams::default();
        // Table 3.1: 1 = 1.96 u + 7.095 u² ⇒ u = 0.2619 m/s.
        let analytic = (-1.96 + (1.96f64.powi(2) + 4.0 * 7.095).sqrt()) / (2.0 * 7.095);
        assert!((analytic - 0.2619).abs() < 5e-5, "{analytic}");
        assert!((v.steady_surge_mps(1.0) - analytic).abs() < 1e-12);
        let tau = ForceBody::new(1.0, 0.0, 0.0);
        let mut nu = VelocityBody::default();
        for _ in 0..6000 {
            nu = rk4(&v, nu, tau, 0.01); // 60 s at 100 Hz, time constant ≈ 4 s
        }
        // Within 0.5 % of 0.2619 m/s.
        assert!(
            (nu.u_mps - 0.2619).abs() / 0.2619 < 0.005,
            "u = {} m/s",
            nu.u_mps
        );
        assert!(nu.v_mps.abs() < 1e-12 && nu.r_radps.abs() < 1e-12);
    }

    #[test]
    fn free_decay_loses_energy_monotonically() {
        for name in ["module1", "module2"] {
            let v = VesselParams::bundled(name).unwrap();
            let mut nu = VelocityBody {
                u_mps: 0.4,
                v_mps: -0.3,
                r_radps: 1.2,
            };
            let mut e = v.kinetic_energy_j(nu);
            let e0 = e;
            for step in 0..3000 {
                nu = rk4(&v, nu, ForceBody::default(), 0.01);
                let e_next = v.kinetic_energy_j(nu);
                assert!(
                    e_next < e || e_next == 0.0,
                    "{name} step {step}: {e} -> {e_next} J"
                );
                e = e_next;
            }
            // After 30 s nearly all energy is gone (below 1 % of the start).
            assert!(e < 0.01 * e0, "{name}: {e} of {e0} J left");
        }
    }

    #[test]
    fn coriolis_does_no_work_and_damping_dissipates() {
        let v = VesselParams::default();
        let nu = VelocityBody {
            u_mps: 0.3,
            v_mps: 0.2,
            r_radps: -0.7,
        };
        let n = nu.to_vector();
        assert!(n.dot(&(v.coriolis(nu) * n)).abs() < 1e-12);
        assert!(n.dot(&(v.damping(nu) * n)) > 0.0);
    }

    #[test]
    fn eta_dot_rotates_body_velocity_into_ned() {
        let v = VesselParams::default();
        let pose = PoseNed::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        let nu = VelocityBody {
            u_mps: 1.0,
            v_mps: 0.0,
            r_radps: 0.1,
        };
        let d = v.eta_dot(pose, nu);
        // Heading east: surge becomes east velocity (1e-12 m/s).
        assert!(d[0].abs() < 1e-12 && (d[1] - 1.0).abs() < 1e-12 && (d[2] - 0.1).abs() < 1e-12);
    }

    #[test]
    fn mass_matrix_matches_table_3_1() {
        let m = VesselParams::default().mass_matrix();
        // m = 6.34 + 5 = 11.34 kg; + 3.5, + 6.5; I_z 0.2 + 0.1 (exact to 1e-12).
        assert!((m[(0, 0)] - 14.84).abs() < 1e-12);
        assert!((m[(1, 1)] - 17.84).abs() < 1e-12);
        assert!((m[(2, 2)] - 0.3).abs() < 1e-12);
    }
}
