//! `cargo bench -p sim --bench slam`: the per-revolution matching time of the SLAM's
//! multi-resolution Gauss–Newton matcher beside the brute-force correlative matcher
//! (`autopilot::slam::correlative_match`, ±0.2 m at the 5 cm cells, ±5° in 0.25° steps) on the
//! same scans against the same map, in the same run (goal: Gauss–Newton median ≤ 2 ms).
//! `cargo bench -p sim --bench slam -- basin harbour` names the maps (default: basin).
//!
//! The trajectory is an exploration of a bundled map by the lock-step runner with the
//! ground-truth pose source (the true pose at every control cycle); the scans are the RPLidar
//! model's with noise (seed 1) at the true pose of each revolution. Each revolution: both
//! matchers start from the same constant-velocity prediction; then `Slam::update` advances the
//! SLAM (its time, match and map update, is printed too). Times are wall-clock, the least of
//! three runs of the same (pure) match, so that a preemption on a shared machine does not count;
//! the thread CPU clock of `/proc/thread-self/schedstat` ticks in 4 ms here, too coarse.

use autopilot::frames::{wrap_pi, PoseNed};
use autopilot::slam::{correlative_match, valid_points, CorrelativeWindow, SlamConfig};
use autopilot::time::Instant as Stamp;
use rand::SeedableRng;
use sim::lidar::{self, LidarConfig};
use sim::runner::{self, slam_source, slam_source::SlamSource};
use sim::scenario::Scenario;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;

/// Wall-clock seconds `f` took and its result.
fn timed<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let t0 = Instant::now();
    let out = black_box(f());
    (t0.elapsed().as_secs_f64(), out)
}

/// The least wall-clock time of three calls of a pure `f`, and its result.
fn least_of_three<T>(mut f: impl FnMut() -> T) -> (f64, T) {
    let (mut best, out) = timed(&mut f);
    for _ in 0..2 {
        best = best.min(timed(&mut f).0);
    }
    (best, out)
}

fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    sim::report::percentile(v, q)
}

/// An exploration of `map` for `seconds` of simulated time with the ground-truth pose source.
fn exploration(map: &str, seconds: f64) -> anyhow::Result<Scenario> {
    let text =
        format!("map = \"{map}\"\nexplore_first = true\nseed = 1\ntime_limit_s = {seconds}\n");
    Scenario::parse(&text, Path::new(".")).map_err(|e| anyhow::anyhow!("{e}"))
}

fn section(map: &str, seconds: f64) -> anyhow::Result<()> {
    let s = exploration(map, seconds)?;
    let lidar_cfg = LidarConfig::default();
    let period = lidar_cfg.period_s();
    let mut poses: Vec<(f64, PoseNed)> = Vec::new();
    let out = runner::run(&s, &mut |p| {
        let next = poses.len() as f64 * period;
        if p.t_s + 1e-9 >= next {
            poses.push((p.t_s, p.pose));
        }
    })
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    let world = out.site.world.clone();
    let start = s.start.unwrap_or(out.site.info.start);
    let mut src = SlamSource::new(
        world.grid().geometry(),
        start,
        SlamConfig::default(),
        slam_source::SLAM_RESOLUTION_M,
    )?;
    let window = CorrelativeWindow::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let (mut gn, mut bf, mut upd) = (Vec::new(), Vec::new(), Vec::new());
    let (mut gn_err, mut bf_err) = (Vec::new(), Vec::new());
    let mut prev: [Option<PoseNed>; 2] = [None, None];
    let mut beams = 0usize;
    // The first revolution is taken at the start (the SLAM frame's placement).
    let first = std::iter::once((0.0, start));
    for (k, (t_s, truth)) in first.chain(poses.iter().copied().skip(1)).enumerate() {
        let scan = lidar::scan(
            &world,
            truth,
            &lidar_cfg,
            Stamp::from_secs_f64(t_s),
            &mut rng,
        );
        if k > 0 {
            let points = valid_points(&scan);
            beams += points.len();
            let p = src.slam().pose();
            let start = match prev {
                [Some(a), Some(b)] => PoseNed::new(
                    2.0 * b.x_m - a.x_m,
                    2.0 * b.y_m - a.y_m,
                    b.psi_rad + wrap_pi(b.psi_rad - a.psi_rad),
                ),
                _ => p,
            };
            let (t, m) = least_of_three(|| src.slam().match_points(&points, start));
            gn.push(t);
            if let Some((q, _)) = m {
                gn_err.push(q.distance_m(truth));
            }
            let grid = &src.slam().levels()[0];
            let (t, m) = least_of_three(|| correlative_match(grid, &points, start, window));
            bf.push(t);
            if let Some((q, _)) = m {
                bf_err.push(q.distance_m(truth));
            }
            let (t, _) = timed(|| src.revolution(&scan, truth, None));
            upd.push(t);
        } else {
            src.revolution(&scan, truth, None);
        }
        prev = [prev[1], Some(src.slam().pose())];
    }
    let n = gn.len();
    let (gm, gp) = (quantile(&mut gn, 0.5), quantile(&mut gn, 0.99));
    let (bm, bp) = (quantile(&mut bf, 0.5), quantile(&mut bf, 0.99));
    let (um, up) = (quantile(&mut upd, 0.5), quantile(&mut upd, 0.99));
    let clock = "wall-clock, least of 3 per revolution";
    println!(
        "{map}: {n} revolutions of a {:.0} s exploration ({:.0} valid beams each, lidar noise on), {clock}:",
        out.report.sim_time_s,
        beams as f64 / n.max(1) as f64
    );
    println!(
        "  Gauss-Newton ({} levels x {} iterations): median {:.3} ms, p99 {:.3} ms (goal median <= 2 ms); match error median {:.1} mm",
        src.slam().config().levels,
        src.slam().config().iterations,
        gm * 1e3,
        gp * 1e3,
        1e3 * quantile(&mut gn_err, 0.5)
    );
    println!(
        "  correlative brute force (+-{} m, +-{:.0} deg in {:.2} deg steps): median {:.3} ms, p99 {:.3} ms; match error median {:.1} mm",
        window.half_width_m,
        window.half_angle_rad.to_degrees(),
        window.angle_step_rad.to_degrees(),
        bm * 1e3,
        bp * 1e3,
        1e3 * quantile(&mut bf_err, 0.5)
    );
    println!(
        "  ratio brute force / Gauss-Newton: median {:.0}x, p99 {:.0}x; whole SLAM revolution (match + map update): median {:.3} ms, p99 {:.3} ms",
        bm / gm.max(1e-12),
        bp / gp.max(1e-12),
        um * 1e3,
        up * 1e3
    );
    let sl = src.summary();
    println!(
        "  SLAM vs truth: ATE RMSE {:.1} mm, heading RMSE {:.3} deg, diverged: {}",
        1e3 * sl.ate_rmse_m,
        sl.heading_rmse_deg,
        sl.diverged_reason.as_deref().unwrap_or("no")
    );
    if sl.diverged {
        println!("  (SLAM diverged: the times above are of matches against a lost map, not representative)");
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    // `cargo bench` passes `--bench`; further arguments name the maps (default: the basin; the
    // harbour's start has one straight quay within the lidar's range and SLAM diverges there).
    let mut maps: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    if maps.is_empty() {
        maps.push("basin".into());
    }
    for map in &maps {
        section(map, 60.0)?;
    }
    Ok(())
}
