//! `fmpm bench`: time the steps of an input without archives.

use std::time::Instant;

use anyhow::{anyhow, bail};
use fmpm::model::{CustomTask, ParticleUpdate, PeriodicXpic, XpicSchedule};
use fmpm::{AnySimulation, Dim, Simulation};
use fmpm_output::stage_table;

use crate::cli::BenchArgs;
use crate::Failure;

/// The fastest run of one method on one thread count.
struct Timing {
    method: String,
    threads: usize,
    seconds_per_step: f64,
    report: String,
}

/// Runs the benchmark.
pub fn bench(args: &BenchArgs) -> Result<(), Failure> {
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
    // One record per (thread count, method), thread counts outermost; each keeps its fastest
    // run. Rounds run every method on every thread count once, so that a machine whose speed
    // drifts (shared VMs do, by tens of percent over minutes) biases no method and no thread
    // count against another.
    let mut timings: Vec<Timing> = thread_counts
        .iter()
        .flat_map(|&threads| {
            args.method.iter().map(move |method| Timing {
                method: method.clone(),
                threads,
                seconds_per_step: f64::INFINITY,
                report: String::new(),
            })
        })
        .collect();
    for _ in 0..args.repeat {
        for (pool, of_pool) in pools.iter().zip(timings.chunks_mut(models.len())) {
            for (model, timing) in models.iter().zip(of_pool) {
                let sim = AnySimulation::new(model).map_err(|e| Failure::Input(anyhow!(e)))?;
                let (seconds_per_step, report) = match sim {
                    AnySimulation::D2(mut s) => pool.install(|| time_steps(&mut s, args.steps)),
                    AnySimulation::D3(mut s) => pool.install(|| time_steps(&mut s, args.steps)),
                }
                .map_err(Failure::Run)?;
                if seconds_per_step < timing.seconds_per_step {
                    (timing.seconds_per_step, timing.report) = (seconds_per_step, report);
                }
            }
        }
    }
    for t in &timings {
        println!(
            "\n== {} with {}, {} thread(s), fastest of {} runs",
            args.input.display(),
            t.method,
            t.threads,
            args.repeat
        );
        print!("{}", t.report);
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
        let ratio = t.seconds_per_step / flip.seconds_per_step;
        let order = t
            .method
            .split(':')
            .nth(1)
            .and_then(|k| k.parse::<f64>().ok());
        match order {
            Some(k) if k > 1.0 => println!(
                "  {:<10} {:6.3}x  ({:+.1}% of a FLIP step per order above 1)",
                t.method,
                ratio,
                100.0 * (ratio - 1.0) / (k - 1.0)
            ),
            _ => println!("  {:<10} {:6.3}x", t.method, ratio),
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
            println!(
                "  {:<10} {} threads: {:.2}x",
                t.method,
                t.threads,
                first.seconds_per_step / t.seconds_per_step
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
    let mem = sim.memory_bytes();
    let per_step = wall / sim.clock.step.max(1) as f64;
    let mut report = stage_table(&sim.timers);
    report += &format!(
        "{} particles, {} steps in {wall:.3} s: {:.3e} particle-updates/s, {:.1} µs per step\n",
        n,
        sim.clock.step,
        n as f64 * sim.clock.step as f64 / wall,
        per_step * 1e6
    );
    report += &format!(
        "memory: {:.0} bytes per particle ({:.0} particle arrays + {:.0} shape buffers + {:.0} grid), {:.1} MiB in all\n",
        mem.total() as f64 / n as f64,
        mem.particles as f64 / n as f64,
        mem.shapes as f64 / n as f64,
        mem.grid as f64 / n as f64,
        mem.total() as f64 / (1024.0 * 1024.0)
    );
    Ok((per_step, report))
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
