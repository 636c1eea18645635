//! PD motion control (thesis eq. 5.4-5.5): τ = R(ψ)ᵀ K_p (η_d − η̂) − K_d ν̂.
//!
//! The position error is taken in the NED frame and rotated into the body frame; the heading
//! error is wrapped to (−π, π] so the boat turns the short way (the thesis does not say; a
//! 350° "error" would spin it round). The output is saturation-aware: τ is scaled by one factor
//! until |X|, |Y| and |N| are within what the thrusters can produce, so a large error does not
//! ask the allocator for a τ far outside its reach and τ keeps its direction — the balance the
//! gains set between turning and translating. (Clamping N on its own would not: with a large
//! heading error the boat would translate at full share while turning at the clamp, and reach
//! a berth's staging pose before its heading; measured on the demo, that cost ~200 s and a
//! worse final heading.) The allocator then reports the τ it really achieved. Pure: no clock,
//! no state.
//!
//! ```
//! use autopilot::control::{Gains, Pd};
//! use autopilot::frames::{PoseNed, VelocityBody};
//! let pd = Pd::new(Gains::default());
//! let tau = pd.tau(PoseNed::new(1.0, 0.0, 0.0), PoseNed::default(), VelocityBody::default());
//! assert!((tau.x_n - 1.5).abs() < 1e-12); // K_p = 1.5 (eq. 5.5) times 1 m ahead
//! ```

use crate::frames::{rotation_body_to_ned, wrap_pi, ForceBody, PoseNed, VelocityBody};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// PD gains (diagonal) and output limits.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    /// K_p diagonal for x, y [N/m] and ψ [N·m/rad] (thesis eq. 5.5: 1.5 I).
    pub kp: [f64; 3],
    /// K_d diagonal for u, v [N·s/m] and r [N·m·s/rad] (thesis eq. 5.5: 4 I).
    pub kd: [f64; 3],
    /// Largest |X| and |Y| asked for [N]; τ is scaled to fit.
    pub max_force_n: f64,
    /// Largest |N| asked for [N·m]; τ is scaled to fit.
    pub max_moment_nm: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Self {
            kp: [1.5; 3],
            kd: [4.0; 3],
            // Two stern thrusters at 1.5 N forward each (config/vessel.toml).
            max_force_n: 3.0,
            // Three thrusters at 1.5 N on r_t = 0.138 m.
            max_moment_nm: 0.6,
        }
    }
}

/// The PD controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pd {
    gains: Gains,
}

impl Pd {
    /// A controller with these gains.
    #[must_use]
    pub fn new(gains: Gains) -> Self {
        Self { gains }
    }

    /// The gains in use.
    #[must_use]
    pub fn gains(&self) -> Gains {
        self.gains
    }

    /// τ for the desired pose `eta_d`, the estimated pose `eta_hat` and velocity `nu_hat`
    /// (eq. 5.4). Non-finite inputs give zero τ (the allocator would reject them anyway).
    #[must_use]
    pub fn tau(&self, eta_d: PoseNed, eta_hat: PoseNed, nu_hat: VelocityBody) -> ForceBody {
        let g = &self.gains;
        let e_ned = Vector3::new(
            eta_d.x_m - eta_hat.x_m,
            eta_d.y_m - eta_hat.y_m,
            wrap_pi(eta_d.psi_rad - eta_hat.psi_rad),
        );
        let e_body = rotation_body_to_ned(eta_hat.psi_rad).transpose() * e_ned;
        let nu = nu_hat.to_vector();
        let t = Vector3::new(
            g.kp[0] * e_body[0] - g.kd[0] * nu[0],
            g.kp[1] * e_body[1] - g.kd[1] * nu[1],
            g.kp[2] * e_body[2] - g.kd[2] * nu[2],
        );
        if !t.iter().all(|x| x.is_finite()) {
            return ForceBody::default();
        }
        saturate(ForceBody::from_vector(&t), g.max_force_n, g.max_moment_nm)
    }
}

/// Scales τ by one factor s ∈ (0, 1] so that |X|, |Y| ≤ `max_force_n` and |N| ≤
/// `max_moment_nm` (direction kept).
#[must_use]
pub fn saturate(tau: ForceBody, max_force_n: f64, max_moment_nm: f64) -> ForceBody {
    let fit = |value: f64, limit: f64| {
        if value > limit && value > 0.0 {
            limit / value
        } else {
            1.0
        }
    };
    let s =
        fit(tau.x_n.abs().max(tau.y_n.abs()), max_force_n).min(fit(tau.n_nm.abs(), max_moment_nm));
    ForceBody::new(tau.x_n * s, tau.y_n * s, tau.n_nm * s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn error_is_rotated_into_the_body_frame() {
        let pd = Pd::new(Gains::default());
        // Boat heading east (ψ = 90°), target 1 m north: the target is to port (−y body).
        let tau = pd.tau(
            PoseNed::new(1.0, 0.0, PI / 2.0),
            PoseNed::new(0.0, 0.0, PI / 2.0),
            VelocityBody::default(),
        );
        // Within 1e-12 N.
        assert!(
            tau.x_n.abs() < 1e-12 && (tau.y_n + 1.5).abs() < 1e-12,
            "{tau:?}"
        );
    }

    #[test]
    fn heading_error_is_wrapped_the_short_way() {
        let pd = Pd::new(Gains::default());
        let tau = pd.tau(
            PoseNed::new(0.0, 0.0, 170f64.to_radians()),
            PoseNed::new(0.0, 0.0, -170f64.to_radians()),
            VelocityBody::default(),
        );
        // From −170° to 170° is −20°, not +340°: N = 1.5 · (−20° in rad) within 1e-9 N·m.
        assert!(
            (tau.n_nm + 1.5 * 20f64.to_radians()).abs() < 1e-9,
            "{tau:?}"
        );
    }

    #[test]
    fn damping_opposes_velocity_and_output_saturates_keeping_direction() {
        let pd = Pd::new(Gains::default());
        let tau = pd.tau(
            PoseNed::default(),
            PoseNed::default(),
            VelocityBody {
                u_mps: 0.1,
                v_mps: -0.05,
                r_radps: 0.02,
            },
        );
        assert!((tau.x_n + 0.4).abs() < 1e-12 && (tau.y_n - 0.2).abs() < 1e-12);
        assert!((tau.n_nm + 0.08).abs() < 1e-12);
        let far = pd.tau(
            PoseNed::new(30.0, 10.0, 3.0),
            PoseNed::default(),
            VelocityBody::default(),
        );
        let g = Gains::default();
        // Unsaturated τ = (45, 15, 4.5): the force limit binds (3 / 45 < 0.6 / 4.5) and one
        // factor scales all three: X at its limit, X : Y : N = 45 : 15 : 4.5 (1e-12).
        assert!((far.x_n - g.max_force_n).abs() < 1e-12);
        assert!((far.y_n / far.x_n - 1.0 / 3.0).abs() < 1e-12);
        assert!((far.n_nm / far.x_n - 0.1).abs() < 1e-12);
        // A large heading error: τ = (1.5, 0, 3) scaled by 0.6 / 3 to (0.3, 0, 0.6), so the
        // boat turns and moves in the proportion the gains ask for (1e-12).
        let turn = pd.tau(
            PoseNed::new(1.0, 0.0, 2.0),
            PoseNed::default(),
            VelocityBody::default(),
        );
        assert!((turn.n_nm - g.max_moment_nm).abs() < 1e-12, "{turn:?}");
        assert!(
            (turn.x_n - 0.3).abs() < 1e-12 && turn.y_n.abs() < 1e-12,
            "{turn:?}"
        );
        let nan = pd.tau(
            PoseNed::new(f64::NAN, 0.0, 0.0),
            PoseNed::default(),
            VelocityBody::default(),
        );
        assert_eq!(nan, ForceBody::default());
    }
}
