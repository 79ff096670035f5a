//! The run log, `<root without '.'>.log.txt` (e.g. `out/run.log.txt`): plain text that restates
//! the model as the engine understood it, then how the run went.
//!
//! The setup part ([`setup_text`]) is written before the first step: description, analysis and
//! units, method (shape functions, strain update, DefGradTerms, damping), the padded grid (limits,
//! cell size, cell and node counts, symmetry planes), materials with their properties (internal
//! units) and particle counts, BCs and loads, the time step (dt, CFL factor, MaxTime, expected
//! steps) and the archive schedule with the archived units. The report part ([`report_text`])
//! is appended when the run ends: how it ended (finished, or the error), steps, simulated time,
//! total wall time, the stage-timer table and the throughput.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use fmpm::model::{CustomTask, MaterialSpec, Model, ShapeFunction, UJOption, XpicSchedule};
use fmpm::simulation::{Clock, StageTimers};
use fmpm::{Dim, Simulation};

use crate::cfmt::{format_e_prec, format_g};
use crate::paths::{create_parent, ArchivePaths};
use crate::units::OutputScale;

/// Facts about the run the simulation does not know.
#[derive(Debug, Clone)]
pub struct RunContext {
    /// The input file.
    pub input: PathBuf,
    /// Output paths.
    pub paths: ArchivePaths,
    /// Worker threads.
    pub threads: usize,
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunOutcome {
    /// It reached MaxTime.
    Finished,
    /// It stopped with this error.
    Failed(String),
}

/// The open log file.
#[derive(Debug)]
pub struct RunLog {
    out: BufWriter<File>,
    path: PathBuf,
}

impl RunLog {
    /// Creates (or truncates) the log, with its parent folders.
    pub fn create(path: impl AsRef<Path>) -> io::Result<Self> {
        let path = path.as_ref().to_path_buf();
        create_parent(&path)?;
        Ok(RunLog {
            out: BufWriter::new(File::create(&path)?),
            path,
        })
    }

    /// The log's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends text and flushes it.
    pub fn write(&mut self, text: &str) -> io::Result<()> {
        self.out.write_all(text.as_bytes())?;
        self.out.flush()
    }
}

/// The NairnMPM name of a shape-function family.
pub fn shape_name(s: ShapeFunction) -> &'static str {
    match s {
        ShapeFunction::Classic => "Classic (Dirac)",
        ShapeFunction::UGimp => "uGIMP",
        ShapeFunction::B2Spline => "B2SPLINE",
        ShapeFunction::B2Gimp => "B2GIMP",
        ShapeFunction::LCpdi => "lCPDI",
        ShapeFunction::QCpdi => "qCPDI",
        ShapeFunction::B2Cpdi => "B2CPDI",
    }
}

/// The number of steps [`Simulation::run`] will take from `clock`: it steps while
/// `time <= max_time`, accumulating `time += dt` (counted exactly up to 10⁸ steps, estimated
/// beyond).
pub fn expected_steps(clock: &Clock) -> u64 {
    if clock.dt.is_nan() || clock.dt <= 0.0 || !clock.max_time.is_finite() {
        return 0;
    }
    let estimate = ((clock.max_time - clock.time) / clock.dt).max(0.0).floor() + 1.0;
    if estimate > 1e8 {
        return estimate as u64;
    }
    let (mut t, mut steps) = (clock.time, clock.step);
    while t <= clock.max_time {
        t += clock.dt;
        steps += 1;
    }
    steps - clock.step
}

fn axis_name(a: usize) -> char {
    ['x', 'y', 'z'][a]
}

/// The setup part of the log.
pub fn setup_text<D: Dim>(model: &Model, sim: &Simulation<D>, ctx: &RunContext) -> String {
    let scale = OutputScale::new(&sim.archive.units);
    let l = &scale.labels;
    let u = |v: f64, unit: &str| OutputScale::with_unit(format_g(v), unit);
    let mut s = String::new();
    let w = &mut s;
    // Writing to a String cannot fail, so the results of writeln! are ignored below.
    let _ = writeln!(w, "fmpm {} run log", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(w, "Input:          {}", ctx.input.display());
    let _ = writeln!(w, "Output folder:  {}", ctx.paths.dir().display());
    let _ = writeln!(w, "Threads:        {}", ctx.threads);
    let _ = writeln!(w, "\n***** 1. DESCRIPTION\n");
    let _ = writeln!(w, "{}", sim.description.trim());

    let m = &sim.method;
    let _ = writeln!(w, "\n***** 2. ANALYSIS AND METHOD\n");
    let _ = writeln!(w, "Analysis:         {}", m.analysis.describe());
    let _ = writeln!(w, "Units:            {}", l.system);
    match m.cpdi_rcrit {
        Some(rho) if m.shape.is_cpdi() => {
            let _ = writeln!(
                w,
                "Shape functions:  {} / rcrit = {}",
                shape_name(m.shape),
                format_g(rho)
            );
        }
        _ => {
            let _ = writeln!(w, "Shape functions:  {}", shape_name(m.shape));
        }
    }
    let _ = writeln!(w, "Strain update:    {}", m.strain_update.describe());
    let _ = writeln!(w, "DefGradTerms:     {}", m.def_grad_terms);
    let _ = writeln!(
        w,
        "Particle update:  {} (first step)",
        sim.update.describe()
    );
    if model.custom_tasks.is_empty() {
        let _ = writeln!(w, "Custom tasks:     none");
    }
    for task in &model.custom_tasks {
        match task {
            CustomTask::PeriodicXpic(x) => {
                let when = match x.schedule {
                    XpicSchedule::Steps(n) => format!("every {n} steps"),
                    XpicSchedule::Time(t) => format!("every {}", u(t * scale.time, l.time)),
                    XpicSchedule::Cfl(c) => format!("every {} x the CFL-1 time step", format_g(c)),
                };
                let _ = writeln!(
                    w,
                    "Custom task:      PeriodicXPIC, {} {when}",
                    x.update.describe()
                );
            }
            CustomTask::AdjustTimeStep(a) => {
                let when = match a.interval {
                    Some(t) => format!("every {}", u(t * scale.time, l.time)),
                    None => "with each particle archive".to_string(),
                };
                let mut extras = Vec::new();
                if let Some(q) = a.max_increase {
                    extras.push(format!("increases at most {}%", format_g(100.0 * q)));
                }
                if let Some(cv) = a.velocity_cfl {
                    extras.push(format!("velocity CFL {}", format_g(cv)));
                }
                if let Some(r) = a.report_ratio {
                    extras.push(format!("reports {}X changes", format_g(r)));
                }
                let extras = if extras.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", extras.join(", "))
                };
                let _ = writeln!(w, "Custom task:      AdjustTimeStep, {when}{extras}");
            }
        }
    }
    let _ = writeln!(
        w,
        "Damping:          grid {}, particle {}",
        u(
            sim.damping.spec.grid,
            if l.internal_time.is_empty() {
                ""
            } else {
                "1/s"
            }
        ),
        u(
            sim.damping.spec.particle,
            if l.internal_time.is_empty() {
                ""
            } else {
                "1/s"
            }
        )
    );
    let g = sim.gravity.as_ref();
    let _ = writeln!(
        w,
        "Gravity:          ({})",
        g.iter()
            .map(|x| format_g(*x))
            .collect::<Vec<_>>()
            .join(", ")
    );

    let grid = &sim.grid;
    let _ = writeln!(w, "\n***** 3. GRID\n");
    if grid.is_tartan() {
        let _ = writeln!(
            w,
            "Structured orthogonal grid with variable element sizes ({} areas of interest)",
            model.grid.areas.len()
        );
    }
    for a in 0..D::N {
        let (limits, sizes) = if grid.is_tartan() {
            let largest = grid.axis_nodes[a]
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(0.0, f64::max);
            (
                "object",
                format!(
                    "cell sizes {} to {}",
                    u(grid.h[a], l.length),
                    u(largest, l.length)
                ),
            )
        } else {
            ("as given", format!("cell size {}", u(grid.h[a], l.length)))
        };
        let _ = writeln!(
            w,
            "{}: padded {} to {}, {limits} {} to {}, {sizes}, {} cells",
            axis_name(a),
            u(grid.min[a], l.length),
            u(grid.max[a], l.length),
            u(grid.user_min[a], l.length),
            u(grid.user_max[a], l.length),
            grid.cells[a]
        );
    }
    let _ = writeln!(
        w,
        "Nodes: {}       Cells: {}",
        grid.node_count(),
        grid.cell_count()
    );
    if D::N == 2 {
        let _ = writeln!(w, "Thickness: {}", u(model.grid.thickness, l.length));
    }
    let mut planes = Vec::new();
    // Axisymmetric grids that reach the axis get the implied r = 0 plane instead of a symmin.
    let axis_plane = sim.method.analysis.is_axisymmetric() && sim.grid.min[0] <= 0.0;
    for (a, axis) in model.grid.axes.iter().enumerate().take(D::N) {
        if a == 0 && axis_plane {
            planes.push("r = 0 (the axis, implied)".to_string());
        } else if let Some(c) = axis.symmetry_min {
            planes.push(format!("{} = {} (symmin)", axis_name(a), u(c, l.length)));
        }
        if let Some(c) = axis.symmetry_max {
            planes.push(format!("{} = {} (symmax)", axis_name(a), u(c, l.length)));
        }
    }
    let _ = writeln!(
        w,
        "Symmetry planes: {}{}",
        planes.len(),
        if planes.is_empty() {
            String::new()
        } else {
            format!(": {}", planes.join(", "))
        }
    );

    let mut counts = vec![0usize; sim.materials.len()];
    for &mat in &sim.particles.material {
        counts[mat as usize] += 1;
    }
    let _ = writeln!(w, "\n***** 4. MATERIALS (internal units)\n");
    for (k, spec) in model.materials.iter().enumerate() {
        let _ = writeln!(w, "Material {}: {}", k + 1, spec.name());
        let stress = l.internal_stress;
        match spec {
            MaterialSpec::LinearElastic(e) => {
                let shear = e.e / (2.0 * (1.0 + e.nu));
                let bulk = e.e / (3.0 * (1.0 - 2.0 * e.nu));
                let _ = writeln!(w, "    Type 1, isotropic linear elastic");
                let _ = writeln!(
                    w,
                    "    E = {}, nu = {}, G = {}, K = {}, CTE = {} 1/K",
                    u(e.e, stress),
                    format_g(e.nu),
                    u(shear, stress),
                    u(bulk, stress),
                    format_g(e.alpha)
                );
            }
            MaterialSpec::MooneyRivlin(mr) => {
                let uj = match mr.uj_option {
                    UJOption::Default => "0 (default)",
                    UJOption::Quadratic => "1 (quadratic)",
                    UJOption::LogSquared => "2 (ln J squared)",
                };
                let _ = writeln!(w, "    Type 8, Mooney-Rivlin");
                let _ = writeln!(
                    w,
                    "    G1 = {}, G2 = {}, K = {}, UJOption {uj}, CTE = {} 1/K",
                    u(mr.g1, stress),
                    u(mr.g2, stress),
                    u(mr.k, stress),
                    format_g(mr.alpha)
                );
            }
        }
        let _ = writeln!(
            w,
            "    rho = {}, wave speed = {}, particles: {}",
            u(spec.density(), l.internal_density),
            u(
                sim.materials.get(k).map_or(f64::NAN, |m| m.wave_speed()),
                if l.internal_time.is_empty() {
                    ""
                } else {
                    "mm/s"
                }
            ),
            counts.get(k).copied().unwrap_or(0)
        );
    }

    let _ = writeln!(w, "\n***** 5. MATERIAL POINTS\n");
    let _ = writeln!(w, "Particles:        {}", sim.particles.len());
    for (k, c) in counts.iter().enumerate() {
        let _ = writeln!(w, "    material {}: {c}", k + 1);
    }
    let _ = writeln!(w, "Points per cell:  {}", model.points_per_cell);
    let _ = writeln!(
        w,
        "Leave limit:      more than {} particles leaving the grid stops the run",
        sim.leave_limit
    );

    let _ = writeln!(w, "\n***** 6. BOUNDARY CONDITIONS AND LOADS\n");
    let _ = writeln!(
        w,
        "Velocity BCs:     {} given, {} node conditions",
        model.velocity_bcs.len(),
        sim.bcs.list.len()
    );
    let _ = writeln!(
        w,
        "Symmetry planes:  {} ({} node conditions)",
        planes.len(),
        sim.bcs.symmetry_nodes.len()
    );
    let _ = writeln!(w, "Particle loads:   {}", model.particle_loads.len());
    write_notices(w, "Notices at setup", &sim.notices);

    let c = &sim.clock;
    let t = |v: f64| {
        let internal = OutputScale::with_unit(format_e_prec(v, 8), l.internal_time);
        if scale.time != 1.0 {
            format!("{internal} ({})", u(v * scale.time, l.time))
        } else {
            internal
        }
    };
    let _ = writeln!(w, "\n***** 7. TIME STEP\n");
    let _ = writeln!(w, "dt:               {}", t(c.dt));
    let _ = writeln!(
        w,
        "CFL factor:       {} (TimeStep {})",
        format_g(model.timing.cfl_factor),
        model.timing.time_step.map_or("not given".to_string(), t)
    );
    let _ = writeln!(
        w,
        "TransTimeFactor:  {} (no effect without transport)",
        format_g(model.timing.transport_factor)
    );
    match &sim.time_control.restart {
        Some(r) => {
            let _ = writeln!(
                w,
                "Restart steps:    when a node travels more than {} x the smallest cell ({}) in a step; rescale dt by {}{} (USL only)",
                format_g(r.cfl),
                u(r.max_travel, l.length),
                format_g(r.factor),
                if r.verbose { ", verbose" } else { "" }
            );
        }
        None => {
            let _ = writeln!(w, "Restart steps:    off");
        }
    }
    let _ = writeln!(w, "MaxTime:          {}", t(c.max_time));
    let _ = writeln!(
        w,
        "Expected steps:   {}{}",
        expected_steps(c),
        if sim.time_control.restart.is_some()
            || sim
                .tasks
                .iter()
                .any(|t| matches!(t, fmpm::tasks::Task::AdjustTimeStep(_)))
        {
            " (at this dt; restarts and AdjustTimeStep change it)"
        } else {
            ""
        }
    );

    let a = &sim.archive;
    let every = |v: Option<f64>, none: &str| match v {
        Some(0.0) => "every step".to_string(),
        Some(v) => format!("every {}", u(v * scale.time, l.time)),
        None => none.to_string(),
    };
    let _ = writeln!(w, "\n***** 8. ARCHIVES\n");
    if a.global.is_empty() {
        let _ = writeln!(w, "Global archive:   none (no <GlobalArchive> quantities)");
    } else {
        let _ = writeln!(
            w,
            "Global archive:   {}, {}; time in {}",
            ctx.paths.global().display(),
            every(a.global_interval, "with each particle archive"),
            if l.time.is_empty() {
                "time units"
            } else {
                l.time
            }
        );
        for q in &a.global {
            let unit = scale.global_unit(q.spec.quantity);
            let _ = writeln!(
                w,
                "    \"{}\"{}",
                q.column_name(),
                if unit.is_empty() {
                    String::new()
                } else {
                    format!(" [{unit}]")
                }
            );
        }
    }
    let _ = writeln!(
        w,
        "Particle archives: {}, {}; collection {}",
        ctx.paths.vtu_pattern().display(),
        every(a.particle_interval, "first and last steps only"),
        ctx.paths.pvd().display()
    );
    let _ = writeln!(
        w,
        "    arrays: Points [{len}], velocity [{vel}], displacement [{len}], stress (Cauchy, 9 components) [{st}], strain (Biot, 9 components, fraction), material (1-based), mass [{mass}], strain_energy [{en}]",
        len = l.length,
        vel = l.velocity,
        st = l.stress,
        mass = l.mass,
        en = l.energy
    );
    s
}

/// The stage-timer table: stage, seconds, share of the total.
pub fn stage_table(timers: &StageTimers) -> String {
    let total = timers.total().as_secs_f64();
    let width = timers
        .stages
        .iter()
        .map(|(n, _)| n.len())
        .max()
        .unwrap_or(0)
        .max(5);
    let mut s = String::new();
    let _ = writeln!(s, "{:<width$}  {:>10}  {:>6}", "stage", "seconds", "%");
    for (name, d) in &timers.stages {
        let secs = d.as_secs_f64();
        let pct = if total > 0.0 {
            100.0 * secs / total
        } else {
            0.0
        };
        let _ = writeln!(s, "{name:<width$}  {secs:>10.4}  {pct:>6.1}");
    }
    let _ = writeln!(s, "{:<width$}  {total:>10.4}  {:>6.1}", "total", 100.0);
    s
}

/// The report part of the log, appended when the run ends.
pub fn report_text<D: Dim>(sim: &Simulation<D>, wall: Duration, outcome: &RunOutcome) -> String {
    let scale = OutputScale::new(&sim.archive.units);
    let mut s = String::new();
    let _ = writeln!(s, "\n***** 9. RUN\n");
    let time = OutputScale::with_unit(format_g(sim.clock.time * scale.time), scale.labels.time);
    match outcome {
        RunOutcome::Finished => {
            let _ = writeln!(s, "Ended:            finished");
            let _ = writeln!(s, "Steps:            {}", sim.clock.step);
            let _ = writeln!(s, "Simulated time:   {time}");
        }
        RunOutcome::Failed(e) => {
            let _ = writeln!(s, "Ended:            ERROR: {e}");
            let _ = writeln!(
                s,
                "Stopped in step:  {} (which started at t = {time})",
                sim.clock.step
            );
        }
    }
    let tc = &sim.time_control;
    if tc.restart.is_some() {
        let _ = writeln!(
            s,
            "Restarted steps:  {} ({} restarts in all)",
            tc.restarted_steps, tc.restarts
        );
    }
    if let Some((lo, hi)) = tc.dt_range.filter(|(lo, hi)| lo != hi) {
        let dt = |v: f64| OutputScale::with_unit(format_g(v * scale.time), scale.labels.time);
        let _ = writeln!(
            s,
            "Time step range:  {} to {} (max/min {})",
            dt(lo),
            dt(hi),
            format_g(hi / lo)
        );
    }
    let _ = writeln!(s, "Wall time:        {:.3} s", wall.as_secs_f64());
    let _ = writeln!(
        s,
        "Throughput:       {:.4e} particle-updates/s (stage timers)",
        sim.throughput()
    );
    write_notices(&mut s, "Notices during the run", &sim.notices);
    let _ = writeln!(s, "\n{}", stage_table(&sim.timers));
    s
}

/// The most notices a log lists; the rest are counted.
pub const MAX_LOGGED_NOTICES: usize = 1000;

fn write_notices(w: &mut String, title: &str, notices: &[String]) {
    if notices.is_empty() {
        return;
    }
    let _ = writeln!(w, "{title}: {}", notices.len());
    for n in notices.iter().take(MAX_LOGGED_NOTICES) {
        let _ = writeln!(w, "    {n}");
    }
    if notices.len() > MAX_LOGGED_NOTICES {
        let _ = writeln!(w, "    ... and {} more", notices.len() - MAX_LOGGED_NOTICES);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expected_steps_counts_the_first_step_past_max_time() {
        // TwoDisks: dt = 0.031818046 ms, MaxTime 20 ms → 629 steps (reference CASE.md).
        let clock = Clock {
            time: 0.0,
            step: 0,
            dt: 3.1818046e-5,
            max_time: 0.02,
        };
        assert_eq!(expected_steps(&clock), 629);
        let zero = Clock {
            max_time: 0.0,
            ..clock
        };
        assert_eq!(expected_steps(&zero), 1);
    }

    #[test]
    fn stage_table_gives_shares_of_the_total() {
        let mut t = StageTimers::default();
        t.add("Initialize", Duration::from_millis(250));
        t.add("Update Particles", Duration::from_millis(750));
        let table = stage_table(&t);
        assert!(table.contains("Initialize"), "{table}");
        assert!(table.contains("  25.0"), "{table}");
        assert!(table.contains("  75.0"), "{table}");
        assert!(table.lines().last().unwrap().starts_with("total"));
    }
}
