//! The vessel: its parameters (thesis Table 3.1, sec. 2.1, ch. 4) and the 3-DOF maneuvering
//! model M ν̇ + C(ν)ν + (D + Dₙ(ν))ν = τ (thesis eq. 3.5-3.6).
//!
//! Parameters come from a TOML file ([`VesselConfig`]); the bundled one
//! (`autopilot/config/vessel.toml`) holds the CS Saucer with module 1 (m_e = 5 kg, the default)
//! and module 2 (m_e = 3.5 kg). The model itself ([`VesselParams::nu_dot`],
//! [`VesselParams::eta_dot`], …) lives in `model.rs`.
//!
//! ```
//! use autopilot::frames::{ForceBody, VelocityBody};
//! use autopilot::vessel::VesselParams;
//! let vessel = VesselParams::default(); // module 1
//! let nu_dot = vessel.nu_dot(VelocityBody::default(), ForceBody::new(1.0, 0.0, 0.0));
//! assert!(nu_dot.u_mps > 0.0);
//! ```

mod config;
mod model;

pub use config::{VesselConfig, VesselError, BUNDLED_TOML};

use crate::actuation::ThrusterLayout;
use serde::{Deserialize, Serialize};

/// Limits of one thruster (the same for all three). Not given in the thesis: the bundled values
/// are assumptions, documented in `config/vessel.toml`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterLimits {
    /// Largest positive thrust [N].
    pub max_forward_thrust_n: f64,
    /// Largest reverse thrust, as a positive magnitude [N] (weaker than forward).
    pub max_reverse_thrust_n: f64,
    /// Smallest non-zero |thrust| the motor can produce [N] (thesis sec. 6.3: the lowest thrust
    /// is too high for the boat to stop smoothly).
    pub min_thrust_n: f64,
    /// Azimuth servo slew rate [rad/s].
    pub servo_rate_radps: f64,
    /// Time constant of the first-order thrust lag [s].
    pub thrust_time_constant_s: f64,
}

/// Everything the model and the simulator need to know about one vessel.
///
/// Hydrodynamic coefficients use the thesis' sign convention: added-mass and damping
/// derivatives are negative (Table 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VesselParams {
    /// Mass of the bare vessel m_v [kg].
    pub m_v_kg: f64,
    /// Mass of the fitted module m_e [kg]; the rigid-body mass is m = m_v + m_e.
    pub m_e_kg: f64,
    /// Yaw moment of inertia I_z [kg·m²].
    pub i_z_kgm2: f64,
    /// Added mass in surge X_u̇ [kg] (negative).
    pub x_udot_kg: f64,
    /// Added mass in sway Y_v̇ [kg] (negative).
    pub y_vdot_kg: f64,
    /// Added inertia in yaw N_ṙ [kg·m²] (negative).
    pub n_rdot_kgm2: f64,
    /// Linear surge damping X_u [kg/s] (negative).
    pub x_u_kgps: f64,
    /// Linear sway damping Y_v [kg/s] (negative).
    pub y_v_kgps: f64,
    /// Linear yaw damping N_r [kg·m²/s] (negative).
    pub n_r_kgm2ps: f64,
    /// Quadratic surge damping X_u|u| [kg/m] (negative).
    pub x_uu_kgpm: f64,
    /// Quadratic sway damping Y_v|v| [kg/m] (negative).
    pub y_vv_kgpm: f64,
    /// Quadratic yaw damping N_r|r| [kg·m²] (negative).
    pub n_rr_kgm2: f64,
    /// Radius of the circular hull [m] (thesis sec. 2.1: top diameter 548 mm).
    pub hull_radius_m: f64,
    /// Where the thrusters sit.
    pub layout: ThrusterLayout,
    /// What each thruster can do.
    pub limits: ThrusterLimits,
}

impl Default for VesselParams {
    /// The bundled default vessel (module 1, m_e = 5 kg).
    fn default() -> Self {
        // The bundled file is part of the build and parsed by a unit test, so this cannot fail
        // at run time; `expect` documents that invariant.
        #[allow(clippy::expect_used)]
        VesselConfig::bundled()
            .default_vessel()
            .copied()
            .expect("bundled config/vessel.toml is valid (checked by unit test)")
    }
}

impl VesselParams {
    /// Rigid-body mass m = m_v + m_e [kg].
    #[must_use]
    pub fn mass_kg(&self) -> f64 {
        self.m_v_kg + self.m_e_kg
    }

    /// The default vessel of a TOML config text (see [`VesselConfig::from_toml_str`]).
    ///
    /// # Errors
    /// [`VesselError::Parse`] naming the field and line, or [`VesselError::Invalid`].
    pub fn from_toml_str(text: &str) -> Result<Self, VesselError> {
        VesselConfig::from_toml_str(text)?.default_vessel().copied()
    }

    /// The default vessel of a TOML config file.
    ///
    /// # Errors
    /// As [`Self::from_toml_str`], plus [`VesselError::Io`] naming the path.
    pub fn load(path: &std::path::Path) -> Result<Self, VesselError> {
        VesselConfig::load(path)?.default_vessel().copied()
    }

    /// A named vessel of the bundled config (`"module1"`, `"module2"`).
    ///
    /// # Errors
    /// [`VesselError::UnknownVessel`] listing the names there are.
    pub fn bundled(name: &str) -> Result<Self, VesselError> {
        VesselConfig::bundled().vessel(name).copied()
    }
}
