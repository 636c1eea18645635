//! The observer: an extended Kalman filter on the 3-DOF vessel model that estimates the pose η̂
//! (NED), the velocity ν̂ (body) and a slowly varying bias b (NED force: current, wind, thrust
//! errors) from pose measurements (SLAM or external positioning) and the thrust the thrusters
//! really applied.
//!
//! ## Model
//! η̇ = R(ψ)ν, M ν̇ + C(ν)ν + D(ν)ν = τ + Rᵀ(ψ)b, ḃ = w (random walk), see `model.rs`; M, C
//! and D come from [`VesselParams`] (thesis eq. 3.3-3.6), τ = T(α)f of the *applied*
//! thrust ([`crate::actuation::ThrusterLayout::force_of`]), i.e. after saturation, minimum
//! thrust and lag, not the command. A constant current shows up in b as the force that
//! keeps the hull moving with the water.
//!
//! ## Why an EKF and not a nonlinear passive observer
//! The passive observer of Fossen & Strand (1999) is the classic choice for ships: globally
//! exponentially stable, few gains. Here it fits less well: its fixed gains assume a steady
//! measurement stream, while our pose comes from SLAM or an external system at its own,
//! varying rate, with dropouts and latency; its design uses linear damping, while this hull's
//! quadratic damping dominates at docking speeds; and it gives no covariance, so outliers
//! cannot be gated statistically. The EKF uses the full nonlinear model, its gain follows the
//! actual measurement timing through P, its innovation covariance S gives the Mahalanobis
//! gate, and late measurements are fused at their own stamp. What it costs: no global
//! convergence proof (it is linearised; the reset below covers the cases where the model is
//! plainly wrong, such as a collision), Q and R to tune ([`ObserverParams`]), and 9×9 matrix
//! products per step (a few µs per control cycle).
//!
//! ## Measurements
//! The heading innovation is wrapped to (−π, π]. A measurement whose squared Mahalanobis
//! distance yᵀS⁻¹y exceeds [`ObserverParams::gate_chi2`] is rejected and counted; after
//! [`ObserverParams::reset_after_rejections`] rejections in a row the filter re-initialises
//! at the last one (ν̂ set to zero, b̂ kept, covariance reset). Non-finite measurements and
//! thrust are rejected and counted, never fused.
//!
//! ## Latency
//! A measurement stamped before the filter's time is fused *at its stamp* by re-propagation,
//! not merely predicted from it: the filter keeps [`ObserverParams::history_s`] of states and
//! applied thrust (`history.rs`), goes back to the state at the stamp, fuses the measurement
//! there and re-propagates to the present with the thrust that was applied, re-fusing the
//! measurements that came in between (out-of-order arrival is therefore handled too). A
//! measurement older than the history is rejected (`TooOld`). One stamped ahead of the
//! filter time makes the filter predict to that stamp first.
//!
//! Pure: time and inputs are values; no clock, no IO.
//!
//! ```
//! use autopilot::frames::{ForceBody, PoseNed};
//! use autopilot::observer::{Observer, ObserverParams};
//! use autopilot::pilot::PoseMeasurement;
//! use autopilot::time::Instant;
//! let mut obs = Observer::new(Default::default(), ObserverParams::default()).unwrap();
//! obs.update(PoseMeasurement::new(Instant::ZERO, PoseNed::new(1.0, 2.0, 0.0))).unwrap();
//! obs.predict(Instant::from_secs_f64(1.0), ForceBody::new(1.0, 0.0, 0.0)).unwrap();
//! let e = obs.estimate().unwrap();
//! assert!(e.pose.x_m > 1.0 && e.velocity.u_mps > 0.0); // pushed forward for a second
//! ```

mod history;
mod model;
mod params;
mod update;

#[cfg(test)]
mod tests;

pub use params::{ObserverError, ObserverParams, SLAM_BIAS_SCALE};

use crate::frames::{ForceBody, PoseNed, VelocityBody};
use crate::pilot::PoseMeasurement;
use crate::time::Instant;
use crate::vessel::VesselParams;
use history::{History, Node};
use model::{Cov, State};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// The estimated bias as a force in the NED frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BiasNed {
    /// North force [N].
    pub x_n: f64,
    /// East force [N].
    pub y_n: f64,
    /// Yaw moment [N·m].
    pub n_nm: f64,
}

/// The filter's estimate at its current time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// The filter time the estimate is for.
    pub stamp: Instant,
    /// η̂.
    pub pose: PoseNed,
    /// ν̂.
    pub velocity: VelocityBody,
    /// b̂.
    pub bias: BiasNed,
    /// Standard deviations of x, y [m] and ψ [rad].
    pub pose_sigma: [f64; 3],
    /// Standard deviations of u, v [m/s] and r [rad/s].
    pub velocity_sigma: [f64; 3],
}

/// What happened to the observer so far.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct ObserverCounters {
    /// Measurements fused.
    pub accepted: u64,
    /// Of those, fused late (stamped before the filter time, re-propagated).
    pub late: u64,
    /// Measurements rejected by the Mahalanobis gate.
    pub gated: u64,
    /// Measurements rejected for a non-finite number.
    pub non_finite: u64,
    /// Measurements rejected for being older than the history.
    pub too_old: u64,
    /// Measurements rejected for a numerical failure.
    pub numerical: u64,
    /// Applied thrust inputs rejected for a non-finite number.
    pub non_finite_thrust: u64,
    /// Re-initialisations after consecutive rejections.
    pub resets: u64,
    /// Times the state became non-finite and the filter started over.
    pub diverged: u64,
}

impl ObserverCounters {
    /// Measurements rejected for any reason.
    #[must_use]
    pub fn rejected(&self) -> u64 {
        self.gated + self.non_finite + self.too_old + self.numerical
    }
}

/// What an accepted measurement did.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum UpdateOutcome {
    /// It was the first one: the filter started from it.
    Initialised,
    /// Fused; `d2` is its squared Mahalanobis distance, `late` whether it was re-propagated.
    Fused {
        /// yᵀS⁻¹y.
        d2: f64,
        /// Stamped before the filter time.
        late: bool,
    },
    /// The filter re-initialised at it after this many rejections in a row.
    Reset {
        /// Consecutive rejections, this one included.
        rejected: u32,
    },
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Filter {
    t: Instant,
    x: State,
    p: Cov,
}

/// The extended Kalman filter. Feed it [`Observer::predict`] every control cycle and
/// [`Observer::update`] whenever a pose measurement arrives.
#[derive(Debug, Clone)]
pub struct Observer {
    vessel: VesselParams,
    params: ObserverParams,
    q_c: State,
    r: Matrix3<f64>,
    filter: Option<Filter>,
    history: History,
    tau: ForceBody,
    clock: Instant,
    streak: u32,
    counters: ObserverCounters,
}

impl Observer {
    /// An observer for `vessel`, not yet initialised (it starts at the first measurement).
    ///
    /// # Errors
    /// [`ObserverError::InvalidParameter`] for a bad parameter or a vessel whose mass matrix
    /// is not positive.
    pub fn new(vessel: VesselParams, params: ObserverParams) -> Result<Self, ObserverError> {
        let (q_c, r) = noise_of(&vessel, &params)?;
        Ok(Self {
            vessel,
            params,
            q_c,
            r,
            filter: None,
            history: History::default(),
            tau: ForceBody::default(),
            clock: Instant::ZERO,
            streak: 0,
            counters: ObserverCounters::default(),
        })
    }

    /// The parameters in use.
    #[must_use]
    pub fn params(&self) -> &ObserverParams {
        &self.params
    }

    /// Changes the parameters, keeping the estimate and its covariance (e.g. for another pose
    /// source, [`ObserverParams::for_slam`]): the new noise applies from the next prediction
    /// and measurement, the initial uncertainties from the next (re-)initialisation.
    ///
    /// # Errors
    /// [`ObserverError::InvalidParameter`] for a bad parameter; nothing changes then.
    pub fn retune(&mut self, params: ObserverParams) -> Result<(), ObserverError> {
        let (q_c, r) = noise_of(&self.vessel, &params)?;
        self.params = params;
        self.q_c = q_c;
        self.r = r;
        Ok(())
    }

    /// The estimate at the filter time (`None` before the first measurement).
    #[must_use]
    pub fn estimate(&self) -> Option<Estimate> {
        let f = self.filter.as_ref()?;
        let sd = |i: usize| f.p[(i, i)].max(0.0).sqrt();
        Some(Estimate {
            stamp: f.t,
            pose: model::pose(&f.x),
            velocity: model::velocity(&f.x),
            bias: BiasNed {
                x_n: f.x[6],
                y_n: f.x[7],
                n_nm: f.x[8],
            },
            pose_sigma: [sd(0), sd(1), sd(2)],
            velocity_sigma: [sd(3), sd(4), sd(5)],
        })
    }

    /// Counters of accepted and rejected inputs.
    #[must_use]
    pub fn counters(&self) -> ObserverCounters {
        self.counters
    }

    /// Advances the filter to `to` with `tau` (body frame) the generalised force the
    /// thrusters applied since the last call. Before the first measurement it only records
    /// the time and τ; a `to` not after the filter time changes nothing but τ.
    ///
    /// # Errors
    /// [`ObserverError::NonFiniteThrust`] (counted): time still advances, with the previous τ.
    pub fn predict(&mut self, to: Instant, tau: ForceBody) -> Result<(), ObserverError> {
        let (tau, result) = if tau.is_finite() {
            (tau, Ok(()))
        } else {
            self.counters.non_finite_thrust += 1;
            (self.tau, Err(ObserverError::NonFiniteThrust))
        };
        self.clock = self.clock.max(to);
        self.advance(to, tau);
        self.tau = tau;
        result
    }

    /// Fuses a pose measurement at its stamp (see the module docs on latency).
    ///
    /// # Errors
    /// A rejection, counted, with the estimate unchanged: [`ObserverError::NonFiniteMeasurement`],
    /// [`ObserverError::Gated`], [`ObserverError::TooOld`], [`ObserverError::Numerical`].
    pub fn update(&mut self, m: PoseMeasurement) -> Result<UpdateOutcome, ObserverError> {
        let z = m.pose;
        if !(z.x_m.is_finite() && z.y_m.is_finite() && z.psi_rad.is_finite()) {
            self.counters.non_finite += 1;
            return Err(ObserverError::NonFiniteMeasurement);
        }
        let z = PoseNed::new(z.x_m, z.y_m, z.psi_rad);
        let Some(t) = self.filter.map(|f| f.t) else {
            self.initialise(m.stamp, z, [0.0; 3]);
            return Ok(UpdateOutcome::Initialised);
        };
        if m.stamp > t {
            self.advance(m.stamp, self.tau);
        }
        let r = self.noise_of(&m);
        let result = self.fuse(m.stamp, z, r);
        match result {
            Ok((d2, late)) => {
                self.streak = 0;
                self.counters.accepted += 1;
                if late {
                    self.counters.late += 1;
                }
                Ok(UpdateOutcome::Fused { d2, late })
            }
            Err(ObserverError::Gated { d2, threshold }) => {
                self.streak += 1;
                let n = self.params.reset_after_rejections;
                if n > 0 && self.streak >= n {
                    let rejected = self.streak;
                    let bias = self.filter.map_or([0.0; 3], |f| [f.x[6], f.x[7], f.x[8]]);
                    self.initialise(m.stamp, z, bias);
                    self.counters.resets += 1;
                    return Ok(UpdateOutcome::Reset { rejected });
                }
                self.counters.gated += 1;
                Err(ObserverError::Gated { d2, threshold })
            }
            Err(e) => {
                match e {
                    ObserverError::TooOld { .. } => self.counters.too_old += 1,
                    _ => self.counters.numerical += 1,
                }
                Err(e)
            }
        }
    }

    /// Starts the filter at `z` (stamped `stamp`) with zero velocity and bias `bias`, then
    /// predicts to the latest time given to [`Observer::predict`].
    fn initialise(&mut self, stamp: Instant, z: PoseNed, bias: [f64; 3]) {
        let pr = &self.params;
        let mut d = State::zeros();
        d[0] = pr.pose_sigma_m.powi(2);
        d[1] = pr.pose_sigma_m.powi(2);
        d[2] = pr.heading_sigma_rad.powi(2);
        for i in 0..3 {
            d[3 + i] = pr.initial_velocity_sigma[i].powi(2);
            d[6 + i] = pr.initial_bias_sigma[i].powi(2);
        }
        let mut x = State::zeros();
        x[0] = z.x_m;
        x[1] = z.y_m;
        x[2] = z.psi_rad;
        x[6] = bias[0];
        x[7] = bias[1];
        x[8] = bias[2];
        let p = Cov::from_diagonal(&d);
        self.filter = Some(Filter { t: stamp, x, p });
        self.streak = 0;
        self.history.clear();
        self.history.push(Node {
            t: stamp,
            x,
            p,
            tau: self.tau,
            measurement: Some((z, self.r)),
        });
        self.advance(self.clock, self.tau);
    }

    /// Propagates the filter from its time to `to` with `tau`, recording the interval.
    fn advance(&mut self, to: Instant, tau: ForceBody) {
        let Some(mut f) = self.filter else {
            return;
        };
        if to <= f.t {
            return;
        }
        match self.history.last_mut() {
            Some(n) if n.t == f.t => n.tau = tau,
            _ => self.history.push(Node {
                t: f.t,
                x: f.x,
                p: f.p,
                tau,
                measurement: None,
            }),
        }
        let dt = (to - f.t).as_secs_f64();
        (f.x, f.p) = self.propagate(&f.x, &f.p, tau, dt);
        f.t = to;
        let finite = f.x.iter().chain(f.p.iter()).all(|v| v.is_finite());
        if !finite {
            self.filter = None;
            self.history.clear();
            self.counters.diverged += 1;
            return;
        }
        self.filter = Some(f);
        let keep = Duration::from_secs_f64(self.params.history_s);
        let horizon = Instant::from_micros(to.as_micros().saturating_sub(keep.as_micros() as u64));
        self.history.prune(horizon);
    }

    fn propagate(&self, x: &State, p: &Cov, tau: ForceBody, dt_s: f64) -> (State, Cov) {
        model::propagate(
            &self.vessel,
            x,
            p,
            tau,
            dt_s,
            self.params.max_step_s,
            &self.q_c,
        )
    }

    /// The noise covariance to fuse `m` with: its own when it is finite, symmetric (to 1e-9 of
    /// its largest entry) and positive definite, else the configured one.
    fn noise_of(&self, m: &PoseMeasurement) -> Matrix3<f64> {
        let Some(c) = m.covariance else {
            return self.r;
        };
        let r = Matrix3::from_fn(|i, j| c[i][j]);
        let scale = r.amax();
        let usable = r.iter().all(|v| v.is_finite())
            && (r - r.transpose()).amax() <= 1e-9 * scale
            && r.cholesky().is_some();
        if usable {
            r
        } else {
            self.r
        }
    }

    /// Gates and fuses `z` with noise `r` at `stamp` (not after the filter time): (d², late).
    fn fuse(
        &mut self,
        stamp: Instant,
        z: PoseNed,
        r: Matrix3<f64>,
    ) -> Result<(f64, bool), ObserverError> {
        let Some(f) = self.filter else {
            return Err(ObserverError::Numerical);
        };
        let gate = |d2: f64, threshold: f64| {
            if d2 > threshold {
                Err(ObserverError::Gated { d2, threshold })
            } else {
                Ok(())
            }
        };
        if stamp >= f.t {
            let (y, s, d2) = update::innovation(&f.x, &f.p, &r, z)?;
            gate(d2, self.params.gate_chi2)?;
            let (x, p) = update::correct(&f.x, &f.p, &r, &y, &s)?;
            self.filter = Some(Filter { t: f.t, x, p });
            self.history.push(Node {
                t: f.t,
                x,
                p,
                tau: self.tau,
                measurement: Some((z, r)),
            });
            return Ok((d2, false));
        }
        let age_s = (f.t - stamp).as_secs_f64();
        let k = self
            .history
            .index_at_or_before(stamp)
            .ok_or(ObserverError::TooOld { age_s })?;
        let node = *self.history.get(k).ok_or(ObserverError::TooOld { age_s })?;
        let (x, p) = self.propagate(&node.x, &node.p, node.tau, (stamp - node.t).as_secs_f64());
        let (y, s, d2) = update::innovation(&x, &p, &r, z)?;
        gate(d2, self.params.gate_chi2)?;
        let (x, p) = update::correct(&x, &p, &r, &y, &s)?;
        self.history.insert(
            k + 1,
            Node {
                t: stamp,
                x,
                p,
                tau: node.tau,
                measurement: Some((z, r)),
            },
        );
        // Re-propagate through the later nodes, re-fusing what they had fused.
        let (mut x, mut p, mut prev) = (x, p, self.history.get(k + 1).copied());
        for j in k + 2..self.history.len() {
            let (Some(pn), Some(n)) = (prev, self.history.get(j).copied()) else {
                break;
            };
            (x, p) = self.propagate(&x, &p, pn.tau, (n.t - pn.t).as_secs_f64());
            if let Some((zj, rj)) = n.measurement {
                if let Ok((y, s, _)) = update::innovation(&x, &p, &rj, zj) {
                    if let Ok(c) = update::correct(&x, &p, &rj, &y, &s) {
                        (x, p) = c;
                    }
                }
            }
            if let Some(node) = self.history.get_mut(j) {
                node.x = x;
                node.p = p;
            }
            prev = self.history.get(j).copied();
        }
        let last = self.history.last().copied().unwrap_or(node);
        let (x, p) = self.propagate(&x, &p, last.tau, (f.t - last.t).as_secs_f64());
        self.filter = Some(Filter { t: f.t, x, p });
        Ok((d2, true))
    }
}

/// The process noise densities (diagonal of Q_c) and the default measurement covariance R of
/// `params` for `vessel`.
fn noise_of(
    vessel: &VesselParams,
    params: &ObserverParams,
) -> Result<(State, Matrix3<f64>), ObserverError> {
    params.validate()?;
    let m = vessel.mass_matrix();
    let mut q_c = State::zeros();
    for i in 0..3 {
        let mii = m[(i, i)];
        if !(mii.is_finite() && mii > 0.0) {
            return Err(ObserverError::InvalidParameter {
                name: "vessel mass matrix",
                value: mii,
                reason: "diagonal must be finite and > 0",
            });
        }
        q_c[i] = params.pose_walk_sigma[i].powi(2);
        q_c[3 + i] = (params.force_sigma[i] / mii).powi(2);
        q_c[6 + i] = params.bias_sigma[i].powi(2);
    }
    let (sp, sh) = (params.pose_sigma_m, params.heading_sigma_rad);
    let r = Matrix3::from_diagonal(&nalgebra::Vector3::new(sp * sp, sp * sp, sh * sh));
    Ok((q_c, r))
}
