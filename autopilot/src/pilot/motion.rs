//! The pilot's motion laws, kept minimal: a pose/velocity estimate from the pose measurements,
//! the setpoint on the path, LOS heading (thesis eq. 5.2) and the PD law (eq. 5.4-5.5).
//!
//! These stand in for `crate::observer`, `crate::guidance` and `crate::control` (issue 4) until
//! those land; the pilot calls only the functions below, so swapping them is local.

use crate::frames::{rotation_body_to_ned, wrap_pi, ForceBody, PoseNed, VelocityBody};
use crate::plan::PointNed;
use crate::time::Instant;
use nalgebra::Vector3;

/// PD gains of eq. 5.5 (K_p = 1.5 I, K_d = 4 I).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    /// Proportional gains on [x, y, ψ] error.
    pub kp: [f64; 3],
    /// Derivative gains on [u, v, r].
    pub kd: [f64; 3],
}

impl Default for Gains {
    fn default() -> Self {
        Self {
            kp: [1.5, 1.5, 1.5],
            kd: [4.0, 4.0, 4.0],
        }
    }
}

/// τ = R(ψ)ᵀ K_p (η_d − η̂) − K_d ν̂ (eq. 5.4), heading error wrapped.
#[must_use]
pub fn pd(setpoint: PoseNed, pose: PoseNed, velocity: VelocityBody, gains: &Gains) -> ForceBody {
    let e = Vector3::new(
        setpoint.x_m - pose.x_m,
        setpoint.y_m - pose.y_m,
        wrap_pi(setpoint.psi_rad - pose.psi_rad),
    );
    let kp_e = Vector3::new(gains.kp[0] * e[0], gains.kp[1] * e[1], gains.kp[2] * e[2]);
    let body = rotation_body_to_ned(pose.psi_rad).transpose() * kp_e;
    let nu = velocity.to_vector();
    ForceBody::new(
        body[0] - gains.kd[0] * nu[0],
        body[1] - gains.kd[1] * nu[1],
        body[2] - gains.kd[2] * nu[2],
    )
}

/// LOS heading toward a target point (eq. 5.2): χ_d = atan2(y_t − y, x_t − x).
#[must_use]
pub fn los_heading(from: PoseNed, target: PointNed) -> f64 {
    (target.y_m - from.y_m).atan2(target.x_m - from.x_m)
}

/// The point on `path` `lookahead_m` beyond the point closest to `pose` (Ueland's
/// Path2SetPoint); the last point when the path ends sooner. `None` for an empty path.
#[must_use]
pub fn lookahead(path: &[PointNed], pose: PoseNed, lookahead_m: f64) -> Option<PointNed> {
    let here = PointNed::new(pose.x_m, pose.y_m);
    let (closest, _) = path
        .iter()
        .enumerate()
        .map(|(i, p)| (i, p.distance_m(here)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    let mut left = lookahead_m.max(0.0);
    for w in path[closest..].windows(2) {
        let seg = w[0].distance_m(w[1]);
        if seg >= left && seg > 0.0 {
            let t = left / seg;
            return Some(PointNed::new(
                w[0].x_m + t * (w[1].x_m - w[0].x_m),
                w[0].y_m + t * (w[1].y_m - w[0].y_m),
            ));
        }
        left -= seg;
    }
    path.last().copied()
}

/// η̂ and ν̂ from pose measurements: an α-β filter per NED axis and heading, velocities
/// rotated into the body frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Estimator {
    pose: Option<PoseNed>,
    /// NED rates [ẋ, ẏ, ψ̇].
    rate: [f64; 3],
    stamp: Option<Instant>,
}

/// Position gain of the α-β filter (per measurement).
const ALPHA: f64 = 0.5;
/// Rate gain of the α-β filter (per measurement).
const BETA: f64 = 0.1;

impl Estimator {
    /// Folds in a measurement taken at `stamp`.
    pub fn update(&mut self, stamp: Instant, measured: PoseNed) {
        let (Some(p), Some(t0)) = (self.pose, self.stamp) else {
            self.pose = Some(measured);
            self.stamp = Some(stamp);
            return;
        };
        let dt = stamp.saturating_since(t0).as_secs_f64();
        if dt <= 0.0 {
            return;
        }
        let pred = [
            p.x_m + self.rate[0] * dt,
            p.y_m + self.rate[1] * dt,
            p.psi_rad + self.rate[2] * dt,
        ];
        let r = [
            measured.x_m - pred[0],
            measured.y_m - pred[1],
            wrap_pi(measured.psi_rad - pred[2]),
        ];
        for (rate, res) in self.rate.iter_mut().zip(r) {
            *rate += BETA / dt * res;
        }
        self.pose = Some(PoseNed::new(
            pred[0] + ALPHA * r[0],
            pred[1] + ALPHA * r[1],
            pred[2] + ALPHA * r[2],
        ));
        self.stamp = Some(stamp);
    }

    /// η̂ predicted to `now`, if any measurement came.
    #[must_use]
    pub fn pose(&self, now: Instant) -> Option<PoseNed> {
        let (p, t0) = (self.pose?, self.stamp?);
        let dt = now.saturating_since(t0).as_secs_f64().min(0.5);
        Some(PoseNed::new(
            p.x_m + self.rate[0] * dt,
            p.y_m + self.rate[1] * dt,
            p.psi_rad + self.rate[2] * dt,
        ))
    }

    /// ν̂ in the body frame.
    #[must_use]
    pub fn velocity(&self) -> VelocityBody {
        let psi = self.pose.map_or(0.0, |p| p.psi_rad);
        let v = rotation_body_to_ned(psi).transpose()
            * Vector3::new(self.rate[0], self.rate[1], self.rate[2]);
        VelocityBody::from_vector(&v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pd_pushes_toward_the_setpoint_in_the_body_frame() {
        // Boat facing east (ψ = 90°), setpoint 1 m north: the force is to port (−y body).
        let t = pd(
            PoseNed::new(1.0, 0.0, std::f64::consts::FRAC_PI_2),
            PoseNed::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
            VelocityBody::default(),
            &Gains::default(),
        );
        // 1.5 N to port within 1e-12 N.
        assert!((t.y_n + 1.5).abs() < 1e-12 && t.x_n.abs() < 1e-12);
    }

    #[test]
    fn lookahead_walks_along_the_path() {
        let path: Vec<PointNed> = (0..=10).map(|k| PointNed::new(f64::from(k), 0.0)).collect();
        let p = lookahead(&path, PoseNed::new(2.1, 0.5, 0.0), 1.5).unwrap();
        // Closest point is (2, 0); 1.5 m beyond is (3.5, 0), within 1e-12 m.
        assert!((p.x_m - 3.5).abs() < 1e-12 && p.y_m.abs() < 1e-12);
        assert_eq!(
            lookahead(&path, PoseNed::new(9.9, 0.0, 0.0), 5.0),
            Some(PointNed::new(10.0, 0.0))
        );
    }

    #[test]
    fn estimator_converges_to_a_constant_velocity() {
        let mut e = Estimator::default();
        for k in 0..200 {
            let t = f64::from(k) * 0.05;
            e.update(Instant::from_secs_f64(t), PoseNed::new(0.2 * t, 0.0, 0.0));
        }
        // Surge 0.2 m/s within 1 mm/s after 10 s of exact measurements.
        assert!(
            (e.velocity().u_mps - 0.2).abs() < 1e-3,
            "{:?}",
            e.velocity()
        );
    }
}
