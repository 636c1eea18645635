//! Telemetry messages built from a [`VehicleState`] snapshot (PROTOCOL.md "Telemetry"). All
//! unit conversions go through `mav_dialect::units`; positions through the geodetic origin.

use super::core::LinkStats;
use super::modes::Mode;
use super::vehicle::{VehicleState, PATH_POINTS};
use crate::sensors::{Range, Scan, UltrasonicPosition};
use mav_dialect::saucer::*;
use mav_dialect::units;
use mission::{FlatEarth, PointNed};
use std::time::Duration;

/// The geodetic origin of the local frame (GPS_GLOBAL_ORIGIN).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Origin {
    /// Flat-earth converter around the origin.
    pub geo: FlatEarth,
    /// Altitude AMSL [m].
    pub alt_m: f64,
}

impl Origin {
    /// lat/lon degE7 of a local point (`None` if not representable).
    #[must_use]
    pub fn deg_e7(&self, p: PointNed) -> Option<(i32, i32)> {
        let (lat, lon) = self.geo.to_geodetic(p);
        Some((units::rad_to_deg_e7(lat)?, units::rad_to_deg_e7(lon)?))
    }
}

fn ms(now: Duration) -> u32 {
    (now.as_millis() % (u128::from(u32::MAX) + 1)) as u32
}

/// HEARTBEAT: surface boat, generic autopilot, custom mode enabled, armed bit, honest state.
#[must_use]
pub fn heartbeat(v: &VehicleState) -> MavMessage {
    let mut base = MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED;
    if v.armed {
        base |= MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED;
    }
    if matches!(
        v.mode,
        Mode::Auto | Mode::Guided | Mode::Dock | Mode::Return | Mode::Explore
    ) {
        base |= MavModeFlag::MAV_MODE_FLAG_AUTO_ENABLED | MavModeFlag::MAV_MODE_FLAG_GUIDED_ENABLED;
    }
    if v.mode == Mode::Manual {
        base |= MavModeFlag::MAV_MODE_FLAG_MANUAL_INPUT_ENABLED;
    }
    let status = if !v.pose_valid {
        MavState::MAV_STATE_CRITICAL
    } else if v.armed {
        MavState::MAV_STATE_ACTIVE
    } else {
        MavState::MAV_STATE_STANDBY
    };
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: v.mode.custom_mode(),
        mavtype: MavType::MAV_TYPE_SURFACE_BOAT,
        autopilot: MavAutopilot::MAV_AUTOPILOT_GENERIC,
        base_mode: base,
        system_status: status,
        mavlink_version: 3,
    })
}

/// Velocity in NED [m/s] from the body velocity and heading.
fn velocity_ned(v: &VehicleState) -> (f64, f64) {
    let (s, c) = v.pose.psi_rad.sin_cos();
    let u = v.velocity_body.u_mps;
    let w = v.velocity_body.v_mps;
    (c * u - s * w, s * u + c * w)
}

/// GLOBAL_POSITION_INT (`None` without an origin or a valid pose: QGC would place the boat
/// at 0°, 0°).
#[must_use]
pub fn global_position(v: &VehicleState, o: &Origin, now: Duration) -> Option<MavMessage> {
    if !v.pose_valid {
        return None;
    }
    let (lat, lon) = o.deg_e7(PointNed::new(v.pose.x_m, v.pose.y_m))?;
    let (vn, ve) = velocity_ned(v);
    let cm = |x: f64| (x * 100.0).round().clamp(-32768.0, 32767.0) as i16;
    Some(MavMessage::GLOBAL_POSITION_INT(GLOBAL_POSITION_INT_DATA {
        time_boot_ms: ms(now),
        lat,
        lon,
        alt: units::m_to_mm(o.alt_m),
        relative_alt: 0,
        vx: cm(vn),
        vy: cm(ve),
        vz: 0,
        hdg: units::rad_to_cdeg_heading(v.pose.psi_rad),
    }))
}

/// ATTITUDE (roll and pitch are not estimated on a 3-DOF boat: 0).
#[must_use]
pub fn attitude(v: &VehicleState, now: Duration) -> MavMessage {
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: ms(now),
        yaw: v.pose.psi_rad as f32,
        yawspeed: v.velocity_body.r_radps as f32,
        ..ATTITUDE_DATA::default()
    })
}

/// MAP_PATH with the planned path (local NED; `count` 0 = no path, unused entries NaN).
#[must_use]
pub fn map_path(v: &VehicleState, now: Duration) -> MavMessage {
    let mut d = MAP_PATH_DATA {
        time_boot_ms: ms(now),
        x: [f32::NAN; PATH_POINTS],
        y: [f32::NAN; PATH_POINTS],
        count: 0,
    };
    for (i, p) in v.path.iter().take(PATH_POINTS).enumerate() {
        d.x[i] = p.north_m as f32;
        d.y[i] = p.east_m as f32;
        d.count += 1;
    }
    MavMessage::MAP_PATH(d)
}

/// LOCAL_POSITION_NED.
#[must_use]
pub fn local_position(v: &VehicleState, now: Duration) -> MavMessage {
    let (vn, ve) = velocity_ned(v);
    MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
        time_boot_ms: ms(now),
        x: v.pose.x_m as f32,
        y: v.pose.y_m as f32,
        z: 0.0,
        vx: vn as f32,
        vy: ve as f32,
        vz: 0.0,
    })
}

/// VFR_HUD.
#[must_use]
pub fn vfr_hud(v: &VehicleState) -> MavMessage {
    let (vn, ve) = velocity_ned(v);
    let heading_deg = f64::from(units::rad_to_cdeg_heading(v.pose.psi_rad) % 36_000) / 100.0;
    MavMessage::VFR_HUD(VFR_HUD_DATA {
        airspeed: 0.0,
        groundspeed: vn.hypot(ve) as f32,
        alt: 0.0,
        climb: 0.0,
        heading: heading_deg.round() as i16,
        throttle: (v.throttle.clamp(0.0, 1.0) * 100.0).round() as u16,
    })
}

fn millivolts(v: f64) -> u16 {
    if v.is_finite() {
        (v * 1000.0).round().clamp(0.0, 65_534.0) as u16
    } else {
        u16::MAX
    }
}

/// SYS_STATUS: the comm drop rate [%·100] and error count from the decoder, the control
/// cycle's load and the error counters of [`super::health`] (its docs say which is which).
#[must_use]
pub fn sys_status(v: &VehicleState, stats: &LinkStats) -> MavMessage {
    let (frames, dropped) = (stats.decode.frames, stats.decode.dropped);
    let errors = super::health::error_counts(&stats.cycle, &stats.queues);
    let present = MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_LASER_POSITION
        | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_BATTERY;
    let mut health = present;
    if v.scan.is_none() {
        health.remove(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_LASER_POSITION);
    }
    let total = frames + dropped;
    let rate = (dropped * 10_000)
        .checked_div(total)
        .map_or(0, |r| r as u16);
    MavMessage::SYS_STATUS(SYS_STATUS_DATA {
        onboard_control_sensors_present: present,
        onboard_control_sensors_enabled: present,
        onboard_control_sensors_health: health,
        voltage_battery: millivolts(v.battery_voltage_v),
        current_battery: -1,
        drop_rate_comm: rate,
        errors_comm: u16::try_from(dropped).unwrap_or(u16::MAX),
        load: stats.cycle.load_permille,
        errors_count1: errors[0],
        errors_count2: errors[1],
        errors_count3: errors[2],
        errors_count4: errors[3],
        battery_remaining: -1,
        ..SYS_STATUS_DATA::default()
    })
}

/// BATTERY_STATUS (only the pack voltage is measured).
#[must_use]
pub fn battery(v: &VehicleState) -> MavMessage {
    let mut voltages = [u16::MAX; 10];
    voltages[0] = millivolts(v.battery_voltage_v);
    MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
        current_consumed: -1,
        energy_consumed: -1,
        temperature: i16::MAX,
        voltages,
        current_battery: -1,
        id: 0,
        battery_function: MavBatteryFunction::MAV_BATTERY_FUNCTION_PROPULSION,
        battery_remaining: -1,
        ..BATTERY_STATUS_DATA::default()
    })
}

/// HOME_POSITION of a local home point.
#[must_use]
pub fn home_position(home: PointNed, o: &Origin) -> Option<MavMessage> {
    let (lat, lon) = o.deg_e7(home)?;
    Some(MavMessage::HOME_POSITION(HOME_POSITION_DATA {
        latitude: lat,
        longitude: lon,
        altitude: units::m_to_mm(o.alt_m),
        x: home.north_m as f32,
        y: home.east_m as f32,
        z: 0.0,
        q: [1.0, 0.0, 0.0, 0.0],
        ..HOME_POSITION_DATA::default()
    }))
}

/// GPS_GLOBAL_ORIGIN.
#[must_use]
pub fn gps_origin(o: &Origin) -> Option<MavMessage> {
    let (lat, lon) = o.deg_e7(PointNed::new(0.0, 0.0))?;
    Some(MavMessage::GPS_GLOBAL_ORIGIN(GPS_GLOBAL_ORIGIN_DATA {
        latitude: lat,
        longitude: lon,
        altitude: units::m_to_mm(o.alt_m),
        time_usec: 0,
    }))
}

/// EXTENDED_SYS_STATE (a boat has no landed state: undefined).
#[must_use]
pub fn extended_sys_state() -> MavMessage {
    MavMessage::EXTENDED_SYS_STATE(EXTENDED_SYS_STATE_DATA::default())
}

/// MISSION_CURRENT with total, state and the three plan ids.
#[must_use]
pub fn mission_current(v: &VehicleState, total: u16, ids: [u32; 3]) -> MavMessage {
    let state = if total == 0 {
        MissionState::MISSION_STATE_NO_MISSION
    } else if v.mission_active {
        MissionState::MISSION_STATE_ACTIVE
    } else if v.mission_seq == 0 {
        MissionState::MISSION_STATE_NOT_STARTED
    } else {
        MissionState::MISSION_STATE_PAUSED
    };
    MavMessage::MISSION_CURRENT(MISSION_CURRENT_DATA {
        seq: v.mission_seq,
        total,
        mission_state: state,
        mission_mode: u8::from(v.mode == Mode::Auto),
        mission_id: ids[0],
        fence_id: ids[1],
        rally_points_id: ids[2],
    })
}

/// DISTANCE_SENSOR for one ultrasonic reading (orientation from its mounting).
#[must_use]
pub fn distance_sensor(r: &Range, id: u8, now: Duration) -> MavMessage {
    let orientation = match r.mount.position {
        UltrasonicPosition::Bow => MavSensorOrientation::MAV_SENSOR_ROTATION_NONE,
        UltrasonicPosition::Stern => MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_180,
        UltrasonicPosition::Port => MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_270,
        UltrasonicPosition::Starboard => MavSensorOrientation::MAV_SENSOR_ROTATION_YAW_90,
    };
    let (sz, cz) = (r.mount.yaw_body_rad * 0.5).sin_cos();
    MavMessage::DISTANCE_SENSOR(DISTANCE_SENSOR_DATA {
        time_boot_ms: ms(now),
        min_distance: units::m_to_cm_u16(r.mount.range_min_m),
        max_distance: units::m_to_cm_u16(r.mount.range_max_m),
        // No echo: just beyond max (MAVLink: > max_distance means no object detected).
        current_distance: r.distance_m.map_or(
            units::m_to_cm_u16(r.mount.range_max_m).saturating_add(1),
            units::m_to_cm_u16,
        ),
        mavtype: MavDistanceSensor::MAV_DISTANCE_SENSOR_ULTRASOUND,
        id,
        orientation,
        covariance: u8::MAX,
        horizontal_fov: (2.0 * r.mount.half_cone_rad) as f32,
        vertical_fov: (2.0 * r.mount.half_cone_rad) as f32,
        quaternion: [cz as f32, 0.0, 0.0, sz as f32],
        signal_quality: 0,
    })
}

/// OBSTACLE_DISTANCE: 72 sectors of 5° from the bow, clockwise, nearest return per sector.
#[must_use]
pub fn obstacle_distance(s: &Scan, now: Duration) -> MavMessage {
    let max_cm = units::m_to_cm_u16(s.range_max_m);
    let mut distances = [u16::MAX; 72];
    for b in &s.beams {
        let deg = units::rad_to_deg(crate::frames::wrap_pi(b.angle_body_rad)).rem_euclid(360.0);
        let i = ((deg / 5.0) as usize).min(71);
        let d = b
            .range_m
            .map_or(max_cm.saturating_add(1), units::m_to_cm_u16);
        distances[i] = distances[i].min(d);
    }
    MavMessage::OBSTACLE_DISTANCE(OBSTACLE_DISTANCE_DATA {
        time_usec: now.as_micros() as u64,
        distances,
        min_distance: units::m_to_cm_u16(s.range_min_m),
        max_distance: max_cm,
        sensor_type: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
        increment: 5,
        increment_f: 5.0,
        angle_offset: 0.0,
        frame: MavFrame::MAV_FRAME_BODY_FRD,
    })
}

/// STATUSTEXT lines for `text`, chunked at 50 characters with a shared id (MAVLink 2 extension).
#[must_use]
pub fn status_text(severity: u8, text: &str, id: u16) -> Vec<MavMessage> {
    let sev = match severity {
        0 => MavSeverity::MAV_SEVERITY_EMERGENCY,
        1 => MavSeverity::MAV_SEVERITY_ALERT,
        2 => MavSeverity::MAV_SEVERITY_CRITICAL,
        3 => MavSeverity::MAV_SEVERITY_ERROR,
        4 => MavSeverity::MAV_SEVERITY_WARNING,
        5 => MavSeverity::MAV_SEVERITY_NOTICE,
        6 => MavSeverity::MAV_SEVERITY_INFO,
        _ => MavSeverity::MAV_SEVERITY_DEBUG,
    };
    let bytes = text.as_bytes();
    let chunks: Vec<&[u8]> = if bytes.is_empty() {
        vec![&[][..]]
    } else {
        bytes.chunks(50).collect()
    };
    let multi = chunks.len() > 1;
    chunks
        .into_iter()
        .enumerate()
        .map(|(i, c)| {
            let mut arr = [0u8; 50];
            arr[..c.len()].copy_from_slice(c);
            MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity: sev,
                text: arr.into(),
                id: if multi { id } else { 0 },
                chunk_seq: i as u8,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::PoseNed;

    fn origin() -> Origin {
        Origin {
            geo: FlatEarth::new(units::deg_to_rad(63.44), units::deg_to_rad(10.40)),
            alt_m: 0.0,
        }
    }

    #[test]
    fn map_path_carries_the_path_and_reaches_a_view() {
        let mut v = VehicleState::at(PoseNed::default());
        v.path = (0..20).map(|i| PointNed::new(f64::from(i), 2.0)).collect();
        let m = map_path(&v, Duration::from_millis(1500));
        let MavMessage::MAP_PATH(p) = &m else {
            panic!()
        };
        assert_eq!(p.count, 16, "at most 16 points");
        assert_eq!((p.x[15], p.y[15]), (15.0, 2.0));
        let mut view = crate::view::model::ViewModel::default();
        view.apply(&m);
        assert_eq!(view.telemetry().path.len(), 16);
        // No path: count 0, NaN padding, and the view's path is cleared.
        v.path = vec![PointNed::new(1.0, 1.0)];
        let MavMessage::MAP_PATH(one) = map_path(&v, Duration::ZERO) else {
            panic!()
        };
        assert_eq!(one.count, 1);
        assert!(one.x[1].is_nan() && one.y[15].is_nan());
        v.path.clear();
        view.apply(&map_path(&v, Duration::ZERO));
        assert!(view.telemetry().path.is_empty());
    }

    #[test]
    fn global_position_is_north_of_origin() {
        let v = VehicleState::at(PoseNed::new(111.32, 0.0, std::f64::consts::FRAC_PI_2));
        let MavMessage::GLOBAL_POSITION_INT(g) =
            global_position(&v, &origin(), Duration::ZERO).unwrap()
        else {
            panic!()
        };
        // 111.32 m north ≈ 0.001° (WGS84 equatorial radius): 10 000 degE7 within 2 units.
        assert!((g.lat - 634_410_000).abs() <= 2, "lat {}", g.lat);
        assert_eq!(g.lon, 104_000_000);
        assert_eq!(g.hdg, 9000);
    }

    #[test]
    fn heartbeat_is_honest() {
        let mut v = VehicleState::at(PoseNed::default());
        let MavMessage::HEARTBEAT(h) = heartbeat(&v) else {
            panic!()
        };
        assert_eq!(h.mavtype, MavType::MAV_TYPE_SURFACE_BOAT);
        assert!(!h
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED));
        assert_eq!(h.system_status, MavState::MAV_STATE_STANDBY);
        v.armed = true;
        let MavMessage::HEARTBEAT(h) = heartbeat(&v) else {
            panic!()
        };
        assert!(h
            .base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED));
        assert_eq!(h.custom_mode, Mode::Hold.custom_mode());
    }

    #[test]
    fn status_text_chunks() {
        let long = "x".repeat(120);
        let parts = status_text(6, &long, 7);
        assert_eq!(parts.len(), 3);
        let MavMessage::STATUSTEXT(s) = &parts[2] else {
            panic!()
        };
        assert_eq!((s.id, s.chunk_seq), (7, 2));
        let one = status_text(6, "Dock: complete", 7);
        let MavMessage::STATUSTEXT(s) = &one[0] else {
            panic!()
        };
        assert_eq!(s.id, 0);
        assert_eq!(s.text.to_str().unwrap(), "Dock: complete");
    }
}
