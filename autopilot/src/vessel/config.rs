//! Loading vessel parameters from TOML, with errors that name the offending field.

use super::VesselParams;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The bundled parameter file (`autopilot/config/vessel.toml`).
pub const BUNDLED_TOML: &str = include_str!("../../config/vessel.toml");

/// Why a vessel config could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VesselError {
    /// The file could not be read.
    #[error("cannot read vessel config {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The TOML is malformed, a field is missing, unknown or of the wrong type
    /// (the message names the field and line).
    #[error("vessel config: {0}")]
    Parse(String),
    /// A field has a value the model cannot use.
    #[error("vessel config: vessels.{vessel}.{field} = {value}: {reason}")]
    Invalid {
        /// Which vessel entry.
        vessel: String,
        /// Which field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The named vessel is not in the file.
    #[error("vessel config: no vessel named {name:?} (have: {available})")]
    UnknownVessel {
        /// The name asked for.
        name: String,
        /// The names in the file, comma separated.
        available: String,
    },
}

/// A vessel parameter file: several named vessels and which one is the default.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VesselConfig {
    /// Name of the vessel used when none is asked for.
    pub default: String,
    /// The vessels by name.
    pub vessels: BTreeMap<String, VesselParams>,
}

impl VesselConfig {
    /// The bundled config (CS Saucer, module 1 and module 2).
    #[must_use]
    pub fn bundled() -> Self {
        // Checked by the unit test `bundled_config_parses`.
        #[allow(clippy::expect_used)]
        Self::from_toml_str(BUNDLED_TOML).expect("bundled config/vessel.toml is valid")
    }

    /// Parses and validates a config.
    ///
    /// # Errors
    /// [`VesselError::Parse`] (names the field and line), [`VesselError::Invalid`] (names the
    /// vessel and field), [`VesselError::UnknownVessel`] when `default` names no vessel.
    pub fn from_toml_str(text: &str) -> Result<Self, VesselError> {
        let config: Self =
            toml::from_str(text).map_err(|e| VesselError::Parse(one_line(&e.to_string())))?;
        for (name, v) in &config.vessels {
            validate(name, v)?;
        }
        config.default_vessel()?;
        Ok(config)
    }

    /// Reads, parses and validates a config file.
    ///
    /// # Errors
    /// [`VesselError::Io`] naming the path, then as [`Self::from_toml_str`].
    pub fn load(path: &Path) -> Result<Self, VesselError> {
        let text = std::fs::read_to_string(path).map_err(|source| VesselError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text)
    }

    /// The default vessel.
    ///
    /// # Errors
    /// [`VesselError::UnknownVessel`] when `default` names no vessel.
    pub fn default_vessel(&self) -> Result<&VesselParams, VesselError> {
        self.vessel(&self.default)
    }

    /// A vessel by name.
    ///
    /// # Errors
    /// [`VesselError::UnknownVessel`] listing the names there are.
    pub fn vessel(&self, name: &str) -> Result<&VesselParams, VesselError> {
        self.vessels
            .get(name)
            .ok_or_else(|| VesselError::UnknownVessel {
                name: name.to_owned(),
                available: self.vessels.keys().cloned().collect::<Vec<_>>().join(", "),
            })
    }
}

/// toml's messages span several lines (with a source excerpt); keep them on one.
fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('|') && *l != "^")
        .collect::<Vec<_>>()
        .join(" ")
}

fn validate(name: &str, v: &VesselParams) -> Result<(), VesselError> {
    let bad = |field: &'static str, value: f64, reason: &'static str| {
        Err(VesselError::Invalid {
            vessel: name.to_owned(),
            field,
            value,
            reason,
        })
    };
    let positive = [
        ("m_v_kg", v.m_v_kg),
        ("i_z_kgm2", v.i_z_kgm2),
        ("hull_radius_m", v.hull_radius_m),
        ("layout.radius_m", v.layout.radius_m),
        ("limits.max_forward_thrust_n", v.limits.max_forward_thrust_n),
        ("limits.max_reverse_thrust_n", v.limits.max_reverse_thrust_n),
        ("limits.servo_rate_radps", v.limits.servo_rate_radps),
        (
            "limits.thrust_time_constant_s",
            v.limits.thrust_time_constant_s,
        ),
    ];
    for (field, value) in positive {
        if !(value.is_finite() && value > 0.0) {
            return bad(field, value, "must be finite and > 0");
        }
    }
    let non_negative = [
        ("m_e_kg", v.m_e_kg),
        ("limits.min_thrust_n", v.limits.min_thrust_n),
    ];
    for (field, value) in non_negative {
        if !(value.is_finite() && value >= 0.0) {
            return bad(field, value, "must be finite and >= 0");
        }
    }
    // Thesis sign convention: hydrodynamic derivatives are ≤ 0, so M is positive definite
    // and D dissipates energy.
    let non_positive = [
        ("x_udot_kg", v.x_udot_kg),
        ("y_vdot_kg", v.y_vdot_kg),
        ("n_rdot_kgm2", v.n_rdot_kgm2),
        ("x_u_kgps", v.x_u_kgps),
        ("y_v_kgps", v.y_v_kgps),
        ("n_r_kgm2ps", v.n_r_kgm2ps),
        ("x_uu_kgpm", v.x_uu_kgpm),
        ("y_vv_kgpm", v.y_vv_kgpm),
        ("n_rr_kgm2", v.n_rr_kgm2),
    ];
    for (field, value) in non_positive {
        if !(value.is_finite() && value <= 0.0) {
            return bad(
                field,
                value,
                "must be finite and <= 0 (thesis sign convention)",
            );
        }
    }
    if v.layout.chi_rad.iter().any(|c| !c.is_finite()) {
        return bad("layout.chi_rad", f64::NAN, "must be finite");
    }
    if v.limits.min_thrust_n
        > v.limits
            .max_reverse_thrust_n
            .min(v.limits.max_forward_thrust_n)
    {
        return bad(
            "limits.min_thrust_n",
            v.limits.min_thrust_n,
            "must not exceed the forward or reverse maximum",
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_config_parses_with_both_modules() {
        let c = VesselConfig::from_toml_str(BUNDLED_TOML).unwrap();
        assert_eq!(c.default, "module1");
        assert_eq!(c.vessel("module1").unwrap().m_e_kg, 5.0);
        assert_eq!(c.vessel("module2").unwrap().m_e_kg, 3.5);
        assert_eq!(VesselParams::default().hull_radius_m, 0.274);
        assert_eq!(VesselParams::bundled("module2").unwrap().m_e_kg, 3.5);
    }

    #[test]
    fn missing_field_is_named() {
        let text = BUNDLED_TOML.replacen("x_u_kgps = -1.96", "", 1);
        let e = VesselConfig::from_toml_str(&text).unwrap_err().to_string();
        assert!(e.contains("x_u_kgps"), "{e}");
        assert!(!e.contains('\n'), "one line: {e}");
    }

    #[test]
    fn unknown_field_is_named() {
        let text = BUNDLED_TOML.replacen("m_v_kg = 6.34", "m_v_kg = 6.34\nmass_typo = 1.0", 1);
        let e = VesselConfig::from_toml_str(&text).unwrap_err().to_string();
        assert!(e.contains("mass_typo"), "{e}");
    }

    #[test]
    fn invalid_value_is_named_with_vessel() {
        let text = BUNDLED_TOML.replacen("x_u_kgps = -1.96", "x_u_kgps = 1.96", 1);
        let e = VesselConfig::from_toml_str(&text).unwrap_err().to_string();
        assert!(e.contains("vessels.module1.x_u_kgps"), "{e}");
    }

    #[test]
    fn unknown_default_and_missing_file_are_reported() {
        let text = BUNDLED_TOML.replacen("default = \"module1\"", "default = \"nope\"", 1);
        let e = VesselConfig::from_toml_str(&text).unwrap_err().to_string();
        assert!(e.contains("nope") && e.contains("module1, module2"), "{e}");
        let e = VesselConfig::load(Path::new("/nonexistent/vessel.toml")).unwrap_err();
        assert!(matches!(e, VesselError::Io { .. }));
        assert!(e.to_string().contains("/nonexistent/vessel.toml"));
    }
}
