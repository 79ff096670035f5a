//! The command line (clap derive). Every argument has help, wrapped at 80 columns.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// fmpm: a material point method engine that runs NairnMPM XML input files.
#[derive(Debug, Parser)]
#[command(name = "fmpm", version, max_term_width = 80, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a simulation and write its archives.
    ///
    /// Writes, relative to the input file's folder (as NairnMPM does) or to --output DIR, the
    /// global archive <ArchiveRoot>.global, one VTK file <ArchiveRoot><step>.vtu per particle
    /// archive with a <ArchiveRoot>.pvd collection for ParaView, and the run log
    /// <ArchiveRoot>.log.txt. Exit status: 0 when the run finished, 2 for bad input, 1 when the
    /// run failed (the archives written until then stay readable).
    Run(RunArgs),
    /// Read and validate an input file without running it.
    ///
    /// Builds the simulation (grid, particles, time step) and prints a summary. Exit status: 0
    /// when the input is valid, 2 when it is not.
    Check(CheckArgs),
    /// Time an input file's steps without writing archives.
    ///
    /// Runs the input (or its first --steps steps) once per --method and reports
    /// particle-updates per second, the time of each stage of the step, the memory held per
    /// particle and the process's peak memory. With several methods it also reports the cost of
    /// each FMPM/XPIC step relative to FLIP.
    Bench(BenchArgs),
    /// Plot columns of global archives against time, as a PNG image.
    ///
    /// Reads NairnMPM global archives (<ArchiveRoot>.global) and draws each --column of each
    /// file against the first column, time, with legend entries "LABEL: COLUMN". Several
    /// columns give one panel per column, stacked vertically. Exit status: 0 when the image was
    /// written, 2 for a missing or unusable file or a column a file does not have (the message
    /// lists the file's columns), 1 when the image cannot be written.
    Plot(PlotArgs),
}

/// `fmpm plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The global archives to plot (*.global).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// A column to plot, by its #setName name (e.g. "Kinetic Energy"), or columns joined by +
    /// to plot their sum (e.g. "Kinetic Energy+Strain Energy"); repeat for one panel per
    /// column.
    #[arg(short, long, value_name = "NAME", required = true)]
    pub column: Vec<String>,
    /// Legend label of a file, one per file in order [default: the file name without
    /// .global].
    #[arg(short, long, value_name = "NAME")]
    pub label: Vec<String>,
    /// Title above the plot.
    #[arg(short, long)]
    pub title: Option<String>,
    /// Label of the x axis (the archive does not record its time unit; Legacy units write ms).
    #[arg(long, value_name = "TEXT", default_value = "time")]
    pub x_label: String,
    /// Label of a panel's y axis, one per --column in order [default: the column].
    #[arg(long, value_name = "TEXT")]
    pub y_label: Vec<String>,
    /// Logarithmic y axes (values <= 0 are left out).
    #[arg(long)]
    pub log_y: bool,
    /// The PNG file to write.
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
    /// Image width in pixels.
    #[arg(long, value_name = "PX", default_value_t = 1200, value_parser = clap::value_parser!(u32).range(100..=10000))]
    pub width: u32,
    /// Image height in pixels.
    #[arg(long, value_name = "PX", default_value_t = 800, value_parser = clap::value_parser!(u32).range(100..=10000))]
    pub height: u32,
}

/// `fmpm bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// The NairnMPM XML input file.
    pub input: PathBuf,
    /// Steps to time [default: the whole run].
    #[arg(short, long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: Option<u64>,
    /// Number of worker threads [default: all cores, at most one per 16,384 particles]; repeat
    /// to compare thread counts in the same rounds (the speed-up over the first is printed).
    #[arg(short = 'j', long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub threads: Vec<u32>,
    /// Particle-update method on every step, replacing the input's custom tasks: "input" (as
    /// the file says), "flip", "fmpm:K" or "xpic:K"; repeat to compare methods.
    #[arg(short, long, value_name = "METHOD", default_value = "input")]
    pub method: Vec<String>,
    /// Runs per method; the fastest counts (the first run also warms caches up). The methods
    /// run in rounds, one run each per round, so that a drifting machine speed favours none.
    #[arg(short, long, value_name = "N", default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..))]
    pub repeat: u32,
    /// Step every (method, thread count) in turn instead of in separate runs: one simulation
    /// each, all held at once, advanced one step each per round in an order shuffled every
    /// round, so that the runs compared share every phase of a drifting machine. Reports the
    /// median step and, for the costs against FLIP and the speed-ups, the median and quartiles
    /// of the ratios of steps taken in the same round (the first step of each left out).
    /// Replaces --repeat.
    #[arg(short, long, conflicts_with = "repeat")]
    pub interleave: bool,
}

/// `fmpm run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The NairnMPM XML input file.
    pub input: PathBuf,
    /// Write outputs under DIR instead of the input file's folder (the global archive becomes
    /// DIR/<ArchiveRoot>.global).
    #[arg(short, long, value_name = "DIR")]
    pub output: Option<PathBuf>,
    /// Number of worker threads [default: all cores, at most one per 16,384 particles].
    #[arg(short = 'j', long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..))]
    pub threads: Option<u32>,
    /// Print no banner, progress or report (warnings and errors still go to stderr).
    #[arg(short, long)]
    pub quiet: bool,
}

/// `fmpm check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The NairnMPM XML input file.
    pub input: PathBuf,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn the_command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn every_argument_has_help() {
        fn check(cmd: &clap::Command, path: &str) {
            for arg in cmd.get_arguments() {
                assert!(
                    arg.get_help().is_some(),
                    "{path} {} has no help",
                    arg.get_id()
                );
            }
            for sub in cmd.get_subcommands() {
                assert!(
                    sub.get_about().is_some(),
                    "{path} {} has no help",
                    sub.get_name()
                );
                check(sub, &format!("{path} {}", sub.get_name()));
            }
        }
        check(&Cli::command(), "fmpm");
    }
}
