//! The SLAM pose source on a synthetic room (exact ray-segment intersection): tracked while the
//! lidar sees the room, lost after 1 s of blind revolutions or of silence, regained at the next
//! trusted revolution.

use super::*;
use crate::frames::{wrap_pi, PoseNed};
use crate::sensors::{Beam, Scan};
use crate::slam::{SlamConfig, Status};
use crate::time::Instant;
use crate::world::GridGeometry;

/// A 7 m × 5 m room with a 0.6 m box, as segments [x0, y0, x1, y1] [m].
const WALLS: [[f64; 4]; 8] = [
    [0.0, 0.0, 7.0, 0.0],
    [7.0, 0.0, 7.0, 5.0],
    [7.0, 5.0, 0.0, 5.0],
    [0.0, 5.0, 0.0, 0.0],
    [4.0, 1.0, 4.6, 1.0],
    [4.6, 1.0, 4.6, 1.6],
    [4.6, 1.6, 4.0, 1.6],
    [4.0, 1.6, 4.0, 1.0],
];

fn range_m(x: f64, y: f64, bearing: f64) -> Option<f64> {
    let (dy, dx) = bearing.sin_cos();
    WALLS
        .iter()
        .filter_map(|&[x0, y0, x1, y1]| {
            let (ex, ey) = (x1 - x0, y1 - y0);
            let den = dx * ey - dy * ex;
            if den.abs() < 1e-12 {
                return None;
            }
            let t = ((x0 - x) * ey - (y0 - y) * ex) / den;
            let u = ((x0 - x) * dy - (y0 - y) * dx) / den;
            (t > 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
        })
        .min_by(f64::total_cmp)
        .filter(|&t| t <= 6.0)
}

pub(crate) fn scan_at(pose: PoseNed, t_s: f64) -> Scan {
    let n = 360;
    Scan {
        stamp: Instant::from_secs_f64(t_s),
        beams: (0..n)
            .map(|k| {
                let a = wrap_pi(f64::from(k) * std::f64::consts::TAU / f64::from(n));
                Beam {
                    angle_body_rad: a,
                    range_m: range_m(pose.x_m, pose.y_m, pose.psi_rad + a),
                }
            })
            .collect(),
        range_min_m: 0.15,
        range_max_m: 6.0,
    }
}

pub(crate) fn chart() -> GridGeometry {
    GridGeometry::new(70, 50, 0.1, [0.0, 0.0])
}

/// Revolution period [s] (RPLidar A1 at 5.5 Hz).
pub(crate) const PERIOD_S: f64 = 0.18;

#[test]
fn a_moving_boat_is_tracked_within_5_cm_from_its_initial_pose() {
    let start = PoseNed::new(2.0, 2.5, 0.3);
    let mut tr = SlamTracker::new(&chart(), start, SlamConfig::default(), Instant::ZERO).unwrap();
    assert_eq!(tr.initial_pose(), start);
    let mut worst_m: f64 = 0.0;
    for k in 0..30 {
        let t = f64::from(k) * PERIOD_S;
        // 0.1 m/s north and 0.05 rad/s: the hint is the true pose (a perfect observer).
        let truth = PoseNed::new(2.0 + 0.1 * t, 2.5, 0.3 + 0.05 * t);
        let r = tr.revolution(&scan_at(truth, t), Some(truth));
        let m = r.measurement.expect("trusted");
        assert_eq!(m.stamp, Instant::from_secs_f64(t));
        worst_m = worst_m.max(m.pose.distance_m(truth));
        assert_eq!(r.event, None);
        assert_eq!(tr.check(Instant::from_secs_f64(t)), None);
    }
    // Exact ranges on 4 cm SLAM cells: within 5 cm [m] (30 mm seen; the runner calls 25 cm
    // diverged).
    assert!(worst_m < 0.05, "{worst_m} m");
    assert!(!tr.is_lost());
}

#[test]
fn blind_revolutions_lose_track_after_1_s_and_a_seen_room_regains_it() {
    let p = PoseNed::new(2.0, 2.5, 0.0);
    let mut tr = SlamTracker::new(&chart(), p, SlamConfig::default(), Instant::ZERO).unwrap();
    let mut t = 0.0;
    for _ in 0..5 {
        assert!(tr.revolution(&scan_at(p, t), None).measurement.is_some());
        t += PERIOD_S;
    }
    let last_trusted = t - PERIOD_S;
    let mut lost = None;
    while lost.is_none() && t < 5.0 {
        let mut blind = scan_at(p, t);
        blind.beams.iter_mut().for_each(|b| b.range_m = None);
        let r = tr.revolution(&blind, None);
        assert_eq!(r.measurement, None, "a blind revolution is no pose");
        assert_eq!(r.outcome.status, Status::TooFewBeams);
        lost = tr.check(Instant::from_secs_f64(t)).map(|e| (t, e));
        t += PERIOD_S;
    }
    let (at, e) = lost.expect("lost");
    // Lost at the first revolution more than 1 s after the last trusted one (±1 period) [s].
    assert!(
        at - last_trusted > SlamTracker::LOST_AFTER_S
            && at - last_trusted <= SlamTracker::LOST_AFTER_S + PERIOD_S + 1e-9,
        "{at} s"
    );
    assert!(matches!(
        e,
        TrackEvent::Lost {
            last: Some(Status::TooFewBeams),
            ..
        }
    ));
    assert!(e.describe().contains("too_few_beams"), "{}", e.describe());
    assert!(tr.is_lost());
    assert_eq!(tr.check(Instant::from_secs_f64(t)), None, "said once");
    let r = tr.revolution(&scan_at(p, t), None);
    assert!(r.measurement.is_some());
    let Some(TrackEvent::Regained { lost_s }) = r.event else {
        panic!("{:?}", r.event)
    };
    assert!((lost_s - (t - at)).abs() < 1e-6, "{lost_s} s");
    assert!(!tr.is_lost());
}

#[test]
fn a_silent_lidar_loses_track_and_odd_input_gives_no_pose() {
    let p = PoseNed::new(2.0, 2.5, 0.0);
    let mut tr = SlamTracker::new(&chart(), p, SlamConfig::default(), Instant::ZERO).unwrap();
    assert!(tr.revolution(&scan_at(p, 0.5), None).measurement.is_some());
    assert_eq!(
        tr.check(Instant::from_secs_f64(1.5)),
        None,
        "1.0 s: not yet"
    );
    let e = tr.check(Instant::from_secs_f64(1.52)).expect("lost");
    assert!(
        matches!(e, TrackEvent::Lost { last: None, untrusted_s } if (untrusted_s - 1.02).abs() < 1e-6)
    );
    assert!(
        e.describe().contains("no revolution came in"),
        "{}",
        e.describe()
    );
    // A revolution stamped before the last one is not matched.
    assert_eq!(tr.revolution(&scan_at(p, 0.3), None).measurement, None);
    // Non-finite ranges and hints: no panic, no pose from the garbage.
    let mut odd = scan_at(p, 2.0);
    odd.beams
        .iter_mut()
        .for_each(|b| b.range_m = Some(f64::NAN));
    let nan = PoseNed::new(f64::NAN, 0.0, 0.0);
    assert_eq!(tr.revolution(&odd, Some(nan)).measurement, None);
    // A non-finite initial pose is refused.
    assert!(SlamTracker::new(&chart(), nan, SlamConfig::default(), Instant::ZERO).is_err());
}

#[test]
fn a_kidnapped_boat_jumps_is_never_trusted_and_loses_track() {
    // Tracked at p, then the revolutions come from 1.5 m east while the prediction stays at p
    // (SLAM diverged from the truth, or the boat was moved): every match is a jump beyond
    // SlamConfig::max_jump_m (0.5 m) or a poor one, none is trusted, lost after 1 s.
    let p = PoseNed::new(2.0, 2.0, 0.0);
    let mut tr = SlamTracker::new(&chart(), p, SlamConfig::default(), Instant::ZERO).unwrap();
    let mut t = 0.0;
    for _ in 0..5 {
        assert!(tr.revolution(&scan_at(p, t), Some(p)).measurement.is_some());
        t += PERIOD_S;
    }
    let moved = PoseNed::new(2.0, 3.5, 0.0);
    let mut lost = None;
    while lost.is_none() && t < 4.0 {
        let r = tr.revolution(&scan_at(moved, t), Some(p));
        assert_eq!(r.measurement, None, "{:?}", r.outcome.status);
        assert!(!r.outcome.status.is_ok());
        lost = tr.check(Instant::from_secs_f64(t));
        t += PERIOD_S;
    }
    assert!(
        matches!(lost, Some(TrackEvent::Lost { untrusted_s, last: Some(_) }) if untrusted_s > 1.0),
        "{lost:?}"
    );
}
