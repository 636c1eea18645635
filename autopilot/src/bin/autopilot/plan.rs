//! `autopilot plan`: one path on a map (thesis or octile cost) as JSON, or a whole Moving AI
//! scenario file checked against its optimal lengths.

use anyhow::{anyhow, bail, Context};
use autopilot::frames::PoseNed;
use autopilot::map::{CostMap, CostParams, HeadingCost, MapParams, OccupancyMap};
use autopilot::plan::astar::{GridAstar, Passable};
use autopilot::plan::scen::{self, Summary};
use autopilot::plan::{Planner, PlannerParams, PointNed};
use autopilot::world::{bundled, TerrainGrid};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Cost model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CostKind {
    /// Eq. 5.6 weights plus inflation (the thesis cost map).
    Thesis,
    /// Moving AI octile: straight 1, diagonal √2, no inflation.
    Octile,
}

/// Arguments of `autopilot plan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Map: a .png / .map / .txt file or a bundled map name (harbour, basin, open).
    #[arg(long)]
    map: Option<String>,
    /// Cell size [m] (default: the bundled map's own, else 0.1 for PNG/text and 1 for .map).
    #[arg(long)]
    resolution: Option<f64>,
    /// Start, NED metres "X,Y".
    #[arg(long, value_parser = parse_xy, allow_hyphen_values = true)]
    from: Option<(f64, f64)>,
    /// Goal, NED metres "X,Y".
    #[arg(long, value_parser = parse_xy, allow_hyphen_values = true)]
    to: Option<(f64, f64)>,
    /// Vessel heading at the start [deg]; turns on the heading cost (thesis appendix A.2).
    #[arg(long = "heading", allow_hyphen_values = true)]
    heading_deg: Option<f64>,
    /// Cost model.
    #[arg(long, value_enum, default_value = "thesis")]
    cost: CostKind,
    /// Run a Moving AI scenario file instead (needs --cost octile); the map is taken from the
    /// scenario's directory unless --map is given.
    #[arg(long)]
    scen: Option<PathBuf>,
}

fn parse_xy(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("expected X,Y, got {s:?}"))?;
    let x: f64 = a.trim().parse().map_err(|_| format!("bad X in {s:?}"))?;
    let y: f64 = b.trim().parse().map_err(|_| format!("bad Y in {s:?}"))?;
    if !(x.is_finite() && y.is_finite()) {
        return Err(format!("non-finite coordinate in {s:?}"));
    }
    Ok((x, y))
}

fn load_map(spec: &str, resolution: Option<f64>) -> anyhow::Result<TerrainGrid> {
    let path = Path::new(spec);
    if !path.exists() && !spec.contains('.') && !spec.contains('/') {
        let b = bundled(spec)?;
        return Ok(match resolution {
            Some(r) => b.grid.with_placement(r, b.info.origin_ned)?,
            None => b.grid,
        });
    }
    let default = if spec.ends_with(".map") { 1.0 } else { 0.1 };
    Ok(TerrainGrid::load(
        path,
        resolution.unwrap_or(default),
        [0.0, 0.0],
    )?)
}

/// Runs the subcommand.
///
/// # Errors
/// Bad flags, unreadable or malformed files and failed plans, naming the cause; the dispatcher
/// prints it in one line and exits 2.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if let Some(r) = args.resolution {
        if !(r.is_finite() && r > 0.0) {
            bail!("--resolution must be a positive number of metres, got {r}");
        }
    }
    if let Some(scen_path) = &args.scen {
        if args.cost != CostKind::Octile {
            bail!("--scen needs --cost octile (Moving AI semantics)");
        }
        return run_scen(scen_path, args.map.as_deref());
    }
    let spec = args
        .map
        .as_deref()
        .ok_or_else(|| anyhow!("--map is required (or --scen)"))?;
    let (from, to) = match (args.from, args.to) {
        (Some(f), Some(t)) => (f, t),
        _ => bail!("--from X,Y and --to X,Y are required"),
    };
    let grid = load_map(spec, args.resolution)?;
    let psi = args.heading_deg.map_or(0.0, f64::to_radians);
    if !psi.is_finite() {
        bail!("--heading must be finite");
    }
    let pose = PoseNed::new(from.0, from.1, psi);
    let goal = PointNed::new(to.0, to.1);
    let out = match args.cost {
        CostKind::Thesis => {
            let map = OccupancyMap::from_terrain(&grid, MapParams::default())?;
            let t0 = Instant::now();
            let cost = CostMap::from_map(&map, CostParams::default());
            let build_us = t0.elapsed().as_secs_f64() * 1e6;
            let mut planner = Planner::new(PlannerParams {
                heading_cost: args.heading_deg.map(|_| HeadingCost::default()),
                ..PlannerParams::default()
            });
            let t1 = Instant::now();
            let path = planner.plan(&cost, pose, goal)?;
            let plan_us = t1.elapsed().as_secs_f64() * 1e6;
            json!({
                "cost_model": "thesis",
                "points": path.points.iter().map(|p| [p.x_m, p.y_m]).collect::<Vec<_>>(),
                "length_m": path.length_m,
                "cost": path.cost,
                "expanded": path.expanded,
                "through_unknown": path.through_unknown,
                "cost_map_us": build_us,
                "plan_us": plan_us,
            })
        }
        CostKind::Octile => {
            let g = *grid.geometry();
            let passable: Vec<bool> = grid.cells().iter().map(|t| !t.blocks_hull()).collect();
            let cell = |(x, y): (f64, f64), what: &str| {
                g.cell_at_ned(x, y)
                    .and_then(|c| g.index(c))
                    .with_context(|| format!("{what} ({x}, {y}) m is outside the map"))
            };
            let (s, e) = (cell(from, "start")?, cell(to, "goal")?);
            let mut astar = GridAstar::new(g.rows, g.cols);
            let t1 = Instant::now();
            let stats = astar.search(&Passable(&passable), s, e)?;
            let plan_us = t1.elapsed().as_secs_f64() * 1e6;
            let points: Vec<[f64; 2]> = astar
                .path()
                .iter()
                .filter_map(|&i| g.cell_of_index(i).map(|c| g.cell_center_ned(c)))
                .collect();
            json!({
                "cost_model": "octile",
                "points": points,
                "length_cells": stats.cost,
                "length_m": stats.cost * g.resolution_m,
                "expanded": stats.expanded,
                "plan_us": plan_us,
            })
        }
    };
    println!("{out}");
    Ok(ExitCode::SUCCESS)
}

fn run_scen(scen_path: &Path, map: Option<&str>) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(scen_path)
        .with_context(|| format!("cannot read scenario {}", scen_path.display()))?;
    let entries =
        scen::parse(&text).with_context(|| format!("scenario {}", scen_path.display()))?;
    let map_path = match (map, entries.first()) {
        (Some(m), _) => PathBuf::from(m),
        (None, Some(e)) => scen_path.parent().unwrap_or(Path::new(".")).join(&e.map),
        (None, None) => bail!("scenario {} has no entries", scen_path.display()),
    };
    let grid = TerrainGrid::load(&map_path, 1.0, [0.0, 0.0])?;
    let g = *grid.geometry();
    if let Some(e) = entries
        .iter()
        .find(|e| e.width != g.cols || e.height != g.rows)
    {
        bail!(
            "scenario made for a {}×{} map, {} is {}×{}",
            e.width,
            e.height,
            map_path.display(),
            g.cols,
            g.rows
        );
    }
    let passable: Vec<bool> = grid.cells().iter().map(|t| !t.blocks_hull()).collect();
    let mut solver = scen::Solver::new(&passable, g.cols, g.rows);
    let mut summary = Summary::default();
    for e in &entries {
        let t0 = Instant::now();
        let v = solver.solve(e);
        summary.add(&v, t0.elapsed().as_secs_f64() * 1e6);
    }
    summary.finish();
    println!("{}", serde_json::to_string(&summary)?);
    Ok(if summary.mismatches == 0 && summary.bad_queries == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
