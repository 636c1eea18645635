//! A heading-aware pose manoeuvre for modes that can neither sway nor turn on the spot
//! (modes 3 and 4: [`crate::allocation::Capabilities`] `can_sway == false` and
//! `can_yaw_in_place == false`).
//!
//! PD on the pose (eq. 5.4) asks such a boat for sway it cannot produce; in mode 4 (one combined
//! stern azimuth, ±45°) every yaw moment also needs surge, |N| ≤ |l_x23| |X| with
//! l_x23 = −0.069 m, and the boat turns on a circle of about 7 m at best (measured in the
//! simulator: r ≈ 0.043 rad/s at u ≈ 0.24 m/s, with a sway drift of ≈ 0.18 m/s). So the pose is
//! reached the way a ship reaches it: along a planned path of curvature it can follow —
//! a Dubins path ([`crate::plan::dubins`]) to a staging pose `final_leg_m` behind the goal on its
//! heading, then the straight final leg — with LOS heading control on the path (the path
//! tangent at the nearest point minus atan(e/Δ), e the signed cross-track error, Δ the
//! look-ahead) and surge-only speed control (the speed ramps down with the distance left along
//! the path and reverses past the goal), with a feed-forward of the turn rate the path's
//! curvature asks for. τ is [X, 0, N]: no sway is ever asked for. Pure: the caller passes pose,
//! velocity and the time step in; no clock.
//!
//! A stop outside the tolerance (the boat arrives with a lateral offset the wide turns could not
//! take out) backs up `backup_m` along the final leg, heading kept, and comes in again, up to
//! `max_retries` times.
//!
//! Measured in the lock-step simulator (mode 4, the 2 m / 90° task, sim/tests/closed_loop.rs):
//! within 7.7 cm and 0.4° from 369 s, a loop of 24 m about the start, no sway asked for. Mode 3
//! gets there too but later and less precisely than with plain PD, so only a mode that can
//! neither sway nor turn on the spot *and* has no bow thruster needs it. Not yet called by the
//! pilot: transit and docking still give every mode the PD setpoint.

use crate::frames::{wrap_pi, ForceBody, PoseNed, VelocityBody};
use crate::plan::dubins::{Dubins, Segment};
use crate::vessel::VesselParams;

/// Parameters of the manoeuvre (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManoeuvreParams {
    /// Turning radius the path is planned with [m] (at least what the mode can follow).
    pub turn_radius_m: f64,
    /// Straight final leg along the goal heading [m].
    pub final_leg_m: f64,
    /// LOS look-ahead Δ [m].
    pub lookahead_m: f64,
    /// Cruise speed along the path [m/s].
    pub cruise_mps: f64,
    /// The speed ramps down linearly over this distance before the goal [m].
    pub slow_m: f64,
    /// Lowest speed asked for while more than `stop_m` is left [m/s] (mode 4 steers only
    /// while it moves).
    pub min_mps: f64,
    /// Within this distance left along the path the speed ramps to zero [m].
    pub stop_m: f64,
    /// Surge speed-error gain [N·s/m].
    pub surge_gain_nspm: f64,
    /// Heading gains: K_p [N·m/rad], K_d [N·m·s/rad].
    pub heading_kp: f64,
    /// See `heading_kp`.
    pub heading_kd: f64,
    /// Largest |X| asked for [N].
    pub max_surge_n: f64,
    /// Largest |N| asked for [N·m].
    pub max_yaw_nm: f64,
    /// Integral LOS gain σ (Caharija et al. 2014; 0 = plain LOS): the integral of the
    /// cross-track error takes up the sideslip of a turning boat.
    pub ilos_sigma: f64,
    /// Slowest speed asked for while more than half of `arrive_m` is left [m/s]: enough thrust
    /// to leave the motors' dead zone.
    pub creep_mps: f64,
    /// Arrived: stopped within this distance of the goal [m]…
    pub arrive_m: f64,
    /// …and this heading error [rad]; otherwise the boat backs up the final leg and comes in
    /// again.
    pub arrive_rad: f64,
    /// How far a retry backs up along the final leg [m].
    pub backup_m: f64,
    /// Retries before the manoeuvre ends where it is.
    pub max_retries: u32,
    /// Cross-track error beyond which the path is planned again from where the boat is [m].
    pub replan_m: f64,
}

impl Default for ManoeuvreParams {
    fn default() -> Self {
        Self {
            turn_radius_m: 8.5,
            final_leg_m: 10.0,
            lookahead_m: 6.0,
            cruise_mps: 0.25,
            slow_m: 2.0,
            min_mps: 0.06,
            stop_m: 0.3,
            surge_gain_nspm: 6.0,
            heading_kp: 1.0,
            heading_kd: 2.0,
            max_surge_n: 1.8,
            max_yaw_nm: 0.3,
            replan_m: 5.0,
            ilos_sigma: 0.0,
            creep_mps: 0.03,
            arrive_m: 0.08,
            arrive_rad: 2f64.to_radians(),
            backup_m: 8.0,
            max_retries: 4,
        }
    }
}

/// Why a manoeuvre could not be planned.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ManoeuvreError {
    /// A pose was not finite.
    #[error("non-finite pose")]
    NonFinitePose,
    /// A parameter is out of range.
    #[error("invalid manoeuvre parameter {name}: {value}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
}

/// Where the manoeuvre is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ManoeuvrePhase {
    /// On the Dubins part of the path.
    Path,
    /// On the straight final leg along the goal heading.
    FinalLeg,
    /// Backing up the final leg after stopping outside the tolerance, to come in again.
    BackingUp,
    /// Stopped within the tolerance (or out of retries): τ = 0 from now on.
    Arrived,
}

/// One cycle's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManoeuvreOutput {
    /// τ to allocate: [X, 0, N] (body frame).
    pub tau: ForceBody,
    /// Desired heading [rad, NED].
    pub heading_rad: f64,
    /// Desired surge speed [m/s].
    pub speed_mps: f64,
    /// Distance left along the path [m] (negative past the goal).
    pub remaining_m: f64,
    /// Where on the path.
    pub phase: ManoeuvrePhase,
}

/// The manoeuvre's state: the planned path and the progress along it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseManoeuvre {
    params: ManoeuvreParams,
    goal: PoseNed,
    dubins: Dubins,
    /// Arc length of the nearest point found last cycle [m].
    s_m: f64,
    /// Integral LOS state y_int [m].
    y_int_m: f64,
    /// Arc length the boat is sent to [m]: the goal, or a point back on the final leg.
    target_s_m: f64,
    /// Retries so far.
    retries: u32,
    /// Stopped at the goal.
    arrived: bool,
    /// Linear and quadratic surge damping of the vessel (−X_u, −X_u|u|), for the feed-forward.
    damping: (f64, f64),
    /// Linear and quadratic yaw damping (−N_r, −N_r|r|), for the turn-rate feed-forward.
    yaw_damping: (f64, f64),
}

impl PoseManoeuvre {
    /// Plans the path from `start` to `goal`.
    ///
    /// # Errors
    /// [`ManoeuvreError`] for a non-finite pose or an out-of-range parameter.
    pub fn plan(
        start: PoseNed,
        goal: PoseNed,
        params: ManoeuvreParams,
        vessel: &VesselParams,
    ) -> Result<Self, ManoeuvreError> {
        let checks = [
            ("turn_radius_m", params.turn_radius_m),
            ("lookahead_m", params.lookahead_m),
            ("cruise_mps", params.cruise_mps),
            ("slow_m", params.slow_m),
            ("stop_m", params.stop_m),
            ("max_surge_n", params.max_surge_n),
            ("max_yaw_nm", params.max_yaw_nm),
            ("replan_m", params.replan_m),
            ("arrive_m", params.arrive_m),
            ("arrive_rad", params.arrive_rad),
            ("backup_m", params.backup_m),
            ("creep_mps", params.creep_mps),
        ];
        for (name, value) in checks {
            if !(value.is_finite() && value > 0.0) {
                return Err(ManoeuvreError::InvalidParameter { name, value });
            }
        }
        for (name, value) in [
            ("final_leg_m", params.final_leg_m),
            ("min_mps", params.min_mps),
            ("surge_gain_nspm", params.surge_gain_nspm),
            ("heading_kp", params.heading_kp),
            ("heading_kd", params.heading_kd),
            ("ilos_sigma", params.ilos_sigma),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ManoeuvreError::InvalidParameter { name, value });
            }
        }
        let dubins = plan_dubins(start, goal, &params)?;
        Ok(Self {
            params,
            goal,
            dubins,
            s_m: 0.0,
            y_int_m: 0.0,
            target_s_m: dubins.length_m() + params.final_leg_m,
            retries: 0,
            arrived: false,
            damping: (-vessel.x_u_kgps, -vessel.x_uu_kgpm),
            yaw_damping: (-vessel.n_r_kgm2ps, -vessel.n_rr_kgm2),
        })
    }

    /// Retries (back up and come in again) so far.
    #[must_use]
    pub fn retries(&self) -> u32 {
        self.retries
    }

    /// The goal pose.
    #[must_use]
    pub fn goal(&self) -> PoseNed {
        self.goal
    }

    /// Total length of the planned path [m] (Dubins part plus final leg).
    #[must_use]
    pub fn length_m(&self) -> f64 {
        self.dubins.length_m() + self.params.final_leg_m
    }

    /// The pose `s_m` along the planned path (clamped to its ends; the final leg continues
    /// straight past the goal).
    #[must_use]
    pub fn sample(&self, s_m: f64) -> PoseNed {
        let ld = self.dubins.length_m();
        if s_m <= ld {
            return self.dubins.sample(s_m);
        }
        let t = s_m - ld - self.params.final_leg_m;
        let (c, s) = (self.goal.psi_rad.cos(), self.goal.psi_rad.sin());
        PoseNed::new(
            self.goal.x_m + t * c,
            self.goal.y_m + t * s,
            self.goal.psi_rad,
        )
    }

    /// Path curvature at `s_m` [1/m], positive turning to starboard (ψ increasing).
    #[must_use]
    pub fn curvature_per_m(&self, s_m: f64) -> f64 {
        let mut left = s_m.max(0.0);
        for &(seg, len) in &self.dubins.segments {
            if left < len {
                return match seg {
                    Segment::Plus => 1.0 / self.dubins.radius_m,
                    Segment::Minus => -1.0 / self.dubins.radius_m,
                    Segment::Straight => 0.0,
                };
            }
            left -= len;
        }
        0.0
    }

    /// One cycle: τ for the boat at `pose` moving with `velocity`, `dt_s` after the last cycle
    /// (for the integral). Non-finite input gives zero τ and leaves the state unchanged.
    pub fn step(&mut self, pose: PoseNed, velocity: VelocityBody, dt_s: f64) -> ManoeuvreOutput {
        let p = self.params;
        let finite = dt_s.is_finite()
            && dt_s >= 0.0
            && pose.x_m.is_finite()
            && pose.y_m.is_finite()
            && pose.psi_rad.is_finite()
            && velocity.u_mps.is_finite()
            && velocity.v_mps.is_finite()
            && velocity.r_radps.is_finite();
        if !finite {
            return ManoeuvreOutput {
                tau: ForceBody::default(),
                heading_rad: self.goal.psi_rad,
                speed_mps: 0.0,
                remaining_m: self.length_m() - self.s_m,
                phase: self.phase(),
            };
        }
        if self.arrived {
            return ManoeuvreOutput {
                tau: ForceBody::default(),
                heading_rad: self.goal.psi_rad,
                speed_mps: 0.0,
                remaining_m: self.length_m() - self.s_m,
                phase: ManoeuvrePhase::Arrived,
            };
        }
        let (s, e) = self.nearest(pose);
        let backing = self.target_s_m < self.length_m();
        if e.abs() > p.replan_m && !backing {
            // Far off the path (a disturbance): plan again from here.
            if let Ok(d) = plan_dubins(pose, self.goal, &p) {
                self.dubins = d;
                self.s_m = 0.0;
                self.y_int_m = 0.0;
                self.target_s_m = self.length_m();
                return self.step(pose, velocity, dt_s);
            }
        }
        self.s_m = s;
        if backing && s <= self.target_s_m {
            // Backed up far enough: come in again.
            self.target_s_m = self.length_m();
        }
        let remaining = self.target_s_m - s;
        // Stopped: the surge speed below the creep speed (the thrust dead zone can hold the
        // boat a few centimetres short; the creep speed pushes it through).
        let stopped = velocity.u_mps.hypot(velocity.v_mps) < 0.5 * p.creep_mps
            && velocity.r_radps.abs() < 0.01;
        if !backing && remaining.abs() < p.arrive_m && stopped {
            let close = pose.distance_m(self.goal) <= p.arrive_m
                && wrap_pi(pose.psi_rad - self.goal.psi_rad).abs() <= p.arrive_rad;
            if close || self.retries >= p.max_retries {
                self.arrived = true;
                return self.step(pose, velocity, dt_s);
            }
            self.retries += 1;
            self.target_s_m = (self.length_m() - p.backup_m).max(self.dubins.length_m());
            return self.step(pose, velocity, dt_s);
        }
        let backing = self.target_s_m < self.length_m();
        let tangent = self.sample(s).psi_rad;
        // Integral LOS on the path tangent (Caharija et al. 2014, as in
        // [`crate::guidance::IntegralLos`]): χ_d = tangent − atan((e + σ y_int)/Δ), mirrored
        // when backing up (the course is then the heading + π). The boat drifts outward in a
        // turn (mode 4: sideslip ≈ 38° at full turn); compensating the measured sideslip
        // (heading = course − β) was tried and diverged, as β grows with the turn it corrects;
        // the integral (σ > 0) diverged as well in the 2 m / 90° test, so it is off by default.
        let d = p.lookahead_m;
        let ei = e + p.ilos_sigma * self.y_int_m;
        let heading = if backing {
            wrap_pi(tangent + (ei / d).atan())
        } else {
            wrap_pi(tangent - (ei / d).atan())
        };
        self.y_int_m = (self.y_int_m + dt_s * d * e / (ei * ei + d * d)).clamp(-1e3, 1e3);
        let speed = desired_speed(remaining, &p);
        let (du, duu) = self.damping;
        let feed = (du + duu * speed.abs()) * speed;
        let x = (feed + p.surge_gain_nspm * (speed - velocity.u_mps))
            .clamp(-p.max_surge_n, p.max_surge_n);
        // Turn-rate feed-forward: the rate the path's curvature asks for at the desired speed,
        // and the yaw moment that holds it against damping.
        let r_ff = self.curvature_per_m(s) * speed;
        let (dr, drr) = self.yaw_damping;
        let n_ff = (dr + drr * r_ff.abs()) * r_ff;
        let n = (n_ff
            + p.heading_kp * wrap_pi(heading - pose.psi_rad)
            + p.heading_kd * (r_ff - velocity.r_radps))
            .clamp(-p.max_yaw_nm, p.max_yaw_nm);
        ManoeuvreOutput {
            tau: ForceBody::new(x, 0.0, n),
            heading_rad: heading,
            speed_mps: speed,
            remaining_m: remaining,
            phase: self.phase(),
        }
    }

    fn phase(&self) -> ManoeuvrePhase {
        if self.arrived {
            ManoeuvrePhase::Arrived
        } else if self.target_s_m < self.length_m() {
            ManoeuvrePhase::BackingUp
        } else if self.s_m < self.dubins.length_m() {
            ManoeuvrePhase::Path
        } else {
            ManoeuvrePhase::FinalLeg
        }
    }

    /// The nearest point's arc length, searched forward of the last one (at most 1 m back, 3 m
    /// ahead, so a loop that passes near itself is not cut short), and the signed cross-track
    /// error there [m], positive to starboard of the path.
    fn nearest(&self, pose: PoseNed) -> (f64, f64) {
        const STEP_M: f64 = 0.02;
        let lo = (self.s_m - 1.0).max(0.0);
        let hi = self.s_m + 3.0;
        let mut best = (self.s_m, f64::INFINITY);
        let mut s = lo;
        while s <= hi {
            let q = self.sample(s);
            let d2 = (q.x_m - pose.x_m).powi(2) + (q.y_m - pose.y_m).powi(2);
            if d2 < best.1 {
                best = (s, d2);
            }
            s += STEP_M;
        }
        // On the final leg the line continues past the goal: project onto it exactly.
        let q = self.sample(best.0);
        let (c, sn) = (q.psi_rad.cos(), q.psi_rad.sin());
        let (dx, dy) = (pose.x_m - q.x_m, pose.y_m - q.y_m);
        let along = dx * c + dy * sn;
        let s_best = if best.0 >= self.dubins.length_m() {
            (best.0 + along).max(self.dubins.length_m())
        } else {
            best.0
        };
        let q = self.sample(s_best);
        let (dx, dy) = (pose.x_m - q.x_m, pose.y_m - q.y_m);
        let e = -dx * q.psi_rad.sin() + dy * q.psi_rad.cos();
        (s_best, e)
    }
}

/// Dubins path from `start` to the staging pose `final_leg_m` behind `goal` along its heading.
fn plan_dubins(
    start: PoseNed,
    goal: PoseNed,
    p: &ManoeuvreParams,
) -> Result<Dubins, ManoeuvreError> {
    let finite = |q: PoseNed| q.x_m.is_finite() && q.y_m.is_finite() && q.psi_rad.is_finite();
    if !(finite(start) && finite(goal)) {
        return Err(ManoeuvreError::NonFinitePose);
    }
    let staging = PoseNed::new(
        goal.x_m - p.final_leg_m * goal.psi_rad.cos(),
        goal.y_m - p.final_leg_m * goal.psi_rad.sin(),
        goal.psi_rad,
    );
    Dubins::shortest(start, staging, p.turn_radius_m).ok_or(ManoeuvreError::NonFinitePose)
}

/// Desired surge speed for `remaining_m` left along the path (negative: the target is behind):
/// cruise, ramping down over `slow_m` to at least `min_mps` until `stop_m` is left, then
/// linearly down to `creep_mps`, and zero within half of `arrive_m`; the same profile astern.
fn desired_speed(remaining_m: f64, p: &ManoeuvreParams) -> f64 {
    let d = remaining_m.abs();
    let v = if d <= 0.5 * p.arrive_m {
        0.0
    } else if d <= p.stop_m {
        (p.min_mps.max(p.cruise_mps * p.stop_m / p.slow_m) * d / p.stop_m).max(p.creep_mps)
    } else {
        (p.cruise_mps * d / p.slow_m).clamp(p.min_mps.min(p.cruise_mps), p.cruise_mps)
    };
    v.copysign(remaining_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn manoeuvre() -> PoseManoeuvre {
        PoseManoeuvre::plan(
            PoseNed::new(0.0, 0.0, 0.0),
            PoseNed::new(2f64.sqrt(), 2f64.sqrt(), FRAC_PI_2),
            ManoeuvreParams::default(),
            &VesselParams::default(),
        )
        .unwrap()
    }

    #[test]
    fn path_starts_at_the_boat_and_ends_on_the_goal_heading() {
        let m = manoeuvre();
        let a = m.sample(0.0);
        assert!(a.distance_m(PoseNed::default()) < 1e-9);
        let g = m.sample(m.length_m());
        // Within 1e-5 m and 1e-6 rad of the goal (the Dubins closed form's check).
        assert!(g.distance_m(m.goal()) < 1e-5, "{g:?}");
        assert!(wrap_pi(g.psi_rad - FRAC_PI_2).abs() < 1e-6);
        // The final leg is straight along the goal heading (90°, east): 1 m before the goal
        // it is 1 m west of it, within 1e-9 m.
        let b = m.sample(m.length_m() - 1.0);
        assert!((b.y_m - (m.goal().y_m - 1.0)).abs() < 1e-9 && (b.x_m - m.goal().x_m).abs() < 1e-9);
        // Longer than a quarter circle at the planning radius: the boat cannot turn tighter.
        assert!(m.length_m() > 8.5 * FRAC_PI_2);
    }

    #[test]
    fn never_asks_for_sway_and_respects_its_limits() {
        let mut m = manoeuvre();
        let p = ManoeuvreParams::default();
        for k in 0..200 {
            let t = f64::from(k) * 0.1;
            let pose = PoseNed::new(t.sin(), 0.3 * t, 0.2 * t);
            let vel = VelocityBody {
                u_mps: 0.3 * t.cos(),
                v_mps: 0.1,
                r_radps: 0.05 * t.sin(),
            };
            let out = m.step(pose, vel, 0.02);
            assert_eq!(out.tau.y_n, 0.0);
            assert!(out.tau.x_n.abs() <= p.max_surge_n + 1e-12);
            assert!(out.tau.n_nm.abs() <= p.max_yaw_nm + 1e-12);
            assert!(out.tau.is_finite());
        }
        let nan = m.step(
            PoseNed::new(f64::NAN, 0.0, 0.0),
            VelocityBody::default(),
            0.02,
        );
        assert_eq!(nan.tau, ForceBody::default());
    }

    #[test]
    fn steers_back_toward_the_path_and_slows_to_a_stop_at_the_goal() {
        let mut m = manoeuvre();
        // On the start pose, 0.5 m to starboard of the path (start heading north: +y is
        // starboard): the desired heading turns to port, by atan(0.5 / Δ) within 1e-2 rad.
        let out = m.step(PoseNed::new(0.0, 0.5, 0.0), VelocityBody::default(), 0.02);
        assert!(
            (out.heading_rad + (0.5f64 / ManoeuvreParams::default().lookahead_m).atan()).abs()
                < 1e-2,
            "{out:?}"
        );
        assert!(out.tau.x_n > 0.0 && out.phase == ManoeuvrePhase::Path);
        // Speed profile: cruise far away, zero at the goal, reverse past it (m/s, 1e-12).
        let p = ManoeuvreParams::default();
        assert!((desired_speed(10.0, &p) - p.cruise_mps).abs() < 1e-12);
        assert!(desired_speed(0.0, &p).abs() < 1e-12);
        assert!((desired_speed(0.05, &p) - p.creep_mps).abs() < 1e-12);
        assert!(desired_speed(-0.2, &p) < 0.0);
        assert!(desired_speed(0.5, &p) >= p.min_mps - 1e-12);
    }

    #[test]
    fn bad_parameters_are_typed_errors() {
        let p = ManoeuvreParams {
            turn_radius_m: 0.0,
            ..ManoeuvreParams::default()
        };
        let e = PoseManoeuvre::plan(
            PoseNed::default(),
            PoseNed::new(1.0, 1.0, 0.0),
            p,
            &VesselParams::default(),
        );
        assert!(matches!(
            e,
            Err(ManoeuvreError::InvalidParameter {
                name: "turn_radius_m",
                ..
            })
        ));
        let e = PoseManoeuvre::plan(
            PoseNed::new(f64::NAN, 0.0, 0.0),
            PoseNed::new(1.0, 1.0, 0.0),
            ManoeuvreParams::default(),
            &VesselParams::default(),
        );
        assert_eq!(e, Err(ManoeuvreError::NonFinitePose));
    }
}
