//! `sim map --info`: size, resolution, extent and cell counts of a map as JSON.

use crate::map_args::MapArgs;
use anyhow::bail;
use std::process::ExitCode;

/// Flags of `sim map`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    map: MapArgs,
    /// Print `{"rows","cols","resolution","extent":[x_min,x_max,y_min,y_max],"cells":{…}}`.
    #[arg(long)]
    info: bool,
}

/// Runs the command.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if !args.info {
        bail!("sim map: nothing to do (use --info)");
    }
    let (world, _) = args.map.load()?;
    let g = world.grid().geometry();
    let out = serde_json::json!({
        "rows": g.rows,
        "cols": g.cols,
        "resolution": g.resolution_m,
        "extent": g.extent_ned(),
        "cells": world.grid().counts(),
    });
    println!("{out}");
    Ok(ExitCode::SUCCESS)
}
