//! The parameter registry the GCS link serves (PARAM_REQUEST_LIST / READ / SET): every tunable
//! of every module registers here with its name (≤ 16 characters, MAVLink's `param_id`),
//! default, range and meaning. Values are sent as `MAV_PARAM_TYPE_REAL32`; they are kept as
//! f64 so an origin latitude set through SET_GPS_GLOBAL_ORIGIN keeps its precision in the
//! persisted file. Persistence is text (JSON `{"NAME": value}`), written by the shell.

use std::collections::BTreeMap;

/// Longest parameter name MAVLink carries.
pub const MAX_NAME_LEN: usize = 16;

/// One parameter's definition.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamDef {
    /// Name, ≤ 16 ASCII characters, upper case by convention.
    pub name: &'static str,
    /// Value at first start.
    pub default: f64,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// What it does, with its unit.
    pub doc: &'static str,
}

impl ParamDef {
    /// A definition.
    #[must_use]
    pub const fn new(
        name: &'static str,
        default: f64,
        min: f64,
        max: f64,
        doc: &'static str,
    ) -> Self {
        Self {
            name,
            default,
            min,
            max,
            doc,
        }
    }
}

/// Why a parameter operation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ParamError {
    /// No parameter of that name.
    #[error("unknown parameter {0:?}")]
    Unknown(String),
    /// A name longer than 16 characters or not ASCII.
    #[error("parameter name {0:?} is longer than 16 characters or not ASCII")]
    BadName(String),
    /// Registered twice.
    #[error("parameter {0:?} is registered twice")]
    Duplicate(String),
    /// NaN or infinite.
    #[error("parameter {name}: value {value} is not finite")]
    NotFinite {
        /// Parameter.
        name: String,
        /// Offending value.
        value: f64,
    },
    /// Outside [min, max].
    #[error("parameter {name}: {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// Parameter.
        name: String,
        /// Offending value.
        value: f64,
        /// Minimum.
        min: f64,
        /// Maximum.
        max: f64,
    },
    /// The persisted file is not a JSON object of numbers.
    #[error("parameter file: {0}")]
    File(String),
}

/// What loading a persisted file did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadReport {
    /// Values applied.
    pub applied: usize,
    /// Names in the file this build does not know (kept out, reported).
    pub unknown: Vec<String>,
    /// Values refused (out of range, not finite), with why.
    pub rejected: Vec<ParamError>,
}

/// The registry: definitions in registration order (= PARAM_VALUE index) and current values.
#[derive(Debug, Clone, Default)]
pub struct Params {
    defs: Vec<ParamDef>,
    values: Vec<f64>,
}

impl Params {
    /// An empty registry.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a parameter at its default.
    ///
    /// # Errors
    /// [`ParamError::BadName`], [`ParamError::Duplicate`], or a default outside its own range.
    pub fn register(&mut self, def: ParamDef) -> Result<(), ParamError> {
        if def.name.is_empty() || def.name.len() > MAX_NAME_LEN || !def.name.is_ascii() {
            return Err(ParamError::BadName(def.name.to_owned()));
        }
        if self.index_of(def.name).is_some() {
            return Err(ParamError::Duplicate(def.name.to_owned()));
        }
        check(&def, def.default)?;
        self.values.push(def.default);
        self.defs.push(def);
        Ok(())
    }

    /// Registers all of `defs`.
    ///
    /// # Errors
    /// The first failure of [`Params::register`].
    pub fn register_all(&mut self, defs: &[ParamDef]) -> Result<(), ParamError> {
        defs.iter().try_for_each(|d| self.register(d.clone()))
    }

    /// Number of parameters.
    #[must_use]
    pub fn len(&self) -> usize {
        self.defs.len()
    }

    /// True when nothing is registered.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.defs.is_empty()
    }

    /// Index of a name.
    #[must_use]
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.defs.iter().position(|d| d.name == name)
    }

    /// Current value of `name`.
    #[must_use]
    pub fn get(&self, name: &str) -> Option<f64> {
        self.index_of(name)
            .and_then(|i| self.values.get(i).copied())
    }

    /// Definition and value at `index`.
    #[must_use]
    pub fn at(&self, index: usize) -> Option<(&ParamDef, f64)> {
        Some((self.defs.get(index)?, *self.values.get(index)?))
    }

    /// Sets `name`, returning its index.
    ///
    /// # Errors
    /// [`ParamError::Unknown`], [`ParamError::NotFinite`], [`ParamError::OutOfRange`].
    pub fn set(&mut self, name: &str, value: f64) -> Result<usize, ParamError> {
        let i = self
            .index_of(name)
            .ok_or_else(|| ParamError::Unknown(name.to_owned()))?;
        check(&self.defs[i], value)?;
        self.values[i] = value;
        Ok(i)
    }

    /// The persisted form: a JSON object of every value, sorted by name.
    #[must_use]
    pub fn to_json(&self) -> String {
        let map: BTreeMap<&str, f64> = self
            .defs
            .iter()
            .zip(&self.values)
            .map(|(d, v)| (d.name, *v))
            .collect();
        serde_json::to_string_pretty(&map).unwrap_or_else(|_| "{}".to_owned())
    }

    /// Applies a persisted file; bad entries are reported, not fatal.
    ///
    /// # Errors
    /// [`ParamError::File`] if the text is not a JSON object of numbers.
    pub fn load_json(&mut self, text: &str) -> Result<LoadReport, ParamError> {
        let map: BTreeMap<String, f64> =
            serde_json::from_str(text).map_err(|e| ParamError::File(e.to_string()))?;
        let mut report = LoadReport::default();
        for (name, value) in map {
            match self.set(&name, value) {
                Ok(_) => report.applied += 1,
                Err(ParamError::Unknown(n)) => report.unknown.push(n),
                Err(e) => report.rejected.push(e),
            }
        }
        Ok(report)
    }
}

fn check(def: &ParamDef, value: f64) -> Result<(), ParamError> {
    if !value.is_finite() {
        return Err(ParamError::NotFinite {
            name: def.name.to_owned(),
            value,
        });
    }
    if value < def.min || value > def.max {
        return Err(ParamError::OutOfRange {
            name: def.name.to_owned(),
            value,
            min: def.min,
            max: def.max,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn registry() -> Params {
        let mut p = Params::new();
        p.register(ParamDef::new("DOCK_SPEED", 0.1, 0.0, 1.0, "m/s"))
            .unwrap();
        p.register(ParamDef::new("SYSID_THISMAV", 1.0, 1.0, 255.0, ""))
            .unwrap();
        p
    }

    #[test]
    fn set_checks_range_and_finiteness() {
        let mut p = registry();
        assert_eq!(p.set("DOCK_SPEED", 0.5), Ok(0));
        assert_eq!(p.get("DOCK_SPEED"), Some(0.5));
        assert!(matches!(
            p.set("DOCK_SPEED", 2.0),
            Err(ParamError::OutOfRange { .. })
        ));
        assert!(matches!(
            p.set("DOCK_SPEED", f64::NAN),
            Err(ParamError::NotFinite { .. })
        ));
        assert!(matches!(p.set("NOPE", 1.0), Err(ParamError::Unknown(_))));
        assert_eq!(p.get("DOCK_SPEED"), Some(0.5), "failed sets change nothing");
    }

    #[test]
    fn names_are_checked() {
        let mut p = registry();
        assert!(matches!(
            p.register(ParamDef::new("A_NAME_OF_17_CHAR", 0.0, 0.0, 1.0, "")),
            Err(ParamError::BadName(_))
        ));
        assert!(matches!(
            p.register(ParamDef::new("DOCK_SPEED", 0.1, 0.0, 1.0, "")),
            Err(ParamError::Duplicate(_))
        ));
        assert!(p
            .register(ParamDef::new("EXACTLY_16_CHARS", 0.0, 0.0, 1.0, ""))
            .is_ok());
    }

    #[test]
    fn json_roundtrip_reports_unknown_and_rejected() {
        let mut p = registry();
        p.set("SYSID_THISMAV", 7.0).unwrap();
        let text = p.to_json();
        let mut q = registry();
        let r = q.load_json(&text).unwrap();
        assert_eq!(r.applied, 2);
        assert_eq!(q.get("SYSID_THISMAV"), Some(7.0));
        let r = q
            .load_json(r#"{"OLD_PARAM": 1.0, "DOCK_SPEED": 9.0}"#)
            .unwrap();
        assert_eq!(r.unknown, vec!["OLD_PARAM".to_owned()]);
        assert_eq!(r.rejected.len(), 1);
        assert!(q.load_json("[1, 2]").is_err());
    }
}
