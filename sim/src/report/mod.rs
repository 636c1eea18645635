//! What a run leaves behind: `report.json` ([`Report`]), the recorded time series ([`Trace`])
//! and the figures (`map.png`, `pose.png`, `thrust.png`), written into one folder.

pub mod figures;
pub mod slam;
pub mod summary;
pub mod trace;

pub use figures::{BerthMark, CellClass, MapFigure, Truth};
pub use slam::SlamSummary;
pub use summary::{percentile, CycleCpu, DockResult, Outcome, Report};
pub use trace::{Sample, Trace};

use std::path::{Path, PathBuf};

/// Errors from writing a report folder.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum WriteError {
    /// Creating the folder or writing a file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A figure could not be encoded.
    #[error("{0}")]
    Png(#[from] crate::plot::PngError),
    /// The report could not be serialised.
    #[error("cannot serialise report.json: {0}")]
    Json(#[from] serde_json::Error),
}

/// Writes `report.json`, `map.png`, `pose.png` and `thrust.png` into `dir` (created if needed);
/// returns the files written.
///
/// # Errors
/// [`WriteError`] for any file that cannot be written.
pub fn write_folder(
    dir: &Path,
    report: &Report,
    trace: &Trace,
    map: &MapFigure<'_>,
) -> Result<Vec<PathBuf>, WriteError> {
    let io = |p: &Path| {
        let path = p.display().to_string();
        move |source| WriteError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let json = dir.join("report.json");
    let text = serde_json::to_string_pretty(report)?;
    std::fs::write(&json, text + "\n").map_err(io(&json))?;
    let files = [
        (dir.join("map.png"), figures::map_figure(map, trace)),
        (dir.join("pose.png"), figures::pose_figure(trace)),
        (dir.join("thrust.png"), figures::thrust_figure(trace)),
    ];
    let mut out = vec![json];
    for (path, canvas) in files {
        canvas.save_png(&path)?;
        out.push(path);
    }
    Ok(out)
}
