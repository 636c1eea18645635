//! Build script: generates the `saucer` dialect (common.xml + ours) with `mavlink-bindgen`.
//!
//! Pure: no network, no git, no child processes. The upstream XML is not in this repository;
//! it is taken from the `mavlink` crate's package, which Cargo has already unpacked because
//! `mavlink` is a build-dependency of this crate (its source directory is found by scanning
//! the Cargo registry for the version locked in Cargo.lock). Set `SAUCER_MAVLINK_DEFINITIONS`
//! to a directory holding common.xml to override the search (vendored or offline builds).

use std::collections::BTreeSet;
use std::env;
use std::fs;
use std::path::{Path, PathBuf};

/// Our dialect files in `message_definitions/`; the first one is the generated module.
const OUR_XML: &[&str] = &["saucer.xml"];
/// The upstream file our XML includes; its own `<include>`s are followed recursively.
const UPSTREAM_ROOT: &str = "common.xml";
/// Override for the upstream definitions directory.
const OVERRIDE_ENV: &str = "SAUCER_MAVLINK_DEFINITIONS";

fn main() {
    if let Err(e) = run() {
        // A build script reports failure through its exit status; the message goes to stderr,
        // which cargo shows in full.
        eprintln!("mav-dialect build.rs: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let manifest_dir = PathBuf::from(env_var("CARGO_MANIFEST_DIR")?);
    let out_dir = PathBuf::from(env_var("OUT_DIR")?);
    let ours_dir = manifest_dir.join("message_definitions");
    println!("cargo::rerun-if-changed=message_definitions");
    println!("cargo::rerun-if-env-changed={OVERRIDE_ENV}");
    println!("cargo::rerun-if-env-changed=CARGO_HOME");
    // The generated code carries `cfg(feature = "serde" | "arbitrary" | "ts-rs")` attributes
    // for the `mavlink` crate's features; we offer none of them, so declare them as known.
    println!("cargo::rustc-check-cfg=cfg(feature, values(\"serde\", \"arbitrary\", \"ts-rs\"))");

    let upstream_dir = upstream_definitions(&manifest_dir)?;
    let defs_dir = out_dir.join("definitions");
    fs::create_dir_all(&defs_dir).map_err(|e| format!("create {}: {e}", defs_dir.display()))?;

    let mut copied = BTreeSet::new();
    copy_with_includes(&upstream_dir, UPSTREAM_ROOT, &defs_dir, &mut copied)?;
    for name in OUR_XML {
        let src = ours_dir.join(name);
        copy(&src, &defs_dir.join(name))?;
    }

    let files: Vec<PathBuf> = vec![defs_dir.join(OUR_XML[0])];
    let gen_dir = out_dir.join("generated");
    fs::create_dir_all(&gen_dir).map_err(|e| format!("create {}: {e}", gen_dir.display()))?;
    mavlink_bindgen::generate(mavlink_bindgen::XmlDefinitions::Files(files), &gen_dir)
        .map_err(|e| format!("mavlink-bindgen failed: {e}"))?;
    // Our own module declaration instead of bindgen's mod.rs (which gates every dialect behind
    // a `dialect-*` feature): the lints are relaxed for generated code only.
    let wrapper = gen_dir.join("dialects.rs");
    fs::write(&wrapper, WRAPPER).map_err(|e| format!("write {}: {e}", wrapper.display()))?;
    Ok(())
}

/// Declares the generated module; `include!`d by src/lib.rs, so `mod saucer;` resolves to
/// `generated/saucer.rs` next to it.
const WRAPPER: &str = r#"
/// The generated `saucer` dialect: every message and enum of common.xml (with standard.xml and
/// minimal.xml) plus ours (MAP_INFO, MAP_TILE, BOAT_THRUSTER_COMMAND, BOAT_STATUS,
/// MAV_CMD_SAUCER_NAV_DOCK, SAUCER_* enums), with MAVLink 2 extension fields. One
/// [`saucer::MavMessage`] covers all of them, so one connection handles everything.
#[allow(
    missing_docs,
    non_camel_case_types,
    non_snake_case,
    deprecated,
    unused_imports,
    clippy::all,
    clippy::pedantic,
    clippy::unwrap_used
)]
pub mod saucer;
"#;

fn env_var(name: &str) -> Result<String, String> {
    env::var(name).map_err(|_| format!("environment variable {name} is not set"))
}

fn copy(src: &Path, dst: &Path) -> Result<(), String> {
    fs::copy(src, dst)
        .map(|_| ())
        .map_err(|e| format!("copy {} -> {}: {e}", src.display(), dst.display()))
}

/// Copies `name` from `from` to `to`, then every file it `<include>`s, once each.
fn copy_with_includes(
    from: &Path,
    name: &str,
    to: &Path,
    done: &mut BTreeSet<String>,
) -> Result<(), String> {
    if !done.insert(name.to_owned()) {
        return Ok(());
    }
    let src = from.join(name);
    let text = fs::read_to_string(&src).map_err(|e| format!("read {}: {e}", src.display()))?;
    copy(&src, &to.join(name))?;
    for include in includes(&text) {
        copy_with_includes(from, &include, to, done)?;
    }
    Ok(())
}

/// The file names in `<include>...</include>` elements.
fn includes(xml: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = xml;
    while let Some(start) = rest.find("<include>") {
        let after = &rest[start + "<include>".len()..];
        let Some(end) = after.find("</include>") else {
            break;
        };
        out.push(after[..end].trim().to_owned());
        rest = &after[end..];
    }
    out
}

/// The directory holding the `mavlink` crate's `common.xml` for the locked version.
fn upstream_definitions(manifest_dir: &Path) -> Result<PathBuf, String> {
    if let Ok(dir) = env::var(OVERRIDE_ENV) {
        let dir = PathBuf::from(dir);
        return if dir.join(UPSTREAM_ROOT).is_file() {
            Ok(dir)
        } else {
            Err(format!(
                "{OVERRIDE_ENV}={} holds no {UPSTREAM_ROOT}",
                dir.display()
            ))
        };
    }
    let version = locked_mavlink_version(manifest_dir)?;
    let package = format!("mavlink-{version}");
    let mut searched = Vec::new();
    for home in cargo_homes() {
        let src = home.join("registry").join("src");
        searched.push(src.display().to_string());
        let Ok(registries) = fs::read_dir(&src) else {
            continue;
        };
        let mut candidates: Vec<PathBuf> = registries
            .flatten()
            .map(|r| {
                r.path()
                    .join(&package)
                    .join("mavlink")
                    .join("message_definitions")
                    .join("v1.0")
            })
            .filter(|d| d.join(UPSTREAM_ROOT).is_file())
            .collect();
        candidates.sort();
        if let Some(dir) = candidates.into_iter().next() {
            return Ok(dir);
        }
    }
    Err(format!(
        "cannot find {package}/mavlink/message_definitions/v1.0/{UPSTREAM_ROOT} under {}; \
         run `cargo fetch` or set {OVERRIDE_ENV} to a directory holding the MAVLink XML",
        searched.join(", ")
    ))
}

/// Candidate Cargo homes: `$CARGO_HOME`, then `$HOME/.cargo`.
fn cargo_homes() -> Vec<PathBuf> {
    let mut homes = Vec::new();
    if let Ok(h) = env::var("CARGO_HOME") {
        homes.push(PathBuf::from(h));
    }
    if let Ok(h) = env::var("HOME") {
        homes.push(PathBuf::from(h).join(".cargo"));
    }
    homes
}

/// The `mavlink` version in the nearest Cargo.lock above this crate.
fn locked_mavlink_version(manifest_dir: &Path) -> Result<String, String> {
    let mut dir = Some(manifest_dir);
    while let Some(d) = dir {
        let lock = d.join("Cargo.lock");
        if lock.is_file() {
            println!("cargo::rerun-if-changed={}", lock.display());
            let text =
                fs::read_to_string(&lock).map_err(|e| format!("read {}: {e}", lock.display()))?;
            return package_version(&text, "mavlink")
                .ok_or_else(|| format!("{} has no package \"mavlink\"", lock.display()));
        }
        dir = d.parent();
    }
    Err(format!("no Cargo.lock above {}", manifest_dir.display()))
}

/// The version of package `name` in a Cargo.lock text (`name = "x"` then `version = "v"`).
fn package_version(lock: &str, name: &str) -> Option<String> {
    let wanted = format!("name = \"{name}\"");
    let mut lines = lock.lines();
    while let Some(line) = lines.next() {
        if line.trim() == wanted {
            let version = lines.next()?.trim().strip_prefix("version = \"")?;
            return Some(version.trim_end_matches('"').to_owned());
        }
    }
    None
}
