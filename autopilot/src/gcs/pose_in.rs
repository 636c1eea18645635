//! External positioning over MAVLink (a lab's motion capture, a GNSS-RTK companion, or the
//! simulator's ground truth): ODOMETRY, VISION_POSITION_ESTIMATE and ATT_POS_MOCAP to a pose in
//! the local NED frame. Only the horizontal pose is used (3-DOF model).

use crate::frames::{wrap_pi, PoseNed};
use mav_dialect::saucer::{MavFrame, MavMessage};

/// Why a pose message was not used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PoseRefused {
    /// ODOMETRY in a frame other than local NED / FRD.
    Frame,
    /// A field was NaN or infinite.
    NotFinite,
}

/// Heading [rad] of a unit quaternion `[w, x, y, z]` (body to NED), ZYX Euler yaw.
#[must_use]
pub fn yaw_of_quaternion(q: [f32; 4]) -> f64 {
    let [w, x, y, z] = q.map(f64::from);
    wrap_pi((2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z)))
}

/// The pose a message carries: `None` for other messages, `Some(Err)` for a pose message that
/// cannot be used.
#[must_use]
pub fn pose_of(m: &MavMessage) -> Option<Result<PoseNed, PoseRefused>> {
    let (x, y, psi) = match m {
        MavMessage::ODOMETRY(o) => {
            if !matches!(
                o.frame_id,
                MavFrame::MAV_FRAME_LOCAL_NED | MavFrame::MAV_FRAME_LOCAL_FRD
            ) {
                return Some(Err(PoseRefused::Frame));
            }
            (o.x, o.y, yaw_of_quaternion(o.q))
        }
        MavMessage::VISION_POSITION_ESTIMATE(v) => (v.x, v.y, f64::from(v.yaw)),
        MavMessage::ATT_POS_MOCAP(a) => (a.x, a.y, yaw_of_quaternion(a.q)),
        _ => return None,
    };
    let pose = PoseNed::new(f64::from(x), f64::from(y), wrap_pi(psi));
    Some(
        if pose.x_m.is_finite() && pose.y_m.is_finite() && pose.psi_rad.is_finite() {
            Ok(pose)
        } else {
            Err(PoseRefused::NotFinite)
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use mav_dialect::saucer::{ATT_POS_MOCAP_DATA, ODOMETRY_DATA, VISION_POSITION_ESTIMATE_DATA};

    fn quat_yaw(psi: f64) -> [f32; 4] {
        [(psi / 2.0).cos() as f32, 0.0, 0.0, (psi / 2.0).sin() as f32]
    }

    #[test]
    fn all_three_messages_give_the_pose() {
        let tol = 1e-5; // m and rad (f32 on the wire)
        for psi in [0.0, 1.0, -2.5, 3.1] {
            let odo = MavMessage::ODOMETRY(ODOMETRY_DATA {
                x: 1.5,
                y: -2.0,
                q: quat_yaw(psi),
                frame_id: MavFrame::MAV_FRAME_LOCAL_NED,
                ..ODOMETRY_DATA::DEFAULT
            });
            let mocap = MavMessage::ATT_POS_MOCAP(ATT_POS_MOCAP_DATA {
                x: 1.5,
                y: -2.0,
                q: quat_yaw(psi),
                ..ATT_POS_MOCAP_DATA::DEFAULT
            });
            let vision = MavMessage::VISION_POSITION_ESTIMATE(VISION_POSITION_ESTIMATE_DATA {
                x: 1.5,
                y: -2.0,
                yaw: psi as f32,
                ..VISION_POSITION_ESTIMATE_DATA::DEFAULT
            });
            for m in [odo, mocap, vision] {
                let p = pose_of(&m).unwrap().unwrap();
                assert!((p.x_m - 1.5).abs() < tol && (p.y_m + 2.0).abs() < tol);
                assert!(
                    wrap_pi(p.psi_rad - psi).abs() < tol,
                    "{psi} -> {}",
                    p.psi_rad
                );
            }
        }
    }

    #[test]
    fn wrong_frame_and_nan_are_refused_other_messages_ignored() {
        let odo = MavMessage::ODOMETRY(ODOMETRY_DATA {
            frame_id: MavFrame::MAV_FRAME_GLOBAL,
            ..ODOMETRY_DATA::DEFAULT
        });
        assert_eq!(pose_of(&odo), Some(Err(PoseRefused::Frame)));
        let nan = MavMessage::VISION_POSITION_ESTIMATE(VISION_POSITION_ESTIMATE_DATA {
            x: f32::NAN,
            ..VISION_POSITION_ESTIMATE_DATA::DEFAULT
        });
        assert_eq!(pose_of(&nan), Some(Err(PoseRefused::NotFinite)));
        let hb = MavMessage::HEARTBEAT(mav_dialect::saucer::HEARTBEAT_DATA::DEFAULT);
        assert_eq!(pose_of(&hb), None);
    }
}
