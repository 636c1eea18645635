//! `report.json`: what one scenario run measured, in SI units (angles in degrees only where the
//! key says `_deg`).

use serde::{Deserialize, Serialize};

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Every dock of the mission was reached and settled within tolerance.
    Docked,
    /// The mission ended without docking (aborted, unreachable, collision, exploration only
    /// finished without a dock is `Completed`).
    Failed,
    /// The time limit passed first.
    Timeout,
    /// A mission without docks (e.g. explore only) finished.
    Completed,
}

/// One dock of the mission, as measured when it settled (or when the run ended).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DockResult {
    /// Berth position, north / east [m].
    pub berth: [f64; 2],
    /// Required heading at the berth [deg].
    pub heading_deg: f64,
    /// Distance of the hull centre from the berth [m] (true pose, not the estimate).
    pub position_error_m: f64,
    /// |heading − required heading| [deg], wrapped.
    pub heading_error_deg: f64,
    /// Simulated time at which the dock settled (or the run ended) [s].
    pub time_s: f64,
    /// True when the sequencer reported the dock complete.
    pub settled: bool,
}

/// Median and 99th percentile of the measured control-cycle CPU time [µs].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct CycleCpu {
    /// Median [µs].
    pub median: f64,
    /// 99th percentile [µs].
    pub p99: f64,
}

impl CycleCpu {
    /// From a set of samples [µs] (empty gives zeros).
    #[must_use]
    pub fn from_samples(samples: &mut [f64]) -> Self {
        samples.sort_by(f64::total_cmp);
        Self {
            median: percentile(samples, 0.5),
            p99: percentile(samples, 0.99),
        }
    }
}

/// The `q` quantile of sorted samples by nearest rank (0 for none).
#[must_use]
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    let rank = (q.clamp(0.0, 1.0) * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// Everything `report.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Scenario name.
    pub scenario: String,
    /// Allocation mode (`fixed`, `1`..`4`).
    pub mode: String,
    /// Seed of the run.
    pub seed: u64,
    /// How the run ended.
    pub outcome: Outcome,
    /// Why, in words.
    pub reason: String,
    /// Each dock of the mission, in order.
    pub docks: Vec<DockResult>,
    /// Hull contacts with occupied cells.
    pub contacts: u64,
    /// Smallest distance between the hull and any obstacle over the run [m].
    pub min_clearance_m: f64,
    /// Time of the last settled dock [s] (null when nothing docked).
    pub time_to_dock_s: Option<f64>,
    /// Distance travelled by the hull centre [m].
    pub path_length_m: f64,
    /// Share of the reachable water the map knows as free or occupied at the end, 0..1.
    pub explored_fraction: f64,
    /// Simulated time of the run [s].
    pub sim_time_s: f64,
    /// Control cycles run.
    pub cycles: u64,
    /// Measured CPU time per control cycle (sensors excluded) [µs]. Varies run to run.
    pub cycle_cpu_us: CycleCpu,
    /// Wall time of the whole run [s]. Varies run to run.
    pub wall_time_s: f64,
    /// Events from the autopilot, `"t=12.30 dock complete"`, in order.
    pub events: Vec<String>,
    /// Per-run counters of things that went wrong but did not stop the run (allocation
    /// fallbacks, planner failures, …), name → count.
    pub counters: std::collections::BTreeMap<String, u64>,
    /// What the scenario's mission file asks that the run could not carry out (a speed change,
    /// a dock without heading or side, an unused geofence, …), in words; empty when all was done.
    #[serde(default)]
    pub notes: Vec<String>,
    /// SLAM accuracy when the run's pose source was SLAM (`pose = "slam"`), else null.
    #[serde(default)]
    pub slam: Option<super::SlamSummary>,
}

impl Report {
    /// The report as JSON without the measured timing keys (`cycle_cpu_us`, `wall_time_s`,
    /// `slam.revolution_cpu_us`): what must be identical for the same seed.
    #[must_use]
    pub fn deterministic_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if let Some(o) = v.as_object_mut() {
            o.remove("cycle_cpu_us");
            o.remove("wall_time_s");
            if let Some(slam) = o.get_mut("slam").and_then(|s| s.as_object_mut()) {
                slam.remove("revolution_cpu_us");
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_by_nearest_rank() {
        let mut v: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        let c = CycleCpu::from_samples(&mut v);
        assert_eq!((c.median, c.p99), (50.0, 99.0));
        assert_eq!(CycleCpu::from_samples(&mut []), CycleCpu::default());
        assert_eq!(percentile(&[3.0], 0.99), 3.0);
    }

    #[test]
    fn json_has_the_issue_keys_and_drops_timing_for_comparison() {
        let r = Report {
            scenario: "s".into(),
            mode: "fixed".into(),
            seed: 1,
            outcome: Outcome::Docked,
            reason: "docked".into(),
            docks: vec![DockResult {
                berth: [1.0, 2.0],
                heading_deg: 90.0,
                position_error_m: 0.01,
                heading_error_deg: 0.5,
                time_s: 30.0,
                settled: true,
            }],
            contacts: 0,
            min_clearance_m: 0.2,
            time_to_dock_s: Some(30.0),
            path_length_m: 12.0,
            explored_fraction: 0.5,
            sim_time_s: 31.0,
            cycles: 1550,
            cycle_cpu_us: CycleCpu {
                median: 40.0,
                p99: 90.0,
            },
            wall_time_s: 0.3,
            events: vec![],
            counters: Default::default(),
            notes: vec!["speed change at item 2 not supported".into()],
            slam: None,
        };
        let v = serde_json::to_value(&r).unwrap();
        for k in [
            "outcome",
            "reason",
            "docks",
            "contacts",
            "min_clearance_m",
            "path_length_m",
            "explored_fraction",
            "cycle_cpu_us",
            "notes",
            "slam",
        ] {
            assert!(v.get(k).is_some(), "missing {k}");
        }
        assert_eq!(v["outcome"], "docked");
        assert!(v["docks"][0]["position_error_m"].is_number());
        assert!(v["docks"][0]["heading_error_deg"].is_number());
        assert!(v["docks"][0]["time_s"].is_number());
        assert!(v["cycle_cpu_us"]["median"].is_number() && v["cycle_cpu_us"]["p99"].is_number());
        let d = r.deterministic_json();
        assert!(d.get("cycle_cpu_us").is_none() && d.get("wall_time_s").is_none());
        assert_eq!(d["contacts"], 0);
        assert!(v["slam"].is_null(), "a truth run has \"slam\": null");
        let with_slam = Report {
            slam: Some(crate::report::SlamSummary {
                ate_rmse_m: 0.01,
                heading_rmse_deg: 0.2,
                max_position_error_m: 0.03,
                max_heading_error_deg: 0.6,
                diverged: false,
                diverged_reason: None,
                revolutions: 100,
                untrusted: Default::default(),
                longest_untrusted_s: 0.0,
                map_updates: 20,
                revolution_cpu_us: CycleCpu {
                    median: 500.0,
                    p99: 900.0,
                },
            }),
            ..r
        };
        let v = serde_json::to_value(&with_slam).unwrap();
        for k in ["ate_rmse_m", "heading_rmse_deg", "diverged"] {
            assert!(v["slam"].get(k).is_some(), "missing slam.{k}");
        }
        let d = with_slam.deterministic_json();
        assert!(d["slam"].get("revolution_cpu_us").is_none());
        assert_eq!(d["slam"]["diverged"], false);
    }
}
