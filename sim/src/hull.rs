//! Hull dynamics: the thesis' 3-DOF model ([`autopilot::vessel`]) integrated with classical
//! fourth-order Runge–Kutta, τ held constant over the step. No collisions here (see `boat.rs`).

use autopilot::frames::{ForceBody, PoseNed, VelocityBody};
use autopilot::vessel::VesselParams;
use nalgebra::Vector3;

/// The default physics rate [Hz] (issue 2: RK4 at 100 Hz).
pub const DEFAULT_RATE_HZ: f64 = 100.0;

/// Pose and velocity of the hull: η (NED) and ν (body).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct HullState {
    /// η = [x, y, ψ].
    pub pose: PoseNed,
    /// ν = [u, v, r].
    pub velocity: VelocityBody,
}

/// One RK4 step of η̇ = R(ψ)ν, Mν̇ = τ − C(ν)ν − D(ν)ν over `dt_s`; ψ is wrapped afterwards.
#[must_use]
pub fn step(vessel: &VesselParams, state: HullState, tau: ForceBody, dt_s: f64) -> HullState {
    // ψ is integrated unwrapped inside the step (it is continuous), wrapped at the end.
    let f = |eta: Vector3<f64>, nu: Vector3<f64>| {
        let pose = PoseNed {
            x_m: eta[0],
            y_m: eta[1],
            psi_rad: eta[2],
        };
        let v = VelocityBody::from_vector(&nu);
        (vessel.eta_dot(pose, v), vessel.nu_dot(v, tau).to_vector())
    };
    let eta = Vector3::new(state.pose.x_m, state.pose.y_m, state.pose.psi_rad);
    let nu = state.velocity.to_vector();
    let h = dt_s;
    let (k1e, k1n) = f(eta, nu);
    let (k2e, k2n) = f(eta + k1e * (h / 2.0), nu + k1n * (h / 2.0));
    let (k3e, k3n) = f(eta + k2e * (h / 2.0), nu + k2n * (h / 2.0));
    let (k4e, k4n) = f(eta + k3e * h, nu + k3n * h);
    let eta = eta + (k1e + k2e * 2.0 + k3e * 2.0 + k4e) * (h / 6.0);
    let nu = nu + (k1n + k2n * 2.0 + k3n * 2.0 + k4n) * (h / 6.0);
    HullState {
        pose: PoseNed::from_vector(&eta),
        velocity: VelocityBody::from_vector(&nu),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surge_force_reaches_steady_state_and_moves_north() {
        let v = VesselParams::default();
        let mut s = HullState::default();
        for _ in 0..6000 {
            s = step(&v, s, ForceBody::new(1.0, 0.0, 0.0), 0.01);
        }
        // Table 3.1: u = 0.2619 m/s within 0.5 %.
        assert!(
            (s.velocity.u_mps - 0.2619).abs() / 0.2619 < 0.005,
            "{:?}",
            s.velocity
        );
        assert!(s.pose.x_m > 14.0 && s.pose.y_m.abs() < 1e-9, "{:?}", s.pose);
    }

    #[test]
    fn rk4_agrees_with_fine_euler_for_a_turn() {
        let v = VesselParams::default();
        let tau = ForceBody::new(0.8, 0.2, 0.05);
        let mut rk = HullState::default();
        let mut eu = HullState::default();
        for _ in 0..500 {
            rk = step(&v, rk, tau, 0.01);
        }
        for _ in 0..500_000 {
            let nu = eu.velocity;
            let eta = v.eta_dot(eu.pose, nu);
            let nd = v.nu_dot(nu, tau);
            let h = 1e-5;
            eu.pose = PoseNed {
                x_m: eu.pose.x_m + eta[0] * h,
                y_m: eu.pose.y_m + eta[1] * h,
                psi_rad: eu.pose.psi_rad + eta[2] * h,
            };
            eu.velocity = VelocityBody::from_vector(&(nu.to_vector() + nd.to_vector() * h));
        }
        // 5 s of motion: positions agree to 1 mm, heading to 1 mrad.
        assert!(
            rk.pose.distance_m(eu.pose) < 1e-3,
            "{:?} vs {:?}",
            rk.pose,
            eu.pose
        );
        assert!((rk.pose.psi_rad - eu.pose.psi_rad).abs() < 1e-3);
    }
}
