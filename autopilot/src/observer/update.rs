//! The measurement update for a pose z = [x, y, ψ] + noise (H = [I₃ 0]): heading innovation
//! wrapped, Mahalanobis gate, Kalman gain, Joseph-form covariance.

use super::model::{Cov, State, N, PSI};
use super::ObserverError;
use crate::frames::{wrap_pi, PoseNed};
use nalgebra::{Matrix3, SMatrix, Vector3};

/// Innovation y = z − Hx with the heading part wrapped into (−π, π], and its squared
/// Mahalanobis distance yᵀS⁻¹y with S = HPHᵀ + R.
///
/// # Errors
/// [`ObserverError::Numerical`] when S is not positive definite.
pub(super) fn innovation(
    x: &State,
    p: &Cov,
    r: &Matrix3<f64>,
    z: PoseNed,
) -> Result<(Vector3<f64>, Matrix3<f64>, f64), ObserverError> {
    let y = Vector3::new(z.x_m - x[0], z.y_m - x[1], wrap_pi(z.psi_rad - x[PSI]));
    let s = p.fixed_view::<3, 3>(0, 0).into_owned() + r;
    let chol = s.cholesky().ok_or(ObserverError::Numerical)?;
    let d2 = y.dot(&chol.solve(&y));
    if !d2.is_finite() {
        return Err(ObserverError::Numerical);
    }
    Ok((y, s, d2))
}

/// The corrected state and covariance for innovation `y` with covariance `s`.
///
/// # Errors
/// [`ObserverError::Numerical`] when S cannot be inverted.
pub(super) fn correct(
    x: &State,
    p: &Cov,
    r: &Matrix3<f64>,
    y: &Vector3<f64>,
    s: &Matrix3<f64>,
) -> Result<(State, Cov), ObserverError> {
    let s_inv = s.try_inverse().ok_or(ObserverError::Numerical)?;
    // P Hᵀ is the first three columns of P.
    let pht: SMatrix<f64, N, 3> = p.fixed_view::<N, 3>(0, 0).into_owned();
    let k = pht * s_inv;
    let mut x = x + k * y;
    x[PSI] = wrap_pi(x[PSI]);
    let mut i_kh = Cov::identity();
    {
        let mut block = i_kh.fixed_view_mut::<N, 3>(0, 0);
        block -= k;
    }
    let p = i_kh * p * i_kh.transpose() + k * r * k.transpose();
    let p = (p + p.transpose()) * 0.5;
    if x.iter().chain(p.iter()).all(|v| v.is_finite()) {
        Ok((x, p))
    } else {
        Err(ObserverError::Numerical)
    }
}
