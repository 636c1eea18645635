//! Thesis Fig. 6.1: on the harbour, low boats below the lidar plane are seen by the ultrasonic
//! sensors only. Passing near the low boat east of the start, the proximity layer marks it,
//! the lidar layer never marks a low boat, and there is no contact.

use autopilot::map::LidarState;
use autopilot::world::Terrain;
use sim::runner;
use sim::scenario::Scenario;
use std::path::Path;

#[test]
fn only_the_proximity_layer_sees_the_low_boats() {
    // The low boat at about (9.0, 12.0) m; the route passes it at about 0.8 m.
    let s = Scenario::parse(
        "map = \"harbour\"\nstart = [8.0, 10.0, 0.0]\nseed = 4\ntime_limit_s = 80\nnoise = false\n\
         [[items]]\nkind = \"waypoint\"\nposition = [10.5, 11.2]\n\
         [[items]]\nkind = \"waypoint\"\nposition = [11.0, 13.0]\n",
        Path::new("."),
    )
    .unwrap();
    let out = runner::run(&s, &mut |_| {}).unwrap();
    assert_eq!(out.report.contacts, 0, "{:?}", out.report.events);
    let grid = out.site.world.grid();
    let g = grid.geometry();
    let map = out.pilot.navigation().map();
    let (mut low_cells, mut low_seen_by_lidar, mut proximity_on_low) = (0, 0, 0);
    for c in g.cells() {
        if grid.get(c) != Some(Terrain::Low) {
            continue;
        }
        low_cells += 1;
        let [x, y] = g.cell_center_ned(c);
        let Some(i) = map.cell_at(x, y) else { continue };
        if map.lidar(i) == LidarState::Occupied {
            low_seen_by_lidar += 1;
        }
        // A proximity detection on the low boat or its edge (within one cell).
        let near = [(0.0, 0.0), (0.1, 0.0), (-0.1, 0.0), (0.0, 0.1), (0.0, -0.1)]
            .iter()
            .any(|(dx, dy)| {
                map.cell_at(x + dx, y + dy)
                    .is_some_and(|j| map.proximity(j))
            });
        if near {
            proximity_on_low += 1;
        }
    }
    assert!(low_cells > 0);
    assert_eq!(low_seen_by_lidar, 0, "the lidar never marks a low boat");
    assert!(
        proximity_on_low >= 3,
        "the ultrasonic sensors marked the low boat passed near ({proximity_on_low} cells)"
    );
}
