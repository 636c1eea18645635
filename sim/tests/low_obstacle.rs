//! The thesis's low obstacle (sec. 6.2): a block below the lidar plane (green) across the path
//! of a go-to. Only the ultrasonic sensors see it: the detections go into the map's proximity
//! layer, the path is replanned around it, and the mission completes without touching it. (At
//! this speed the wall is seen at 1 m and avoided before the ultrasonic stop's 0.5 m; the stop
//! itself is tested on the pilot, `autopilot/src/pilot/proximity_stop.rs` and `cycle.rs`.)

use autopilot::world::{GridGeometry, Terrain, TerrainGrid};
use sim::report::Outcome;
use sim::runner;
use sim::scenario::Scenario;

#[test]
fn a_low_obstacle_only_the_ultrasonic_sensors_see_is_mapped_and_avoided() {
    let geometry = GridGeometry {
        rows: 200,
        cols: 200,
        resolution_m: 0.1,
        origin_ned: [0.0, 0.0],
    };
    let mut grid = TerrainGrid::free(geometry).unwrap();
    // A low wall 2 m wide (east 9-11 m) and 0.4 m deep (north 13.0-13.4 m), across the line
    // from (10, 10) to (17, 10).
    for cell in geometry.cells().collect::<Vec<_>>() {
        let [x, y] = geometry.cell_center_ned(cell);
        if (13.0..13.4).contains(&x) && (9.0..11.0).contains(&y) {
            grid.set(cell, Terrain::Low);
        }
    }
    let dir = std::env::temp_dir().join(format!("saucer-low-obstacle-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("low.png"), grid.to_png_bytes().unwrap()).unwrap();
    let s = Scenario::parse(
        "map = \"low.png\"\nresolution = 0.1\nstart = [10.0, 10.0, 0.0]\nseed = 4\n\
         time_limit_s = 150\n[[items]]\nkind = \"waypoint\"\nposition = [17.0, 10.0]\n",
        &dir,
    )
    .unwrap();
    let mut warnings = Vec::new();
    let out = runner::run(&s, &mut |p| {
        for e in p.events {
            if let autopilot::pilot::Event::Warning { message } = e {
                warnings.push((p.t_s, p.pose, message.clone()));
            }
        }
    })
    .unwrap();
    let r = &out.report;
    eprintln!("warnings: {warnings:?}");
    assert_eq!(r.outcome, Outcome::Completed, "{}", r.reason);
    assert_eq!(r.contacts, 0, "the hull touched the low wall");
    // The wall is in the proximity layer (the lidar cannot see it).
    let map = out.pilot.navigation().map();
    let marked = geometry
        .cells()
        .filter(|&c| {
            let [x, y] = geometry.cell_center_ned(c);
            (12.8..13.6).contains(&x)
                && (9.0..11.0).contains(&y)
                && map.proximity(c.row * geometry.cols + c.col)
        })
        .count();
    assert!(
        marked >= 3,
        "only {marked} cells of the low wall in the proximity layer"
    );
    // The path went around it: the boat crossed the wall's row outside its 2 m width.
    let crossing = out
        .trace
        .samples
        .iter()
        .find(|s| s.eta.x_m > 13.2)
        .map(|s| s.eta.y_m)
        .unwrap();
    assert!(
        !(9.0 - 0.274..11.0 + 0.274).contains(&crossing),
        "crossed the wall's row at east {crossing:.2} m"
    );
    std::fs::remove_dir_all(&dir).ok();
}
