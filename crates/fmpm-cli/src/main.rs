//! `fmpm`: run or check NairnMPM XML input files with the fmpm engine.
//!
//! `main` prints `Error:` and the cause chain and exits 2 for bad input (a read error or a
//! `ModelError`) and 1 for a failed run (a `RunError`, or outputs that cannot be written).

mod bench;
mod cli;
mod plot;
mod progress;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{anyhow, Context};
use clap::Parser;
use fmpm::{AnySimulation, Dim, Model, Simulation};
use fmpm_output::{
    expected_steps, format_g, report_text, setup_text, stage_table, ArchivePaths, OutputScale,
    RunArchives, RunContext, RunLog, RunOutcome,
};

use crate::cli::{CheckArgs, Cli, Command, RunArgs};
use crate::progress::Reporter;

/// Why the tool stopped, with its exit status.
pub(crate) enum Failure {
    /// The input could not be read or validated (exit 2).
    Input(anyhow::Error),
    /// The run or its outputs failed (exit 1).
    Run(anyhow::Error),
}

impl Failure {
    fn code(&self) -> u8 {
        match self {
            Failure::Input(_) => 2,
            Failure::Run(_) => 1,
        }
    }

    fn error(&self) -> &anyhow::Error {
        match self {
            Failure::Input(e) | Failure::Run(e) => e,
        }
    }
}

fn main() -> ExitCode {
    end_quietly_on_a_closed_pipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run(&args),
        Command::Check(args) => check(&args),
        Command::Bench(args) => bench::bench(&args),
        Command::Plot(args) => plot::plot(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("Error: {:#}", f.error());
            ExitCode::from(f.code())
        }
    }
}

/// Lets a write to a closed pipe (`fmpm bench input.xml | head`) end the process, as it ends
/// other command-line tools, instead of panicking in `println!`: Rust programs start with
/// SIGPIPE ignored, which turns the write into an error that the print macros panic on.
fn end_quietly_on_a_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any other thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Reads the input, prints its warnings and builds the simulation; every error here is bad
/// input.
pub(crate) fn load(input: &Path) -> Result<(Model, AnySimulation), Failure> {
    let shown = input.display().to_string();
    let parsed = fmpm_nairn::read_file(input).map_err(|e| {
        // Name the file unless the reader's message already does.
        let named = e.to_string().contains(&shown);
        let e = anyhow::Error::new(e);
        Failure::Input(if named {
            e
        } else {
            e.context(format!("cannot read {shown}"))
        })
    })?;
    for w in &parsed.warnings {
        eprintln!("warning: {w}");
    }
    let sim = AnySimulation::new(&parsed.model)
        .map_err(|e| Failure::Input(anyhow!(e).context(format!("invalid model in {shown}"))))?;
    Ok((parsed.model, sim))
}

/// The facts `fmpm check` prints and the `fmpm run` banner starts with, as (label, value).
fn summary<D: Dim>(sim: &Simulation<D>) -> Vec<(&'static str, String)> {
    let scale = OutputScale::new(&sim.archive.units);
    let time = |t: f64| OutputScale::with_unit(format_g(t * scale.time), scale.labels.time);
    let materials = sim.materials.len();
    vec![
        ("analysis", sim.method.analysis.describe().to_string()),
        (
            "method",
            format!(
                "{} / {}",
                sim.method.strain_update.describe(),
                fmpm_output::log::shape_name(sim.method.shape)
            ),
        ),
        (
            "particles",
            format!(
                "{} ({materials} material{})",
                sim.particles.len(),
                if materials == 1 { "" } else { "s" }
            ),
        ),
        (
            "nodes",
            format!(
                "{} ({} cells)",
                sim.grid.node_count(),
                sim.grid.cell_count()
            ),
        ),
        ("dt", time(sim.clock.dt)),
        (
            "steps",
            format!(
                "{} expected (MaxTime {})",
                expected_steps(&sim.clock),
                time(sim.clock.max_time)
            ),
        ),
    ]
}

fn print_summary(lines: &[(&str, String)], mut print: impl FnMut(String)) {
    for (label, value) in lines {
        print(format!("  {label:<10} {value}"));
    }
}

/// `fmpm check`: read and validate, print a summary.
fn check(args: &CheckArgs) -> Result<(), Failure> {
    let (_, sim) = load(&args.input)?;
    println!("{}: valid", args.input.display());
    let lines = match &sim {
        AnySimulation::D2(s) => summary(s),
        AnySimulation::D3(s) => summary(s),
    };
    print_summary(&lines, |l| println!("{l}"));
    Ok(())
}

/// `fmpm run`.
/// The thread count when the user gives none: all cores, but no more than one per
/// [`fmpm::scatter::SERIAL_BELOW`] particles, the size below which the engine's scatters stay
/// on one thread because another costs more than it saves (the 1,432-particle TwoDisks runs at
/// 6.1 M/s on one thread and 5.1-5.5 M/s on two; the 141,376-particle version 1.9x faster on
/// two). Results do not depend on it.
fn default_threads(particles: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    cores.min(particles / fmpm::scatter::SERIAL_BELOW).max(1)
}

fn run(args: &RunArgs) -> Result<(), Failure> {
    let (model, sim) = load(&args.input)?;
    let dir = match &args.output {
        Some(d) => d.clone(),
        None => match args.input.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        },
    };
    let threads = args
        .threads
        .map_or_else(|| default_threads(sim.particle_count()), |n| n as usize);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")
        .map_err(Failure::Run)?;
    match sim {
        AnySimulation::D2(mut s) => run_sim(&mut s, &model, args, dir, threads, &pool),
        AnySimulation::D3(mut s) => run_sim(&mut s, &model, args, dir, threads, &pool),
    }
}

fn run_sim<D: Dim>(
    sim: &mut Simulation<D>,
    model: &Model,
    args: &RunArgs,
    dir: PathBuf,
    threads: usize,
    pool: &rayon::ThreadPool,
) -> Result<(), Failure>
where
    RunArchives: fmpm::ArchiveSink<D>,
{
    let paths = ArchivePaths::new(&dir, &sim.archive.root);
    let ctx = RunContext {
        input: args.input.clone(),
        paths: paths.clone(),
        threads,
    };
    let scale = OutputScale::new(&sim.archive.units);
    let time = |t: f64| OutputScale::with_unit(format_g(t * scale.time), scale.labels.time);
    let steps = expected_steps(&sim.clock);
    let output_error =
        |e: std::io::Error| Failure::Run(anyhow!(e).context("cannot write the outputs"));

    let mut log = RunLog::create(paths.log())
        .with_context(|| format!("cannot create the run log {}", paths.log().display()))
        .map_err(Failure::Run)?;
    log.write(&setup_text(model, sim, &ctx))
        .map_err(output_error)?;

    if !args.quiet {
        eprintln!(
            "fmpm {}: {}",
            env!("CARGO_PKG_VERSION"),
            args.input.display()
        );
        let mut lines = summary(sim);
        lines.push(("threads", threads.to_string()));
        lines.push((
            "output",
            format!("{} (log {})", dir.display(), paths.log().display()),
        ));
        print_summary(&lines, |l| eprintln!("{l}"));
    }

    // Setup notices are in the log's setup part; print them and keep the run's apart.
    progress::NoticePrinter::new().print(&sim.notices, |line| eprintln!("{line}"));
    sim.notices.clear();
    let reporter = Reporter::new(args.quiet, steps);
    let mut archives = RunArchives::create(&paths, &sim.archive)
        .map_err(output_error)?
        .with_progress(reporter.callback(&scale, steps));
    let start = Instant::now();
    let result = pool.install(|| sim.run(&mut archives));
    let wall = start.elapsed();
    reporter.finish();
    // Notices of a step that failed never reached the progress callback.
    let unseen = sim
        .notices
        .get(archives.notices_seen()..)
        .unwrap_or_default();
    progress::NoticePrinter::new().print(unseen, |line| eprintln!("{line}"));

    let outcome = match &result {
        Ok(()) => RunOutcome::Finished,
        Err(e) => RunOutcome::Failed(e.to_string()),
    };
    let log_result = log.write(&report_text(sim, wall, &outcome));

    let plural = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    let wrote = format!(
        "{}{} in {}; log {}",
        archives.global_path().map_or(String::new(), |p| format!(
            "{} ({}), ",
            p.display(),
            plural(archives.global_rows(), "row")
        )),
        plural(archives.particle_archives(), "particle archive"),
        archives.pvd_path().display(),
        paths.log().display()
    );
    match result {
        Ok(()) => {
            if !args.quiet {
                eprintln!(
                    "\nfinished: {} steps, t = {}, wall time {:.3} s",
                    sim.clock.step,
                    time(sim.clock.time),
                    wall.as_secs_f64()
                );
                eprint!("{}", stage_table(&sim.timers));
                eprintln!(
                    "throughput: {:.4e} particle-updates/s on {threads} thread{}",
                    sim.throughput(),
                    if threads == 1 { "" } else { "s" }
                );
                eprintln!("wrote {wrote}");
            }
            log_result.map_err(output_error)
        }
        Err(e) => {
            eprintln!("the run stopped; kept {wrote}");
            Err(Failure::Run(anyhow!(e).context(format!(
                "the run of {} failed in step {} (which started at t = {})",
                args.input.display(),
                sim.clock.step,
                time(sim.clock.time)
            ))))
        }
    }
}
