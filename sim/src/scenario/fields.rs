//! Typed reads of TOML values that name the offending field in every error.

use super::ScenarioError;
use toml::Value;

/// `Field` error for `field` with a reason.
pub(crate) fn bad(field: &str, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::Field {
        field: field.to_string(),
        reason: reason.into(),
    }
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date-time",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

/// A finite number (integer or float).
pub(crate) fn number(field: &str, v: &Value) -> Result<f64, ScenarioError> {
    let x = match v {
        Value::Float(f) => *f,
        Value::Integer(i) => *i as f64,
        other => {
            return Err(bad(
                field,
                format!("expected a number, found {}", type_name(other)),
            ))
        }
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(bad(field, format!("must be finite, found {x}")))
    }
}

/// A number strictly greater than zero.
pub(crate) fn positive(field: &str, v: &Value) -> Result<f64, ScenarioError> {
    let x = number(field, v)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(bad(field, format!("must be > 0, found {x}")))
    }
}

/// A number in [lo, hi].
pub(crate) fn in_range(field: &str, v: &Value, lo: f64, hi: f64) -> Result<f64, ScenarioError> {
    let x = number(field, v)?;
    if (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(bad(
            field,
            format!("must be within [{lo}, {hi}], found {x}"),
        ))
    }
}

/// An array of exactly `N` numbers.
pub(crate) fn numbers<const N: usize>(field: &str, v: &Value) -> Result<[f64; N], ScenarioError> {
    let Value::Array(a) = v else {
        return Err(bad(
            field,
            format!("expected an array of {N} numbers, found {}", type_name(v)),
        ));
    };
    if a.len() != N {
        return Err(bad(
            field,
            format!("expected {N} numbers, found {}", a.len()),
        ));
    }
    let mut out = [0.0; N];
    for (i, (o, x)) in out.iter_mut().zip(a).enumerate() {
        *o = number(&format!("{field}[{i}]"), x)?;
    }
    Ok(out)
}

/// A string.
pub(crate) fn string<'a>(field: &str, v: &'a Value) -> Result<&'a str, ScenarioError> {
    v.as_str()
        .ok_or_else(|| bad(field, format!("expected a string, found {}", type_name(v))))
}

/// A boolean.
pub(crate) fn boolean(field: &str, v: &Value) -> Result<bool, ScenarioError> {
    v.as_bool().ok_or_else(|| {
        bad(
            field,
            format!("expected true or false, found {}", type_name(v)),
        )
    })
}

/// A non-negative integer.
pub(crate) fn unsigned(field: &str, v: &Value) -> Result<u64, ScenarioError> {
    match v {
        Value::Integer(i) => {
            u64::try_from(*i).map_err(|_| bad(field, format!("must be ≥ 0, found {i}")))
        }
        other => Err(bad(
            field,
            format!("expected an integer, found {}", type_name(other)),
        )),
    }
}

/// A table.
pub(crate) fn table<'a>(field: &str, v: &'a Value) -> Result<&'a toml::Table, ScenarioError> {
    v.as_table()
        .ok_or_else(|| bad(field, format!("expected a table, found {}", type_name(v))))
}

/// Rejects keys outside `known` (a typo must not silently fall back to a default).
pub(crate) fn only_known(
    prefix: &str,
    t: &toml::Table,
    known: &[&str],
) -> Result<(), ScenarioError> {
    for k in t.keys() {
        if !known.contains(&k.as_str()) {
            let name = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            return Err(bad(
                &name,
                format!("unknown key (known: {})", known.join(", ")),
            ));
        }
    }
    Ok(())
}
