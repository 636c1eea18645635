//! [`OnboardSlam`]: the SLAM pose source as [`super::PilotVehicle`] runs it (`POSE_SOURCE = 1`).
//! SLAM starts at the first lidar revolution, its frame placed at the pilot's current estimate
//! if it has one (switched over from external positioning), else at the start pose (the
//! daemon's `--start`, the bundled map's start, or the chart's origin). Each revolution is
//! matched with the observer's prediction as the odometry hint (the thrust that went out
//! drives its motion model); a trusted one is the cycle's pose measurement. What happens is
//! said in STATUSTEXT lines ([`SlamStep::texts`]); losing track is a failsafe the vehicle acts
//! on ([`SlamStep::lost`]). Pure: the time and the inputs come in as values.

use crate::actuation::ThrusterCommand;
use crate::frames::PoseNed;
use crate::pilot::{Pilot, PoseMeasurement};
use crate::pose_source::{observer_hint, SlamTracker, TrackEvent};
use crate::sensors::Scan;
use crate::slam::SlamConfig;
use crate::time::Instant;

/// MAV_SEVERITY_CRITICAL.
const CRITICAL: u8 = 2;
/// MAV_SEVERITY_INFO.
const INFO: u8 = 6;

/// What one control cycle of the SLAM source gave.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlamStep {
    /// The pose measurement of a trusted revolution.
    pub measurement: Option<PoseMeasurement>,
    /// STATUSTEXT lines (severity, text).
    pub texts: Vec<(u8, String)>,
    /// SLAM lost track this cycle (the vehicle stops and holds).
    pub lost: bool,
}

/// SLAM on board.
#[derive(Debug, Clone)]
pub struct OnboardSlam {
    config: SlamConfig,
    start: PoseNed,
    tracker: Option<SlamTracker>,
    setup_failed: bool,
}

impl OnboardSlam {
    /// SLAM with `config`, its frame placed at `start` unless the pilot has an estimate when
    /// the first revolution comes.
    #[must_use]
    pub fn new(start: PoseNed, config: SlamConfig) -> Self {
        Self {
            config,
            start,
            tracker: None,
            setup_failed: false,
        }
    }

    /// The tracker, once SLAM has started.
    #[must_use]
    pub fn tracker(&self) -> Option<&SlamTracker> {
        self.tracker.as_ref()
    }

    /// True while SLAM has lost track.
    #[must_use]
    pub fn is_lost(&self) -> bool {
        self.tracker.as_ref().is_some_and(SlamTracker::is_lost)
    }

    /// One control cycle at `now`: `scan` the revolution that arrived since the last one,
    /// `applied` the command that went out last cycle, `estimate` the pilot's current pose.
    pub fn step(
        &mut self,
        now: Instant,
        scan: Option<&Scan>,
        pilot: &Pilot,
        applied: &ThrusterCommand,
        estimate: Option<PoseNed>,
    ) -> SlamStep {
        let mut out = SlamStep::default();
        if let (None, Some(_), false) = (&self.tracker, scan, self.setup_failed) {
            let at = estimate.unwrap_or(self.start);
            let chart = pilot.navigation().map().geometry();
            match SlamTracker::new(chart, at, self.config, now) {
                Ok(t) => {
                    out.texts.push((
                        INFO,
                        format!(
                            "SLAM: started at {:.2} m N, {:.2} m E, heading {:.0} deg",
                            at.x_m,
                            at.y_m,
                            at.psi_rad.to_degrees().rem_euclid(360.0)
                        ),
                    ));
                    self.tracker = Some(t);
                }
                Err(e) => {
                    self.setup_failed = true;
                    out.texts
                        .push((CRITICAL, format!("SLAM: cannot start: {e}")));
                }
            }
        }
        let Some(tracker) = self.tracker.as_mut() else {
            return out;
        };
        if let Some(scan) = scan {
            let tau = pilot.vessel().layout.force_of(applied);
            let hint = observer_hint(pilot.observer(), scan.stamp, tau);
            let r = tracker.revolution(scan, hint);
            out.measurement = r.measurement;
            if let Some(e) = r.event {
                out.texts.push((INFO, e.describe()));
            }
        }
        if let Some(e @ TrackEvent::Lost { .. }) = tracker.check(now) {
            out.texts.push((CRITICAL, e.describe()));
            out.lost = true;
        }
        out
    }
}
