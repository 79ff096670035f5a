//! `fmpm bench`: time the steps of an input without archives.

use std::time::Instant;

use anyhow::{anyhow, bail};
use fmpm::model::{CustomTask, ParticleUpdate, PeriodicXpic, XpicSchedule};
use fmpm::{AnySimulation, Dim, Model, Simulation};
use fmpm_output::stage_table;

use crate::cli::BenchArgs;
use crate::Failure;

/// The timing of one method on one thread count.
struct Timing {
    method: String,
    threads: usize,
    /// The fastest run's seconds per step, or with `--interleave` the median step's.
    seconds_per_step: f64,
    /// With `--interleave`, the seconds of every step after the first, in step order: the
    /// ratios against other records are then taken step by step.
    step_seconds: Vec<f64>,
    report: String,
}

/// Runs the benchmark.
pub fn bench(args: &BenchArgs) -> Result<(), Failure> {
    if args.interleave && args.steps == Some(1) {
        return Err(Failure::Input(anyhow!(
            "--interleave needs --steps of at least 2: the first step of each run is left out"
        )));
    }
    let (model, sim) = crate::load(&args.input)?;
    let mut thread_counts: Vec<usize> = Vec::new();
    for &n in &args.threads {
        if !thread_counts.contains(&(n as usize)) {
            thread_counts.push(n as usize);
        }
    }
    if thread_counts.is_empty() {
        thread_counts.push(crate::default_threads(sim.particle_count()));
    }
    drop(sim);
    let pools = thread_counts
        .iter()
        .map(|&n| rayon::ThreadPoolBuilder::new().num_threads(n).build())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| Failure::Run(anyhow!(e)))?;
    let models = args
        .method
        .iter()
        .map(|method| {
            let mut m = model.clone();
            if method != "input" {
                m.custom_tasks = every_step(method)?;
            }
            Ok(m)
        })
        .collect::<anyhow::Result<Vec<_>>>()
        .map_err(Failure::Input)?;
    // One record per (thread count, method), thread counts outermost.
    let mut timings: Vec<Timing> = thread_counts
        .iter()
        .flat_map(|&threads| {
            args.method.iter().map(move |method| Timing {
                method: method.clone(),
                threads,
                seconds_per_step: f64::INFINITY,
                step_seconds: Vec::new(),
                report: String::new(),
            })
        })
        .collect();
    // runs[i] fills timings[i]: the same order.
    let runs: Vec<Run> = pools
        .iter()
        .flat_map(|pool| models.iter().map(move |model| Run { pool, model }))
        .collect();
    let how = if args.interleave {
        interleave(&runs, &mut timings, args.steps)?;
        "stepped in turn alongside the others".to_string()
    } else {
        run_in_rounds(&runs, &mut timings, args.steps, args.repeat)?;
        format!("fastest of {} runs", args.repeat)
    };
    for t in &timings {
        println!(
            "\n== {} with {}, {} thread(s), {how}",
            args.input.display(),
            t.method,
            t.threads,
        );
        print!("{}", t.report);
    }
    if args.interleave {
        println!(
            "\nratios below: the median of the step-by-step ratios, their quartiles in brackets"
        );
    }
    for &threads in &thread_counts {
        let of_count: Vec<&Timing> = timings.iter().filter(|t| t.threads == threads).collect();
        print_cost_against_flip(&of_count, thread_counts.len() > 1);
    }
    if thread_counts.len() > 1 {
        print_speed_ups(&timings, &thread_counts);
    }
    println!("peak resident memory of the process: {}", peak_memory());
    Ok(())
}

/// One (thread count, method) to time: the pool to run it in and the model to build.
struct Run<'a> {
    pool: &'a rayon::ThreadPool,
    model: &'a Model,
}

/// Times every run `repeat` times, a fresh simulation each time, keeping each record's fastest.
/// Rounds run every method on every thread count once, so that a machine whose speed drifts
/// (shared VMs do, by tens of percent over minutes) biases no method and no thread count
/// against another.
fn run_in_rounds(
    runs: &[Run],
    timings: &mut [Timing],
    steps: Option<u64>,
    repeat: u32,
) -> Result<(), Failure> {
    for _ in 0..repeat {
        for (run, timing) in runs.iter().zip(timings.iter_mut()) {
            let sim = AnySimulation::new(run.model).map_err(|e| Failure::Input(anyhow!(e)))?;
            let (seconds_per_step, report) = match sim {
                AnySimulation::D2(mut s) => run.pool.install(|| time_steps(&mut s, steps)),
                AnySimulation::D3(mut s) => run.pool.install(|| time_steps(&mut s, steps)),
            }
            .map_err(Failure::Run)?;
            if seconds_per_step < timing.seconds_per_step {
                (timing.seconds_per_step, timing.report) = (seconds_per_step, report);
            }
        }
    }
    Ok(())
}

/// Builds one simulation per run and advances them one step each in turn
/// ([`step_each_in_turn`]).
fn interleave(runs: &[Run], timings: &mut [Timing], steps: Option<u64>) -> Result<(), Failure> {
    let (mut plane, mut solid) = (Vec::new(), Vec::new());
    for run in runs {
        match AnySimulation::new(run.model).map_err(|e| Failure::Input(anyhow!(e)))? {
            AnySimulation::D2(s) => plane.push(s),
            AnySimulation::D3(s) => solid.push(s),
        }
    }
    let pools: Vec<_> = runs.iter().map(|r| r.pool).collect();
    let results = if solid.is_empty() {
        step_each_in_turn(&mut plane, &pools, steps)
    } else if plane.is_empty() {
        step_each_in_turn(&mut solid, &pools, steps)
    } else {
        Err(anyhow!(
            "the methods built simulations of different dimensions"
        ))
    }
    .map_err(Failure::Run)?;
    for (timing, (step_seconds, report)) in timings.iter_mut().zip(results) {
        timing.seconds_per_step = median(&step_seconds);
        (timing.step_seconds, timing.report) = (step_seconds, report);
    }
    Ok(())
}

/// Advances `sims` one step each in turn, `sims[c]` in `pools[c]`, in an order shuffled anew
/// each round ([`visiting_order`]), until `steps` steps or the end of the first
/// to finish. Returns for each simulation the seconds of its steps after the first (which
/// touches fresh memory) and its report, the median step's rate.
fn step_each_in_turn<D: Dim>(
    sims: &mut [Simulation<D>],
    pools: &[&rayon::ThreadPool],
    steps: Option<u64>,
) -> anyhow::Result<Vec<(Vec<f64>, String)>> {
    let mut seconds = vec![Vec::new(); sims.len()];
    for round in 0..steps.unwrap_or(u64::MAX) {
        if sims.iter().any(|s| s.clock.time > s.clock.max_time) {
            break;
        }
        for c in visiting_order(round as usize, sims.len()) {
            let sim = &mut sims[c];
            let start = Instant::now();
            pools[c].install(|| fmpm::step::step(sim))?;
            let elapsed = start.elapsed().as_secs_f64();
            sim.clock.time += sim.clock.dt;
            if round > 0 {
                seconds[c].push(elapsed);
            }
        }
    }
    if seconds[0].is_empty() {
        bail!("the run ended after its first step, which an interleaved benchmark leaves out");
    }
    Ok(sims
        .iter()
        .zip(seconds)
        .map(|(sim, s)| {
            let per_step = median(&s);
            let line = format!(
                "{} particles, {} steps after the first: median {:.3e} particle-updates/s, {:.1} µs per step\n",
                sim.particles.len(),
                s.len(),
                sim.particles.len() as f64 / per_step,
                per_step * 1e6
            );
            let report = stage_table(&sim.timers) + &line + &memory_line(sim);
            (s, report)
        })
        .collect())
}

/// The order in which round `round` visits `n` runs: a permutation drawn from a fixed
/// sequence, so that each run follows every other (a step finds the caches, and the other
/// core's state, as the step before it left them: a two-thread step after a long one-thread
/// step may find the second core idle for a while) and benchmarks repeat exactly.
fn visiting_order(round: usize, n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    let mut state = round as u64;
    for i in (1..n).rev() {
        let j = (split_mix(&mut state) % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    order
}

/// The next value of the SplitMix64 sequence at `state`.
fn split_mix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The median of `values` (not empty).
fn median(values: &[f64]) -> f64 {
    quantile(values, 0.5)
}

/// The `q` quantile of `values` (not empty), interpolated between neighbouring ranks.
fn quantile(values: &[f64], q: f64) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let at = q * (sorted.len() - 1) as f64;
    let (below, above) = (at.floor() as usize, at.ceil() as usize);
    sorted[below] + (at - below as f64) * (sorted[above] - sorted[below])
}

/// How much longer record `a`'s step is than record `b`'s: from the fastest runs, or with
/// step-by-step records the median of the ratios of steps taken in the same round, with their
/// quartiles.
struct Ratio {
    value: f64,
    quartiles: Option<(f64, f64)>,
}

impl Ratio {
    fn of(a: &Timing, b: &Timing) -> Ratio {
        if a.step_seconds.is_empty() || b.step_seconds.is_empty() {
            return Ratio {
                value: a.seconds_per_step / b.seconds_per_step,
                quartiles: None,
            };
        }
        let ratios: Vec<f64> = a
            .step_seconds
            .iter()
            .zip(&b.step_seconds)
            .map(|(x, y)| x / y)
            .collect();
        Ratio {
            value: median(&ratios),
            quartiles: Some((quantile(&ratios, 0.25), quantile(&ratios, 0.75))),
        }
    }

    /// The quartiles as " [low, high]", mapped through `f`, or nothing.
    fn quartiles_shown(&self, f: impl Fn(f64) -> f64, precision: usize) -> String {
        self.quartiles.map_or(String::new(), |(low, high)| {
            format!(" [{:.precision$}, {:.precision$}]", f(low), f(high))
        })
    }
}

/// Each method's step against FLIP's on the same thread count, and for FMPM(k) and XPIC(k) the
/// extra cost per order above 1 (the "each extra order" figure).
fn print_cost_against_flip(timings: &[&Timing], name_threads: bool) {
    let Some(flip) = timings.iter().find(|t| t.method == "flip") else {
        return;
    };
    if name_threads {
        println!(
            "\ncost per step relative to FLIP, {} thread(s):",
            flip.threads
        );
    } else {
        println!("\ncost per step relative to FLIP:");
    }
    for t in timings {
        let ratio = Ratio::of(t, flip);
        let order = t
            .method
            .split(':')
            .nth(1)
            .and_then(|k| k.parse::<f64>().ok());
        let shown = ratio.quartiles_shown(|r| r, 3);
        match order {
            Some(k) if k > 1.0 => {
                let per_order = |r: f64| 100.0 * (r - 1.0) / (k - 1.0);
                println!(
                    "  {:<10} {:6.3}x{shown}  ({:+.1}%{} of a FLIP step per order above 1)",
                    t.method,
                    ratio.value,
                    per_order(ratio.value),
                    ratio.quartiles_shown(per_order, 1),
                )
            }
            _ => println!("  {:<10} {:6.3}x{shown}", t.method, ratio.value),
        }
    }
}

/// Each method's speed-up on every thread count over the first one given, from the same
/// rounds.
fn print_speed_ups(timings: &[Timing], thread_counts: &[usize]) {
    let base = thread_counts[0];
    println!("\nspeed-up over {base} thread(s), same rounds:");
    for first in timings.iter().filter(|t| t.threads == base) {
        for t in timings
            .iter()
            .filter(|t| t.method == first.method && t.threads != base)
        {
            let ratio = Ratio::of(first, t);
            println!(
                "  {:<10} {} threads: {:.2}x{}",
                t.method,
                t.threads,
                ratio.value,
                ratio.quartiles_shown(|r| r, 2)
            );
        }
    }
}

/// A PeriodicXPIC task running `method` ("flip", "fmpm:K", "xpic:K") on every step.
fn every_step(method: &str) -> anyhow::Result<Vec<CustomTask>> {
    let update = match method.split_once(':') {
        None if method == "flip" => return Ok(Vec::new()),
        Some((kind, k)) => {
            let order: usize = k.parse().map_err(|_| {
                anyhow!("--method {method}: the order after ':' must be a whole number")
            })?;
            if order == 0 {
                bail!("--method {method}: the order must be at least 1");
            }
            match kind {
                "fmpm" => ParticleUpdate::Fmpm { order },
                "xpic" => ParticleUpdate::Xpic { order },
                _ => bail!("--method {method}: expected input, flip, fmpm:K or xpic:K"),
            }
        }
        None => bail!("--method {method}: expected input, flip, fmpm:K or xpic:K"),
    };
    Ok(vec![CustomTask::PeriodicXpic(PeriodicXpic {
        update,
        schedule: XpicSchedule::Steps(1),
        verbose: false,
    })])
}

/// Steps the simulation; returns seconds per step and the timing report.
fn time_steps<D: Dim>(
    sim: &mut Simulation<D>,
    steps: Option<u64>,
) -> anyhow::Result<(f64, String)> {
    let limit = steps.unwrap_or(u64::MAX);
    let start = Instant::now();
    while sim.clock.time <= sim.clock.max_time && sim.clock.step < limit {
        fmpm::step::step(sim)?;
        sim.clock.time += sim.clock.dt;
    }
    let wall = start.elapsed().as_secs_f64();
    let n = sim.particles.len();
    let per_step = wall / sim.clock.step.max(1) as f64;
    let mut report = stage_table(&sim.timers);
    report += &format!(
        "{} particles, {} steps in {wall:.3} s: {:.3e} particle-updates/s, {:.1} µs per step\n",
        n,
        sim.clock.step,
        n as f64 * sim.clock.step as f64 / wall,
        per_step * 1e6
    );
    report += &memory_line(sim);
    Ok((per_step, report))
}

/// Bytes per particle, by part, and in all.
fn memory_line<D: Dim>(sim: &Simulation<D>) -> String {
    let mem = sim.memory_bytes();
    let n = sim.particles.len() as f64;
    format!(
        "memory: {:.0} bytes per particle ({:.0} particle arrays + {:.0} shape buffers + {:.0} grid), {:.1} MiB in all\n",
        mem.total() as f64 / n,
        mem.particles as f64 / n,
        mem.shapes as f64 / n,
        mem.grid as f64 / n,
        mem.total() as f64 / (1024.0 * 1024.0)
    )
}

/// VmHWM from /proc/self/status, where the system has it.
fn peak_memory() -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .map(|l| l[6..].trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timing(step_seconds: Vec<f64>) -> Timing {
        Timing {
            method: "flip".into(),
            threads: 1,
            seconds_per_step: step_seconds.first().copied().unwrap_or(1.0),
            step_seconds,
            report: String::new(),
        }
    }

    #[test]
    fn quantiles_interpolate_between_ranks() {
        let values = [4.0, 1.0, 3.0, 2.0];
        assert_eq!(median(&values), 2.5);
        assert_eq!(quantile(&values, 0.25), 1.75);
        assert_eq!(quantile(&values, 0.0), 1.0);
        assert_eq!(quantile(&values, 1.0), 4.0);
        assert_eq!(median(&[7.0]), 7.0);
    }

    #[test]
    fn each_round_visits_every_run_once_and_every_run_follows_every_other() {
        let n = 4;
        let mut follows = vec![vec![0; n]; n];
        let mut first = vec![0; n];
        for round in 0..200 {
            let order = visiting_order(round, n);
            let mut sorted = order.clone();
            sorted.sort();
            assert_eq!(
                sorted,
                (0..n).collect::<Vec<_>>(),
                "round {round}: {order:?}"
            );
            first[order[0]] += 1;
            for pair in order.windows(2) {
                follows[pair[1]][pair[0]] += 1;
            }
        }
        for (run, before) in follows.iter().enumerate() {
            for (other, &k) in before.iter().enumerate() {
                assert!(
                    run == other || k > 20,
                    "{run} after {other}: {k} times in 200 rounds"
                );
            }
        }
        assert!(first.iter().all(|&k| k > 30), "{first:?}");
        assert_eq!(visiting_order(7, n), visiting_order(7, n));
    }

    #[test]
    fn step_by_step_ratios_cancel_a_machine_speed_that_changes_between_rounds() {
        // The machine's speed changes by up to 3x from round to round, and one run is always
        // 30% slower than the other in the same round: the paired ratio is 1.3 whatever the
        // drift.
        let drift = [1.0, 2.9, 1.1, 3.0, 1.2, 2.8];
        let slow = timing(drift.iter().map(|d| 1.3 * d).collect());
        let fast = timing(drift.to_vec());
        let ratio = Ratio::of(&slow, &fast);
        assert!((ratio.value - 1.3).abs() < 1e-12);
        let (low, high) = ratio.quartiles.unwrap();
        assert!((low - 1.3).abs() < 1e-12 && (high - 1.3).abs() < 1e-12);
        // Steps of different rounds paired up do not give 1.3.
        let mut shifted = drift.to_vec();
        shifted.rotate_left(1);
        let misaligned = Ratio::of(&slow, &timing(shifted));
        assert!((misaligned.value - 1.3).abs() > 0.1, "{}", misaligned.value);
    }

    #[test]
    fn fastest_runs_give_a_plain_ratio() {
        let mut a = timing(Vec::new());
        let mut b = timing(Vec::new());
        (a.seconds_per_step, b.seconds_per_step) = (3.0, 2.0);
        let ratio = Ratio::of(&a, &b);
        assert_eq!(ratio.value, 1.5);
        assert!(ratio.quartiles.is_none());
        assert_eq!(ratio.quartiles_shown(|r| r, 2), "");
    }
}
