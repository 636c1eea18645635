//! Thrust allocation: from a desired generalised force τ_d to thruster thrusts and azimuths.
//!
//! One [`Allocator`] trait, five implementations selected at run time by [`Mode`]:
//!
//! - [`Mode::Fixed`]: the thesis's working configuration (eq. 4.2-4.4), α = χ + 90°, f = T⁻¹τ,
//!   saturation by uniform scaling so τ keeps its direction;
//! - [`Mode::Mode1`]..[`Mode::Mode4`]: the constrained configurations of thesis 4.2.1-4.2.4
//!   (bow thruster fixed at 90°, stern azimuths within ±45° of the body x-axis with thrust of either
//!   sign), each solved as a convex problem in extended thrust T_e (eq. 4.7-4.11) with `clarabel`.
//!
//! The thesis's own solver (MATLAB `quadprog`) "proved too unreliable: if the solver could not find
//! a solution the output became zero". Here every call returns a command that lies inside the
//! thrust, sector and rate limits, together with the τ it really produces and an [`Outcome`] that
//! says how it was found. A non-finite τ_d is rejected (the previous command is repeated); an
//! absurdly large one is scaled down before solving; any solver status other than *solved* gives a
//! feasible fallback, reported as such. Solve time is not measured here: the caller times the call
//! (cores never read a clock).
//!
//! ```
//! use autopilot::allocation::{allocator_for, Config, Mode, Outcome};
//! use autopilot::frames::ForceBody;
//!
//! let mut alloc = allocator_for(Mode::Mode1, Config::default()).unwrap();
//! let out = alloc.allocate(ForceBody::new(1.0, 0.0, 0.0), None);
//! assert_eq!(out.outcome, Outcome::Solved);
//! // Two stern thrusters share the surge force (thesis Fig. 4.4): 0.5 N each within 1 mN.
//! assert!((out.command.thrust_n[1] - 0.5).abs() < 1e-3);
//! ```

mod constrained;
mod dense;
mod fixed;
mod limits;
mod problem;
mod sector;
#[cfg(test)]
mod tests_dense;
#[cfg(test)]
mod tests_modes;

pub use constrained::Constrained;
pub use fixed::Fixed;
pub use limits::{Config, Limits, Weights};
pub use sector::{violation, Violation};

use crate::actuation::ThrusterCommand;
use crate::frames::ForceBody;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Thruster configuration, selectable at run time (a parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Mode {
    /// All three thrusters fixed tangentially (α = χ + 90°, thesis 4.1).
    Fixed,
    /// Bow thruster and two independent stern azimuths (thesis 4.2.1).
    Mode1,
    /// Two independent stern azimuths, no bow thruster (thesis 4.2.2).
    Mode2,
    /// Bow thruster and one combined stern azimuth (thesis 4.2.3).
    Mode3,
    /// One combined stern azimuth only: underactuated (thesis 4.2.4).
    Mode4,
}

impl Mode {
    /// All modes, fixed first.
    pub const ALL: [Mode; 5] = [
        Mode::Fixed,
        Mode::Mode1,
        Mode::Mode2,
        Mode::Mode3,
        Mode::Mode4,
    ];

    /// The name used on the command line and in parameters: `fixed`, `1`, `2`, `3`, `4`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Mode::Fixed => "fixed",
            Mode::Mode1 => "1",
            Mode::Mode2 => "2",
            Mode::Mode3 => "3",
            Mode::Mode4 => "4",
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A mode name that is none of `fixed`, `1`, `2`, `3`, `4`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown allocation mode {0:?} (expected fixed, 1, 2, 3 or 4)")]
pub struct ParseModeError(pub String);

impl FromStr for Mode {
    type Err = ParseModeError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "fixed" | "0" => Ok(Mode::Fixed),
            "1" | "mode1" => Ok(Mode::Mode1),
            "2" | "mode2" => Ok(Mode::Mode2),
            "3" | "mode3" => Ok(Mode::Mode3),
            "4" | "mode4" => Ok(Mode::Mode4),
            _ => Err(ParseModeError(s.to_owned())),
        }
    }
}

/// What a mode can do, for guidance and planning (they choose heading-aware paths when the boat
/// cannot sway or turn on the spot).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Capabilities {
    /// Every direction of τ is attainable (small enough τ is produced exactly).
    pub fully_actuated: bool,
    /// A pure sway force [0, Y, 0] is attainable.
    pub can_sway: bool,
    /// A pure yaw moment [0, 0, N] is attainable (turn on the spot).
    pub can_yaw_in_place: bool,
    /// The bow thruster is in use.
    pub has_bow_thruster: bool,
}

/// The command the caller sent last, for rate limits and half-plane hysteresis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Previous {
    /// The command actually applied in the last cycle (after any downstream limits).
    pub command: ThrusterCommand,
    /// Time since it was applied [s]; rate limits allow `rate · dt_s` of change.
    pub dt_s: f64,
}

/// Why a fallback command was returned instead of the solver's optimum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum FallbackReason {
    /// The solver ended with this status on every convex piece tried.
    Solver(SolverStatusKind),
    /// The solver could not be set up with this call's data.
    Setup,
    /// The previous command was unusable (non-finite, or dt ≤ 0); allocated from rest instead.
    PreviousIgnored,
}

impl FallbackReason {
    fn label(&self) -> &'static str {
        match self {
            FallbackReason::Solver(SolverStatusKind::AlmostSolved) => "almost_solved",
            FallbackReason::Solver(SolverStatusKind::PrimalInfeasible) => "primal_infeasible",
            FallbackReason::Solver(SolverStatusKind::DualInfeasible) => "dual_infeasible",
            FallbackReason::Solver(SolverStatusKind::Limit) => "iteration_limit",
            FallbackReason::Solver(SolverStatusKind::Numerical) => "numerical_error",
            FallbackReason::Solver(SolverStatusKind::Other) => "solver_error",
            FallbackReason::Setup => "setup",
            FallbackReason::PreviousIgnored => "previous_ignored",
        }
    }
}

/// The `clarabel` statuses other than *solved*, as our own enum (no solver type leaks out).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum SolverStatusKind {
    /// Reduced-accuracy solution.
    AlmostSolved,
    /// Primal infeasible (cannot happen with the slack; kept for honesty).
    PrimalInfeasible,
    /// Dual infeasible.
    DualInfeasible,
    /// Iteration or time limit.
    Limit,
    /// Numerical error or insufficient progress.
    Numerical,
    /// Anything else.
    Other,
}

/// Why an input was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum RejectReason {
    /// τ_d had a NaN or infinite component.
    NonFiniteTau,
}

/// How an [`Allocation`] was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Outcome {
    /// The optimum of the (convex piece of the) allocation problem, or the closed form (fixed).
    Solved,
    /// τ_d was scaled down to the largest demand the solver is given, then solved.
    Clamped,
    /// A feasible fallback (the previous command or a scaled projection), with the reason.
    Fallback {
        /// Why.
        reason: FallbackReason,
    },
    /// The input was rejected: the command is the previous one (zero thrust without one).
    Rejected {
        /// Why.
        reason: RejectReason,
    },
}

impl Outcome {
    /// Short machine-readable name: `solved`, `clamped`, `fallback:<why>`, `rejected:<why>`.
    #[must_use]
    pub fn label(&self) -> String {
        match self {
            Outcome::Solved => "solved".into(),
            Outcome::Clamped => "clamped".into(),
            Outcome::Fallback { reason } => format!("fallback:{}", reason.label()),
            Outcome::Rejected { reason } => match reason {
                RejectReason::NonFiniteTau => "rejected:non_finite_tau".into(),
            },
        }
    }
}

/// The result of one allocation call.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Allocation {
    /// Thrust and azimuth per physical thruster, inside every limit.
    pub command: ThrusterCommand,
    /// τ the command really produces, T(α) f (eq. 4.1).
    pub tau_achieved: ForceBody,
    /// How the command was found.
    pub outcome: Outcome,
    /// Convex pieces (forward/reverse half combinations) solved in this call, by the dense
    /// fast path or `clarabel`; 0 when the closed form was optimal (fixed mode, or the
    /// unconstrained optimum lay inside a piece).
    pub solver_calls: u8,
    /// Pieces handed to `clarabel` (solved or not) because the dense fast path gave up.
    pub clarabel_calls: u8,
}

/// Why an allocator could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A limit or weight is not finite and positive.
    #[error("invalid allocation parameter {name}: {value}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
    },
    /// The convex solver refused the problem structure.
    #[error("solver setup failed: {0}")]
    Solver(String),
}

/// Maps a desired τ to a thruster command; one implementation per [`Mode`].
pub trait Allocator: Send {
    /// The mode this allocator implements.
    fn mode(&self) -> Mode;
    /// What the mode can do, for guidance and planning.
    fn capabilities(&self) -> Capabilities;
    /// Allocates τ_d. Without `previous` the allocation is static (from rest, no rate limits);
    /// with it, thrust and azimuth change by at most `rate · dt` from the previous command.
    /// Never panics; the returned command is always inside the limits.
    fn allocate(&mut self, tau_desired: ForceBody, previous: Option<&Previous>) -> Allocation;
}

/// Builds the allocator for `mode`.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive or non-finite limit or weight,
/// [`Error::Solver`] if `clarabel` rejects the problem structure.
pub fn allocator_for(mode: Mode, config: Config) -> Result<Box<dyn Allocator>, Error> {
    config.validate()?;
    Ok(match mode {
        Mode::Fixed => Box::new(Fixed::new(config)),
        m => Box::new(Constrained::new(m, config)?),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mode_names_round_trip() {
        for m in Mode::ALL {
            assert_eq!(m.name().parse::<Mode>(), Ok(m));
        }
        assert!("5".parse::<Mode>().is_err());
    }

    #[test]
    fn outcome_labels_are_lower_case() {
        let o = Outcome::Fallback {
            reason: FallbackReason::Solver(SolverStatusKind::Limit),
        };
        assert_eq!(o.label(), "fallback:iteration_limit");
        assert_eq!(Outcome::Solved.label(), "solved");
    }
}
