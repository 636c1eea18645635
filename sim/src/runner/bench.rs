//! The docking benchmark's pure parts: random reachable berths with random headings, and the
//! per-mode success table (success = docked within 5 cm and 3° with zero contacts).

use super::Site;
use crate::report::{percentile, Outcome, Report};
use crate::World;
use autopilot::frames::{wrap_pi, PoseNed};
use autopilot::world::Cell;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Position tolerance of a successful dock [m].
pub const SUCCESS_POSITION_M: f64 = 0.05;
/// Heading tolerance of a successful dock [deg].
pub const SUCCESS_HEADING_DEG: f64 = 3.0;
/// Margin beyond the hull the centre of a reachable cell keeps from obstacles [m] (the
/// planner's default inflation margin).
const REACH_MARGIN_M: f64 = 0.05;
/// A berth's hull clearance: at least this [m] (the sequencer's default dock margin)…
const BERTH_MIN_CLEARANCE_M: f64 = 0.1;
/// …and at most this [m], so berths lie near something to dock against.
const BERTH_MAX_CLEARANCE_M: f64 = 1.0;
/// Length of the straight final approach that must be clear behind a berth [m].
const APPROACH_M: f64 = 1.5;

/// Cells whose centre the hull can reach from `start` (8-connected through cells with centre
/// clearance ≥ hull radius + margin).
#[must_use]
pub fn hull_reachable(world: &World, start: PoseNed, hull_radius_m: f64) -> Vec<bool> {
    let grid = world.grid();
    let g = grid.geometry();
    let need = hull_radius_m + REACH_MARGIN_M;
    let ok = |c: Cell| {
        let [x, y] = g.cell_center_ned(c);
        world.clearance_m(x, y, need).is_none_or(|d| d >= need)
    };
    let mut mask = vec![false; g.len()];
    let mut seen = vec![false; g.len()];
    let Some(c0) = g.cell_at_ned(start.x_m, start.y_m) else {
        return mask;
    };
    let mut stack = vec![c0];
    while let Some(c) = stack.pop() {
        let Some(i) = g.index(c) else { continue };
        if seen[i] {
            continue;
        }
        seen[i] = true;
        if !ok(c) {
            continue;
        }
        mask[i] = true;
        for dr in -1..=1 {
            for dc in -1..=1 {
                if let Some(n) = g.offset(c, dr, dc) {
                    stack.push(n);
                }
            }
        }
    }
    mask
}

/// `n` random berths (pose = hull centre and heading) that the hull can reach from `start`,
/// each near an obstacle, with a clear straight final approach of 1.5 m along its heading.
/// Deterministic for `seed`; fewer than `n` when the map has no room.
#[must_use]
pub fn random_berths(
    site: &Site,
    start: PoseNed,
    hull_radius_m: f64,
    n: usize,
    seed: u64,
) -> Vec<PoseNed> {
    let world = &site.world;
    let g = *world.grid().geometry();
    let reach = hull_reachable(world, start, hull_radius_m);
    let candidates: Vec<usize> = reach
        .iter()
        .enumerate()
        .filter(|(_, r)| **r)
        .map(|(i, _)| i)
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::with_capacity(n);
    let clear = |x: f64, y: f64, need: f64| world.clearance_m(x, y, need).is_none_or(|d| d >= need);
    let mut tries = 0usize;
    while out.len() < n && tries < 200 * n.max(1) && !candidates.is_empty() {
        tries += 1;
        let idx = candidates[rng.random_range(0..candidates.len())];
        let Some(cell) = g.cell_of_index(idx) else {
            continue;
        };
        let [cx, cy] = g.cell_center_ned(cell);
        // Jitter inside the cell so berths are not on the cell lattice.
        let res = g.resolution_m;
        let x = cx + (rng.random::<f64>() - 0.5) * res;
        let y = cy + (rng.random::<f64>() - 0.5) * res;
        let psi = wrap_pi(rng.random::<f64>() * std::f64::consts::TAU);
        let d = world.clearance_m(x, y, hull_radius_m + BERTH_MAX_CLEARANCE_M);
        let Some(d) = d else { continue };
        let c = d - hull_radius_m;
        if !(BERTH_MIN_CLEARANCE_M..=BERTH_MAX_CLEARANCE_M).contains(&c) {
            continue;
        }
        // The final approach comes in along the heading: the line from the staging point
        // (behind the berth) to the berth must keep the dock margin, and the staging point
        // must be reachable.
        let (s, co) = psi.sin_cos();
        let steps = (APPROACH_M / (0.5 * res)).ceil() as usize;
        let line_ok = (0..=steps).all(|k| {
            let t = APPROACH_M * k as f64 / steps as f64;
            clear(x - t * co, y - t * s, hull_radius_m + BERTH_MIN_CLEARANCE_M)
        });
        let (sx, sy) = (x - APPROACH_M * co, y - APPROACH_M * s);
        let staging_ok = g
            .cell_at_ned(sx, sy)
            .and_then(|c| g.index(c))
            .is_some_and(|i| reach[i]);
        if line_ok && staging_ok {
            out.push(PoseNed::new(x, y, psi));
        }
    }
    out
}

/// True when a report counts as a successful dock: docked, every dock within 5 cm and 3°, no
/// contacts.
#[must_use]
pub fn success(r: &Report) -> bool {
    r.outcome == Outcome::Docked
        && r.contacts == 0
        && !r.docks.is_empty()
        && r.docks.iter().all(|d| {
            d.settled
                && d.position_error_m <= SUCCESS_POSITION_M
                && d.heading_error_deg <= SUCCESS_HEADING_DEG
        })
}

/// One row of the success table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeSummary {
    /// Mode name.
    pub mode: String,
    /// Scenarios run.
    pub n: usize,
    /// Successful docks (see [`success`]).
    pub successes: usize,
    /// successes / n.
    pub success_rate: f64,
    /// Runs whose outcome was `docked` (whatever the error).
    pub docked: usize,
    /// Median and 95th percentile of the final position error over settled docks [m]
    /// (`None`: no dock settled).
    pub position_error_m: Option<[f64; 2]>,
    /// Median and 95th percentile of the final heading error over settled docks [deg].
    pub heading_error_deg: Option<[f64; 2]>,
    /// Total contacts over the runs.
    pub contacts: u64,
    /// Runs with at least one contact.
    pub runs_with_contacts: usize,
    /// Median time to dock over docked runs [s] (`None`: none docked).
    pub median_time_to_dock_s: Option<f64>,
    /// Outcomes other than docked, reason → count.
    pub failures: std::collections::BTreeMap<String, usize>,
}

/// Aggregates the reports of one mode.
#[must_use]
pub fn summarize(mode: &str, reports: &[&Report]) -> ModeSummary {
    let settled: Vec<_> = reports
        .iter()
        .flat_map(|r| r.docks.iter())
        .filter(|d| d.settled)
        .collect();
    let mut pe: Vec<f64> = settled.iter().map(|d| d.position_error_m).collect();
    let mut he: Vec<f64> = settled.iter().map(|d| d.heading_error_deg).collect();
    pe.sort_by(f64::total_cmp);
    he.sort_by(f64::total_cmp);
    let mut tt: Vec<f64> = reports.iter().filter_map(|r| r.time_to_dock_s).collect();
    tt.sort_by(f64::total_cmp);
    let successes = reports.iter().filter(|r| success(r)).count();
    let mut failures = std::collections::BTreeMap::new();
    for r in reports.iter().filter(|r| r.outcome != Outcome::Docked) {
        let key = reason_group(&r.reason);
        *failures
            .entry(format!("{:?}: {key}", r.outcome).to_lowercase())
            .or_insert(0) += 1;
    }
    ModeSummary {
        mode: mode.to_string(),
        n: reports.len(),
        successes,
        success_rate: if reports.is_empty() {
            0.0
        } else {
            successes as f64 / reports.len() as f64
        },
        docked: reports
            .iter()
            .filter(|r| r.outcome == Outcome::Docked)
            .count(),
        position_error_m: median_p95(&pe),
        heading_error_deg: median_p95(&he),
        contacts: reports.iter().map(|r| r.contacts).sum(),
        runs_with_contacts: reports.iter().filter(|r| r.contacts > 0).count(),
        median_time_to_dock_s: (!tt.is_empty()).then(|| percentile(&tt, 0.5)),
        failures,
    }
}

/// Median and 95th percentile of sorted samples, `None` for none.
fn median_p95(sorted: &[f64]) -> Option<[f64; 2]> {
    (!sorted.is_empty()).then(|| [percentile(sorted, 0.5), percentile(sorted, 0.95)])
}

/// A failure reason with its measured values (decimals, coordinates) masked, so that similar
/// failures group ("time limit 600 s reached while transit", "no path to the goal # from #").
fn reason_group(reason: &str) -> String {
    let mut words: Vec<&str> = Vec::new();
    for w in reason.split_whitespace() {
        let measured = w.bytes().any(|b| b.is_ascii_digit())
            && w.bytes().any(|b| matches!(b, b'.' | b',' | b'(' | b')'));
        let w = if measured { "#" } else { w };
        if !(w == "#" && words.last() == Some(&"#")) {
            words.push(w);
        }
    }
    words.join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runner::load_site;
    use crate::scenario::Scenario;

    #[test]
    fn random_berths_are_reachable_clear_and_deterministic() {
        let s = Scenario::parse(
            "map = \"harbour\"\nexplore_first = true",
            std::path::Path::new("."),
        )
        .unwrap();
        let site = load_site(&s).unwrap();
        let r = 0.274;
        let a = random_berths(&site, site.info.start, r, 12, 5);
        let b = random_berths(&site, site.info.start, r, 12, 5);
        assert_eq!(a, b, "same seed, same berths");
        assert_eq!(a.len(), 12);
        for p in &a {
            let d = site.world.clearance_m(p.x_m, p.y_m, 3.0).unwrap() - r;
            // Clearance within [0.1, 1.0] m (1e-9 m slack for rounding).
            assert!(
                (BERTH_MIN_CLEARANCE_M - 1e-9..=BERTH_MAX_CLEARANCE_M + 1e-9).contains(&d),
                "{p:?}: {d}"
            );
        }
        let c = random_berths(&site, site.info.start, r, 12, 6);
        assert_ne!(a, c, "another seed, other berths");
    }

    #[test]
    fn failure_reasons_group_without_their_numbers_and_keep_their_words() {
        assert_eq!(
            reason_group("time limit 600 s reached while transit"),
            "time limit 600 s reached while transit"
        );
        assert_eq!(
            reason_group("no path to the goal (12.3, 4.5) from (1.0, 2.0)"),
            "no path to the goal # from #"
        );
    }
}
