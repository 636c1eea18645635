//! The `sim` command line: JSON outputs of `map --info`, `open-loop` and `scan`, and the
//! one-line error with exit code 2 for bad flags and files.
#![allow(clippy::unwrap_used)]

use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn sim(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sim"))
        .args(args)
        .output()
        .expect("run sim");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn json(args: &[&str]) -> Value {
    let (code, out, err) = sim(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

/// A file in the temp dir, unique to this process and test.
fn temp_file(name: &str, bytes: &[u8]) -> PathBuf {
    let p = std::env::temp_dir().join(format!("sim-cli-{}-{name}", std::process::id()));
    std::fs::write(&p, bytes).unwrap();
    p
}

fn assert_one_line_error(args: &[&str], needle: &str) {
    let (code, out, err) = sim(args);
    assert_eq!(code, 2, "{args:?}: stdout {out} stderr {err}");
    assert!(out.is_empty(), "{args:?}: {out}");
    assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
}

#[test]
fn map_info_describes_the_harbour() {
    let v = json(&["map", "--info"]);
    assert_eq!(v["rows"], 256);
    assert_eq!(v["cols"], 256);
    assert_eq!(v["resolution"], 0.1);
    assert_eq!(v["extent"], serde_json::json!([0.0, 25.6, 0.0, 25.6]));
    let c = &v["cells"];
    let total =
        c["free"].as_u64().unwrap() + c["occupied"].as_u64().unwrap() + c["low"].as_u64().unwrap();
    assert_eq!(total, 65_536);
    assert!(c["low"].as_u64().unwrap() > 0);
    let v = json(&[
        "map",
        "--info",
        "--map",
        "basin",
        "--origin",
        "-5,-3",
        "--resolution",
        "0.1",
    ]);
    assert_eq!(v["extent"][0], -5.0);
    assert_eq!(v["extent"][2], -3.0);
}

#[test]
fn open_loop_reaches_the_analytic_surge_speed() {
    let v = json(&[
        "open-loop",
        "--map",
        "open",
        "--start",
        "2,10,0",
        "--tau",
        "1,0,0",
        "--seconds",
        "40",
        "--json",
    ]);
    let u = v["nu"][0].as_f64().unwrap();
    // Table 3.1: X = 1 N ⇒ u = 0.2619 m/s, within 0.5 %.
    assert!((u - 0.2619).abs() / 0.2619 < 0.005, "{v}");
    assert_eq!(v["contacts"], 0);
    assert!(v["eta"][0].as_f64().unwrap() > 8.0, "{v}");
    assert!(v["eta"][1].as_f64().unwrap() == 10.0, "{v}");
}

#[test]
fn open_loop_into_a_wall_counts_a_contact_and_stops() {
    // 30 × 30 cells of 0.1 m; rows 0-1 are a wall: its face is at x = 2.8 m.
    let text =
        (format!("{}\n", "#".repeat(30))).repeat(2) + &format!("{}\n", ".".repeat(30)).repeat(28);
    let wall = temp_file("wall.txt", text.as_bytes());
    let map = wall.to_str().unwrap();
    let v = json(&[
        "open-loop",
        "--map",
        map,
        "--start",
        "1,1.5,0",
        "--tau",
        "2,0,0",
        "--seconds",
        "10",
    ]);
    assert_eq!(v["contacts"], 1, "{v}");
    // The hull stops touching the face: centre at 2.8 − 0.274 m (1 µm), at rest.
    assert!((v["eta"][0].as_f64().unwrap() - 2.526).abs() < 1e-6, "{v}");
    assert_eq!(v["nu"], serde_json::json!([0.0, 0.0, 0.0]));
    std::fs::remove_file(wall).ok();
}

#[test]
fn scan_matches_geometry_without_noise() {
    // 60 × 60 cells of 0.1 m; a red wall at x ≥ 5.0 (rows 0-9) and a green block east.
    let mut text = String::new();
    for r in 0..60 {
        for c in 0..60 {
            text.push(if r < 10 {
                '#'
            } else if (25..35).contains(&r) && c >= 45 {
                'l'
            } else {
                '.'
            });
        }
        text.push('\n');
    }
    let f = temp_file("scan.txt", text.as_bytes());
    let v = json(&[
        "scan",
        "--map",
        f.to_str().unwrap(),
        "--pose",
        "3,3,0",
        "--noise",
        "off",
        "--json",
    ]);
    let lidar = v["lidar"].as_array().unwrap();
    assert_eq!(lidar.len(), 364);
    // Beam 0 (bow, north): wall at 2.0 m from the centre (1 mm).
    assert_eq!(lidar[0][0], 0.0);
    assert!(
        (lidar[0][1].as_f64().unwrap() - 2.0).abs() < 1e-3,
        "{}",
        lidar[0]
    );
    // Bow sensor on the hull: 2.0 − 0.274 m, within its 2.06 m reach.
    let bow = v["ultrasonic"]["bow"].as_f64().unwrap();
    assert!((bow - 1.726).abs() < 1e-3, "{bow}");
    // Starboard (east): green block starts at y = 4.5 ⇒ 1.5 − 0.274 from the sensor; the lidar
    // beam east (body 90°) passes through it to nothing.
    let stbd = v["ultrasonic"]["starboard"].as_f64().unwrap();
    assert!((stbd - 1.226).abs() < 1e-3, "{stbd}");
    let east = lidar.iter().min_by(|a, b| {
        let d = |x: &Value| (x[0].as_f64().unwrap() - std::f64::consts::FRAC_PI_2).abs();
        d(a).total_cmp(&d(b))
    });
    assert_eq!(east.unwrap()[1], Value::Null);
    assert_eq!(v["ultrasonic"]["stern"], Value::Null);
    std::fs::remove_file(f).ok();
}

#[test]
fn scan_noise_is_seeded() {
    let a = sim(&["scan", "--seed", "4"]).1;
    assert_eq!(a, sim(&["scan", "--seed", "4"]).1);
    assert_ne!(a, sim(&["scan", "--seed", "5"]).1);
}

#[test]
fn bad_flags_and_files_give_one_line_and_exit_2() {
    assert_one_line_error(&["open-loop", "--tau", "1,0", "--seconds", "1"], "--tau");
    assert_one_line_error(&["open-loop", "--tau", "1,0,x", "--seconds", "1"], "\"x\"");
    assert_one_line_error(
        &["open-loop", "--tau", "1,0,0", "--seconds", "-1"],
        "--seconds",
    );
    assert_one_line_error(
        &[
            "open-loop",
            "--tau",
            "1,0,0",
            "--seconds",
            "1",
            "--start",
            "0,0,0",
        ],
        "obstacle",
    );
    assert_one_line_error(
        &[
            "open-loop",
            "--tau",
            "1,0,0",
            "--seconds",
            "1",
            "--vessel",
            "module9",
        ],
        "module9",
    );
    assert_one_line_error(&["map", "--info", "--map", "atlantis"], "atlantis");
    assert_one_line_error(&["map", "--info", "--resolution", "0"], "--resolution");
    assert_one_line_error(&["map"], "--info");
    assert_one_line_error(&["scan", "--lidar-hz", "20"], "2-10 Hz");
    assert_one_line_error(&["frobnicate"], "frobnicate");
    let bad_text = temp_file("bad.txt", b"...\n.x.\n");
    assert_one_line_error(
        &["map", "--info", "--map", bad_text.to_str().unwrap()],
        "line 2",
    );
    let bad_png = temp_file("bad.png", b"\x89PNG not really");
    assert_one_line_error(
        &["map", "--info", "--map", bad_png.to_str().unwrap()],
        "PNG",
    );
    let bad_ext = temp_file("bad.bmp", b"");
    assert_one_line_error(
        &["map", "--info", "--map", bad_ext.to_str().unwrap()],
        "unknown format",
    );
    for f in [bad_text, bad_png, bad_ext] {
        std::fs::remove_file(f).ok();
    }
    // `sim sitl` refuses bad flags before it starts anything.
    assert_one_line_error(&["sitl", "--mode", "7"], "unknown allocation mode");
    assert_one_line_error(&["sitl", "--speedup", "0"], "--speedup");
    assert_one_line_error(&["sitl", "--pose", "gps"], "expected truth or slam");
    assert_one_line_error(
        &["sitl", "--battery", "31"],
        "--battery 31: must be between 0 and 30 V",
    );
    assert_one_line_error(&["serve", "--battery-drain", "NaN"], "--battery-drain NaN");
    assert_one_line_error(
        &["sitl", "--autopilot", "/nonexistent/autopilot"],
        "no such file",
    );
    assert_one_line_error(
        &[
            "sitl",
            "--map",
            "atlantis",
            "--autopilot",
            env!("CARGO_BIN_EXE_sim"),
        ],
        "atlantis",
    );
    assert_one_line_error(&["serve", "--duration-s=-1"], "--duration-s");
}

#[test]
fn png_with_a_foreign_colour_names_the_pixel() {
    // 2 × 2 RGB: blue, blue / blue, grey (128, 128, 128) at row 1, column 1.
    let mut bytes = Vec::new();
    {
        let mut e = png::Encoder::new(&mut bytes, 2, 2);
        e.set_color(png::ColorType::Rgb);
        e.set_depth(png::BitDepth::Eight);
        let mut w = e.write_header().unwrap();
        w.write_image_data(&[0, 0, 255, 0, 0, 255, 0, 0, 255, 128, 128, 128])
            .unwrap();
        w.finish().unwrap();
    }
    let f = temp_file("grey.png", &bytes);
    assert_one_line_error(
        &["map", "--info", "--map", f.to_str().unwrap()],
        "row 1, column 1",
    );
    std::fs::remove_file(f).ok();
}
