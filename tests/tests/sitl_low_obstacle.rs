//! End-to-end SITL (rig in `saucer_tests::sitl`): the thesis's low obstacle (sec. 6.2), a wall
//! below the lidar plane across a guided go-to 2.9 m north, in the simulator's world only (the
//! daemon's chart, the bundled `open` map, has nothing there). Only the ultrasonic sensors see
//! it: their readings come over the real boat link from the firmware in the loop into the
//! daemon's proximity layer (the ground station's tile mirror shows them). Wanted: the path goes
//! around it, the go-to completes, the hull never touches it, and a detection nearer than the
//! 0.5 m stop distance stops the boat in words ("Obstacle: ...").
//!
//! The stop distance is set to the proximity layer's 1 m over MAVLink (`PRX_STOP_DIST`,
//! default 0.5 m) so that the first readings of the wall stop the boat: the stop, the mark and
//! the replan are all exercised end to end. `cargo test -p saucer-tests --test
//! sitl_low_obstacle -- --nocapture` (about 50 s of real time).
//! History: before the pilot looked before it went (`autopilot::pilot::turn_first`) the hull
//! touched the wall during the detour, in the 60° gap between the bow and port cones. With it
//! the test passed 4 times, then the fresh-clone CI of 5c8baeb touched the wall's west end
//! once (2 control-loop overruns): the closest pass was about 6 cm (5.8-6.2 cm in two runs).
//! Since 2026-12-22 an ultrasonic detection the lidar does not explain counts 8 cm nearer in
//! the cost map (`autopilot::map::keep_out`): in eleven runs on a machine shared with builds
//! the closest pass was 0.168-0.176 m (nine runs) or 0.109-0.110 m (two; one of them had 2
//! control-loop overruns), one stop in words at 0.99 m, 66-72 proximity cells at the wall, about 50 s for
//! the go-to. The test asserts 0 contacts and an 8 cm pass (more than the 6 cm before the
//! margin, with 3 cm to spare below the closest run seen).
#![allow(clippy::unwrap_used, missing_docs)]

use autopilot::frames::PoseNed;
use autopilot::world::{Terrain, TerrainGrid};
use mav_dialect::saucer::*;
use saucer_tests::sitl::{under_way_to, Rig};
use sim::boatlink::Electrics;
use sim::World;
use std::time::{Duration, Instant};

/// The wall: north 11.4-11.8 m, east 9-11 m, 2 m wide across the line (10, 10) → (12.9, 10);
/// 1.13 m from the bow sensor at the start, beyond the proximity layer's 1 m: found under way.
fn in_wall(x: f64, y: f64) -> bool {
    (11.4..11.8).contains(&x) && (9.0..11.0).contains(&y)
}

/// Gap [m] between the hull (radius 0.274 m) at NED (x, y) and the wall's rectangle.
fn hull_gap_m(x: f64, y: f64) -> f64 {
    let dx = (11.4 - x).max(x - 11.8).max(0.0);
    let dy = (9.0 - y).max(y - 11.0).max(0.0);
    dx.hypot(dy) - autopilot::map::HULL_RADIUS_M
}

#[test]
fn a_low_wall_only_the_ultrasonic_sensors_see_is_mapped_and_avoided() {
    let open = autopilot::world::bundled("open").unwrap().grid;
    let g = *open.geometry();
    let mut grid: TerrainGrid = open;
    for cell in g.cells().collect::<Vec<_>>() {
        let [x, y] = g.cell_center_ned(cell);
        if in_wall(x, y) {
            grid.set(cell, Terrain::Low);
        }
    }
    let start = PoseNed::new(10.0, 10.0, 0.0);
    let mut rig = Rig::start_in(
        "sitl-low-wall",
        "open",
        World::new(grid),
        start,
        Electrics::default(),
    );
    // The stop distance at the proximity layer's 1 m (default 0.5 m): the first readings of
    // the wall, at about 1 m, are inside it, so the stop itself is exercised end to end.
    rig.gs.wait_heartbeat(Duration::from_secs(5)).unwrap();
    assert_eq!(rig.gs.param_set("PRX_STOP_DIST", 1.0).unwrap(), 1.0);
    under_way_to(&mut rig, 12.9, 10.0);
    let end = Instant::now() + Duration::from_secs(90);
    let done = |rig: &Rig| rig.gs.lines().iter().any(|l| l.starts_with("Guided: done"));
    while !done(&rig) && Instant::now() < end {
        rig.gs.pump(Duration::from_millis(200));
    }
    let track: Vec<(f64, f64)> = rig
        .gs
        .log
        .iter()
        .filter_map(|r| match &r.frame.message {
            Some(MavMessage::LOCAL_POSITION_NED(p)) => Some((f64::from(p.x), f64::from(p.y))),
            _ => None,
        })
        .collect();
    let stops: Vec<String> = rig
        .gs
        .lines()
        .into_iter()
        .filter(|l| l.starts_with("Obstacle:"))
        .collect();
    // The ground station's mirror of the live map: where the proximity layer has the wall.
    assert_eq!(
        rig.gs.param_set("MAP_TILE_BPS", 50_000.0).unwrap(),
        50_000.0
    );
    let since = rig.gs.log.len();
    assert_eq!(rig.gs.request_message(53_001, 0.0).unwrap(), 0);
    let n_tiles = g.rows.div_ceil(16) * g.cols.div_ceil(16);
    let (mirror, seen) = rig
        .gs
        .mirror_tiles(since, n_tiles, Duration::from_secs(10))
        .unwrap();
    let layers = |c: autopilot::world::Cell| {
        mav_dialect::tile::cell_layers(mirror.cells[c.row * g.cols + c.col])
    };
    // The wall and a cell around it (a reading's arc lies on the wall's near face).
    let near_wall = |c: autopilot::world::Cell| {
        let [x, y] = g.cell_center_ned(c);
        (11.2..12.0).contains(&x) && (8.9..11.1).contains(&y)
    };
    let marked = g
        .cells()
        .filter(|&c| near_wall(c) && layers(c).1 == 2)
        .count();
    let lidar_marked = g
        .cells()
        .filter(|&c| {
            let [x, y] = g.cell_center_ned(c);
            in_wall(x, y) && layers(c).0 == 2
        })
        .count();
    let completed = done(&rig);
    let s = rig.stop();
    let sampled: Vec<String> = track
        .iter()
        .step_by(10)
        .map(|(x, y)| format!("({x:.2}, {y:.2})"))
        .collect();
    let closest_m = track
        .iter()
        .map(|&(x, y)| hull_gap_m(x, y))
        .fold(f64::INFINITY, f64::min);
    eprintln!(
        "{} contacts; closest hull-to-wall gap {closest_m:.3} m; ultrasonic stops {stops:?}; \
         {marked} proximity cells at the wall, {lidar_marked} lidar-occupied; track (1 s \
         apart) {}",
        s.contacts,
        sampled.join(" ")
    );
    assert_eq!(seen, n_tiles, "every tile arrived");
    assert_eq!(
        s.contacts,
        0,
        "the hull touched the low wall; last position {:?}",
        track.last()
    );
    assert!(completed, "the go-to did not complete within 90 s");
    assert!(
        closest_m >= 0.08,
        "the hull passed {closest_m:.3} m from the wall; want ≥ 0.08 m (the keep-out margin)"
    );
    // Around the wall: the boat crossed its row (north 11.6 m) clear of its 2 m width.
    let crossing = track.iter().find(|p| p.0 > 11.6).map(|p| p.1).unwrap();
    assert!(
        !(9.0 - 0.274..11.0 + 0.274).contains(&crossing),
        "crossed the wall's row at east {crossing:.2} m (the wall spans 9-11 m, hull radius 0.274 m)"
    );
    assert!(
        stops
            .iter()
            .any(|l| l.contains("ultrasonic") && l.contains("stopped, replanning")),
        "no ultrasonic stop in words: {stops:?}"
    );
    assert!(
        marked >= 3,
        "only {marked} cells at the wall in the proximity layer"
    );
    assert_eq!(lidar_marked, 0, "the lidar cannot see a low wall");
}
