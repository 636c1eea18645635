//! The ultrasonic stop (issue 9; the thesis's low obstacles, sec. 6.2): a detection within the
//! stop distance by a sensor facing the direction of travel, at a point the path ahead passes
//! too close to, stops the boat where it is, holds it there for a moment, and makes the
//! planner plan again. The detection itself is already in the map's proximity layer (thesis
//! 5.3.2), so the new path goes around it, and the same obstacle does not stop the boat again
//! while it follows that path past it. Readings below the proximity layer's lower limit
//! (0.15 m: the HC-SR04's unreliable near range, thesis 6.2.2) never stop it.
//!
//! It watches only the activities that travel in open water (transit, exploration, return
//! after exploring): during the dock approach, the final glide, docked and take-off the quay is
//! meant to be close.

use super::io::Activity;
use crate::frames::{wrap_pi, PoseNed, VelocityBody};
use crate::plan::PointNed;
use crate::sensors::Range;
use crate::time::Instant;
use std::time::Duration;

/// Parameters of the ultrasonic stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProximityStopParams {
    /// Off: readings only go into the map.
    pub enabled: bool,
    /// A reading nearer than this from its sensor (on the hull) stops the boat [m]. Below the
    /// proximity layer's 1 m limit, so what stopped the boat is also in the map.
    pub stop_distance_m: f64,
    /// Readings nearer than this are not trusted (the proximity layer's lower limit) [m].
    pub min_distance_m: f64,
    /// The detection blocks the path when the path ahead passes nearer to it than this [m]
    /// (hull radius plus a margin).
    pub path_clearance_m: f64,
    /// How far ahead along the path to look [m].
    pub lookahead_m: f64,
    /// A sensor faces the direction of travel when its axis is within this of the velocity's
    /// direction [rad].
    pub sector_rad: f64,
    /// Slower than this the boat is not travelling anywhere [m/s].
    pub min_speed_m_s: f64,
    /// How long the boat holds at the stop before the new path is followed.
    pub hold: Duration,
}

impl Default for ProximityStopParams {
    fn default() -> Self {
        Self {
            enabled: true,
            stop_distance_m: 0.5,
            min_distance_m: 0.15,
            path_clearance_m: crate::map::HULL_RADIUS_M + 0.05,
            lookahead_m: 2.0,
            sector_rad: 35f64.to_radians(),
            min_speed_m_s: 0.05,
            hold: Duration::from_millis(1500),
        }
    }
}

/// What the stop decides this cycle.
#[derive(Debug, Clone, PartialEq)]
pub enum StopDecision {
    /// Carry on.
    Clear,
    /// A detection just stopped the boat: hold at `at`, drop the path, and say `message`.
    Tripped {
        /// Where to hold.
        at: PoseNed,
        /// In words, for the operator.
        message: String,
    },
    /// Still holding at `at` after a trip.
    Holding {
        /// Where to hold.
        at: PoseNed,
    },
}

/// The ultrasonic stop's state.
#[derive(Debug, Clone, Default)]
pub struct ProximityStop {
    params: ProximityStopParams,
    holding: Option<(PoseNed, Instant)>,
    trips: u64,
}

/// Whether `activity` travels in open water (the stop watches it).
fn watched(activity: Activity) -> bool {
    matches!(
        activity,
        Activity::Transit | Activity::Explore | Activity::Return
    )
}

impl ProximityStop {
    /// A stop with `params`.
    #[must_use]
    pub fn new(params: ProximityStopParams) -> Self {
        Self {
            params,
            ..Self::default()
        }
    }

    /// Sets the stop distance [m] (parameter `PRX_STOP_DIST`): 0 turns the stop off (readings
    /// then only go into the map); negative or non-finite values are ignored.
    pub fn set_stop_distance(&mut self, distance_m: f64) {
        if distance_m.is_finite() && distance_m >= 0.0 {
            self.params.stop_distance_m = distance_m;
            self.params.enabled = distance_m > 0.0;
        }
    }

    /// The parameters in force.
    #[must_use]
    pub fn params(&self) -> &ProximityStopParams {
        &self.params
    }

    /// Stops so far.
    #[must_use]
    pub fn trips(&self) -> u64 {
        self.trips
    }

    /// Decides at `now` from the readings that arrived this cycle, the estimated `pose` and
    /// body-frame `velocity`, what the sequencer is doing and the path it follows (`None`: no
    /// path, every detection ahead blocks).
    pub fn check(
        &mut self,
        now: Instant,
        pose: PoseNed,
        velocity: VelocityBody,
        ranges: &[Range],
        activity: Activity,
        path: Option<&[PointNed]>,
    ) -> StopDecision {
        let p = self.params;
        if let Some((at, since)) = self.holding {
            if now.saturating_since(since) < p.hold && watched(activity) {
                return StopDecision::Holding { at };
            }
            self.holding = None;
        }
        let speed = velocity.u_mps.hypot(velocity.v_mps);
        if !p.enabled || !watched(activity) || speed < p.min_speed_m_s {
            return StopDecision::Clear;
        }
        // Direction of travel in the body frame, clockwise from the bow (as the mounts' yaw).
        let travel = velocity.v_mps.atan2(velocity.u_mps);
        let hit = ranges.iter().find_map(|r| {
            let d = r
                .distance_m
                .filter(|d| d.is_finite() && (p.min_distance_m..p.stop_distance_m).contains(d))?;
            let ahead = wrap_pi(r.mount.yaw_body_rad - travel).abs() <= p.sector_rad;
            (ahead && self.blocks(pose, detected_point(pose, r, d), path)).then_some((r, d))
        });
        let Some((r, d)) = hit else {
            return StopDecision::Clear;
        };
        self.trips += 1;
        self.holding = Some((pose, now));
        StopDecision::Tripped {
            at: pose,
            message: format!(
                "Obstacle: {} ultrasonic {d:.2} m in the direction of travel; stopped, replanning",
                r.mount.position.name()
            ),
        }
    }
}

/// Where reading `r` of distance `d` puts the obstacle, in NED.
fn detected_point(pose: PoseNed, r: &Range, d: f64) -> PointNed {
    let xb = r.mount.x_body_m + d * r.mount.yaw_body_rad.cos();
    let yb = r.mount.y_body_m + d * r.mount.yaw_body_rad.sin();
    let (s, c) = pose.psi_rad.sin_cos();
    PointNed::new(pose.x_m + c * xb - s * yb, pose.y_m + s * xb + c * yb)
}

/// Distance from `q` to the segment `a`-`b`.
fn segment_distance_m(q: PointNed, a: PointNed, b: PointNed) -> f64 {
    let (dx, dy) = (b.x_m - a.x_m, b.y_m - a.y_m);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((q.x_m - a.x_m) * dx + (q.y_m - a.y_m) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    q.distance_m(PointNed::new(a.x_m + t * dx, a.y_m + t * dy))
}

impl ProximityStop {
    /// True when the path ahead of `pose` passes nearer to `obstacle` than the clearance.
    fn blocks(&self, pose: PoseNed, obstacle: PointNed, path: Option<&[PointNed]>) -> bool {
        let p = self.params;
        let Some(points) = path.filter(|pts| pts.len() >= 2) else {
            return true;
        };
        let here = PointNed::new(pose.x_m, pose.y_m);
        points.windows(2).any(|w| {
            segment_distance_m(here, w[0], w[1]) <= p.lookahead_m
                && segment_distance_m(obstacle, w[0], w[1]) < p.path_clearance_m
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensors::{UltrasonicMount, UltrasonicPosition};

    fn reading(position: UltrasonicPosition, d: Option<f64>) -> Range {
        Range {
            stamp: Instant::ZERO,
            mount: UltrasonicMount::on_hull(position, 0.274),
            distance_m: d,
        }
    }

    fn forward(u: f64) -> VelocityBody {
        VelocityBody {
            u_mps: u,
            v_mps: 0.0,
            r_radps: 0.0,
        }
    }

    #[test]
    fn a_bow_detection_while_going_ahead_stops_and_holds_then_clears() {
        let mut s = ProximityStop::default();
        let pose = PoseNed::new(3.0, 4.0, 0.5);
        let t0 = Instant::from_secs_f64(10.0);
        let bow = [reading(UltrasonicPosition::Bow, Some(0.4))];
        match s.check(t0, pose, forward(0.3), &bow, Activity::Transit, None) {
            StopDecision::Tripped { at, message } => {
                assert_eq!(at, pose);
                assert!(
                    message.starts_with("Obstacle: bow ultrasonic 0.40 m"),
                    "{message}"
                );
            }
            other => panic!("{other:?}"),
        }
        // Held for 1.5 s whatever is read meanwhile, then clear again.
        let later = Instant::from_secs_f64(11.0);
        assert_eq!(
            s.check(later, pose, forward(0.0), &[], Activity::Transit, None),
            StopDecision::Holding { at: pose }
        );
        let after = Instant::from_secs_f64(11.6);
        assert_eq!(
            s.check(after, pose, forward(0.0), &[], Activity::Transit, None),
            StopDecision::Clear
        );
        assert_eq!(s.trips(), 1);
    }

    #[test]
    fn the_stop_distance_parameter_moves_the_trip_point_and_zero_turns_it_off() {
        let pose = PoseNed::new(3.0, 4.0, 0.0);
        let t0 = Instant::from_secs_f64(10.0);
        let bow = [reading(UltrasonicPosition::Bow, Some(0.8))];
        let trips = |d: f64| {
            let mut s = ProximityStop::default();
            s.set_stop_distance(d);
            let out = s.check(t0, pose, forward(0.3), &bow, Activity::Transit, None);
            (
                matches!(out, StopDecision::Tripped { .. }),
                s.params().stop_distance_m,
            )
        };
        // 0.8 m: beyond the default 0.5 m, inside 1.0 m.
        assert_eq!(trips(0.5), (false, 0.5));
        assert_eq!(trips(1.0), (true, 1.0));
        let (tripped, _) = trips(0.0);
        assert!(!tripped, "0 turns the stop off");
        // Nonsense values keep what was there (the default).
        assert_eq!(trips(-1.0), (false, 0.5));
        assert_eq!(trips(f64::NAN), (false, 0.5));
    }

    #[test]
    fn only_the_sensor_facing_the_travel_direction_counts() {
        let mut s = ProximityStop::default();
        let pose = PoseNed::default();
        let t = Instant::ZERO;
        // Going ahead: stern, port and starboard detections do not stop.
        for side in [
            UltrasonicPosition::Stern,
            UltrasonicPosition::Port,
            UltrasonicPosition::Starboard,
        ] {
            let r = [reading(side, Some(0.3))];
            assert_eq!(
                s.check(t, pose, forward(0.3), &r, Activity::Transit, None),
                StopDecision::Clear,
                "{side:?}"
            );
        }
        // Sliding to starboard (fixed mode): the starboard sensor stops it.
        let r = [reading(UltrasonicPosition::Starboard, Some(0.3))];
        let sideways = VelocityBody {
            u_mps: 0.02,
            v_mps: 0.2,
            r_radps: 0.0,
        };
        assert!(matches!(
            s.check(t, pose, sideways, &r, Activity::Transit, None),
            StopDecision::Tripped { .. }
        ));
    }

    #[test]
    fn far_readings_slow_boats_and_docking_activities_do_not_stop() {
        let pose = PoseNed::default();
        let t = Instant::ZERO;
        let near = [reading(UltrasonicPosition::Bow, Some(0.3))];
        let far = [
            reading(UltrasonicPosition::Bow, Some(0.6)),
            reading(UltrasonicPosition::Bow, None),
        ];
        let mut s = ProximityStop::default();
        assert_eq!(
            s.check(t, pose, forward(0.3), &far, Activity::Transit, None),
            StopDecision::Clear
        );
        assert_eq!(
            s.check(t, pose, forward(0.03), &near, Activity::Transit, None),
            StopDecision::Clear,
            "below 0.05 m/s the boat is not travelling"
        );
        for a in [
            Activity::Approach,
            Activity::Final,
            Activity::Docked,
            Activity::TakeOff,
            Activity::Hold,
        ] {
            assert_eq!(
                s.check(t, pose, forward(0.3), &near, a, None),
                StopDecision::Clear,
                "{a:?}"
            );
        }
        let mut off = ProximityStop::new(ProximityStopParams {
            enabled: false,
            ..ProximityStopParams::default()
        });
        assert_eq!(
            off.check(t, pose, forward(0.3), &near, Activity::Transit, None),
            StopDecision::Clear
        );
    }

    #[test]
    fn a_path_that_already_avoids_the_detection_is_not_stopped() {
        let mut s = ProximityStop::default();
        let pose = PoseNed::new(10.0, 10.0, 0.0);
        let bow = [reading(UltrasonicPosition::Bow, Some(0.4))];
        // The obstacle is at (10.674, 10): straight ahead.
        let through = [PointNed::new(10.0, 10.0), PointNed::new(14.0, 10.0)];
        let around = [
            PointNed::new(10.0, 10.0),
            PointNed::new(10.3, 11.0),
            PointNed::new(14.0, 11.0),
        ];
        assert!(matches!(
            s.check(
                Instant::ZERO,
                pose,
                forward(0.3),
                &bow,
                Activity::Transit,
                Some(&through)
            ),
            StopDecision::Tripped { .. }
        ));
        let mut s = ProximityStop::default();
        assert_eq!(
            s.check(
                Instant::ZERO,
                pose,
                forward(0.3),
                &bow,
                Activity::Transit,
                Some(&around)
            ),
            StopDecision::Clear
        );
    }

    #[test]
    fn the_pilot_stops_where_it_is_and_plans_around_the_detection() {
        use crate::allocation::Mode;
        use crate::pilot::{Event, Inputs, Pilot, PilotConfig, PoseMeasurement, Task};
        use crate::vessel::VesselParams;
        use crate::world::GridGeometry;
        let geometry = GridGeometry {
            rows: 200,
            cols: 200,
            resolution_m: 0.1,
            origin_ned: [0.0, 0.0],
        };
        let goal = Task::Goto {
            x_m: 17.0,
            y_m: 10.0,
            heading_rad: None,
        };
        let cfg = PilotConfig::new(geometry, VesselParams::default(), Mode::Fixed, vec![goal]);
        let mut pilot = Pilot::new(cfg).expect("pilot");
        // Poses moving north at 0.3 m/s for 3 s (external positioning at 50 Hz).
        let pose_at = |k: u32| PoseNed::new(10.0 + 0.3 * f64::from(k) * 0.02, 10.0, 0.0);
        let measured = |now: Instant, k: u32| Some(PoseMeasurement::new(now, pose_at(k)));
        let mut last = None;
        for k in 0..150 {
            let now = Instant::from_secs_f64(f64::from(k) * 0.02);
            let pose = measured(now, k);
            last = Some(pilot.step(
                now,
                &Inputs {
                    pose,
                    ..Inputs::default()
                },
            ));
        }
        let before = last.expect("stepped").telemetry;
        assert!(
            before.velocity.u_mps > 0.1,
            "estimated surge {}",
            before.velocity.u_mps
        );
        let now = Instant::from_secs_f64(3.0);
        let ranges = [Range {
            stamp: now,
            mount: UltrasonicMount::on_hull(UltrasonicPosition::Bow, 0.274),
            distance_m: Some(0.35),
        }];
        let out = pilot.step(
            now,
            &Inputs {
                ranges: &ranges,
                pose: measured(now, 150),
                ..Inputs::default()
            },
        );
        let said = out.events.iter().any(|e| {
            matches!(e, Event::Warning { message } if message.starts_with("Obstacle: bow ultrasonic 0.35 m"))
        });
        assert!(said, "{:?}", out.events);
        let sp = out.telemetry.setpoint.expect("a setpoint");
        let est = out.telemetry.pose;
        assert!(
            (sp.x_m - est.x_m).hypot(sp.y_m - est.y_m) < 1e-9,
            "holds where it is: setpoint {sp:?}, estimate {est:?}"
        );
        // Held for 1.5 s, then the new path keeps the hull clear of the detection.
        let obstacle = PointNed::new(est.x_m + 0.274 + 0.35, est.y_m);
        for k in 1..=100 {
            let now = Instant::from_secs_f64(3.0 + f64::from(k) * 0.02);
            pilot.step(
                now,
                &Inputs {
                    pose: measured(now, 150),
                    ..Inputs::default()
                },
            );
        }
        let path = pilot.navigation().path().expect("replanned");
        let nearest = path
            .points
            .windows(2)
            .map(|w| segment_distance_m(obstacle, w[0], w[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest >= crate::map::HULL_RADIUS_M,
            "the new path passes {nearest:.3} m from the detection (needs ≥ the hull radius)"
        );
    }
}
