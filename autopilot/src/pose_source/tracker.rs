//! [`SlamTracker`]: SLAM as the daemon's pose source. Each lidar revolution goes to
//! [`Slam::update`] with the observer's prediction as the odometry hint; a trusted outcome
//! ([`Status::is_ok`]) is a pose measurement, an untrusted one gives none. Without a ground
//! truth to compare with, SLAM is taken to have lost track (diverged, or blind) when no
//! revolution was trusted for [`SlamTracker::LOST_AFTER_S`], whether untrusted revolutions
//! kept coming or none came at all (the lidar stopped); it has track again at the next trusted
//! one. Each change is a [`TrackEvent`] for the failsafes and the operator's STATUSTEXT.
//!
//! The SLAM frame is the Basin-relative frame of thesis 3.1.1: SLAM starts its map at the
//! initial pose it is given (where the boat is when SLAM starts, in the chart's local NED
//! frame), and the origin parameters (ORIGIN_LAT / ORIGIN_LON) map that frame to the geodetic
//! one for ground stations. Pure: times come in as values.

use super::{map_geometry, status_name, SLAM_RESOLUTION_M};
use crate::frames::PoseNed;
use crate::pilot::PoseMeasurement;
use crate::sensors::Scan;
use crate::slam::{Outcome, Slam, SlamConfig, SlamError, Status};
use crate::time::Instant;
use crate::world::GridGeometry;

/// A change of SLAM's tracking state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrackEvent {
    /// No revolution was trusted for `untrusted_s` (more than [`SlamTracker::LOST_AFTER_S`]).
    Lost {
        /// Time since the last trusted revolution (or since SLAM started) [s].
        untrusted_s: f64,
        /// The last revolution's status; `None` when no revolution came in that time.
        last: Option<Status>,
    },
    /// A trusted revolution after track was lost.
    Regained {
        /// How long track was lost [s].
        lost_s: f64,
    },
}

impl TrackEvent {
    /// The event in words, for a STATUSTEXT (without the failsafe's action).
    #[must_use]
    pub fn describe(&self) -> String {
        match *self {
            Self::Lost { untrusted_s, last } => format!(
                "SLAM: lost track, no trusted lidar revolution for {untrusted_s:.1} s ({})",
                last.map_or("no revolution came in", status_name)
            ),
            Self::Regained { lost_s } => {
                format!("SLAM: tracking again after {lost_s:.1} s")
            }
        }
    }
}

/// What one revolution gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Revolution {
    /// The pose measurement for the pilot, `None` when SLAM did not trust the revolution.
    pub measurement: Option<PoseMeasurement>,
    /// SLAM's outcome.
    pub outcome: Outcome,
    /// Track regained by this revolution.
    pub event: Option<TrackEvent>,
}

/// SLAM with its tracking state.
#[derive(Debug, Clone)]
pub struct SlamTracker {
    slam: Slam,
    started: Instant,
    initial: PoseNed,
    last_trusted: Option<Instant>,
    last_status: Option<Status>,
    last_revolution: Option<Instant>,
    lost_since: Option<Instant>,
}

impl SlamTracker {
    /// No trusted revolution for longer than this [s] is lost track: the pilot's pose timeout
    /// (`PilotVehicle::POSE_TIMEOUT_S`), the simulator's "diverged" rule.
    pub const LOST_AFTER_S: f64 = 1.0;

    /// SLAM over `chart`'s extent (plus [`super::MAP_MARGIN_M`]) at
    /// [`SLAM_RESOLUTION_M`], its frame placed at `initial`, started at `now`.
    ///
    /// # Errors
    /// [`SlamError`] for a bad configuration, a non-finite initial pose or a map too large.
    pub fn new(
        chart: &GridGeometry,
        initial: PoseNed,
        config: SlamConfig,
        now: Instant,
    ) -> Result<Self, SlamError> {
        if !initial.to_vector().iter().all(|v| v.is_finite()) {
            return Err(SlamError::Parameter {
                name: "initial pose",
                value: f64::NAN,
                expected: "finite",
            });
        }
        let slam =
            Slam::new(config, map_geometry(chart, SLAM_RESOLUTION_M))?.with_initial_pose(initial);
        Ok(Self {
            slam,
            started: now,
            initial,
            last_trusted: None,
            last_status: None,
            last_revolution: None,
            lost_since: None,
        })
    }

    /// Where the SLAM frame was placed.
    #[must_use]
    pub fn initial_pose(&self) -> PoseNed {
        self.initial
    }

    /// The SLAM state (map levels, pose, counters).
    #[must_use]
    pub fn slam(&self) -> &Slam {
        &self.slam
    }

    /// True while track is lost.
    #[must_use]
    pub fn is_lost(&self) -> bool {
        self.lost_since.is_some()
    }

    /// One revolution; `hint` is the observer's predicted pose at the scan's stamp
    /// ([`super::observer_hint`]). A revolution stamped before the previous one is not matched
    /// (it would run the map backwards): it gives no pose.
    pub fn revolution(&mut self, scan: &Scan, hint: Option<PoseNed>) -> Revolution {
        let t = scan.stamp;
        if self.last_revolution.is_some_and(|l| t < l) {
            return Revolution {
                measurement: None,
                outcome: Outcome {
                    pose: self.slam.pose(),
                    covariance: nalgebra::Matrix3::identity() * 1e6,
                    score: 0.0,
                    status: Status::TooFewBeams,
                    map_updated: false,
                    free_directions: 0,
                    constraint: None,
                },
                event: None,
            };
        }
        self.last_revolution = Some(t);
        let outcome = self.slam.update(scan, hint);
        self.last_status = Some(outcome.status);
        if !outcome.status.is_ok() {
            return Revolution {
                measurement: None,
                outcome,
                event: None,
            };
        }
        self.last_trusted = Some(t);
        let event = self.lost_since.take().map(|since| TrackEvent::Regained {
            lost_s: t.saturating_since(since).as_secs_f64(),
        });
        Revolution {
            measurement: Some(super::slam_measurement(t, &outcome)),
            outcome,
            event,
        }
    }

    /// Checks the time since the last trusted revolution at `now` (once per control cycle):
    /// [`TrackEvent::Lost`] the first time it exceeds [`Self::LOST_AFTER_S`].
    pub fn check(&mut self, now: Instant) -> Option<TrackEvent> {
        if self.lost_since.is_some() {
            return None;
        }
        let since = self.last_trusted.unwrap_or(self.started);
        let untrusted_s = now.saturating_since(since).as_secs_f64();
        if untrusted_s <= Self::LOST_AFTER_S {
            return None;
        }
        self.lost_since = Some(now);
        // A last revolution older than the trusted one (none since) says nothing.
        let last = self
            .last_revolution
            .filter(|r| self.last_trusted.is_none_or(|t| *r > t))
            .and(self.last_status);
        Some(TrackEvent::Lost { untrusted_s, last })
    }
}
