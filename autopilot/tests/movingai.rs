//! The grid search reproduces the optimal lengths of the Moving AI benchmark (arena, brc997d;
//! all queries): |Δ| ≤ 1e-3 per query, length-0 entries unreachable or trivial.
#![allow(clippy::unwrap_used)]

use autopilot::plan::scen::{self, Solver, Summary, Verdict};
use autopilot::world::TerrainGrid;
use std::path::Path;

const DIR: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/benchmarks/movingai"
);

fn run(name: &str) -> Summary {
    let dir = Path::new(DIR);
    let map_path = dir.join(format!("{name}.map"));
    assert!(
        map_path.exists(),
        "benchmark map {} not found",
        map_path.display()
    );
    let grid = TerrainGrid::load(&map_path, 1.0, [0.0, 0.0]).unwrap();
    let g = *grid.geometry();
    let passable: Vec<bool> = grid.cells().iter().map(|t| !t.blocks_hull()).collect();
    let text = std::fs::read_to_string(dir.join(format!("{name}.map.scen"))).unwrap();
    let entries = scen::parse(&text).unwrap();
    let mut solver = Solver::new(&passable, g.cols, g.rows);
    let mut s = Summary::default();
    for e in &entries {
        let v = solver.solve(e);
        assert!(
            !matches!(v, Verdict::Mismatch { .. } | Verdict::BadQuery(_)),
            "{name}: {e:?} gave {v:?}"
        );
        s.add(&v, 0.0);
    }
    assert_eq!(s.queries, entries.len());
    s
}

#[test]
fn arena_all_queries_optimal() {
    let s = run("arena");
    assert_eq!(s.mismatches, 0);
    assert_eq!(s.solved, 160);
    assert!(s.max_abs_error <= scen::TOLERANCE, "{}", s.max_abs_error);
}

#[test]
fn brc997d_all_queries_optimal() {
    let s = run("brc997d");
    assert_eq!(s.mismatches, 0);
    // 679 entries: 669 with a listed length, 10 listed 0 that are unreachable pairs.
    assert_eq!(s.solved, 669);
    assert_eq!(s.unreachable, 10);
    assert!(s.max_abs_error <= scen::TOLERANCE, "{}", s.max_abs_error);
}
