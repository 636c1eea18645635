//! The map flags every command shares: `--map NAME|FILE`, `--resolution M`, `--origin X,Y`,
//! and the parsers for comma-separated number lists.

use anyhow::{bail, Context};
use autopilot::world::{MapInfo, TerrainGrid, BUNDLED_NAMES};
use sim::World;
use std::path::Path;

/// Which map, at what resolution and where.
#[derive(Debug, Clone, clap::Args)]
pub struct MapArgs {
    /// A bundled map (harbour, basin, open) or a map file (.png thesis colours, .map Moving AI,
    /// .txt text).
    #[arg(long, default_value = "harbour", value_name = "NAME|FILE")]
    pub map: String,
    /// Cell size [m]; default: the bundled map's own, 0.1 for files.
    #[arg(long, value_name = "M")]
    pub resolution: Option<f64>,
    /// World position [m] of the map's south-west corner (north,east); default: the bundled
    /// map's own, 0,0 for files.
    #[arg(long, value_name = "X,Y", value_parser = parse_pair, allow_hyphen_values = true)]
    pub origin: Option<[f64; 2]>,
}

impl MapArgs {
    /// Loads the map; bundled maps come with their metadata.
    pub fn load(&self) -> anyhow::Result<(World, Option<MapInfo>)> {
        if let Some(r) = self.resolution {
            if !(r.is_finite() && r > 0.0) {
                bail!("--resolution {r}: must be a positive number of metres");
            }
        }
        if BUNDLED_NAMES.contains(&self.map.as_str()) {
            let (world, info) = World::bundled(&self.map)?;
            let g = *world.grid().geometry();
            let grid = world.grid().clone().with_placement(
                self.resolution.unwrap_or(g.resolution_m),
                self.origin.unwrap_or(g.origin_ned),
            )?;
            return Ok((World::new(grid), Some(info)));
        }
        let path = Path::new(&self.map);
        if !path.exists() {
            bail!(
                "--map {}: not a bundled map ({}) and no such file",
                self.map,
                BUNDLED_NAMES.join(", ")
            );
        }
        let grid = TerrainGrid::load(
            path,
            self.resolution.unwrap_or(0.1),
            self.origin.unwrap_or([0.0, 0.0]),
        )
        .with_context(|| format!("--map {}", self.map))?;
        Ok((World::new(grid), None))
    }
}

fn parse_list<const N: usize>(s: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!("expected {N} comma-separated numbers, got {s:?}"));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("{p:?} is not a finite number"))?;
    }
    Ok(out)
}

/// `X,Y`.
pub fn parse_pair(s: &str) -> Result<[f64; 2], String> {
    parse_list::<2>(s)
}

/// `A,B,C`.
pub fn parse_triple(s: &str) -> Result<[f64; 3], String> {
    parse_list::<3>(s)
}
