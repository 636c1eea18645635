//! `cargo bench -p autopilot --bench plan`: the navigation stack's speed figures.
//!
//! 1. Moving AI queries (brc997d: all; maze512-1-0: every 20th) with our A* and with the
//!    `pathfinding` crate's `astar` in the same run: same lengths (|Δ| ≤ 1e-3) and the ratio of
//!    the median times per query.
//! 2. On the thesis cost map of the bundled harbour (256×256 at 0.1 m) and the harbour scaled to
//!    512×512 and 1024×1024 (same water, finer cells): full replan across the map, map update
//!    from one 360-beam revolution, and the cost-map rebuild in its two halves (exact distance
//!    transform + inflation classes; distances in metres + eq. 5.6 weights) and whole.
//!
//! Times are medians of repeated runs (std::time::Instant, the bench is a shell, not a core).

use autopilot::frames::PoseNed;
use autopilot::map::{CellClass, CostMap, CostParams, MapParams, OccupancyMap, Reachable};
use autopilot::plan::scen::{self, Verdict};
use autopilot::plan::{Planner, PlannerParams, PointNed};
use autopilot::sensors::{Beam, Scan};
use autopilot::time::Instant as Stamp;
use autopilot::world::{bundled, GridGeometry, Terrain, TerrainGrid};
use std::time::Instant;

/// The Moving AI maps in `shared/` beside the repository (where CI and every checkout have them).
const MOVINGAI: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/benchmarks/movingai"
);

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        0.0
    } else {
        v[v.len() / 2]
    }
}

/// Integer octile costs for `pathfinding` (its cost type must be `Ord`): 1 = 10⁶.
const UNIT: u64 = 1_000_000;
const DIAG: u64 = 1_414_214;

fn pathfinding_len(pass: &[bool], w: usize, h: usize, s: usize, g: usize) -> Option<f64> {
    let (gr, gc) = ((g / w) as i64, (g % w) as i64);
    let ok = |r: i64, c: i64| {
        r >= 0 && c >= 0 && r < h as i64 && c < w as i64 && pass[r as usize * w + c as usize]
    };
    let res = pathfinding::prelude::astar(
        &s,
        |&n| {
            let (r, c) = ((n / w) as i64, (n % w) as i64);
            let mut out = Vec::with_capacity(8);
            for (dr, dc) in [
                (-1i64, 0i64),
                (1, 0),
                (0, -1),
                (0, 1),
                (-1, -1),
                (-1, 1),
                (1, -1),
                (1, 1),
            ] {
                let (nr, nc) = (r + dr, c + dc);
                if !ok(nr, nc) {
                    continue;
                }
                if dr != 0 && dc != 0 && !(ok(r + dr, c) && ok(r, c + dc)) {
                    continue;
                }
                let cost = if dr != 0 && dc != 0 { DIAG } else { UNIT };
                out.push((nr as usize * w + nc as usize, cost));
            }
            out
        },
        |&n| {
            let (r, c) = ((n / w) as i64, (n % w) as i64);
            let (dr, dc) = ((r - gr).unsigned_abs(), (c - gc).unsigned_abs());
            let (lo, hi) = (dr.min(dc), dr.max(dc));
            // Rounded down so it stays admissible with the rounded diagonal.
            hi * UNIT + lo * (DIAG - UNIT)
        },
        |&n| n == g,
    );
    res.map(|(_, c)| c as f64 / UNIT as f64)
}

fn movingai(name: &str, every: usize) {
    let Ok(grid) = TerrainGrid::load(
        std::path::Path::new(&format!("{MOVINGAI}/{name}.map")),
        1.0,
        [0.0, 0.0],
    ) else {
        println!("{name}: map not found under {MOVINGAI}, skipped");
        return;
    };
    let Ok(text) = std::fs::read_to_string(format!("{MOVINGAI}/{name}.map.scen")) else {
        println!("{name}: scenario not found, skipped");
        return;
    };
    let Ok(entries) = scen::parse(&text) else {
        println!("{name}: scenario malformed, skipped");
        return;
    };
    let g = *grid.geometry();
    let pass: Vec<bool> = grid.cells().iter().map(|t| !t.blocks_hull()).collect();
    // The map is loaded into the search once, as `pass` is built once for pathfinding.
    let mut solver = scen::Solver::new(&pass, g.cols, g.rows);
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    let mut same = 0usize;
    let mut differ = 0usize;
    for e in entries.iter().step_by(every).filter(|e| e.optimal > 0.0) {
        let (s, t) = (e.start.1 * g.cols + e.start.0, e.goal.1 * g.cols + e.goal.0);
        let t0 = Instant::now();
        let v = solver.solve(e);
        ours.push(t0.elapsed().as_secs_f64() * 1e6);
        let t1 = Instant::now();
        let other = pathfinding_len(&pass, g.cols, g.rows, s, t);
        theirs.push(t1.elapsed().as_secs_f64() * 1e6);
        match (v, other) {
            (Verdict::Match { length, .. }, Some(o)) if (length - o).abs() <= 1e-3 => same += 1,
            _ => differ += 1,
        }
    }
    let (mo, mt) = (median(ours), median(theirs));
    println!(
        "{name}: {} queries (every {every}), same length {same}, differ {differ}; median ours {mo:.1} µs, pathfinding::astar {mt:.1} µs, ratio {:.2}×",
        same + differ,
        mt / mo.max(1e-9)
    );
}

/// The harbour upscaled by `k` (each cell becomes k×k cells of 0.1/k m).
fn scaled_harbour(k: usize) -> (TerrainGrid, PoseNed) {
    let Ok(b) = bundled("harbour") else {
        panic!("bundled harbour missing")
    };
    let g0 = *b.grid.geometry();
    let geom = GridGeometry::new(
        g0.rows * k,
        g0.cols * k,
        g0.resolution_m / k as f64,
        g0.origin_ned,
    );
    let mut cells = vec![Terrain::Free; geom.len()];
    for (i, c) in cells.iter_mut().enumerate() {
        let (r, col) = (i / geom.cols / k, (i % geom.cols) / k);
        *c = b.grid.cells()[r * g0.cols + col];
    }
    let Ok(grid) = TerrainGrid::new(geom, cells) else {
        panic!("scaled grid")
    };
    (grid, b.info.start)
}

/// A perfect 360-beam revolution over `grid` from `pose` (ray marching at a quarter cell).
fn perfect_scan(grid: &TerrainGrid, pose: PoseNed) -> Scan {
    let res = grid.geometry().resolution_m;
    let max = 6.0;
    let beams = (0..360)
        .map(|k| {
            let a = f64::from(k).to_radians();
            let (s, c) = (pose.psi_rad + a).sin_cos();
            let mut d = 0.0;
            let mut hit = None;
            while d < max {
                let t = grid.terrain_at_ned(pose.x_m + c * d, pose.y_m + s * d);
                if t.is_none_or(|t| t.seen_by_lidar()) {
                    hit = Some(d);
                    break;
                }
                d += 0.25 * res;
            }
            Beam {
                angle_body_rad: a,
                range_m: hit,
            }
        })
        .collect();
    Scan {
        stamp: Stamp::ZERO,
        beams,
        range_min_m: 0.15,
        range_max_m: max,
    }
}

fn harbour(k: usize) {
    let (grid, start) = scaled_harbour(k);
    let g = *grid.geometry();
    let Ok(map) = OccupancyMap::from_terrain(&grid, MapParams::default()) else {
        panic!("map")
    };
    let mut cost = CostMap::from_map(&map, CostParams::default());
    let reps = match k {
        1 => 50,
        2 => 20,
        _ => 8,
    };
    // Each half of a full rebuild, and the whole (the distance transform is not skipped for
    // unchanged obstacles, every weight is recomputed).
    let mut timed = |part: fn(&mut CostMap, &OccupancyMap)| -> f64 {
        median(
            (0..reps)
                .map(|_| {
                    cost.invalidate();
                    let t = Instant::now();
                    part(&mut cost, &map);
                    t.elapsed().as_secs_f64() * 1e6
                })
                .collect(),
        )
    };
    let inflation = timed(|c, m| c.rebuild_inflation(m));
    let weights = timed(|c, _| c.rebuild_weights());
    let full = timed(|c, m| c.rebuild(m));
    // Full replan across the map: from the start to the reachable free cell farthest away.
    let mut reach = Reachable::new();
    let s = cost.cell_at(start.x_m, start.y_m).unwrap_or(0);
    reach.fill(&cost, s, false);
    let (sx, sy) = cost.centre(s);
    let far = (0..g.len())
        .filter(|&i| reach.contains(i) && cost.class(i) == CellClass::Free)
        .max_by(|&a, &b| {
            let d = |i| {
                let (x, y) = cost.centre(i);
                (x - sx).hypot(y - sy)
            };
            d(a).total_cmp(&d(b))
        })
        .unwrap_or(s);
    let (gx, gy) = cost.centre(far);
    let mut planner = Planner::new(PlannerParams::default());
    let mut expanded = 0;
    let mut length = 0.0;
    let plan: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            let r = planner.plan(&cost, start, PointNed::new(gx, gy));
            let dt = t.elapsed().as_secs_f64() * 1e6;
            if let Ok(p) = r {
                expanded = p.expanded;
                length = p.length_m;
            }
            dt
        })
        .collect();
    // Map update from one 360-beam revolution at the start pose on an unknown map.
    let scan = perfect_scan(&grid, start);
    let Ok(mut live) = OccupancyMap::new(g, MapParams::default()) else {
        panic!("map")
    };
    let upd: Vec<f64> = (0..reps * 4)
        .map(|_| {
            let t = Instant::now();
            live.update_scan(start, &scan);
            t.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    println!(
        "harbour {}×{} ({:.3} m): EDT+inflation median {inflation:.0} µs, cost weights median {weights:.0} µs, full rebuild median {full:.0} µs; full replan median {:.0} µs ({} expanded, {:.1} m to ({gx:.1}, {gy:.1})); 360-beam scan update median {:.1} µs",
        g.rows,
        g.cols,
        g.resolution_m,
        median(plan),
        expanded,
        length,
        median(upd)
    );
}

fn main() {
    // `cargo bench` passes `--bench`; any other argument selects the sections whose name
    // contains it (`cargo bench -p autopilot --bench plan -- harbour`).
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let wanted = |name: &str| filters.is_empty() || filters.iter().any(|f| name.contains(f));
    println!("navigation benchmark (medians; machine load shows in `uptime`)");
    for (name, every) in [("brc997d", 1), ("maze512-1-0", 20)] {
        if wanted(name) {
            movingai(name, every);
        }
    }
    for k in [1, 2, 4] {
        if wanted(&format!("harbour{}", 256 * k)) {
            harbour(k);
        }
    }
}
