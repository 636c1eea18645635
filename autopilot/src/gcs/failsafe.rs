//! Failsafes the ground-station link watches (issue 9), as a pure state machine: the ground
//! station's heartbeat and the battery voltage, against parameters named like ArduPilot Rover's
//! (`FS_GCS_ENABLE`, `FS_GCS_TIMEOUT`, `FS_ACTION`, `BATT_LOW_VOLT`, `BATT_CRT_VOLT`,
//! `BATT_FS_LOW_ACT`, `BATT_FS_CRT_ACT`), so an operator who knows those finds them here.
//!
//! Each failsafe trips once (a STATUSTEXT and an action) and re-arms when its cause is gone.
//! Only an armed boat that is moving on its own is acted on; a disarmed boat only hears words.

use super::vehicle::VehicleState;
use super::Mode;
use std::time::Duration;

/// What a tripped failsafe does (the values of `FS_ACTION` / `BATT_FS_*_ACT`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Warn only; the mission continues.
    Continue,
    /// Return home (NAV_RETURN_TO_LAUNCH).
    Return,
    /// Stop and hold station.
    Hold,
}

impl Action {
    /// The action of a parameter value: 0 continue, 1 return, 2 hold (Rover's numbering).
    #[must_use]
    pub fn from_param(v: f64) -> Action {
        match v.round() as i64 {
            1 => Action::Return,
            2 => Action::Hold,
            _ => Action::Continue,
        }
    }

    fn words(self) -> &'static str {
        match self {
            Action::Continue => "continuing",
            Action::Return => "returning home",
            Action::Hold => "holding",
        }
    }
}

/// The failsafe settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// Watch the ground station's heartbeat.
    pub gcs_enabled: bool,
    /// Ground station silent for this long trips [s].
    pub gcs_timeout_s: f64,
    /// What a lost ground station does.
    pub gcs_action: Action,
    /// Low battery below this [V] (0 = off).
    pub battery_low_v: f64,
    /// Critical battery below this [V] (0 = off).
    pub battery_critical_v: f64,
    /// What a low battery does.
    pub low_action: Action,
    /// What a critical battery does.
    pub critical_action: Action,
}

/// How long a voltage must stay below a threshold before it trips [s] (sag under load is
/// brief; ArduPilot's BATT_LOW_TIMER is 10 s).
pub const BATTERY_TIMER_S: f64 = 5.0;

/// A failsafe that tripped (or cleared), with what to do.
#[derive(Debug, Clone, PartialEq)]
pub struct Trip {
    /// STATUSTEXT severity (2 critical, 4 warning, 6 info).
    pub severity: u8,
    /// The words.
    pub text: String,
    /// What to do (`None`: nothing, e.g. a cleared failsafe or a disarmed boat).
    pub action: Option<Action>,
}

/// The failsafe state.
#[derive(Debug, Clone, Default)]
pub struct Failsafes {
    last_gcs: Option<Duration>,
    gcs_tripped: bool,
    low_since: Option<Duration>,
    low_tripped: bool,
    critical_since: Option<Duration>,
    critical_tripped: bool,
}

fn acts_on(state: &VehicleState) -> bool {
    state.armed && !matches!(state.mode, Mode::Hold | Mode::Manual)
}

impl Failsafes {
    /// A ground station's HEARTBEAT arrived at `now`.
    pub fn gcs_heartbeat(&mut self, now: Duration) {
        self.last_gcs = Some(now);
    }

    /// Checks every failsafe at `now`.
    pub fn check(&mut self, now: Duration, state: &VehicleState, s: &Settings) -> Vec<Trip> {
        let mut out = Vec::new();
        if let Some(last) = self.last_gcs.filter(|_| s.gcs_enabled) {
            let silent = now.saturating_sub(last).as_secs_f64();
            if silent > s.gcs_timeout_s && !self.gcs_tripped {
                self.gcs_tripped = true;
                let act = acts_on(state) && s.gcs_action != Action::Continue;
                out.push(Trip {
                    severity: 2,
                    text: format!(
                        "Failsafe: ground station lost for {silent:.0} s; {}",
                        if act {
                            s.gcs_action.words()
                        } else {
                            "continuing"
                        }
                    ),
                    action: act.then_some(s.gcs_action),
                });
            } else if silent <= s.gcs_timeout_s && self.gcs_tripped {
                self.gcs_tripped = false;
                out.push(Trip {
                    severity: 6,
                    text: "Failsafe: ground station back".to_owned(),
                    action: None,
                });
            }
        }
        let v = state.battery_voltage_v;
        if v.is_finite() {
            for critical in [true, false] {
                let (threshold, action, since, tripped, name) = if critical {
                    (
                        s.battery_critical_v,
                        s.critical_action,
                        &mut self.critical_since,
                        &mut self.critical_tripped,
                        "critical",
                    )
                } else {
                    (
                        s.battery_low_v,
                        s.low_action,
                        &mut self.low_since,
                        &mut self.low_tripped,
                        "low",
                    )
                };
                if threshold <= 0.0 || v >= threshold {
                    *since = None;
                    continue;
                }
                let t0 = *since.get_or_insert(now);
                if !*tripped && now.saturating_sub(t0).as_secs_f64() >= BATTERY_TIMER_S {
                    *tripped = true;
                    // A critical battery also counts as low: do not trip low after it.
                    if critical {
                        self.low_tripped = true;
                    }
                    let act = acts_on(state) && action != Action::Continue;
                    out.push(Trip {
                        severity: if critical { 2 } else { 4 },
                        text: format!(
                            "Failsafe: battery {name} ({v:.2} V < {threshold:.2} V); {}",
                            if act { action.words() } else { "continuing" }
                        ),
                        action: act.then_some(action),
                    });
                    break;
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::PoseNed;

    fn settings() -> Settings {
        Settings {
            gcs_enabled: true,
            gcs_timeout_s: 5.0,
            gcs_action: Action::Hold,
            battery_low_v: 10.5,
            battery_critical_v: 9.9,
            low_action: Action::Return,
            critical_action: Action::Hold,
        }
    }

    fn moving() -> VehicleState {
        let mut s = VehicleState::at(PoseNed::default());
        s.armed = true;
        s.mode = Mode::Auto;
        s
    }

    fn secs(s: f64) -> Duration {
        Duration::from_secs_f64(s)
    }

    #[test]
    fn lost_ground_station_trips_once_and_clears() {
        let mut f = Failsafes::default();
        let st = moving();
        assert!(
            f.check(secs(100.0), &st, &settings()).is_empty(),
            "never heard: nothing"
        );
        f.gcs_heartbeat(secs(0.0));
        assert!(f.check(secs(4.9), &st, &settings()).is_empty());
        let t = f.check(secs(5.1), &st, &settings());
        assert_eq!(t.len(), 1);
        assert_eq!(t[0].action, Some(Action::Hold));
        assert!(t[0].text.contains("ground station lost"), "{}", t[0].text);
        assert!(
            f.check(secs(9.0), &st, &settings()).is_empty(),
            "trips once"
        );
        f.gcs_heartbeat(secs(9.5));
        let t = f.check(secs(9.6), &st, &settings());
        assert_eq!(t[0].action, None);
        assert!(t[0].text.contains("back"));
    }

    #[test]
    fn a_disarmed_or_holding_boat_only_hears_words() {
        let mut f = Failsafes::default();
        let mut st = moving();
        st.mode = Mode::Hold;
        f.gcs_heartbeat(secs(0.0));
        let t = f.check(secs(6.0), &st, &settings());
        assert_eq!(t[0].action, None);
        let mut off = settings();
        off.gcs_enabled = false;
        let mut g = Failsafes::default();
        g.gcs_heartbeat(secs(0.0));
        assert!(g.check(secs(60.0), &moving(), &off).is_empty());
    }

    #[test]
    fn battery_sag_must_last_before_it_trips_and_critical_wins() {
        let mut f = Failsafes::default();
        let mut st = moving();
        st.battery_voltage_v = 10.4; // low, not critical
        assert!(f.check(secs(0.0), &st, &settings()).is_empty());
        st.battery_voltage_v = 11.0; // a brief sag ends
        assert!(f.check(secs(3.0), &st, &settings()).is_empty());
        st.battery_voltage_v = 10.4;
        assert!(f.check(secs(4.0), &st, &settings()).is_empty());
        let t = f.check(secs(9.1), &st, &settings());
        assert_eq!(t.len(), 1, "{t:?}");
        assert_eq!(t[0].action, Some(Action::Return));
        st.battery_voltage_v = 9.5;
        assert!(f.check(secs(10.0), &st, &settings()).is_empty());
        let t = f.check(secs(15.1), &st, &settings());
        assert_eq!(t[0].action, Some(Action::Hold));
        assert!(t[0].text.contains("critical"));
        // NaN (not measured) never trips.
        let mut g = Failsafes::default();
        st.battery_voltage_v = f64::NAN;
        assert!(g.check(secs(0.0), &st, &settings()).is_empty());
        assert!(g.check(secs(60.0), &st, &settings()).is_empty());
    }
}
