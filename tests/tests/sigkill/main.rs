//! Crash-safe persistence (issue 9): the daemon, in a child process, is killed with SIGKILL at
//! seeded random points of mission / fence / rally uploads, clears, refused uploads and
//! parameter sets (after the COUNT, between items, just after the last item, just after the
//! ACK or echo, idle), restarted on the same state directory, and each plan and parameter is
//! then downloaded: it must be exactly what `ops` says is guaranteed at that point (old or new,
//! never torn, never lost once acknowledged). Torn temporary files (`plans.tmp`, `params.tmp`)
//! are planted before some restarts and must not matter.
//!
//! `harness = false`: `main` either is the parent (the test) or, with the child variable set,
//! only runs the daemon. `SAUCER_SIGKILL_SEED` and `SAUCER_SIGKILL_ITERATIONS` override the
//! defaults (seed 9, 200 kills).

mod child;
mod ops;
mod plans;

use anyhow::{bail, ensure, Context as _};
use autopilot::gcs::{Params, PARAMS};
use child::DaemonProcess;
use ops::{End, KillAt, Model, Op, Tally};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use saucer_tests::GroundStation;
use std::path::Path;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The longest busy wait after a send before the kill [µs].
const LONG_DELAY_US: u32 = 20_000;

const NAME: &str = "sigkill_at_random_points_keeps_old_or_new_plans_and_params";

/// What the restarts found, for the summary.
#[derive(Debug, Default)]
struct Seen {
    /// Plans complete but unacknowledged at the kill: found old / new.
    plans_old: u32,
    plans_new: u32,
    /// PARAM_SETs unechoed at the kill: found old / new.
    params_old: u32,
    params_new: u32,
    /// Kills that left a temporary file behind (killed inside `write_atomic`).
    temp_left: u32,
    /// Restarts with torn temporary files planted by the test.
    temp_planted: u32,
    /// Kills per kill point.
    kills: std::collections::BTreeMap<&'static str, u32>,
    /// Restart time (spawn to first HEARTBEAT), worst [s].
    restart_worst_s: f64,
    restart_total_s: f64,
}

fn kill_name(k: Option<KillAt>) -> &'static str {
    match k {
        None => "idle",
        Some(KillAt::Count { .. }) => "after COUNT",
        Some(KillAt::Item { .. }) => "between items",
        Some(KillAt::LastItem { .. }) => "after last item",
        Some(KillAt::Ack) => "after ACK",
        Some(KillAt::ParamSet { .. }) => "after PARAM_SET",
        Some(KillAt::ParamEcho { .. }) => "after echo",
    }
}

/// A random operation that completes (no kill).
fn any_op(rng: &mut ChaCha8Rng, generation: u32) -> Op {
    let t = pick_type(rng);
    match rng.random_range(0..10) {
        0..=5 => Op::Upload {
            mission_type: t,
            items: plans::valid(rng, t, generation),
        },
        6 => Op::Upload {
            mission_type: t,
            items: Vec::new(),
        },
        7 => {
            let items = plans::valid(rng, t, generation);
            let bad = rng.random_range(0..items.len());
            Op::Refused {
                mission_type: t,
                items: plans::spoiled(items, bad),
                bad,
            }
        }
        _ => Op::Params(param_sets(rng)),
    }
}

fn pick_type(rng: &mut ChaCha8Rng) -> u8 {
    match rng.random_range(0..4) {
        0 => 1,
        1 => 2,
        _ => 0,
    }
}

fn param_sets(rng: &mut ChaCha8Rng) -> Vec<(usize, f32)> {
    (0..rng.random_range(1..=3))
        .map(|_| {
            let p = rng.random_range(0..plans::PARAMS.len());
            (p, plans::param_value(rng, p))
        })
        .collect()
}

/// The operation that is killed, and where (None: killed while idle, no operation).
fn killed_op(rng: &mut ChaCha8Rng, generation: u32) -> Option<(Op, KillAt)> {
    let t = pick_type(rng);
    let short = rng.random_range(0..=1000);
    // Spans the daemon's validate + commit + fsync + rename window (ms on ext4).
    let long = rng.random_range(0..=LONG_DELAY_US);
    Some(match rng.random_range(0..100) {
        0..=54 => {
            let items = plans::valid(rng, t, generation);
            let n = items.len() as u16;
            let kill = match rng.random_range(0..20) {
                0..=2 => KillAt::Count { delay_us: short },
                3..=6 if n > 1 => KillAt::Item {
                    seq: rng.random_range(0..n - 1),
                    delay_us: short,
                },
                7..=14 => KillAt::LastItem { delay_us: long },
                _ => KillAt::Ack,
            };
            let op = Op::Upload {
                mission_type: t,
                items,
            };
            (op, kill)
        }
        55..=62 => {
            let kill = if rng.random_bool(0.6) {
                KillAt::Count { delay_us: long }
            } else {
                KillAt::Ack
            };
            let op = Op::Upload {
                mission_type: t,
                items: Vec::new(),
            };
            (op, kill)
        }
        63..=72 => {
            let items = plans::valid(rng, t, generation);
            let bad = rng.random_range(0..items.len());
            let kill = match rng.random_range(0..3) {
                0 => KillAt::Count { delay_us: short },
                1 => KillAt::Item {
                    seq: rng.random_range(0..=bad) as u16,
                    delay_us: long,
                },
                _ => KillAt::Ack,
            };
            let op = Op::Refused {
                mission_type: t,
                items: plans::spoiled(items, bad),
                bad,
            };
            (op, kill)
        }
        73..=93 => {
            let sets = param_sets(rng);
            let index = rng.random_range(0..sets.len());
            let kill = if rng.random_bool(0.6) {
                KillAt::ParamSet {
                    index,
                    delay_us: long,
                }
            } else {
                KillAt::ParamEcho { index }
            };
            (Op::Params(sets), kill)
        }
        _ => return None,
    })
}

/// Starts the daemon and waits for its first HEARTBEAT.
fn start(gs: &mut GroundStation, dir: &Path, seen: &mut Seen) -> anyhow::Result<DaemonProcess> {
    let began = Instant::now();
    let mut d = DaemonProcess::spawn(gs.port()?, dir)?;
    if let Err(e) = gs.wait_heartbeat(Duration::from_secs(5)) {
        if let Some(why) = d.exited() {
            bail!("restart failed: {why}");
        }
        return Err(e.context("restart: no HEARTBEAT"));
    }
    let s = began.elapsed().as_secs_f64();
    seen.restart_worst_s = seen.restart_worst_s.max(s);
    seen.restart_total_s += s;
    Ok(d)
}

/// The files a restart will read: they must load as the daemon loads them.
fn check_files(dir: &Path) -> anyhow::Result<()> {
    let plans = dir.join("plans.json");
    if let Ok(text) = std::fs::read_to_string(&plans) {
        serde_json::from_str::<mission::Plans>(&text)
            .with_context(|| format!("{} does not load", plans.display()))?;
    }
    let params = dir.join("params.json");
    if let Ok(text) = std::fs::read_to_string(&params) {
        let mut p = Params::new();
        p.register_all(PARAMS)?;
        let r = p
            .load_json(&text)
            .with_context(|| format!("{} does not load", params.display()))?;
        ensure!(
            r.unknown.is_empty() && r.rejected.is_empty(),
            "{}: unknown {:?}, rejected {:?}",
            params.display(),
            r.unknown,
            r.rejected
        );
    }
    Ok(())
}

/// Downloads every plan and the test's parameters and checks them against the model; what
/// was in flight and is found becomes acknowledged.
fn verify(gs: &mut GroundStation, model: &mut Model, seen: &mut Seen) -> anyhow::Result<()> {
    for t in plans::TYPES {
        let slot = usize::from(t);
        let got = gs.download(t)?;
        let pending = model.in_flight[slot].take();
        if plans::same(&got, &model.acked[slot]) {
            if pending.is_some_and(|p| !plans::same(&p, &got)) {
                seen.plans_old += 1;
            }
        } else if let Some(p) = pending.filter(|p| plans::same(p, &got)) {
            seen.plans_new += 1;
            model.acked[slot] = p;
        } else {
            bail!(
                "stored {} has {} items: neither the acknowledged one ({} items) nor one in \
                 flight: {got:?}",
                plans::noun(t),
                got.len(),
                model.acked[slot].len()
            );
        }
    }
    for &(name, _, _) in &plans::PARAMS {
        let got = gs.param_read(name)?;
        let acked = model.params.get(name).copied();
        let pending = model.params_in_flight.remove(name);
        if acked.is_some_and(|a| a.to_bits() == got.to_bits()) {
            if pending.is_some_and(|p| p.to_bits() != got.to_bits()) {
                seen.params_old += 1;
            }
        } else if pending.is_some_and(|p| p.to_bits() == got.to_bits()) {
            seen.params_new += 1;
            model.params.insert(name, got);
        } else {
            bail!("{name} is {got}: neither acknowledged {acked:?} nor in flight {pending:?}");
        }
    }
    Ok(())
}

/// When `plans.tmp` and `params.tmp` were last modified (None: absent).
fn temp_files(dir: &Path) -> [Option<std::time::SystemTime>; 2] {
    ["plans.tmp", "params.tmp"].map(|n| {
        std::fs::metadata(dir.join(n))
            .and_then(|m| m.modified())
            .ok()
    })
}

/// Writes what a kill in the middle of `write_atomic` leaves: a torn temporary file.
fn plant_torn_temp_files(dir: &Path) -> anyhow::Result<()> {
    std::fs::write(
        dir.join("plans.tmp"),
        b"{\n  \"mission\": {\n    \"items\": [\n      {",
    )?;
    std::fs::write(dir.join("params.tmp"), b"{\"BATT_CRT_VOLT\":9.")?;
    Ok(())
}

fn test(seed: u64, iterations: u32) -> anyhow::Result<String> {
    let dir = saucer_tests::daemon::temp_dir("sigkill");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut gs = GroundStation::bind()?;
    let mut model = Model::default();
    let mut tally = Tally::default();
    let mut seen = Seen::default();
    let mut daemon = start(&mut gs, &dir, &mut seen)?;
    // The starting values of the parameters the test sets.
    for &(name, _, _) in &plans::PARAMS {
        model.params.insert(name, gs.param_read(name)?);
    }
    verify(&mut gs, &mut model, &mut seen)?;
    let began = Instant::now();
    let mut generation = 0u32;
    for i in 0..iterations {
        let step = |what: &str| format!("seed {seed}, iteration {i}: {what}");
        let temps_before = temp_files(&dir);
        for _ in 0..rng.random_range(0..=2) {
            generation += 1;
            let op = any_op(&mut rng, generation);
            let end = ops::run(&mut gs, &op, None, &mut model, &mut tally)
                .with_context(|| step(&format!("completing the {}", op.describe())))?;
            ensure!(
                end == End::Done,
                "{}",
                step("an unkilled operation stopped")
            );
        }
        generation += 1;
        let killed = killed_op(&mut rng, generation);
        let kill = killed.as_ref().map(|(_, k)| *k);
        let during = killed
            .as_ref()
            .map_or_else(|| "while idle".to_owned(), |(op, _)| op.describe());
        if let Some((op, k)) = &killed {
            let end = ops::run(&mut gs, op, Some(*k), &mut model, &mut tally)
                .with_context(|| step(&format!("{during} up to the kill {k:?}")))?;
            ensure!(end == End::Kill, "{}", step("kill point not reached"));
        }
        daemon
            .kill()
            .with_context(|| step(&format!("killing at {kill:?}")))?;
        *seen.kills.entry(kill_name(kill)).or_default() += 1;
        gs.drain()?;
        check_files(&dir).with_context(|| step(&format!("after a kill at {kill:?}")))?;
        let temps = temp_files(&dir);
        if temps
            .iter()
            .zip(&temps_before)
            .any(|(t, b)| t.is_some() && t != b)
        {
            seen.temp_left += 1;
        }
        if rng.random_range(0..8) == 0 {
            plant_torn_temp_files(&dir)?;
            seen.temp_planted += 1;
        }
        daemon = start(&mut gs, &dir, &mut seen).with_context(|| step("restarting"))?;
        verify(&mut gs, &mut model, &mut seen)
            .with_context(|| step(&format!("after a kill at {kill:?} during the {during}")))?;
    }
    daemon.kill()?;
    let _ = std::fs::remove_dir_all(&dir);
    let kills: Vec<String> = seen.kills.iter().map(|(k, n)| format!("{k} {n}")).collect();
    Ok(format!(
        "sigkill: seed {seed}: {iterations} kills in {:.1} s ({}); {} uploads accepted, {} \
         refused, {} parameter sets; complete but unacknowledged at the kill: plans found old {} / \
         new {}, parameters old {} / new {}; kills inside a write (temp file left) {}; restarts \
         with torn temp files planted {}; restart to first HEARTBEAT mean {:.0} ms, worst {:.0} ms",
        began.elapsed().as_secs_f64(),
        kills.join(", "),
        tally.accepted,
        tally.refused,
        tally.params_set,
        seen.plans_old,
        seen.plans_new,
        seen.params_old,
        seen.params_new,
        seen.temp_left,
        seen.temp_planted,
        seen.restart_total_s / f64::from(iterations + 1) * 1e3,
        seen.restart_worst_s * 1e3,
    ))
}

fn env_number<T: std::str::FromStr>(name: &str, default: T) -> Result<T, String> {
    match std::env::var(name) {
        Ok(v) => v
            .parse()
            .map_err(|_| format!("{name}={v:?} is not a number")),
        Err(_) => Ok(default),
    }
}

/// Whether libtest-style arguments (filters, `--skip`, `--exact`) select this test.
fn selected(args: &[String]) -> bool {
    let exact = args.iter().any(|a| a == "--exact");
    let mut filters = Vec::new();
    let mut skips = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--skip" => skips.extend(it.next()),
            "--test-threads" | "--format" | "--color" | "--logfile" | "-Z" => {
                it.next();
            }
            s if s.starts_with('-') => {}
            s => filters.push(s),
        }
    }
    let hit = |f: &str| if exact { NAME == f } else { NAME.contains(f) };
    (filters.is_empty() || filters.iter().any(|f| hit(f)))
        && !skips.iter().any(|s| NAME.contains(s.as_str()))
}

fn main() -> ExitCode {
    if let Ok(port) = std::env::var(child::CHILD_ENV) {
        return child::run(&port);
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--list") {
        if !args.iter().any(|a| a == "--ignored") {
            println!("{NAME}: test");
        }
        return ExitCode::SUCCESS;
    }
    if !selected(&args) {
        println!("\nrunning 0 tests\n\ntest result: ok. 0 passed; 0 failed; 0 ignored; 0 measured; 1 filtered out; finished in 0.00s\n");
        return ExitCode::SUCCESS;
    }
    let (seed, iterations) = match (
        env_number("SAUCER_SIGKILL_SEED", 9u64),
        env_number("SAUCER_SIGKILL_ITERATIONS", 200u32),
    ) {
        (Ok(s), Ok(n)) => (s, n),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    println!("\nrunning 1 test");
    let t = Instant::now();
    let result = test(seed, iterations);
    let secs = t.elapsed().as_secs_f64();
    match result {
        Ok(summary) => {
            println!("{summary}");
            println!("test {NAME} ... ok\n\ntest result: ok. 1 passed; 0 failed; 0 ignored; 0 measured; 0 filtered out; finished in {secs:.2}s\n");
            ExitCode::SUCCESS
        }
        Err(e) => {
            println!("test {NAME} ... FAILED\n\nfailures:\n    {e:#}\n\ntest result: FAILED. 0 passed; 1 failed; 0 ignored; 0 measured; 0 filtered out; finished in {secs:.2}s\n");
            ExitCode::FAILURE
        }
    }
}
