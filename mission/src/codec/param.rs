//! Parameter checks of MISSION_ITEM_INT fields: each failure names its MAV_MISSION_INVALID_PARAMn.

use crate::item::Setting;
use crate::rejection::Rejection;
use crate::wire::MissionResult;
use mav_dialect::units;

pub(super) fn finite(v: f32, result: MissionResult, what: &str) -> Result<f64, Rejection> {
    if v.is_finite() {
        Ok(f64::from(v))
    } else {
        Err(Rejection::new(
            result,
            format!("{what} must be a finite number, got {v}"),
        ))
    }
}

pub(super) fn non_negative(v: f32, result: MissionResult, what: &str) -> Result<f64, Rejection> {
    let x = finite(v, result, what)?;
    if x < 0.0 {
        return Err(Rejection::new(
            result,
            format!("{what} must be ≥ 0, got {x}"),
        ));
    }
    Ok(x)
}

pub(super) fn integer(
    v: f32,
    min: i64,
    max: i64,
    result: MissionResult,
    what: &str,
) -> Result<i64, Rejection> {
    let x = finite(v, result, what)?;
    if x.fract() != 0.0 || x < min as f64 || x > max as f64 {
        return Err(Rejection::new(
            result,
            format!("{what} must be a whole number in {min}..={max}, got {x}"),
        ));
    }
    Ok(x as i64)
}

pub(super) fn group(v: f32) -> Result<u8, Rejection> {
    Ok(integer(v, 0, 255, MissionResult::InvalidParam2, "inclusion group")? as u8)
}

/// A heading parameter: NaN = free, finite degrees → radians, ±inf refused (param4).
pub(super) fn yaw(v: f32) -> Result<Option<f64>, Rejection> {
    if v.is_nan() {
        return Ok(None);
    }
    finite(v, MissionResult::InvalidParam4, "heading (param4)")
        .map(|deg| Some(units::deg_to_rad(deg)))
}

pub(super) fn setting(
    v: f32,
    result: MissionResult,
    what: &str,
    max: f64,
) -> Result<Setting, Rejection> {
    let x = finite(v, result, what)?;
    match x {
        -1.0 => Ok(Setting::Unchanged),
        -2.0 => Ok(Setting::Default),
        x if (0.0..=max).contains(&x) => Ok(Setting::Value(x)),
        x => Err(Rejection::new(
            result,
            format!("{what} must be -1 (unchanged), -2 (default) or 0..={max}, got {x}"),
        )),
    }
}

pub(super) fn setting_value(s: Setting) -> f32 {
    match s {
        Setting::Unchanged => -1.0,
        Setting::Default => -2.0,
        Setting::Value(v) => v as f32,
    }
}
