//! Reference frames and the quantities that live in them (NED world frame, body frame).
//!
//! World (map) frame: x north, y east, z down. Body frame: x forward (towards thruster 1, the
//! bow), y starboard. Yaw ψ is positive clockwise seen from above and wrapped to (-π, π].
//! The thesis mixes conventions; this crate does not: every pose is a [`PoseNed`], every
//! velocity a [`VelocityBody`], every generalised force a [`ForceBody`].

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Wraps an angle to (-π, π] radians. Non-finite input is returned unchanged.
#[must_use]
pub fn wrap_pi(angle_rad: f64) -> f64 {
    if !angle_rad.is_finite() {
        return angle_rad;
    }
    let mut a = angle_rad.rem_euclid(2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    }
    a
}

/// Pose η = [x, y, ψ] of the body in the NED world frame (metres, metres, radians).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PoseNed {
    /// North position [m].
    pub x_m: f64,
    /// East position [m].
    pub y_m: f64,
    /// Heading ψ [rad], clockwise from north, in (-π, π].
    pub psi_rad: f64,
}

impl PoseNed {
    /// A pose from north, east [m] and heading [rad] (the heading is wrapped).
    #[must_use]
    pub fn new(x_m: f64, y_m: f64, psi_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            psi_rad: wrap_pi(psi_rad),
        }
    }

    /// η as a vector [x, y, ψ].
    #[must_use]
    pub fn to_vector(self) -> Vector3<f64> {
        Vector3::new(self.x_m, self.y_m, self.psi_rad)
    }

    /// From a vector [x, y, ψ]; ψ is wrapped.
    #[must_use]
    pub fn from_vector(v: &Vector3<f64>) -> Self {
        Self::new(v[0], v[1], v[2])
    }

    /// Transforms a point given in this pose's body frame to the NED world frame.
    #[must_use]
    pub fn body_to_ned(self, x_body_m: f64, y_body_m: f64) -> (f64, f64) {
        let (s, c) = self.psi_rad.sin_cos();
        (
            self.x_m + c * x_body_m - s * y_body_m,
            self.y_m + s * x_body_m + c * y_body_m,
        )
    }

    /// Euclidean distance between the positions of two poses [m].
    #[must_use]
    pub fn distance_m(self, other: PoseNed) -> f64 {
        (self.x_m - other.x_m).hypot(self.y_m - other.y_m)
    }
}

/// Velocity ν = [u, v, r] in the body frame (m/s, m/s, rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct VelocityBody {
    /// Surge speed u [m/s].
    pub u_mps: f64,
    /// Sway speed v [m/s].
    pub v_mps: f64,
    /// Yaw rate r [rad/s].
    pub r_radps: f64,
}

impl VelocityBody {
    /// ν as a vector [u, v, r].
    #[must_use]
    pub fn to_vector(self) -> Vector3<f64> {
        Vector3::new(self.u_mps, self.v_mps, self.r_radps)
    }

    /// From a vector [u, v, r].
    #[must_use]
    pub fn from_vector(v: &Vector3<f64>) -> Self {
        Self {
            u_mps: v[0],
            v_mps: v[1],
            r_radps: v[2],
        }
    }
}

/// Generalised force τ = [X, Y, N] in the body frame (N, N, N·m).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ForceBody {
    /// Surge force X [N].
    pub x_n: f64,
    /// Sway force Y [N].
    pub y_n: f64,
    /// Yaw moment N [N·m].
    pub n_nm: f64,
}

impl ForceBody {
    /// A force from X [N], Y [N], N [N·m].
    #[must_use]
    pub fn new(x_n: f64, y_n: f64, n_nm: f64) -> Self {
        Self { x_n, y_n, n_nm }
    }

    /// τ as a vector [X, Y, N].
    #[must_use]
    pub fn to_vector(self) -> Vector3<f64> {
        Vector3::new(self.x_n, self.y_n, self.n_nm)
    }

    /// From a vector [X, Y, N].
    #[must_use]
    pub fn from_vector(v: &Vector3<f64>) -> Self {
        Self::new(v[0], v[1], v[2])
    }

    /// True when every component is finite.
    #[must_use]
    pub fn is_finite(self) -> bool {
        self.x_n.is_finite() && self.y_n.is_finite() && self.n_nm.is_finite()
    }
}

/// R(ψ) of thesis eq. 3.3-3.4: rotates body-frame vectors into the NED frame (η̇ = R(ψ) ν).
#[must_use]
pub fn rotation_body_to_ned(psi_rad: f64) -> Matrix3<f64> {
    let (s, c) = psi_rad.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_pi_maps_into_half_open_interval() {
        for k in -20..=20 {
            let a = f64::from(k) * 0.7;
            let w = wrap_pi(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            // Same angle modulo 2π (tolerance 1e-9 rad).
            assert!(
                ((a - w) / (2.0 * PI))
                    .round()
                    .mul_add(-2.0 * PI, a - w)
                    .abs()
                    < 1e-9
            );
        }
        assert!((wrap_pi(PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(-PI) - PI).abs() < 1e-12);
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
        assert!(wrap_pi(f64::NAN).is_nan());
    }

    #[test]
    fn rotation_is_orthonormal_with_unit_determinant() {
        for k in 0..16 {
            let r = rotation_body_to_ned(f64::from(k) * 0.41 - 3.0);
            let e = r.transpose() * r - Matrix3::identity();
            assert!(e.norm() < 1e-12);
            assert!((r.determinant() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn body_to_ned_turns_bow_east_at_ninety_degrees() {
        let p = PoseNed::new(1.0, 2.0, PI / 2.0);
        let (x, y) = p.body_to_ned(1.0, 0.0);
        assert!((x - 1.0).abs() < 1e-12 && (y - 3.0).abs() < 1e-12);
    }
}
