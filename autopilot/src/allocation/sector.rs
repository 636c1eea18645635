//! The stern azimuth's "bow-tie": servo angle within ±S of the body x-axis, thrust of either sign.
//!
//! The set of forces one stern thruster can produce is {f·(cos α, sin α) : |α| ≤ S, |f| ≤ f_max},
//! two opposite cones that meet only at zero thrust: non-convex. Each half (forward, σ = +1, or
//! reverse, σ = −1) is convex, and so is its intersection with the rate limits of one step:
//! servo angle within α_prev ± Δα (a narrower cone), |f| ≤ |f_prev| + Δf (a second-order cone)
//! and the projection on the previous direction ≥ |f_prev| − Δf (a half-plane that implies
//! |f| ≥ |f_prev| − Δf, conservative by at most 1 − cos Δα). A [`Window`] is one such piece.

use super::{Config, Limits, Mode, Previous};
use crate::actuation::ThrusterCommand;
use crate::frames::wrap_pi;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

/// Narrowest angle window handed to the solver [rad]: a zero-width cone has no interior.
const MIN_WIDTH_RAD: f64 = 1e-6;

/// One convex piece of a stern unit's allowed forces for this call (angles in rad, thrust in N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Window {
    /// +1 forward half, −1 reverse half.
    pub sigma: f64,
    /// Lowest servo angle.
    pub lo_rad: f64,
    /// Highest servo angle.
    pub hi_rad: f64,
    /// Smallest thrust magnitude.
    pub mag_lo_n: f64,
    /// Largest thrust magnitude.
    pub mag_hi_n: f64,
    /// Servo angle of the previous command (kept when idle).
    pub alpha_prev_rad: f64,
}

/// A previous stern state in canonical form: servo angle in the sector, |f| ≤ f_max.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SternPrev {
    /// Signed thrust [N].
    pub thrust_n: f64,
    /// Servo angle [rad], |α| ≤ S.
    pub alpha_rad: f64,
}

/// Rewrites (f, α) with α beyond ±90° as (−f, α + π), then clamps into the sector and magnitude.
/// A previous command from the fixed mode (α₃ = −150°) thus becomes α₃ = 30° with reversed thrust.
pub(crate) fn canonical(thrust_n: f64, alpha_rad: f64, limits: &Limits) -> SternPrev {
    let mut a = wrap_pi(alpha_rad);
    let mut f = thrust_n;
    if a.abs() > FRAC_PI_2 {
        a = wrap_pi(a + PI);
        f = -f;
    }
    let s = limits.stern_sector_half_rad;
    SternPrev {
        thrust_n: f.clamp(-limits.thrust_max_n, limits.thrust_max_n),
        alpha_rad: a.clamp(-s, s),
    }
}

/// Per-step reach (Δf [N], Δα [rad]) of a previous command, or `None` for a static allocation.
pub(crate) fn reach(limits: &Limits, previous: Option<&Previous>) -> Option<(f64, f64)> {
    previous.map(|p| {
        (
            limits.thrust_rate_n_per_s * p.dt_s,
            limits.angle_rate_rad_per_s * p.dt_s,
        )
    })
}

/// The window of one physical stern thruster in half `sigma`, scaled by `scale` (1 for a single
/// thruster, 2 for the combined pair's magnitudes). `prev` and `reach` absent: from rest.
pub(crate) fn window(
    sigma: f64,
    prev: Option<SternPrev>,
    reach: Option<(f64, f64)>,
    limits: &Limits,
) -> Option<Window> {
    let s = limits.stern_sector_half_rad;
    let f_max = limits.thrust_max_n;
    let (Some(p), Some((df, da))) = (prev, reach) else {
        return Some(Window {
            sigma,
            lo_rad: -s,
            hi_rad: s,
            mag_lo_n: 0.0,
            mag_hi_n: f_max,
            alpha_prev_rad: prev.map_or(0.0, |p| p.alpha_rad),
        });
    };
    let lo = (p.alpha_rad - da).max(-s);
    let hi = (p.alpha_rad + da).min(s);
    let same_half = p.thrust_n * sigma > 0.0 || p.thrust_n == 0.0;
    let mag = p.thrust_n.abs();
    let (mag_lo, mag_hi) = if same_half {
        ((mag - df).max(0.0), (mag + df).min(f_max))
    } else if mag < df {
        // Crossing zero this step: the rest of the rate budget is left for the new sign.
        (0.0, (df - mag).min(f_max))
    } else {
        return None;
    };
    Some(Window {
        sigma,
        lo_rad: lo,
        hi_rad: hi.max(lo),
        mag_lo_n: mag_lo,
        mag_hi_n: mag_hi.max(mag_lo),
        alpha_prev_rad: p.alpha_rad,
    })
}

/// The window of the combined stern pair (modes 3-4): both servos at one angle, each thruster
/// half the thrust, so angles intersect and magnitudes add.
pub(crate) fn combine(a: Window, b: Window) -> Window {
    let mut lo = a.lo_rad.max(b.lo_rad);
    let mut hi = a.hi_rad.min(b.hi_rad);
    if hi < lo {
        // The servos are too far apart to meet this step: aim between; the per-servo
        // projection keeps each one inside its own rate limit.
        let mid = 0.5 * (lo + hi);
        lo = mid;
        hi = mid;
    }
    Window {
        sigma: a.sigma,
        lo_rad: lo,
        hi_rad: hi,
        mag_lo_n: 2.0 * a.mag_lo_n.max(b.mag_lo_n),
        mag_hi_n: 2.0 * a.mag_hi_n.min(b.mag_hi_n).max(a.mag_lo_n.max(b.mag_lo_n)),
        alpha_prev_rad: 0.5 * (a.alpha_prev_rad + b.alpha_prev_rad),
    }
}

impl Window {
    /// The same window widened where needed so the solver sees a cone with an interior.
    pub(crate) fn for_solver(mut self) -> Self {
        if self.hi_rad - self.lo_rad < MIN_WIDTH_RAD {
            let mid = 0.5 * (self.lo_rad + self.hi_rad);
            self.lo_rad = mid - 0.5 * MIN_WIDTH_RAD;
            self.hi_rad = mid + 0.5 * MIN_WIDTH_RAD;
        }
        self.mag_hi_n = self.mag_hi_n.max(self.mag_lo_n + 1e-9).max(1e-9);
        self
    }

    /// Projects a force (fx, fy) [N] onto this window: signed thrust and servo angle.
    /// Below `zero_n` the thruster is idle and keeps its previous angle.
    pub(crate) fn project(&self, fx: f64, fy: f64, zero_n: f64) -> (f64, f64) {
        let mag = fx.hypot(fy);
        let alpha = if mag < zero_n || !mag.is_finite() {
            self.alpha_prev_rad
        } else {
            (self.sigma * fy).atan2(self.sigma * fx)
        };
        let alpha = alpha.clamp(self.lo_rad, self.hi_rad);
        let mag = if mag.is_finite() { mag } else { 0.0 };
        let mag = if mag < zero_n && self.mag_lo_n == 0.0 {
            0.0
        } else {
            mag.clamp(self.mag_lo_n, self.mag_hi_n)
        };
        (self.sigma * mag, alpha)
    }
}

/// Largest excess of a command over its limits, in the units of each limit.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Violation {
    /// Thrust beyond f_max or the thrust-rate limit [N] (0 when inside).
    pub thrust_n: f64,
    /// Angle outside the sector, off the fixed angle, or beyond the rate limit [rad].
    pub angle_rad: f64,
}

/// Measures how far `cmd` lies outside the limits of `mode` (bench and tests).
/// Stern angles are compared in canonical form (servo angle within ±90°, thrust signed).
#[must_use]
pub fn violation(
    mode: Mode,
    config: &Config,
    cmd: &ThrusterCommand,
    previous: Option<&Previous>,
) -> Violation {
    let limits = &config.limits;
    let mut v = Violation::default();
    let mut thrust = |x: f64| v.thrust_n = v.thrust_n.max(x);
    for f in cmd.thrust_n {
        thrust(if f.is_finite() {
            f.abs() - limits.thrust_max_n
        } else {
            f64::INFINITY
        });
    }
    let reach = reach(limits, previous);
    if let (Some(p), Some((df, _))) = (previous, reach) {
        for i in 0..3 {
            let now = canonical(cmd.thrust_n[i], cmd.angle_body_rad[i], limits).thrust_n;
            let before = canonical(p.command.thrust_n[i], p.command.angle_body_rad[i], limits);
            let d = if i == 0 || mode == Mode::Fixed {
                (cmd.thrust_n[i] - p.command.thrust_n[i]).abs()
            } else {
                (now - before.thrust_n).abs()
            };
            thrust(d - df);
        }
    }
    let mut angle = 0.0f64;
    let fixed_angles: [Option<f64>; 3] = match mode {
        // Tangential: α = χ + 90° (eq. 4.2), with the thesis layout 90°, −30° and −150°.
        Mode::Fixed => config.layout.chi_rad.map(|chi| Some(chi + FRAC_PI_2)),
        _ => [Some(limits.bow_angle_rad), None, None],
    };
    for (i, fixed_angle) in fixed_angles.iter().enumerate() {
        let a = cmd.angle_body_rad[i];
        if !a.is_finite() {
            angle = f64::INFINITY;
            continue;
        }
        match *fixed_angle {
            Some(fixed) => angle = angle.max(wrap_pi(a - fixed).abs()),
            None => {
                let w = wrap_pi(a);
                let servo = if w.abs() > FRAC_PI_2 {
                    wrap_pi(w + PI)
                } else {
                    w
                };
                angle = angle.max(servo.abs() - limits.stern_sector_half_rad);
                if let (Some(p), Some((_, da))) = (previous, reach) {
                    let before =
                        canonical(p.command.thrust_n[i], p.command.angle_body_rad[i], limits);
                    angle = angle.max((servo - before.alpha_rad).abs() - da);
                }
            }
        }
    }
    if matches!(mode, Mode::Mode2 | Mode::Mode4) {
        thrust(cmd.thrust_n[0].abs());
    }
    v.angle_rad = angle.max(0.0);
    v.thrust_n = v.thrust_n.max(0.0);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_flips_reverse_angles_into_the_sector() {
        let l = Limits::default();
        let p = canonical(1.0, (-150f64).to_radians(), &l);
        assert!((p.alpha_rad - 30f64.to_radians()).abs() < 1e-12);
        assert!((p.thrust_n + 1.0).abs() < 1e-12);
        let p = canonical(9.0, 1.0, &l);
        assert!((p.alpha_rad - l.stern_sector_half_rad).abs() < 1e-12);
        assert!((p.thrust_n - l.thrust_max_n).abs() < 1e-12);
    }

    #[test]
    fn other_half_is_reachable_only_through_zero() {
        let l = Limits::default();
        let prev = Some(SternPrev {
            thrust_n: 0.05,
            alpha_rad: 0.1,
        });
        let r = Some((0.08, 0.02));
        let w = window(-1.0, prev, r, &l).unwrap();
        // 0.08 N of budget, 0.05 N spent reaching zero: 0.03 N left (1e-12 N).
        assert!((w.mag_hi_n - 0.03).abs() < 1e-12 && w.mag_lo_n == 0.0);
        assert!((w.lo_rad - 0.08).abs() < 1e-12 && (w.hi_rad - 0.12).abs() < 1e-12);
        let far = Some(SternPrev {
            thrust_n: 0.5,
            alpha_rad: 0.0,
        });
        assert!(window(-1.0, far, r, &l).is_none());
    }

    #[test]
    fn projection_keeps_previous_angle_when_idle() {
        let l = Limits::default();
        let w = window(
            1.0,
            Some(SternPrev {
                thrust_n: 0.0,
                alpha_rad: 0.3,
            }),
            Some((1.0, 1.0)),
            &l,
        )
        .unwrap();
        let (f, a) = w.project(0.0, 0.0, 1e-4);
        assert_eq!(f, 0.0);
        assert!((a - 0.3).abs() < 1e-12);
        // A force pointing outside the sector is clipped onto its edge (45°).
        let (_, a) = w.project(1.0, 5.0, 1e-4);
        assert!((a - l.stern_sector_half_rad).abs() < 1e-12);
    }
}
