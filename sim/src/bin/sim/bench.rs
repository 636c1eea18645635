//! `sim bench --maps DIR --n N --seed S --modes fixed,1,2,3,4`: random reachable berths with
//! random headings, scenarios in parallel threads, a success table per mode (printed, and
//! written as bench.json and bench.png), and the lock-step loop speed against the simulator
//! alone measured in the same run.

use anyhow::{bail, Context};
use autopilot::allocation::Mode;
use autopilot::world::BUNDLED_NAMES;
use sim::plot::{Axes, Canvas, PixelRect, Rgb, PALETTE};
use sim::report::Report;
use sim::runner::{self, bench};
use sim::scenario::{Attitude, Item, MapSource, Noise, Place, PoseSource, Scenario};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Flags of `sim bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A folder of maps (bundled maps are recognised by name, e.g. autopilot/maps), or a
    /// comma-separated list of bundled names and map files.
    #[arg(long, default_value = "harbour,basin,open")]
    maps: String,
    /// Scenarios per mode.
    #[arg(long, default_value_t = 50)]
    n: usize,
    /// Seed of the berths and of every run (run k uses seed + k).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Modes to run, comma-separated.
    #[arg(long, default_value = "fixed,1,2,3,4")]
    modes: String,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Simulated time limit of each scenario [s] (the scenario files' usual 600 s: with an
    /// unknown map the far harbour berths take 310-315 s, after a detour into a dead end).
    #[arg(long, default_value_t = 600.0)]
    time_limit_s: f64,
    /// Folder for bench.json and bench.png.
    #[arg(long, default_value = "bench-report")]
    out: PathBuf,
    /// Pose source of every run: `truth` (noisy ground truth) or `slam` (lidar SLAM), as the
    /// scenario key `pose`.
    #[arg(long, default_value = "truth")]
    pose: String,
    /// Also write each run's report folder (report.json and its figures) into
    /// `DIR/<mode>/<scenario>` (for finding out why runs fail).
    #[arg(long, value_name = "DIR")]
    runs: Option<PathBuf>,
}

fn map_sources(spec: &str) -> anyhow::Result<Vec<MapSource>> {
    let p = Path::new(spec);
    let mut out = Vec::new();
    if p.is_dir() {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(p)
            .with_context(|| format!("--maps {spec}"))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|f| {
                matches!(
                    f.extension().and_then(|e| e.to_str()),
                    Some("png" | "map" | "txt")
                )
            })
            .collect();
        entries.sort();
        for f in entries {
            let stem = f.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
            out.push(if BUNDLED_NAMES.contains(&stem) {
                MapSource::Bundled(stem.to_string())
            } else {
                MapSource::File(f.clone())
            });
        }
    } else {
        for name in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            out.push(if BUNDLED_NAMES.contains(&name) {
                MapSource::Bundled(name.to_string())
            } else {
                MapSource::File(PathBuf::from(name))
            });
        }
    }
    if out.is_empty() {
        bail!("--maps {spec}: no maps found");
    }
    Ok(out)
}

fn modes(spec: &str) -> anyhow::Result<Vec<Mode>> {
    spec.split(',')
        .map(str::trim)
        .map(|s| {
            Mode::ALL
                .into_iter()
                .find(|m| m.name() == s)
                .ok_or_else(|| anyhow::anyhow!("--modes: unknown mode {s:?} (fixed, 1, 2, 3 or 4)"))
        })
        .collect()
}

fn base(map: &MapSource, mode: Mode, seed: u64, time_limit_s: f64, pose: PoseSource) -> Scenario {
    Scenario {
        name: match map {
            MapSource::Bundled(n) => n.clone(),
            MapSource::File(f) => f
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("map")
                .to_string(),
        },
        map: map.clone(),
        resolution_m: None,
        origin_ned: None,
        start: None,
        mode,
        seed,
        explore_first: false,
        time_limit_s,
        items: Vec::new(),
        mission_file: None,
        noise: Noise::default(),
        current_ned_mps: [0.0, 0.0],
        pose_rate_hz: 20.0,
        pose,
    }
}

/// Runs the benchmark.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    if args.n == 0 {
        bail!("--n must be at least 1");
    }
    if !(args.time_limit_s.is_finite() && args.time_limit_s > 0.0) {
        bail!("--time-limit-s must be > 0");
    }
    let pose = PoseSource::ALL
        .into_iter()
        .find(|p| p.name() == args.pose)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--pose: unknown pose source {:?} (truth or slam)",
                args.pose
            )
        })?;
    let maps = map_sources(&args.maps)?;
    let modes = modes(&args.modes)?;
    // The same berths for every mode: berth k lies on map k mod M, or, when that map has no
    // room left (a map without quays has none), on the next map that has, so every mode runs
    // n scenarios whenever the maps hold n berths in all.
    let mut jobs: Vec<Scenario> = Vec::new();
    let mut per_map: Vec<Vec<autopilot::frames::PoseNed>> = Vec::new();
    for (mi, m) in maps.iter().enumerate() {
        let s = base(m, Mode::Fixed, args.seed, args.time_limit_s, pose);
        let site = runner::load_site(&s).map_err(|e| anyhow::anyhow!("{e}"))?;
        let fair = (args.n + maps.len() - 1 - mi) / maps.len();
        // The berths of a seed are a prefix-stable sequence: asking for n keeps the first ones.
        let berths = bench::random_berths(
            &site,
            site.info.start,
            0.274,
            args.n,
            args.seed.wrapping_add(mi as u64),
        );
        if berths.len() < fair {
            eprintln!(
                "warning: map {} has room for only {} of {} berths; the others go to the other maps",
                s.name,
                berths.len(),
                fair
            );
        }
        per_map.push(berths);
    }
    let mut cursor = vec![0usize; maps.len()];
    let mut assigned: Vec<(usize, autopilot::frames::PoseNed)> = Vec::new();
    for k in 0..args.n {
        let pick = (0..maps.len())
            .map(|o| (k + o) % maps.len())
            .find(|&mi| cursor[mi] < per_map[mi].len());
        let Some(mi) = pick else {
            eprintln!("warning: the maps hold only {k} berths of {}", args.n);
            break;
        };
        assigned.push((mi, per_map[mi][cursor[mi]]));
        cursor[mi] += 1;
    }
    for &mode in &modes {
        for (k, &(mi, b)) in assigned.iter().enumerate() {
            let mut s = base(
                &maps[mi],
                mode,
                args.seed.wrapping_add(k as u64),
                args.time_limit_s,
                pose,
            );
            s.items = vec![Item::Dock {
                place: Place::Position([b.x_m, b.y_m]),
                attitude: Some(Attitude::Heading(b.psi_rad)),
            }];
            s.name = format!("{}-{k}", s.name);
            jobs.push(s);
        }
    }
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    eprintln!(
        "bench: {} scenarios ({} modes × {} berths) on {} thread(s)",
        jobs.len(),
        modes.len(),
        args.n,
        threads
    );
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, Result<Report, String>)>> = Mutex::new(Vec::new());
    let wall = std::time::Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(s) = jobs.get(i) else { break };
                let r = runner::run(s, &mut |_| {})
                    .map_err(|e| e.to_string())
                    .and_then(|o| {
                        if let Some(dir) = &args.runs {
                            let d = dir.join(s.mode.name()).join(&s.name);
                            o.write(&d)
                                .map_err(|e| format!("writing {}: {e}", d.display()))?;
                        }
                        Ok(o.report)
                    });
                if let Ok(rep) = &r {
                    eprintln!(
                        "  {:<12} mode {:<5} {:?}{}",
                        s.name,
                        s.mode.name(),
                        rep.outcome,
                        if bench::success(rep) {
                            ""
                        } else {
                            " (not a success)"
                        }
                    );
                }
                if let Ok(mut v) = results.lock() {
                    v.push((i, r));
                }
            });
        }
    });
    let total_wall = wall.elapsed().as_secs_f64();
    let mut results = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a worker thread panicked"))?;
    results.sort_by_key(|(i, _)| *i);
    let mut errors = 0usize;
    let mut reports: Vec<(Mode, Report)> = Vec::new();
    for (i, r) in results {
        match r {
            Ok(rep) => reports.push((jobs[i].mode, rep)),
            Err(e) => {
                errors += 1;
                eprintln!("error: scenario {}: {e}", jobs[i].name);
            }
        }
    }
    let summaries: Vec<bench::ModeSummary> = modes
        .iter()
        .map(|m| {
            let rs: Vec<&Report> = reports
                .iter()
                .filter(|(mm, _)| mm == m)
                .map(|(_, r)| r)
                .collect();
            bench::summarize(m.name(), &rs)
        })
        .collect();
    // Loop speed: simulated seconds per wall second of one thread (each run is single-threaded).
    let sim_s: f64 = reports.iter().map(|(_, r)| r.sim_time_s).sum();
    let run_wall_s: f64 = reports.iter().map(|(_, r)| r.wall_time_s).sum();
    let speed = sim_s / run_wall_s.max(1e-9);
    let baseline = simulator_alone_speed()?;
    println!("| mode | n | success (≤ {} cm, ≤ {}°, 0 contacts) | docked | pos. error median / p95 [mm] | heading error median / p95 [°] | contacts (runs) | median time to dock [s] |", (100.0 * bench::SUCCESS_POSITION_M) as i64, bench::SUCCESS_HEADING_DEG);
    println!("|---|---|---|---|---|---|---|---|");
    for s in &summaries {
        // "–" where no dock settled (never a zero that looks like a perfect dock).
        let pe = s.position_error_m.map_or("–".into(), |[m, p]| {
            format!("{:.1} / {:.1}", 1000.0 * m, 1000.0 * p)
        });
        let he = s
            .heading_error_deg
            .map_or("–".into(), |[m, p]| format!("{m:.2} / {p:.2}"));
        let tt = s
            .median_time_to_dock_s
            .map_or("–".into(), |t| format!("{t:.1}"));
        println!(
            "| {} | {} | {:.0} % ({}) | {} | {pe} | {he} | {} ({}) | {tt} |",
            s.mode,
            s.n,
            100.0 * s.success_rate,
            s.successes,
            s.docked,
            s.contacts,
            s.runs_with_contacts,
        );
    }
    for s in &summaries {
        for (why, n) in &s.failures {
            println!("  mode {}: {n} × {why}", s.mode);
        }
    }
    if pose == PoseSource::Slam {
        for m in &modes {
            let rs: Vec<&Report> = reports
                .iter()
                .filter(|(mm, _)| mm == m)
                .map(|(_, r)| r)
                .collect();
            println!("  mode {}: {}", m.name(), slam_line(&rs));
        }
    }
    println!(
        "lock-step loop (sensors, map, planner, control, allocation): {speed:.0}× real time on one core ({sim_s:.0} s simulated in {run_wall_s:.1} s of thread time; goal ≥ 100×); simulator alone (physics + sensors, same run): {baseline:.0}× real time; {:.1} s wall on {threads} thread(s)",
        total_wall
    );
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let json = serde_json::json!({
        "command": std::env::args().collect::<Vec<_>>().join(" "),
        "maps": args.maps, "pose": pose.name(), "n": args.n, "seed": args.seed, "time_limit_s": args.time_limit_s,
        "success_criterion": {"position_m": bench::SUCCESS_POSITION_M, "heading_deg": bench::SUCCESS_HEADING_DEG, "contacts": 0},
        "modes": summaries,
        "loop_speed_x_real_time": speed, "simulator_alone_x_real_time": baseline,
        "wall_time_s": total_wall, "threads": threads, "errors": errors,
        "runs": reports.iter().map(|(m, r)| serde_json::json!({"mode": m.name(), "scenario": r.scenario, "outcome": r.outcome, "reason": r.reason, "docks": r.docks, "contacts": r.contacts, "success": bench::success(r), "slam": r.slam})).collect::<Vec<_>>(),
    });
    let jp = args.out.join("bench.json");
    std::fs::write(&jp, serde_json::to_string_pretty(&json)? + "\n")
        .with_context(|| format!("writing {}", jp.display()))?;
    let pp = args.out.join("bench.png");
    chart(&summaries)
        .save_png(&pp)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    eprintln!("wrote {} and {}", jp.display(), pp.display());
    Ok(if errors == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// SLAM accuracy over the runs of one mode, in one line.
fn slam_line(reports: &[&Report]) -> String {
    let sl: Vec<_> = reports.iter().filter_map(|r| r.slam.as_ref()).collect();
    let sorted = |f: &dyn Fn(&sim::report::SlamSummary) -> f64| {
        let mut v: Vec<f64> = sl.iter().map(|s| f(s)).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let ate = sorted(&|s| s.ate_rmse_m);
    let hdg = sorted(&|s| s.heading_rmse_deg);
    let cpu = sorted(&|s| s.revolution_cpu_us.median);
    let q = sim::report::percentile;
    format!(
        "SLAM ATE RMSE median / max {:.1} / {:.1} mm, heading RMSE median / max {:.2} / {:.2}°, diverged in {} of {} runs, revolution CPU median {:.0} µs",
        1000.0 * q(&ate, 0.5),
        1000.0 * ate.last().copied().unwrap_or(0.0),
        q(&hdg, 0.5),
        hdg.last().copied().unwrap_or(0.0),
        sl.iter().filter(|s| s.diverged).count(),
        sl.len(),
        q(&cpu, 0.5)
    )
}

/// Physics and sensors alone for 60 s of simulated time on the harbour: the baseline the
/// loop speed is compared with.
fn simulator_alone_speed() -> anyhow::Result<f64> {
    use sim::runner::sensors::Sensors;
    let (world, info) = sim::World::bundled("harbour").map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut boat = sim::Boat::new(world, Default::default(), info.start)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let mut sensors = Sensors::new(&Noise::default(), 1, 0.274, 20.0);
    let cmd = autopilot::actuation::ThrusterCommand {
        thrust_n: [0.0, 0.3, 0.3],
        angle_body_rad: [0.0, 0.3, 0.3],
    };
    let t0 = std::time::Instant::now();
    let mut n = 0usize;
    while boat.time().as_secs_f64() < 60.0 {
        let r = sensors.poll(boat.world(), boat.pose(), boat.time());
        n += r.ranges.len();
        boat.step(&cmd);
        boat.step(&cmd);
    }
    let wall = t0.elapsed().as_secs_f64();
    std::hint::black_box(n);
    Ok(60.0 / wall.max(1e-9))
}

/// Bar chart: success rate per mode, with the docked share as a lighter bar behind it.
fn chart(summaries: &[bench::ModeSummary]) -> Canvas {
    let mut c = Canvas::new(720, 420, Rgb::WHITE);
    let rect = PixelRect {
        left: 70.0,
        top: 50.0,
        right: 700.0,
        bottom: 360.0,
    };
    let n = summaries.len().max(1) as f64;
    let mut axes = Axes::new(rect, (0.0, n), (0.0, 100.0));
    axes.grid = true;
    axes.draw_frame(&mut c, "", "share of runs [%]", "docking success per mode");
    for (i, s) in summaries.iter().enumerate() {
        let x0 = i as f64 + 0.2;
        let x1 = i as f64 + 0.8;
        let (l, b) = axes.to_px(x0, 0.0);
        let (r, t) = axes.to_px(x1, 100.0 * s.docked as f64 / s.n.max(1) as f64);
        c.fill_rect(l, t, r, b, PALETTE[0].mix(Rgb::WHITE, 0.7));
        let (_, ts) = axes.to_px(x1, 100.0 * s.success_rate);
        c.fill_rect(l, ts, r, b, PALETTE[0]);
        let label = format!("{:.0} %", 100.0 * s.success_rate);
        c.text(
            0.5 * (l + r) - Canvas::text_width(&label, 1) / 2.0,
            ts - 12.0,
            &label,
            1,
            Rgb::BLACK,
        );
        let name = format!("mode {}", s.mode);
        c.text(
            0.5 * (l + r) - Canvas::text_width(&name, 1) / 2.0,
            b + 24.0,
            &name,
            1,
            Rgb::BLACK,
        );
    }
    c.fill_rect(80.0, 392.0, 92.0, 404.0, PALETTE[0]);
    c.text(
        98.0,
        395.0,
        "success: docked within 5 cm and 3° with no contact",
        1,
        Rgb::BLACK,
    );
    c.fill_rect(420.0, 392.0, 432.0, 404.0, PALETTE[0].mix(Rgb::WHITE, 0.7));
    c.text(438.0, 395.0, "docked (any error)", 1, Rgb::BLACK);
    c
}
