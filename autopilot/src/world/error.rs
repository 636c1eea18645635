//! Why a map could not be loaded.

use std::path::PathBuf;

/// Errors of the map loaders; each names the pixel, line or field at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MapError {
    /// The file could not be read.
    #[error("cannot read map {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the OS said.
        source: std::io::Error,
    },
    /// The file extension names no known format.
    #[error("map {path}: unknown format (expected .png, .map or .txt)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// The PNG could not be decoded.
    #[error("PNG: {0}")]
    Png(String),
    /// A pixel is none of the thesis colours (red, green, blue).
    #[error(
        "PNG pixel at row {row}, column {col} (x={col}, y={row}) has RGB ({r}, {g}, {b}): \
         expected red (occupied), green (low) or blue (free)"
    )]
    Colour {
        /// Pixel row from the top.
        row: usize,
        /// Pixel column from the left.
        col: usize,
        /// Red.
        r: u8,
        /// Green.
        g: u8,
        /// Blue.
        b: u8,
    },
    /// A line of a text or Moving AI map is malformed.
    #[error("{format} map line {line}: {message}")]
    Line {
        /// `"text"` or `"Moving AI"`.
        format: &'static str,
        /// 1-based line number in the file.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The map has no cells or too many.
    #[error("map size {rows}×{cols}: {reason}")]
    Size {
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
        /// What is wrong.
        reason: &'static str,
    },
    /// The resolution is not finite and positive.
    #[error("map resolution {0} m: must be finite and > 0")]
    BadResolution(f64),
    /// The origin is not finite.
    #[error("map origin ({0}, {1}) m: must be finite")]
    BadOrigin(f64, f64),
    /// No bundled map has this name.
    #[error("no bundled map named {name:?} (have: {available})")]
    UnknownMap {
        /// The name asked for.
        name: String,
        /// The bundled names, comma separated.
        available: String,
    },
    /// A map's metadata TOML is invalid.
    #[error("map metadata {name}: {message}")]
    Metadata {
        /// Which map.
        name: String,
        /// What is wrong (names the field).
        message: String,
    },
}

/// Largest accepted map, in cells (16 M cells = 4096 × 4096); protects against absurd headers.
pub(crate) const MAX_CELLS: usize = 1 << 24;

/// Checks size, resolution and origin shared by every loader.
pub(crate) fn check_geometry(
    rows: usize,
    cols: usize,
    resolution_m: f64,
    origin_ned: [f64; 2],
) -> Result<(), MapError> {
    if rows == 0 || cols == 0 {
        return Err(MapError::Size {
            rows,
            cols,
            reason: "a map needs at least one cell",
        });
    }
    if rows.checked_mul(cols).is_none_or(|n| n > MAX_CELLS) {
        return Err(MapError::Size {
            rows,
            cols,
            reason: "more than 16 777 216 cells",
        });
    }
    if !(resolution_m.is_finite() && resolution_m > 0.0) {
        return Err(MapError::BadResolution(resolution_m));
    }
    if !(origin_ned[0].is_finite() && origin_ned[1].is_finite()) {
        return Err(MapError::BadOrigin(origin_ned[0], origin_ned[1]));
    }
    Ok(())
}
