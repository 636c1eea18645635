//! Thruster geometry and commands: three azimuth thrusters on a circle (thesis ch. 4).
//!
//! Thruster *i* sits at angle χᵢ on a circle of radius r_t around the hull centre, in the body
//! frame. Its azimuth αᵢ is the direction, in the body frame, of the force it produces for
//! *positive* thrust (0 = forward, clockwise positive); thrust may be negative (reverse).
//! A force (fx, fy) at (lx, ly) gives the yaw moment N = lx·fy − ly·fx.

use crate::frames::ForceBody;
use nalgebra::{Matrix3, SMatrix, Vector3};
use serde::{Deserialize, Serialize};

/// Positions of the three thrusters (index 0 = thruster 1 at the bow).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThrusterLayout {
    /// Radius of the circle the thrusters sit on [m] (thesis: 0.138).
    pub radius_m: f64,
    /// Angular positions χᵢ on the circle [rad] (thesis: 0°, −120°, +120°).
    pub chi_rad: [f64; 3],
}

impl Default for ThrusterLayout {
    fn default() -> Self {
        Self {
            radius_m: 0.138,
            chi_rad: [0.0, (-120f64).to_radians(), 120f64.to_radians()],
        }
    }
}

impl ThrusterLayout {
    /// Position (lx, ly) of thruster `i` in the body frame [m].
    #[must_use]
    pub fn position_body_m(&self, i: usize) -> (f64, f64) {
        let chi = self.chi_rad[i % 3];
        (self.radius_m * chi.cos(), self.radius_m * chi.sin())
    }

    /// T(α) of thesis eq. 4.1: τ = T(α) f for thrusts f and azimuths α.
    #[must_use]
    pub fn t_matrix(&self, alpha_rad: &[f64; 3]) -> Matrix3<f64> {
        let mut t = Matrix3::zeros();
        for i in 0..3 {
            let (lx, ly) = self.position_body_m(i);
            let (s, c) = alpha_rad[i].sin_cos();
            t[(0, i)] = c;
            t[(1, i)] = s;
            t[(2, i)] = lx * s - ly * c;
        }
        t
    }

    /// The extended T_e of thesis eq. 4.7-4.11: τ = T_e f_e with
    /// f_e = [f1x, f1y, f2x, f2y, f3x, f3y], the Cartesian force components of each thruster.
    #[must_use]
    pub fn t_extended(&self) -> SMatrix<f64, 3, 6> {
        let mut t = SMatrix::<f64, 3, 6>::zeros();
        for i in 0..3 {
            let (lx, ly) = self.position_body_m(i);
            t[(0, 2 * i)] = 1.0;
            t[(1, 2 * i + 1)] = 1.0;
            t[(2, 2 * i)] = -ly;
            t[(2, 2 * i + 1)] = lx;
        }
        t
    }

    /// τ produced by a command, from T(α) f.
    #[must_use]
    pub fn force_of(&self, cmd: &ThrusterCommand) -> ForceBody {
        let f = Vector3::from_column_slice(&cmd.thrust_n);
        ForceBody::from_vector(&(self.t_matrix(&cmd.angle_body_rad) * f))
    }
}

/// What the thrusters are asked to do: thrust [N] (negative = reverse) and azimuth [rad] each.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ThrusterCommand {
    /// Thrust per thruster [N]; negative is reverse.
    pub thrust_n: [f64; 3],
    /// Azimuth per thruster [rad]: direction of the force for positive thrust, body frame.
    pub angle_body_rad: [f64; 3],
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extended_matrix_matches_azimuth_matrix() {
        let layout = ThrusterLayout::default();
        let alpha = [0.3, -1.1, 2.4];
        let f = [0.7, -0.4, 1.3];
        let tau = layout.t_matrix(&alpha) * Vector3::from_column_slice(&f);
        let mut fe = SMatrix::<f64, 6, 1>::zeros();
        for i in 0..3 {
            fe[2 * i] = f[i] * alpha[i].cos();
            fe[2 * i + 1] = f[i] * alpha[i].sin();
        }
        let tau_e = layout.t_extended() * fe;
        // Same generalised force within 1e-12 N / N·m.
        assert!((tau - tau_e).norm() < 1e-12);
    }

    #[test]
    fn bow_thruster_pushing_starboard_turns_clockwise() {
        let layout = ThrusterLayout::default();
        let cmd = ThrusterCommand {
            thrust_n: [1.0, 0.0, 0.0],
            angle_body_rad: [std::f64::consts::FRAC_PI_2, 0.0, 0.0],
        };
        let tau = layout.force_of(&cmd);
        assert!((tau.y_n - 1.0).abs() < 1e-12);
        assert!((tau.n_nm - 0.138).abs() < 1e-12);
    }
}
