//! Unit tests of the SLAM core on a synthetic room (exact ray-segment intersection).

use super::*;
use crate::sensors::{Beam, Scan};
use crate::time::Instant;

/// Walls of a 6 m × 5 m room with an L-shaped pier and a box, as segments [x0, y0, x1, y1].
const WALLS: [[f64; 4]; 10] = [
    [0.0, 0.0, 6.0, 0.0],
    [6.0, 0.0, 6.0, 5.0],
    [6.0, 5.0, 0.0, 5.0],
    [0.0, 5.0, 0.0, 0.0],
    [4.0, 1.0, 4.0, 2.5],
    [4.0, 2.5, 4.5, 2.5],
    [1.0, 3.5, 1.8, 3.5],
    [1.8, 3.5, 1.8, 4.1],
    [1.8, 4.1, 1.0, 4.1],
    [1.0, 4.1, 1.0, 3.5],
];

fn range(x: f64, y: f64, bearing: f64) -> Option<f64> {
    let (dy, dx) = bearing.sin_cos();
    let mut best: Option<f64> = None;
    for [x0, y0, x1, y1] in WALLS {
        let (ex, ey) = (x1 - x0, y1 - y0);
        let den = dx * ey - dy * ex;
        if den.abs() < 1e-12 {
            continue;
        }
        let t = ((x0 - x) * ey - (y0 - y) * ex) / den;
        let u = ((x0 - x) * dy - (y0 - y) * dx) / den;
        if t > 0.0 && (0.0..=1.0).contains(&u) && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    }
    best.filter(|&t| t <= 6.0)
}

fn scan_at(pose: PoseNed) -> Scan {
    let n = 364;
    let beams = (0..n)
        .map(|k| {
            let a = wrap_pi(k as f64 * std::f64::consts::TAU / n as f64);
            Beam {
                angle_body_rad: a,
                range_m: range(pose.x_m, pose.y_m, pose.psi_rad + a),
            }
        })
        .collect();
    Scan {
        stamp: Instant::ZERO,
        beams,
        range_min_m: 0.15,
        range_max_m: 6.0,
    }
}

fn room_slam(start: PoseNed) -> Slam {
    room_slam_with(SlamConfig::default(), start)
}

fn room_slam_with(config: SlamConfig, start: PoseNed) -> Slam {
    let g = GridGeometry::new(140, 120, 0.05, [-0.5, -0.5]);
    Slam::new(config, g).unwrap().with_initial_pose(start)
}

#[test]
fn interpolated_gradient_matches_finite_differences() {
    let start = PoseNed::new(2.0, 2.0, 0.3);
    let mut slam = room_slam(start);
    assert_eq!(
        slam.update(&scan_at(start), None).status,
        Status::Initialised
    );
    let mut checked = 0;
    for grid in slam.levels() {
        let res = grid.geometry().resolution_m;
        // Central differences with h = res/1000 inside a cell: the interpolant is bilinear, so
        // the difference is exact up to rounding; tolerance 1e-6 per metre.
        let h = res * 1e-3;
        for k in 0..400 {
            // Points scattered over the room, off the sample lattice.
            let x = 0.1 + (k as f64 * 0.7371) % 5.8;
            let y = 0.1 + (k as f64 * 0.3119) % 4.8;
            let (_, [gx, gy]) = grid.interpolate(x, y).unwrap();
            let f = |x: f64, y: f64| grid.interpolate(x, y).unwrap().0;
            let u = (x - grid.geometry().origin_ned[0]) / res - 0.5;
            let v = (y - grid.geometry().origin_ned[1]) / res - 0.5;
            let inside = |w: f64| (w - w.floor()) > 0.01 && (w - w.floor()) < 0.99;
            if !(inside(u) && inside(v)) {
                continue;
            }
            let fx = (f(x + h, y) - f(x - h, y)) / (2.0 * h);
            let fy = (f(x, y + h) - f(x, y - h)) / (2.0 * h);
            assert!(
                (fx - gx).abs() < 1e-6,
                "∂M/∂x at ({x}, {y}) res {res}: {gx} vs {fx}"
            );
            assert!(
                (fy - gy).abs() < 1e-6,
                "∂M/∂y at ({x}, {y}) res {res}: {gy} vs {fy}"
            );
            checked += usize::from(gx.abs() + gy.abs() > 1e-3);
        }
    }
    assert!(checked > 100, "only {checked} points with a gradient");
}

#[test]
fn single_match_converges_from_ten_centimetres_and_three_degrees() {
    let truth = PoseNed::new(2.5, 2.0, 0.2);
    for (dx, dy, dpsi_deg) in [
        (0.1, 0.0, 3.0),
        (0.0, -0.1, -3.0),
        (-0.07, 0.07, 3.0),
        (0.07, 0.07, -3.0),
    ] {
        // Without the prediction's weight, which pulls towards a wrong start (below).
        let unweighted = SlamConfig {
            prediction_weight: 0.0,
            ..Default::default()
        };
        let mut slam = room_slam_with(unweighted, truth);
        slam.update(&scan_at(truth), None);
        let mut weighted = room_slam(truth);
        weighted.update(&scan_at(truth), None);
        let offset = PoseNed::new(
            truth.x_m + dx,
            truth.y_m + dy,
            truth.psi_rad + f64::to_radians(dpsi_deg),
        );
        let mut at_truth = slam.clone();
        let out = slam.update(&scan_at(truth), Some(offset));
        let reference = at_truth.update(&scan_at(truth), Some(truth));
        // The default weight (3 points' worth) costs at most 3 mm from a 10 cm wrong start.
        let pulled = weighted.update(&scan_at(truth), Some(offset));
        assert!(
            pulled.pose.distance_m(reference.pose) < 0.003,
            "{:?} vs {:?}",
            pulled.pose,
            reference.pose
        );
        assert_eq!(out.status, Status::Tracked, "{out:?}");
        // Converges to the same minimum as a match started at the truth (2 mm, 0.05°)…
        assert!(
            out.pose.distance_m(reference.pose) < 0.002,
            "{:?} vs {:?}",
            out.pose,
            reference.pose
        );
        assert!(wrap_pi(out.pose.psi_rad - reference.pose.psi_rad).abs() < 0.05f64.to_radians());
        // … which the point-to-line finish puts within 5 mm and 0.3° of the truth (the grid
        // match alone: 3.5 cm, half a 5 cm cell, on a one-revolution map).
        assert!(
            out.pose.distance_m(truth) < 0.005,
            "{:?} vs {truth:?}",
            out.pose
        );
        assert!(
            wrap_pi(out.pose.psi_rad - truth.psi_rad).abs() < 0.3f64.to_radians(),
            "{out:?}"
        );
        // The score reads the grid, whose occupied cells lie beside the surface, not on it: at
        // the true pose about half the endpoints fall in them (0.38 here), well above the
        // failure bound `min_score` (0.2).
        assert!(out.score > 0.3, "score {}", out.score);
        // The covariance is positive definite and small (< 1 cm² in x, y).
        assert!(out.covariance.cholesky().is_some());
        assert!(
            out.covariance[(0, 0)] < 1e-4 && out.covariance[(1, 1)] < 1e-4,
            "{}",
            out.covariance
        );
    }
}

#[test]
fn odd_scans_do_not_panic_and_report_too_few_beams() {
    let start = PoseNed::new(2.0, 2.0, 0.0);
    let mut slam = room_slam(start);
    let mut s = scan_at(start);
    let empty = Scan {
        beams: vec![],
        ..s.clone()
    };
    assert_eq!(slam.update(&empty, None).status, Status::TooFewBeams);
    let none = Scan {
        beams: s
            .beams
            .iter()
            .map(|b| Beam {
                range_m: None,
                ..*b
            })
            .collect(),
        ..s.clone()
    };
    assert_eq!(slam.update(&none, None).status, Status::TooFewBeams);
    let nan = Scan {
        beams: s
            .beams
            .iter()
            .map(|b| Beam {
                range_m: Some(f64::NAN),
                ..*b
            })
            .collect(),
        ..s.clone()
    };
    assert_eq!(slam.update(&nan, None).status, Status::TooFewBeams);
    let bad_limits = Scan {
        range_max_m: f64::NAN,
        ..s.clone()
    };
    assert_eq!(slam.update(&bad_limits, None).status, Status::TooFewBeams);
    // A NaN hint is ignored, infinite angles are skipped; the scan still initialises.
    s.beams[0].angle_body_rad = f64::INFINITY;
    let nan_hint = PoseNed {
        x_m: f64::NAN,
        ..start
    };
    assert_eq!(slam.update(&s, Some(nan_hint)).status, Status::Initialised);
    assert_eq!(slam.pose(), start);
    assert_eq!(slam.counters().failed, 4);
}

#[test]
fn jumps_and_poor_matches_are_reported() {
    let start = PoseNed::new(2.0, 2.0, 0.0);
    let mut slam = room_slam(start);
    slam.update(&scan_at(start), None);
    // The scan from 1 m away, with a hint at the start: the match may not move that far.
    let far = PoseNed::new(3.0, 2.0, 0.0);
    let out = slam.update(&scan_at(far), Some(start));
    assert!(
        matches!(out.status, Status::Jump | Status::PoorMatch),
        "{out:?}"
    );
    assert!(!out.status.is_ok() && !out.map_updated);
    // A scan of a different place (all beams 0.5 m): nothing matches.
    let mut s = scan_at(start);
    s.beams.iter_mut().for_each(|b| b.range_m = Some(0.5));
    let out = slam.update(&s, Some(start));
    assert!(!out.status.is_ok(), "{out:?}");
    assert!(out.covariance[(0, 0)] >= 1e6);
}

#[test]
fn bad_configuration_is_a_typed_error() {
    let g = GridGeometry::new(10, 10, 0.05, [0.0, 0.0]);
    let bad = |c: SlamConfig| Slam::new(c, g).unwrap_err();
    assert!(matches!(
        bad(SlamConfig {
            levels: 0,
            ..Default::default()
        }),
        SlamError::Parameter { name: "levels", .. }
    ));
    assert!(matches!(
        bad(SlamConfig {
            max_jump_m: f64::NAN,
            ..Default::default()
        }),
        SlamError::Parameter {
            name: "max_jump_m",
            ..
        }
    ));
    assert!(matches!(
        bad(SlamConfig {
            prediction_weight: -1.0,
            ..Default::default()
        }),
        SlamError::Parameter {
            name: "prediction_weight",
            ..
        }
    ));
    let empty = GridGeometry::new(0, 10, 0.05, [0.0, 0.0]);
    assert!(matches!(
        Slam::new(SlamConfig::default(), empty),
        Err(SlamError::Geometry { .. })
    ));
    let huge = GridGeometry::new(1 << 20, 1 << 20, 0.05, [0.0, 0.0]);
    assert!(matches!(
        Slam::new(SlamConfig::default(), huge),
        Err(SlamError::Geometry { .. })
    ));
    let neg = GridGeometry::new(10, 10, -0.05, [0.0, 0.0]);
    assert!(Slam::new(SlamConfig::default(), neg).is_err());
}

/// Only the beams that end on the east wall (x = 6 m): one straight wall in view.
fn east_wall_scan(pose: PoseNed) -> Scan {
    let mut s = scan_at(pose);
    for b in &mut s.beams {
        let on_wall = b.range_m.is_some_and(|r| {
            let (x, _) = pose.body_to_ned(r * b.angle_body_rad.cos(), r * b.angle_body_rad.sin());
            x > 5.95
        });
        if !on_wall {
            b.range_m = None;
        }
    }
    s
}

#[test]
fn along_a_lone_wall_the_match_keeps_the_prediction() {
    let truth = PoseNed::new(4.5, 2.5, 0.1);
    let mut slam = room_slam(truth);
    assert_eq!(
        slam.update(&east_wall_scan(truth), None).status,
        Status::Initialised
    );
    // The hint is 3 cm off across the wall (x) and 10 cm along it (y), 2° off in heading.
    let hint = PoseNed::new(truth.x_m - 0.03, truth.y_m + 0.1, truth.psi_rad + 0.035);
    let out = slam.update(&east_wall_scan(truth), Some(hint));
    assert_eq!(out.status, Status::Tracked, "{out:?}");
    // Across the wall and in heading the scan wins: within 4 cm and 0.5° of the truth (a
    // noise-free one-revolution map at 5 cm cells: the wall face x = 6 m is a cell boundary, so
    // its hits are sampled 2.5 cm behind it, at the cell centre, and the Gauss–Newton steps on
    // the piecewise-linear map end up to 1.5 cm beyond that: 3.8 cm here), nearer it than the
    // hint in heading…
    assert!((out.pose.x_m - truth.x_m).abs() < 0.04, "{out:?}");
    let dpsi = wrap_pi(out.pose.psi_rad - truth.psi_rad).abs();
    assert!(dpsi < 0.5f64.to_radians(), "{out:?}");
    // … along it the pose stays at the prediction (to 5 mm, of the 10 cm the hint is off: the
    // free direction found from the normals is not exactly the wall's), the scan says nothing.
    assert!((out.pose.y_m - hint.y_m).abs() < 0.005, "{out:?}");
}

#[test]
fn surfaces_the_map_does_not_know_yet_leave_the_lone_wall_degenerate() {
    let truth = PoseNed::new(4.5, 2.5, 0.1);
    let mut slam = room_slam(truth);
    // The map knows only the east wall (x = 6 m).
    assert_eq!(
        slam.update(&east_wall_scan(truth), None).status,
        Status::Initialised
    );
    // The full scan also sees the room's other walls, the pier and the box: by geometry alone
    // nothing is free…
    let full = valid_points(&scan_at(truth));
    assert!(degeneracy::weak_directions(
        &full,
        &degeneracy::body_normals(&full),
        &[],
        truth.psi_rad
    )
    .is_empty());
    // … but those surfaces are not in the map, so against it only the east wall constrains:
    // one free direction, along the wall (world y, to 0.05 of the unit vector, sign free).
    let known = slam.known_weights(&full, truth);
    let weak = degeneracy::weak_directions(
        &full,
        &degeneracy::body_normals(&full),
        &known,
        truth.psi_rad,
    );
    assert_eq!(weak.len(), 1, "{weak:?}");
    assert!(weak[0][1].abs() > 0.95, "{weak:?}");
    // Once the map knows them too, nothing is free.
    slam.integrate(truth, &full);
    let known = slam.known_weights(&full, truth);
    assert!(degeneracy::weak_directions(
        &full,
        &degeneracy::body_normals(&full),
        &known,
        truth.psi_rad
    )
    .is_empty());
}

/// Range noise like the simulator's lidar (σ = 2 mm + 0.5 % of range), from a seeded
/// generator so that the test is deterministic.
fn noisy(mut scan: Scan, seed: u64) -> Scan {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for b in &mut scan.beams {
        if let Some(r) = b.range_m.as_mut() {
            // Box–Muller.
            let (u, v): (f64, f64) = (rng.random::<f64>().max(1e-12), rng.random());
            let z = (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos();
            *r += z * (0.002 + 0.005 * *r);
        }
    }
    scan
}

/// Tracks the room along a curve, every revolution given the true pose as its prediction:
/// the position RMSE over revolutions 1-59 [m].
fn tracking_rmse_from_perfect_predictions(config: SlamConfig, noise: bool) -> f64 {
    let start = PoseNed::new(2.0, 2.0, 0.3);
    let g = GridGeometry::new(140, 120, 0.05, [-0.5, -0.5]);
    let mut slam = Slam::new(config, g).unwrap().with_initial_pose(start);
    let mut sum = 0.0;
    for i in 0..60u32 {
        let t = f64::from(i) * 0.05;
        let truth = PoseNed::new(2.0 + 0.4 * t, 2.0 + 0.2 * t.sin(), 0.3 + 0.2 * t);
        let scan = if noise {
            noisy(scan_at(truth), u64::from(i))
        } else {
            scan_at(truth)
        };
        let out = slam.update(&scan, Some(truth));
        assert!(out.status.is_ok(), "revolution {i}: {:?}", out.status);
        if i > 0 {
            sum += out.pose.distance_m(truth).powi(2);
        }
    }
    (sum / 59.0).sqrt()
}

#[test]
fn the_point_to_line_match_is_sub_cell_accurate() {
    let grid_only = SlamConfig {
        point_to_line: false,
        ..Default::default()
    };
    // Measured 2026-12-22 (5 cm cells): grid match alone 36 mm noise-free and 23 mm with the
    // lidar's noise; with the point-to-line finish 0.7 mm and 1.9 mm (against the pooled
    // centroids of `surfels`; 0.2 mm and 4 mm against the nearest cell's centroid).
    let exact = tracking_rmse_from_perfect_predictions(SlamConfig::default(), false);
    let exact_grid = tracking_rmse_from_perfect_predictions(grid_only, false);
    assert!(
        exact < 0.002,
        "noise-free, refined: RMSE {exact} m (bound 2 mm)"
    );
    assert!(
        exact_grid > 0.01,
        "noise-free, grid only: RMSE {exact_grid} m (expected > 1 cm)"
    );
    let noisy_rmse = tracking_rmse_from_perfect_predictions(SlamConfig::default(), true);
    let noisy_grid = tracking_rmse_from_perfect_predictions(grid_only, true);
    eprintln!(
        "tracking RMSE [mm]: noise-free {:.2} refined / {:.2} grid; noisy {:.2} / {:.2}",
        exact * 1e3,
        exact_grid * 1e3,
        noisy_rmse * 1e3,
        noisy_grid * 1e3
    );
    assert!(
        noisy_rmse < 0.008,
        "noisy, refined: RMSE {noisy_rmse} m (bound 8 mm)"
    );
    assert!(
        noisy_rmse < 0.5 * noisy_grid,
        "noisy: refined {noisy_rmse} m not under half the grid match's {noisy_grid} m"
    );
}
