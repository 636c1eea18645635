//! The fixed configuration of thesis 4.1: every thruster tangential, α = χ + 90° (eq. 4.2),
//! f = T⁻¹τ (eq. 4.3-4.4). Saturation scales f uniformly so τ keeps its direction; with a previous
//! command the step towards the new thrusts is shortened uniformly to respect the thrust rate.

use super::{
    Allocation, Allocator, Capabilities, Config, FallbackReason, Mode, Outcome, Previous,
    RejectReason,
};
use crate::actuation::ThrusterCommand;
use crate::frames::ForceBody;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::FRAC_PI_2;

/// Closed-form allocator of the fixed mode.
pub struct Fixed {
    config: Config,
    angles: [f64; 3],
    t_inv: Option<Matrix3<f64>>,
}

impl Fixed {
    /// Builds the allocator; T is inverted once here (it is constant).
    #[must_use]
    pub fn new(config: Config) -> Self {
        let angles = config.layout.chi_rad.map(|chi| chi + FRAC_PI_2);
        let t_inv = config.layout.t_matrix(&angles).try_inverse();
        Self {
            config,
            angles,
            t_inv,
        }
    }

    fn command(&self, thrust_n: [f64; 3]) -> ThrusterCommand {
        ThrusterCommand {
            thrust_n,
            angle_body_rad: self.angles,
        }
    }
}

impl Allocator for Fixed {
    fn mode(&self) -> Mode {
        Mode::Fixed
    }

    fn capabilities(&self) -> Capabilities {
        Capabilities {
            fully_actuated: true,
            can_sway: true,
            can_yaw_in_place: true,
            has_bow_thruster: true,
        }
    }

    fn allocate(&mut self, tau_desired: ForceBody, previous: Option<&Previous>) -> Allocation {
        let usable = previous.filter(|p| {
            p.dt_s.is_finite() && p.dt_s > 0.0 && p.command.thrust_n.iter().all(|f| f.is_finite())
        });
        let mut outcome = if previous.is_some() && usable.is_none() {
            Outcome::Fallback {
                reason: FallbackReason::PreviousIgnored,
            }
        } else {
            Outcome::Solved
        };
        let (f, out) = match self.t_inv {
            Some(t_inv) if tau_desired.is_finite() => {
                let f = t_inv * tau_desired.to_vector();
                let f_max = self.config.limits.thrust_max_n;
                let peak = f.amax();
                // Uniform scaling keeps τ's direction (saturation, thesis 4.1 has none).
                let f = if peak > f_max { f * (f_max / peak) } else { f };
                (f, outcome)
            }
            Some(_) => {
                outcome = Outcome::Rejected {
                    reason: RejectReason::NonFiniteTau,
                };
                let f = usable.map_or([0.0; 3], |p| p.command.thrust_n);
                (Vector3::from(f), outcome)
            }
            None => (
                Vector3::zeros(),
                Outcome::Fallback {
                    reason: FallbackReason::Setup,
                },
            ),
        };
        let mut f = f;
        if let (Some(p), Outcome::Solved | Outcome::Fallback { .. }) = (usable, out) {
            // The previous command's thrust along the fixed angles (another mode may have
            // left the azimuths elsewhere; the servos are then assumed to have turned).
            let before = Vector3::from(p.command.thrust_n);
            let step = f - before;
            let df = self.config.limits.thrust_rate_n_per_s * p.dt_s;
            let peak = step.amax();
            if peak > df {
                f = before + step * (df / peak);
                let f_max = self.config.limits.thrust_max_n;
                f = f.map(|x| x.clamp(-f_max, f_max));
            }
        }
        let command = self.command([f[0], f[1], f[2]]);
        Allocation {
            tau_achieved: self.config.layout.force_of(&command),
            command,
            outcome: out,
            solver_calls: 0,
            clarabel_calls: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_angles_are_tangential() {
        let a = Fixed::new(Config::default());
        let deg = a.angles.map(f64::to_degrees);
        // Eq. 4.2: 90°, −30°, −150° within 1e-9°.
        assert!((deg[0] - 90.0).abs() < 1e-9);
        assert!((deg[1] + 30.0).abs() < 1e-9);
        assert!((crate::frames::wrap_pi(a.angles[2]).to_degrees() + 150.0).abs() < 1e-9);
    }

    #[test]
    fn small_tau_is_exact_and_large_tau_keeps_direction() {
        let mut a = Fixed::new(Config::default());
        let tau = ForceBody::new(0.3, -0.2, 0.05);
        let out = a.allocate(tau, None);
        assert_eq!(out.outcome, Outcome::Solved);
        // Exact within 1e-12 N.
        assert!((out.tau_achieved.to_vector() - tau.to_vector()).norm() < 1e-12);
        let big = ForceBody::new(30.0, 10.0, 0.0);
        let out = a.allocate(big, None);
        let f_max = a.config.limits.thrust_max_n;
        assert!(out
            .command
            .thrust_n
            .iter()
            .all(|f| f.abs() <= f_max + 1e-12));
        let got = out.tau_achieved.to_vector();
        // Same direction within 1e-9 (cross product of unit vectors).
        assert!(got.normalize().cross(&big.to_vector().normalize()).norm() < 1e-9);
        assert!(got.norm() > 0.5, "saturated, not zero: {got:?}");
    }

    #[test]
    fn nan_repeats_previous_and_rate_limit_holds() {
        let mut a = Fixed::new(Config::default());
        let prev = Previous {
            command: a.command([0.1, 0.2, -0.3]),
            dt_s: 0.02,
        };
        let out = a.allocate(ForceBody::new(f64::NAN, 0.0, 0.0), Some(&prev));
        assert!(matches!(out.outcome, Outcome::Rejected { .. }));
        assert_eq!(out.command.thrust_n, [0.1, 0.2, -0.3]);
        let out = a.allocate(ForceBody::new(3.0, 0.0, 0.0), Some(&prev));
        let df = a.config.limits.thrust_rate_n_per_s * 0.02;
        for i in 0..3 {
            // Rate limit within 1e-12 N per step.
            assert!((out.command.thrust_n[i] - prev.command.thrust_n[i]).abs() <= df + 1e-12);
        }
    }
}
