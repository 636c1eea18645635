//! A KNOWN FAILURE of issue 9 (ignored in CI; `cargo test -p sim --test low_post_blind_gap --
//! --ignored --nocapture`, seconds): small low posts (0.2 m square, below the lidar plane) off
//! the start heading, on the line of a go-to. The four ultrasonic cones (±15° at the bow, sides
//! and stern) leave 60° gaps; a post in a gap is not seen until the boat has turned towards it,
//! and the boat touches it, mostly without the ultrasonic stop tripping. Wanted: no contact in
//! any of these lock-step runs (deterministic, seed 4). Found on 2026-12-21: contact in every
//! case below. The SITL form of the problem is `tests/tests/sitl_low_obstacle.rs`.
#![allow(clippy::unwrap_used)]

use autopilot::world::{GridGeometry, Terrain, TerrainGrid};
use sim::runner;
use sim::scenario::Scenario;

/// Contacts of a go-to from (10, 10) heading north towards `bearing_deg`, 6 m, with a post
/// `distance_m` from the start on that line; and the ultrasonic stops said.
fn run(bearing_deg: f64, distance_m: f64) -> (u64, Vec<String>) {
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
             time_limit_s = 60\n[[items]]\nkind = \"waypoint\"\nposition = [{}, {}]\n",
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
    (out.report.contacts, stops)
}

#[test]
#[ignore = "known failure: low posts in the ultrasonic cones' blind gaps are touched"]
fn low_posts_in_the_ultrasonic_blind_gaps_are_not_touched() {
    let mut touched = Vec::new();
    for (bearing_deg, distance_m) in [(45.0, 1.2), (45.0, 1.4), (45.0, 1.6), (60.0, 1.2)] {
        let (contacts, stops) = run(bearing_deg, distance_m);
        eprintln!("post at {bearing_deg}°, {distance_m} m: {contacts} contacts, stops {stops:?}");
        if contacts > 0 {
            touched.push((bearing_deg, distance_m, contacts));
        }
    }
    assert!(
        touched.is_empty(),
        "touched (bearing deg, distance m, contacts): {touched:?}"
    );
}
