//! The one place where MAVLink's units meet SI: degrees, degE7, centimetres, centidegrees,
//! millimetres ⇄ metres and radians. Nobody else converts.

/// Radians from degrees.
#[must_use]
pub fn deg_to_rad(deg: f64) -> f64 {
    deg.to_radians()
}

/// Degrees from radians.
#[must_use]
pub fn rad_to_deg(rad: f64) -> f64 {
    rad.to_degrees()
}

/// Radians from a MAVLink degE7 integer (latitude / longitude in `*_INT` messages).
#[must_use]
pub fn deg_e7_to_rad(deg_e7: i32) -> f64 {
    (f64::from(deg_e7) * 1e-7).to_radians()
}

/// A MAVLink degE7 integer from radians; `None` if not finite or out of the i32 range.
#[must_use]
pub fn rad_to_deg_e7(rad: f64) -> Option<i32> {
    let v = round(rad.to_degrees() * 1e7);
    if v.is_finite() && v >= f64::from(i32::MIN) && v <= f64::from(i32::MAX) {
        Some(v as i32)
    } else {
        None
    }
}

/// Metres from centimetres.
#[must_use]
pub fn cm_to_m(cm: f64) -> f64 {
    cm * 0.01
}

/// Centimetres from metres, rounded and saturated to the u16 range used by DISTANCE_SENSOR.
#[must_use]
pub fn m_to_cm_u16(m: f64) -> u16 {
    if m.is_nan() {
        return 0;
    }
    round((m * 100.0).clamp(0.0, f64::from(u16::MAX))) as u16
}

/// Metres from millimetres (LOCAL_POSITION / GLOBAL_POSITION_INT altitude).
#[must_use]
pub fn mm_to_m(mm: i32) -> f64 {
    f64::from(mm) * 1e-3
}

/// Millimetres from metres, rounded and saturated to i32.
#[must_use]
pub fn m_to_mm(m: f64) -> i32 {
    if m.is_nan() {
        return 0;
    }
    round((m * 1000.0).clamp(f64::from(i32::MIN), f64::from(i32::MAX))) as i32
}

/// Radians from centidegrees (e.g. GLOBAL_POSITION_INT.hdg).
#[must_use]
pub fn cdeg_to_rad(cdeg: f64) -> f64 {
    (cdeg * 0.01).to_radians()
}

/// Centidegrees in [0, 36000) from radians, as GLOBAL_POSITION_INT.hdg wants; 65535 (unknown)
/// for a non-finite input.
#[must_use]
pub fn rad_to_cdeg_heading(rad: f64) -> u16 {
    if !rad.is_finite() {
        return u16::MAX;
    }
    let cdeg = round(rad.to_degrees() * 100.0) as i64;
    cdeg.rem_euclid(36_000) as u16
}

/// Degrees from a MAVLink degE7 integer (what QGC `.plan` and `QGC WPL` files store).
#[must_use]
pub fn deg_e7_to_deg(deg_e7: i32) -> f64 {
    f64::from(deg_e7) * 1e-7
}

/// A MAVLink degE7 integer from degrees; `None` if not finite or out of the i32 range.
#[must_use]
pub fn deg_to_deg_e7(deg: f64) -> Option<i32> {
    to_i32(round(deg * 1e7))
}

/// Metres from the `m * 1e4` integer that MISSION_ITEM_INT uses for x / y in local frames.
#[must_use]
pub fn m_e4_to_m(m_e4: i32) -> f64 {
    f64::from(m_e4) * 1e-4
}

/// The `m * 1e4` integer of MISSION_ITEM_INT local x / y; `None` if not finite or out of range.
#[must_use]
pub fn m_to_m_e4(m: f64) -> Option<i32> {
    to_i32(round(m * 1e4))
}

fn to_i32(v: f64) -> Option<i32> {
    if v.is_finite() && v >= f64::from(i32::MIN) && v <= f64::from(i32::MAX) {
        Some(v as i32)
    } else {
        None
    }
}

/// Rounds half away from zero without `std` (the firmware has no libm); values beyond 2^52
/// are already integers and come back unchanged.
fn round(x: f64) -> f64 {
    if !x.is_finite() || x.abs() >= 4_503_599_627_370_496.0 {
        return x;
    }
    let t = x as i64 as f64;
    let frac = x - t;
    if frac >= 0.5 {
        t + 1.0
    } else if frac <= -0.5 {
        t - 1.0
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deg_e7_round_trips_within_one_unit() {
        for &d in &[
            0,
            1,
            -1,
            633_000_000,
            -1_799_999_999,
            1_800_000_000,
            104_000_000,
        ] {
            let back = rad_to_deg_e7(deg_e7_to_rad(d)).unwrap();
            assert!((i64::from(back) - i64::from(d)).abs() <= 1, "{d} -> {back}");
        }
        assert_eq!(rad_to_deg_e7(f64::NAN), None);
        assert_eq!(rad_to_deg_e7(1e9), None);
    }

    #[test]
    fn heading_centidegrees_wrap_to_positive() {
        assert_eq!(rad_to_cdeg_heading(-core::f64::consts::FRAC_PI_2), 27000);
        assert_eq!(rad_to_cdeg_heading(0.0), 0);
        assert_eq!(rad_to_cdeg_heading(f64::NAN), u16::MAX);
    }

    #[test]
    fn round_is_half_away_from_zero() {
        assert_eq!(round(2.5), 3.0);
        assert_eq!(round(-2.5), -3.0);
        assert_eq!(round(2.49), 2.0);
        assert_eq!(round(-0.2), 0.0);
        assert_eq!(round(1e300), 1e300);
    }

    #[test]
    fn distances_saturate_and_round() {
        assert_eq!(m_to_cm_u16(1.234), 123);
        assert_eq!(m_to_cm_u16(-1.0), 0);
        assert_eq!(m_to_cm_u16(1e9), u16::MAX);
        assert_eq!(m_to_mm(-0.0015), -2);
        assert!((cm_to_m(150.0) - 1.5).abs() < 1e-12);
    }

    #[test]
    fn deg_e7_and_m_e4_round_trip_exactly() {
        for &v in &[0, 1, -1, 633_000_000, -1_799_999_999, i32::MAX, i32::MIN] {
            assert_eq!(deg_to_deg_e7(deg_e7_to_deg(v)), Some(v), "degE7 {v}");
            assert_eq!(m_to_m_e4(m_e4_to_m(v)), Some(v), "mE4 {v}");
            assert_eq!(
                rad_to_deg_e7(deg_e7_to_rad(v)),
                Some(v),
                "degE7 via rad {v}"
            );
        }
        assert_eq!(deg_to_deg_e7(f64::INFINITY), None);
        assert_eq!(m_to_m_e4(1e9), None);
        assert_eq!(m_to_m_e4(1.23456), Some(12_346));
    }
}
