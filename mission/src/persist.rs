//! The three plans on disk: one versioned JSON file, written atomically (temp file, fsync,
//! rename, fsync of the directory) so a crash leaves either the old or the new plans, never half.

use crate::codec;
use crate::plan::{Plan, Plans};
use crate::wire::MissionType;
use serde::{Deserialize, Serialize};
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The `format` marker of the file.
pub const FORMAT: &str = "saucer-plans";
/// The file version this build writes and reads.
pub const VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
struct Header {
    format: String,
    version: u32,
}

#[derive(Serialize, Deserialize)]
struct FileV1 {
    format: String,
    version: u32,
    mission: Plan,
    fence: Plan,
    rally: Plan,
}

/// Why the plans could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SaveError {
    /// Writing, syncing or renaming failed.
    #[error("cannot write plans to {path}: {source}")]
    Io {
        /// The file (or its temporary sibling).
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The plans could not be encoded (a non-finite number slipped in).
    #[error("cannot encode plans: {0}")]
    Encode(serde_json::Error),
}

/// Why the plans could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LoadError {
    /// No file yet: start with empty plans.
    #[error("no plans file at {0}")]
    NotFound(PathBuf),
    /// Reading failed.
    #[error("cannot read plans from {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not valid JSON or not the expected shape.
    #[error("{path}:{line}:{column}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was wrong.
        message: String,
    },
    /// A JSON file, but not a plans file.
    #[error("{path} is not a plans file (format {found:?}, expected {FORMAT:?})")]
    Format {
        /// The file.
        path: PathBuf,
        /// The `format` it has.
        found: String,
    },
    /// A plans file of a version this build does not read.
    #[error("{path} has plans format version {found}; this build reads version {VERSION}")]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
    /// An item that would not pass an upload.
    #[error("{path}: {mission_type} item {seq}: {reason}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Which plan ("mission", "fence", "rally").
        mission_type: &'static str,
        /// The item.
        seq: usize,
        /// Why.
        reason: String,
    },
}

/// Writes all three plans to `path` atomically.
///
/// # Errors
/// [`SaveError`] if encoding, writing, syncing or renaming fails; the old file is then intact.
pub fn save(path: &Path, plans: &Plans) -> Result<(), SaveError> {
    let file = FileV1 {
        format: FORMAT.to_string(),
        version: VERSION,
        mission: plans.mission.clone(),
        fence: plans.fence.clone(),
        rally: plans.rally.clone(),
    };
    let mut bytes = serde_json::to_vec_pretty(&file).map_err(SaveError::Encode)?;
    bytes.push(b'\n');
    let name = path
        .file_name()
        .map_or_else(|| "plans".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| SaveError::Io { path: p, source }
    };
    let mut f = File::create(&tmp).map_err(io(&tmp))?;
    f.write_all(&bytes).map_err(io(&tmp))?;
    f.sync_all().map_err(io(&tmp))?;
    drop(f);
    fs::rename(&tmp, path).map_err(io(path))?;
    // The rename is durable only once the directory entry is on disk.
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(io(dir))?;
    Ok(())
}

/// Reads the plans written by [`save`] and checks every item as an upload would (numbers,
/// frames, commands), so a hand-edited file cannot smuggle in what MAVLink would refuse.
///
/// # Errors
/// [`LoadError::NotFound`] when there is no file (start empty); the other variants name the
/// problem, with line and column for JSON errors.
pub fn load(path: &Path) -> Result<Plans, LoadError> {
    let text = fs::read_to_string(path).map_err(|source| {
        if source.kind() == std::io::ErrorKind::NotFound {
            LoadError::NotFound(path.to_path_buf())
        } else {
            LoadError::Io {
                path: path.to_path_buf(),
                source,
            }
        }
    })?;
    let parse = |e: serde_json::Error| LoadError::Parse {
        path: path.to_path_buf(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    };
    let header: Header = serde_json::from_str(&text).map_err(parse)?;
    if header.format != FORMAT {
        return Err(LoadError::Format {
            path: path.to_path_buf(),
            found: header.format,
        });
    }
    if header.version != VERSION {
        return Err(LoadError::Version {
            path: path.to_path_buf(),
            found: header.version,
        });
    }
    let file: FileV1 = serde_json::from_str(&text).map_err(parse)?;
    let plans = Plans {
        mission: file.mission,
        fence: file.fence,
        rally: file.rally,
    };
    for t in MissionType::EACH {
        for (seq, item) in plans.get(t).items.iter().enumerate() {
            let w = codec::encode(item, u16::try_from(seq).unwrap_or(u16::MAX), t);
            if let Err(rej) = codec::decode(&w, t) {
                return Err(LoadError::Invalid {
                    path: path.to_path_buf(),
                    mission_type: t.noun(),
                    seq,
                    reason: rej.reason,
                });
            }
        }
    }
    Ok(plans)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::item::{Item, Position, Waypoint};

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mission-persist-{}-{name}", std::process::id()));
        fs::create_dir_all(&d).unwrap();
        d
    }

    fn plans() -> Plans {
        let wp = Item::Waypoint(Waypoint {
            position: Position::LocalNed {
                north_m: 1.25,
                east_m: -3.5,
                down_m: 0.0,
            },
            hold_s: 2.0,
            acceptance_radius_m: 0.5,
            pass_radius_m: 0.0,
            yaw_rad: None,
        });
        let mut p = Plans::default();
        p.mission.replace(vec![wp, Item::Return]);
        p.rally.replace(vec![Item::Rally {
            position: Position::LocalNed {
                north_m: 2.0,
                east_m: 2.0,
                down_m: 0.0,
            },
        }]);
        p
    }

    #[test]
    fn save_then_load_is_identical_and_leaves_no_temp_file() {
        let d = dir("roundtrip");
        let path = d.join("plans.json");
        save(&path, &plans()).unwrap();
        save(&path, &plans()).unwrap(); // overwrite
        assert_eq!(load(&path).unwrap(), plans());
        let names: Vec<_> = fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("plans.json")]);
        fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn save_into_a_missing_directory_names_the_path_and_keeps_nothing() {
        let path = std::env::temp_dir()
            .join("mission-persist-no-such-dir")
            .join("plans.json");
        let err = save(&path, &plans()).unwrap_err();
        assert!(
            matches!(&err, SaveError::Io { path: p, .. } if p.ends_with(".plans.json.tmp")),
            "{err}"
        );
        assert!(!path.exists());
    }

    #[test]
    fn load_errors_are_typed() {
        let d = dir("errors");
        assert!(matches!(
            load(&d.join("none.json")),
            Err(LoadError::NotFound(_))
        ));
        let p = d.join("bad.json");
        fs::write(
            &p,
            "{\n  \"format\": \"saucer-plans\",\n  \"version\": 1,\n  oops\n}",
        )
        .unwrap();
        match load(&p) {
            Err(LoadError::Parse { line, .. }) => assert_eq!(line, 4),
            other => panic!("{other:?}"),
        }
        fs::write(&p, r#"{"format": "saucer-plans", "version": 9}"#).unwrap();
        assert!(matches!(load(&p), Err(LoadError::Version { found: 9, .. })));
        fs::write(&p, r#"{"format": "something", "version": 1}"#).unwrap();
        assert!(matches!(load(&p), Err(LoadError::Format { .. })));
        let mut bad = plans();
        bad.mission.items[0] = Item::Delay {
            delay_s: -3.0,
            kind: crate::item::DelayKind::Condition,
        };
        save(&p, &bad).unwrap();
        let err = load(&p).unwrap_err();
        assert!(
            err.to_string()
                .contains("mission item 0: delay must be ≥ 0"),
            "{err}"
        );
        fs::remove_dir_all(d).unwrap();
    }
}
