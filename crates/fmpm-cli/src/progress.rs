//! Progress on stderr: an indicatif bar on a terminal, plain lines about every 10% otherwise,
//! nothing under `--quiet`. Engine notices (particles pushed back into the grid, ...) are
//! printed in every mode, the first [`MAX_PRINTED_NOTICES`] of them; the log lists them all.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use fmpm_output::{format_g, OutputScale, Progress, ProgressFn};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Notices printed on stderr before the rest go to the log only.
pub const MAX_PRINTED_NOTICES: usize = 20;

/// Prints engine notices, counting them against [`MAX_PRINTED_NOTICES`].
pub struct NoticePrinter {
    printed: usize,
}

impl NoticePrinter {
    /// A printer that has printed nothing yet.
    pub fn new() -> Self {
        NoticePrinter { printed: 0 }
    }

    /// Prints `notices` through `print`, the first ones only.
    pub fn print(&mut self, notices: &[String], mut print: impl FnMut(String)) {
        for n in notices {
            if self.printed < MAX_PRINTED_NOTICES {
                print(format!("notice: {n}"));
            } else if self.printed == MAX_PRINTED_NOTICES {
                print("notice: further notices go to the run log only".to_string());
            }
            self.printed += 1;
        }
    }
}

/// How progress is shown.
pub enum Reporter {
    /// A live bar (stderr is a terminal).
    Bar(ProgressBar),
    /// Plain lines (stderr is a file or a pipe).
    Lines,
    /// Nothing.
    Silent,
}

impl Reporter {
    /// The reporter for this terminal and these options.
    pub fn new(quiet: bool, expected_steps: u64) -> Self {
        if quiet {
            Reporter::Silent
        } else if std::io::stderr().is_terminal() {
            let bar = ProgressBar::with_draw_target(
                Some(expected_steps),
                ProgressDrawTarget::stderr_with_hz(10),
            );
            // No colours in the template, so NO_COLOR needs no handling.
            bar.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:20}] step {pos}/{len} ETA {eta}  {wide_msg}",
                )
                .expect("the progress template is valid")
                .progress_chars("=> "),
            );
            Reporter::Bar(bar)
        } else {
            Reporter::Lines
        }
    }

    /// The callback for [`fmpm_output::RunArchives::with_progress`].
    pub fn callback(&self, scale: &OutputScale, expected_steps: u64) -> ProgressFn {
        let time_unit = scale.labels.time;
        let time_factor = scale.time;
        let describe = move |p: &Progress| {
            format!(
                "t = {}/{}, {:.2e} particle-updates/s",
                format_g(p.time * time_factor),
                OutputScale::with_unit(format_g(p.max_time * time_factor), time_unit),
                p.throughput
            )
        };
        let mut notices = NoticePrinter::new();
        match self {
            Reporter::Silent => Box::new(move |p: &Progress| {
                notices.print(p.notices, |line| eprintln!("{line}"));
            }),
            Reporter::Bar(bar) => {
                let bar = bar.clone();
                let mut last = Instant::now();
                Box::new(move |p: &Progress| {
                    notices.print(p.notices, |line| bar.println(line));
                    if p.step > bar.length().unwrap_or(0) {
                        bar.set_length(p.step);
                    }
                    bar.set_position(p.step);
                    if p.step == 1 || last.elapsed() >= Duration::from_millis(100) {
                        bar.set_message(describe(p));
                        last = Instant::now();
                    }
                })
            }
            Reporter::Lines => {
                let every = (expected_steps / 10).max(1);
                let start = Instant::now();
                Box::new(move |p: &Progress| {
                    notices.print(p.notices, |line| eprintln!("{line}"));
                    if p.step.is_multiple_of(every) {
                        let pct = 100.0 * p.step as f64 / expected_steps.max(1) as f64;
                        eprintln!(
                            "step {}/{expected_steps} ({pct:.0}%)  {}  elapsed {:.1} s",
                            p.step,
                            describe(p),
                            start.elapsed().as_secs_f64()
                        );
                    }
                })
            }
        }
    }

    /// Removes the bar (the report follows it).
    pub fn finish(&self) {
        if let Reporter::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}
