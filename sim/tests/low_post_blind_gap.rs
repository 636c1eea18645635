//! Issue 9: small low posts (0.2 m square, below the lidar plane) off the start heading, on
//! the line of a go-to (`cargo test -p sim --test low_post_blind_gap -- --nocapture`, seconds).
//! The four ultrasonic cones (±15° at the bow, sides and stern) leave 60° gaps; a boat that
//! moves off towards the goal at once carries its hull into the gap before any sensor has
//! looked there, and touched the posts at (45°, 1.2 m), (45°, 1.4 m) and (60°, 1.2 m) (main
//! 9d7229c). The pilot now looks before it goes (`autopilot::pilot::turn_first`): it turns
//! on the spot until the way ahead is within the bow cone, so the bow sensor finds the post
//! (the proximity layer marks it, the path is replanned around it). Wanted: no contact and
//! the go-to completed within 90 s (main 9d7229c took 45-48 s where it completed; looking first, 52-58 s), in every lock-step run (deterministic, seed 4).
//! The SITL form of the problem is `tests/tests/sitl_low_obstacle.rs`.
#![allow(clippy::unwrap_used)]

use autopilot::world::{GridGeometry, Terrain, TerrainGrid};
use sim::report::Outcome;
use sim::runner;
use sim::scenario::Scenario;

/// Contacts of a go-to from (10, 10) heading north towards `bearing_deg`, 6 m, with a post
/// `distance_m` from the start on that line; how the run ended; and the ultrasonic stops said.
fn run(bearing_deg: f64, distance_m: f64) -> (u64, Outcome, f64, Vec<String>) {
    let geometry = GridGeometry {
        rows: 200,
        cols: 200,
        resolution_m: 0.1,
        origin_ned: [0.0, 0.0],
    };
    let (s, c) = bearing_deg.to_radians().sin_cos();
    let post = (10.0 + distance_m * c, 10.0 + distance_m * s);
    let mut grid = TerrainGrid::free(geometry).unwrap();
    for cell in geometry.cells().collect::<Vec<_>>() {
        let [x, y] = geometry.cell_center_ned(cell);
        if (x - post.0).abs() < 0.1 && (y - post.1).abs() < 0.1 {
            grid.set(cell, Terrain::Low);
        }
    }
    let dir = std::env::temp_dir().join(format!(
        "saucer-low-post-{}-{bearing_deg}-{distance_m}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("low.png"), grid.to_png_bytes().unwrap()).unwrap();
    let goal = (10.0 + 6.0 * c, 10.0 + 6.0 * s);
    let scenario = Scenario::parse(
        &format!(
            "map = \"low.png\"\nresolution = 0.1\nstart = [10.0, 10.0, 0.0]\nseed = 4\n\
             time_limit_s = 90\n[[items]]\nkind = \"waypoint\"\nposition = [{}, {}]\n",
            goal.0, goal.1
        ),
        &dir,
    )
    .unwrap();
    let mut stops = Vec::new();
    let out = runner::run(&scenario, &mut |p| {
        for e in p.events {
            if let autopilot::pilot::Event::Warning { message } = e {
                if message.starts_with("Obstacle:") {
                    stops.push(format!("{:.1} s {message}", p.t_s));
                }
            }
        }
    })
    .unwrap();
    std::fs::remove_dir_all(&dir).ok();
    (
        out.report.contacts,
        out.report.outcome,
        out.report.sim_time_s,
        stops,
    )
}

#[test]
fn low_posts_in_the_ultrasonic_blind_gaps_are_not_touched() {
    let mut touched = Vec::new();
    let mut unfinished = Vec::new();
    for (bearing_deg, distance_m) in [(45.0, 1.2), (45.0, 1.4), (45.0, 1.6), (60.0, 1.2)] {
        let (contacts, outcome, t_s, stops) = run(bearing_deg, distance_m);
        eprintln!(
            "post at {bearing_deg}°, {distance_m} m: {contacts} contacts, {outcome:?} at \
             {t_s:.1} s, stops {stops:?}"
        );
        if contacts > 0 {
            touched.push((bearing_deg, distance_m, contacts));
        }
        if outcome != Outcome::Completed {
            unfinished.push((bearing_deg, distance_m, outcome));
        }
    }
    assert!(
        unfinished.is_empty(),
        "go-to not completed within 90 s (bearing deg, distance m, outcome): {unfinished:?}"
    );
    assert!(
        touched.is_empty(),
        "touched (bearing deg, distance m, contacts): {touched:?}"
    );
}
