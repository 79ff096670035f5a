//! [`RunArchives`]: the archive sink the CLI hands to [`Simulation::run`], writing the global
//! archive and the VTK series and reporting progress after every step.

use std::io;
use std::path::PathBuf;

use fmpm::simulation::ArchivePlan;
use fmpm::{ArchiveSink, Dim, Simulation};

use crate::global::GlobalArchive;
use crate::paths::{io_message, ArchivePaths};
use crate::units::OutputScale;
use crate::vtk::{VtkSeries, VtuEncoding};

/// The state a progress display needs, without the dimension (internal units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress<'a> {
    /// Steps done.
    pub step: u64,
    /// Simulated time at the end of the last step.
    pub time: f64,
    /// The run continues while `time <= max_time`.
    pub max_time: f64,
    /// The time step.
    pub dt: f64,
    /// Material points.
    pub particles: usize,
    /// Particle-updates per second so far (stage timers).
    pub throughput: f64,
    /// Notices the engine raised since the last call (particles pushed back into the grid, ...).
    pub notices: &'a [String],
}

impl<'a> Progress<'a> {
    /// The progress of `sim` now, with all its notices.
    pub fn of<D: Dim>(sim: &'a Simulation<D>) -> Self {
        Progress {
            step: sim.clock.step,
            time: sim.clock.time,
            max_time: sim.clock.max_time,
            dt: sim.clock.dt,
            particles: sim.particles.len(),
            throughput: sim.throughput(),
            notices: &sim.notices,
        }
    }
}

/// A progress callback, called after every step.
pub type ProgressFn = Box<dyn FnMut(&Progress<'_>) + Send>;

/// Writes a run's global archive (when it has columns) and VTK particle series.
pub struct RunArchives {
    global: Option<GlobalArchive>,
    global_path: PathBuf,
    vtk: VtkSeries,
    progress: Option<ProgressFn>,
    notices_seen: usize,
}

impl std::fmt::Debug for RunArchives {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunArchives")
            .field("global", &self.global)
            .field("vtk", &self.vtk)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

impl RunArchives {
    /// Opens the global archive (writing its header) under `paths`; the VTK files are written
    /// as archives come. No global file is made when the plan has no global columns.
    pub fn create(paths: &ArchivePaths, plan: &ArchivePlan) -> io::Result<Self> {
        Self::with_encoding(paths, plan, VtuEncoding::default())
    }

    /// As [`RunArchives::create`], choosing how `.vtu` arrays are stored.
    pub fn with_encoding(
        paths: &ArchivePaths,
        plan: &ArchivePlan,
        encoding: VtuEncoding,
    ) -> io::Result<Self> {
        let scale = OutputScale::new(&plan.units);
        let global_path = paths.global();
        let global = if plan.global.is_empty() {
            None
        } else {
            Some(
                GlobalArchive::create(&global_path, &plan.global, &scale).map_err(|e| {
                    io::Error::new(e.kind(), io_message("creating", &global_path, &e))
                })?,
            )
        };
        Ok(RunArchives {
            global,
            global_path,
            vtk: VtkSeries::new(paths.clone(), scale, encoding),
            progress: None,
            notices_seen: 0,
        })
    }

    /// Calls `f` after every step.
    pub fn with_progress(mut self, f: ProgressFn) -> Self {
        self.progress = Some(f);
        self
    }

    /// Global rows written so far (0 when there is no global archive).
    pub fn global_rows(&self) -> usize {
        self.global.as_ref().map_or(0, |g| g.rows())
    }

    /// The global archive's path, when there is one.
    pub fn global_path(&self) -> Option<&std::path::Path> {
        self.global.as_ref().map(|_| self.global_path.as_path())
    }

    /// Particle archives written so far.
    pub fn particle_archives(&self) -> usize {
        self.vtk.len()
    }

    /// How many of the simulation's notices the progress callback has been given.
    pub fn notices_seen(&self) -> usize {
        self.notices_seen
    }

    /// The VTK collection file.
    pub fn pvd_path(&self) -> PathBuf {
        self.vtk.pvd_path()
    }
}

impl<D: Dim> ArchiveSink<D> for RunArchives {
    fn particle_archive(&mut self, sim: &Simulation<D>) -> Result<(), String> {
        self.vtk.write(sim).map(|_| ())
    }

    fn global_row(&mut self, sim: &Simulation<D>) -> Result<(), String> {
        match &mut self.global {
            Some(g) => g
                .write_sim_row(sim)
                .map_err(|e| io_message("writing", &self.global_path, &e)),
            None => Ok(()),
        }
    }

    fn after_step(&mut self, sim: &Simulation<D>) {
        let all = sim.notices.len();
        if all < self.notices_seen {
            // The caller drained the list.
            self.notices_seen = 0;
        }
        if let Some(f) = &mut self.progress {
            let mut p = Progress::of(sim);
            p.notices = &sim.notices[self.notices_seen..];
            f(&p);
        }
        self.notices_seen = all;
    }
}
