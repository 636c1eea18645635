//! Tests of the map layers, inflation, costs and reachability.

use super::*;
use crate::frames::PoseNed;
use crate::sensors::{Beam, Range, Scan, UltrasonicMount, UltrasonicPosition};
use crate::time::Instant;

const N: usize = 40;
const RES: f64 = 0.1;

fn geometry() -> GridGeometry {
    GridGeometry::new(N, N, RES, [0.0, 0.0])
}

fn map_with(params: MapParams) -> OccupancyMap {
    OccupancyMap::new(geometry(), params).unwrap()
}

fn free_map() -> OccupancyMap {
    let mut m = map_with(MapParams::default());
    for i in 0..N * N {
        m.set_lidar(i, LidarState::Free);
    }
    m
}

fn idx_at(m: &OccupancyMap, x: f64, y: f64) -> usize {
    m.cell_at(x, y).unwrap()
}

fn scan(beams: Vec<Beam>) -> Scan {
    Scan {
        stamp: Instant::ZERO,
        beams,
        range_min_m: 0.15,
        range_max_m: 1.5,
    }
}

#[test]
fn scan_clears_along_beam_and_marks_end() {
    let mut m = map_with(MapParams::default());
    let pose = PoseNed::new(2.05, 2.05, 0.0);
    let s = scan(vec![
        Beam {
            angle_body_rad: 0.0,
            range_m: Some(1.0),
        },
        Beam {
            angle_body_rad: std::f64::consts::FRAC_PI_2,
            range_m: None,
        },
        Beam {
            angle_body_rad: std::f64::consts::PI,
            range_m: Some(f64::NAN),
        },
    ]);
    let out = m.update_scan(pose, &s);
    assert_eq!(out.beams_used, 2);
    assert_eq!(
        out.beams_dropped, 1,
        "the NaN range is counted, not swallowed"
    );
    // North beam: 0.1..0.9 m free after one pass (one miss = -0.4 < free_below -0.3),
    // the end cell needs one hit (0.85 > 0.5).
    for k in 0..10 {
        let i = idx_at(&m, 2.05 + 0.1 * f64::from(k), 2.05);
        assert_eq!(m.lidar(i), LidarState::Free, "cell {k} north");
    }
    assert_eq!(m.lidar(idx_at(&m, 3.05, 2.05)), LidarState::Occupied);
    // East beam with no return: only clears, up to range_max, nothing occupied.
    for k in 0..15 {
        assert_eq!(
            m.lidar(idx_at(&m, 2.05, 2.05 + 0.1 * f64::from(k))),
            LidarState::Free
        );
    }
    assert_eq!(m.lidar(idx_at(&m, 2.05, 3.65)), LidarState::Unknown);
    // A cell never touched stays unknown.
    assert_eq!(m.lidar(idx_at(&m, 0.55, 0.55)), LidarState::Unknown);
}

#[test]
fn tile_revisions_mark_only_changed_tiles() {
    let mut m = map_with(MapParams::default());
    assert_eq!(m.tile_grid(), (3, 3), "40 cells / 16 = 3 tiles a side");
    let rev0 = m.revision();
    let s = scan(vec![Beam {
        angle_body_rad: 0.0,
        range_m: Some(0.5),
    }]);
    m.update_scan(PoseNed::new(2.55, 0.25, 0.0), &s); // row 14 → 9, col 2: tile (0, 0)
    let changed: Vec<TileId> = m.tiles_changed_since(rev0).collect();
    assert_eq!(changed, vec![TileId { row: 0, col: 0 }]);
    assert_eq!(
        m.tile_revision(TileId { row: 0, col: 0 }),
        Some(m.revision())
    );
    assert_eq!(m.tile_revision(TileId { row: 2, col: 2 }), Some(0));
    assert_eq!(m.tile_revision(TileId { row: 3, col: 0 }), None);
    // The tile's cells carry their states; edge tiles are 8 cells wide.
    let cells: Vec<_> = m.tile_cells(TileId { row: 0, col: 0 }).collect();
    assert_eq!(cells.len(), 256);
    assert!(cells.iter().any(|c| c.2.lidar == LidarState::Occupied));
    assert_eq!(m.tile_cells(TileId { row: 2, col: 2 }).count(), 64);
    // Repeating the same scan changes no state: the revision stays.
    let rev1 = m.revision();
    m.update_scan(PoseNed::new(2.55, 0.25, 0.0), &s);
    m.update_scan(PoseNed::new(2.55, 0.25, 0.0), &s);
    let rev2 = m.revision();
    m.update_scan(PoseNed::new(2.55, 0.25, 0.0), &s);
    assert!(rev2 >= rev1);
    assert_eq!(m.revision(), rev2, "a saturated update changes nothing");
}

fn bow_sonar(d: Option<f64>) -> Range {
    Range {
        stamp: Instant::ZERO,
        mount: UltrasonicMount {
            position: UltrasonicPosition::Bow,
            x_body_m: 0.0,
            y_body_m: 0.0,
            yaw_body_rad: 0.0,
            half_cone_rad: 0.0, // a single ray: exact cells in the threshold test
            range_min_m: 0.02,
            range_max_m: 4.0,
        },
        distance_m: d,
    }
}

#[test]
fn proximity_thresholds() {
    let pose = PoseNed::new(0.55, 2.05, 0.0);
    for (d, marks) in [
        (0.10, false),
        (0.15, false),
        (0.16, true),
        (0.57, true),
        (0.99, true),
        (1.0, false),
        (1.5, false),
    ] {
        let mut m = free_map();
        let out = m.update_range(pose, &bow_sonar(Some(d)));
        let cell = idx_at(&m, 0.55 + d, 2.05);
        assert_eq!(m.proximity(cell), marks, "d = {d} m: {out:?}");
        assert_eq!(m.is_obstacle(cell), marks, "d = {d} m");
    }
    // Already occupied in the lidar layer: not marked again (thesis step 2).
    let mut m = free_map();
    let cell = idx_at(&m, 1.05, 2.05);
    m.set_lidar(cell, LidarState::Occupied);
    assert_eq!(
        m.update_range(pose, &bow_sonar(Some(0.5))),
        RangeOutcome::Marked(0)
    );
    assert!(!m.proximity(cell));
    // The thresholds are parameters.
    let mut m = map_with(MapParams {
        proximity_max_m: 2.0,
        ..MapParams::default()
    });
    m.update_range(pose, &bow_sonar(Some(1.5)));
    assert!(m.proximity(idx_at(&m, 2.05, 2.05)));
}

#[test]
fn cone_marks_the_whole_arc() {
    let mut m = free_map();
    let mut r = bow_sonar(Some(0.8));
    r.mount.half_cone_rad = 15f64.to_radians();
    let out = m.update_range(PoseNed::new(0.55, 2.05, 0.0), &r);
    // Arc of ±15° at 0.8 m spans ±0.21 m east-west: at least 4 cells.
    let RangeOutcome::Marked(k) = out else {
        panic!("{out:?}")
    };
    assert!(k >= 4, "{k} cells marked");
    assert!(m.proximity(idx_at(
        &m,
        0.55 + 0.8 * 15f64.to_radians().cos(),
        2.05 + 0.8 * 15f64.to_radians().sin() - 0.01
    )));
}

#[test]
fn false_detection_is_cleared_when_seen_through() {
    let pose = PoseNed::new(0.55, 2.05, 0.0);
    let mut m = free_map();
    m.update_range(pose, &bow_sonar(Some(0.5)));
    let cell = idx_at(&m, 1.05, 2.05);
    assert!(m.proximity(cell));
    // First see-through (no echo within 4 m): counted, not yet cleared (clear_after = 2).
    assert_eq!(
        m.update_range(pose, &bow_sonar(None)),
        RangeOutcome::Cleared(0)
    );
    assert!(m.proximity(cell));
    // Second: cleared.
    assert_eq!(
        m.update_range(pose, &bow_sonar(Some(2.5))),
        RangeOutcome::Cleared(1)
    );
    assert!(!m.proximity(cell));
    // A fresh echo in between resets the count.
    m.update_range(pose, &bow_sonar(Some(0.5)));
    m.update_range(pose, &bow_sonar(None));
    m.update_range(pose, &bow_sonar(Some(0.5)));
    m.update_range(pose, &bow_sonar(None));
    assert!(m.proximity(cell), "the echo reset the see-through count");
    // Thesis behaviour (clear_after = 0): never cleared.
    let mut m = map_with(MapParams {
        proximity_clear_after: 0,
        ..MapParams::default()
    });
    m.update_range(pose, &bow_sonar(Some(0.5)));
    for _ in 0..5 {
        m.update_range(pose, &bow_sonar(None));
    }
    assert!(m.proximity(cell));
}

#[test]
fn inflation_is_exact_at_the_radius() {
    let mut m = free_map();
    let centre = 20 * N + 20;
    m.set_lidar(centre, LidarState::Occupied);
    // Radius exactly 3 cells: the cell 3 cells away is on the boundary and traversable, the
    // diagonal (2, 2) at 2.83 cells is inside.
    let cost = CostMap::from_map(
        &m,
        CostParams {
            inflation_radius_m: 0.3,
            ..CostParams::default()
        },
    );
    assert_eq!(cost.class(centre), CellClass::Obstacle);
    assert_eq!(cost.class(20 * N + 23), CellClass::Free);
    assert_eq!(cost.class(23 * N + 20), CellClass::Free);
    assert_eq!(cost.class(20 * N + 22), CellClass::Inflated);
    assert_eq!(cost.class(22 * N + 22), CellClass::Inflated);
    assert_eq!(cost.class(23 * N + 21), CellClass::Free, "√10 = 3.16 cells");
    // Distances are Euclidean, metres; tolerance 1e-12 m.
    assert!((cost.distance_m(23 * N + 24) - 0.5).abs() < 1e-12);
    // Eq. 5.6 at d = 0.5 m: 1 + 5/0.6; tolerance 1e-12.
    assert!((cost.weight(23 * N + 24) - (1.0 + 5.0 / 0.6)).abs() < 1e-12);
    // Proximity detections inflate too (thesis 5.3.3).
    let mut m = free_map();
    m.update_range(PoseNed::new(0.55, 2.05, 0.0), &bow_sonar(Some(0.5)));
    let cost = CostMap::from_map(&m, CostParams::default());
    let cell = idx_at(&m, 1.05, 2.05);
    assert_eq!(cost.class(cell), CellClass::Obstacle);
    assert_eq!(cost.class(cell + 2), CellClass::Inflated);
}

#[test]
fn heading_cost_sector() {
    let h = HeadingCost::default();
    let psi = 0.3;
    let at = |bearing: f64| h.extra(psi, (psi + bearing).cos(), (psi + bearing).sin());
    assert_eq!(at(0.0), 0.0);
    assert_eq!(at(59f64.to_radians()), 0.0);
    assert_eq!(at(-59f64.to_radians()), 0.0);
    // Just outside: 2 · 61° in radians; tolerance 1e-9.
    assert!((at(61f64.to_radians()) - 2.0 * 61f64.to_radians()).abs() < 1e-9);
    assert!((at(-90f64.to_radians()) - std::f64::consts::PI).abs() < 1e-9);
    // Behind is the most expensive.
    let behind = at(std::f64::consts::PI);
    assert!((behind - 2.0 * std::f64::consts::PI).abs() < 1e-9);
    assert!((0..360).all(|d| at(f64::from(d).to_radians()) <= behind + 1e-12));
    // Beyond range: no cost.
    assert_eq!(h.extra(0.0, -7.0, 0.0), 0.0);
}

#[test]
fn reachable_region_stops_at_walls_and_corners() {
    let mut m = free_map();
    // A wall across row 20 with one gap at col 5, closed by the inflation.
    for c in 0..N {
        if c != 5 {
            m.set_lidar(20 * N + c, LidarState::Occupied);
        }
    }
    let tight = CostMap::from_map(
        &m,
        CostParams {
            inflation_radius_m: 0.1,
            ..CostParams::default()
        },
    );
    let mut reach = Reachable::new();
    let n = reach.fill(&tight, 30 * N + 20, false);
    // The gap is exactly one cell wide; the inflation of 1 cell closes cells at d < 1 only,
    // so the gap cell (d = 1 cell) is free and the region spans both halves.
    assert!(reach.contains(10 * N + 20), "through the 1-cell gap");
    assert_eq!(n, N * N - (N - 1));
    let wide = CostMap::from_map(&m, CostParams::default());
    let n = reach.fill(&wide, 30 * N + 20, false);
    assert!(!reach.contains(10 * N + 20), "the inflated gap blocks");
    assert!(reach.contains(35 * N + 35));
    assert!(n < N * N / 2);
    // Unknown cells only when asked.
    let mut m = free_map();
    for c in 0..N {
        m.set_lidar(20 * N + c, LidarState::Unknown);
    }
    let cost = CostMap::from_map(&m, CostParams::default());
    reach.fill(&cost, 30 * N + 20, false);
    assert!(!reach.contains(10 * N + 20));
    reach.fill(&cost, 30 * N + 20, true);
    assert!(reach.contains(10 * N + 20));
}

#[test]
fn a_dropout_inside_a_wall_does_not_cut_a_free_ray_through_it() {
    // A wall 1 m north seen by five beams, the middle one without a return.
    let pose = PoseNed::new(2.05, 2.05, 0.0);
    let beam = |deg: f64, r: Option<f64>| Beam {
        angle_body_rad: deg.to_radians(),
        range_m: r,
    };
    let wall = |mid: Option<f64>| {
        scan(vec![
            beam(-4.0, Some(1.0)),
            beam(-2.0, Some(1.0)),
            beam(0.0, mid),
            beam(2.0, Some(1.0)),
            beam(4.0, Some(1.0)),
        ])
    };
    let mut m = map_with(MapParams::default());
    let beyond = idx_at(&m, 3.35, 2.05); // 1.3 m north, behind the wall
    for _ in 0..5 {
        let out = m.update_scan(pose, &wall(None));
        assert_eq!(out.dropouts, 1);
    }
    assert_eq!(
        m.lidar(beyond),
        LidarState::Unknown,
        "no free ray behind the wall"
    );
    // With open water on one side the same no-return beam is real and clears.
    let mut m = map_with(MapParams::default());
    let open = scan(vec![
        beam(-2.0, Some(1.0)),
        beam(0.0, None),
        beam(2.0, None),
    ]);
    for _ in 0..5 {
        assert_eq!(m.update_scan(pose, &open).dropouts, 0);
    }
    assert_eq!(m.lidar(beyond), LidarState::Free);
}

/// Every layer of two cost maps, cell by cell (exact: both come from the same integers).
fn same_cost(a: &CostMap, b: &CostMap) -> bool {
    (0..N * N).all(|i| {
        a.class(i) == b.class(i)
            && a.distance_m(i).to_bits() == b.distance_m(i).to_bits()
            && a.weight(i).to_bits() == b.weight(i).to_bits()
    }) && a.min_weight().to_bits() == b.min_weight().to_bits()
}

#[test]
fn incremental_rebuild_equals_a_fresh_cost_map() {
    // A reused cost map (distance transform skipped when only free/unknown water changed)
    // must equal one built from scratch after every kind of change.
    let mut m = map_with(MapParams::default());
    m.set_lidar(idx_at(&m, 2.0, 2.0), LidarState::Occupied);
    let mut reused = CostMap::from_map(&m, CostParams::default());
    let before = reused.build_stamp();
    // Only free water added: same obstacles.
    for i in 0..N * N / 2 {
        m.set_lidar(i, LidarState::Free);
    }
    reused.rebuild(&m);
    assert!(reused.build_stamp() > before);
    assert!(same_cost(
        &reused,
        &CostMap::from_map(&m, CostParams::default())
    ));
    assert_eq!(reused.class(N * N - 1), CellClass::Unknown);
    // A new obstacle (lidar) and a proximity detection: the transform must be recomputed.
    m.set_lidar(idx_at(&m, 0.5, 0.5), LidarState::Occupied);
    reused.rebuild(&m);
    assert!(same_cost(
        &reused,
        &CostMap::from_map(&m, CostParams::default())
    ));
    m.update_range(PoseNed::new(3.0, 1.0, 0.0), &bow_sonar(Some(0.5)));
    reused.rebuild(&m);
    assert!(same_cost(
        &reused,
        &CostMap::from_map(&m, CostParams::default())
    ));
    // An obstacle removed again.
    m.set_lidar(idx_at(&m, 0.5, 0.5), LidarState::Free);
    reused.rebuild(&m);
    assert!(same_cost(
        &reused,
        &CostMap::from_map(&m, CostParams::default())
    ));
    assert_eq!(reused.class(idx_at(&m, 0.5, 0.5)), CellClass::Free);
}

/// The scan update as written before the bulk beam walk (a closure per cell over
/// [`raycast::traverse`]): the oracle the fast walk must equal bit for bit.
fn update_scan_reference(m: &mut OccupancyMap, pose: PoseNed, scan: &Scan) -> ScanOutcome {
    let mut out = ScanOutcome::default();
    let (rows, cols) = m.size();
    let start = m.grid_coords(pose.x_m, pose.y_m);
    let res = m.geometry.resolution_m;
    let rev_before = m.revision;
    m.revision += 1;
    let (hit, miss) = (m.params.log_odds_hit, m.params.log_odds_miss);
    let (lo, hi) = (m.params.log_odds_min, m.params.log_odds_max);
    let max_m = scan.range_max_m;
    let n = scan.beams.len();
    let near_hit = |i: usize| {
        scan.beams
            .get(i % n.max(1))
            .and_then(|b| b.range_m)
            .is_some_and(|r| r.is_finite() && r >= scan.range_min_m && r < 0.9 * max_m)
    };
    for (i, beam) in scan.beams.iter().enumerate() {
        if beam.range_m.is_none() && n >= 3 && near_hit(i + n - 1) && near_hit(i + 1) {
            out.dropouts += 1;
            continue;
        }
        let (range_m, hits) = match beam.range_m {
            Some(r) if r.is_finite() && r >= scan.range_min_m && r < max_m => (r, true),
            Some(r) if r.is_finite() && r >= max_m => (max_m, false),
            None if max_m.is_finite() && max_m > 0.0 => (max_m, false),
            _ => {
                out.beams_dropped += 1;
                continue;
            }
        };
        if !beam.angle_body_rad.is_finite() {
            out.beams_dropped += 1;
            continue;
        }
        out.beams_used += 1;
        let (s, c) = (pose.psi_rad + beam.angle_body_rad).sin_cos();
        let end = (start.0 - c * range_m / res, start.1 + s * range_m / res);
        let (ts, tiles_c, rev) = (m.params.tile_cells, m.tiles_c, m.revision);
        let (occ, free) = (m.params.occupied_above, m.params.free_below);
        let class = |l: f32| u8::from(l > occ) + 2 * u8::from(l < free);
        let (log_odds, tile_rev) = (&mut m.log_odds, &mut m.tile_rev);
        raycast::traverse(rows, cols, start, end, |r, col, last| {
            let l = &mut log_odds[r * cols + col];
            let before = class(*l);
            *l = (*l + if last && hits { hit } else { miss }).clamp(lo, hi);
            if class(*l) != before {
                out.cells_changed += 1;
                tile_rev[(r / ts) * tiles_c + col / ts] = rev;
            }
            true
        });
    }
    if out.cells_changed == 0 {
        m.revision = rev_before;
    }
    out
}

#[test]
fn scan_update_equals_the_per_cell_reference() {
    // Property: random revolutions from inside, on the edge of and outside the map (beams
    // leaving it, entering it, missing it), with hits, no-returns, dropouts and junk ranges,
    // leave the fast walk's map identical to the reference's: every log-odds bit, every tile
    // revision, the outcome counts.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let params = MapParams {
        tile_cells: 7,
        ..MapParams::default()
    };
    let mut fast = map_with(params);
    let mut slow = map_with(params);
    for round in 0..200 {
        let pose = PoseNed::new(
            rng.random_range(-1.0..5.0),
            rng.random_range(-1.0..5.0),
            rng.random_range(-4.0..4.0),
        );
        let beams = (0..rng.random_range(0..90))
            .map(|k| Beam {
                angle_body_rad: f64::from(k) * 0.07 + rng.random_range(-0.01..0.01),
                range_m: match rng.random_range(0..10) {
                    0 => None,
                    1 => Some(f64::NAN),
                    2 => Some(0.05),
                    3 => Some(9.0),
                    _ => Some(rng.random_range(0.15..2.0)),
                },
            })
            .collect();
        let s = scan(beams);
        let a = fast.update_scan(pose, &s);
        let b = update_scan_reference(&mut slow, pose, &s);
        assert_eq!(a, b, "round {round}");
        assert_eq!(fast.revision, slow.revision, "round {round}");
        assert_eq!(fast.tile_rev, slow.tile_rev, "round {round}");
        assert!(
            fast.log_odds
                .iter()
                .zip(&slow.log_odds)
                .all(|(x, y)| x.to_bits() == y.to_bits()),
            "round {round}"
        );
    }
    // The property had something to compare: cells of every state.
    let states: std::collections::HashSet<_> = (0..N * N).map(|i| fast.lidar(i)).collect();
    assert_eq!(states.len(), 3);
}
