//! Turning a [`Model`] into a runnable [`Simulation`], and the run loop with its archive schedule.

use std::time::Duration;

use crate::bcs::{GridBcs, ParticleLoads, SymmetryPlane};
use crate::damping::DampingState;
use crate::dim::{Dim, D2, D3};
use crate::error::{ModelError, RunError};
use crate::generation::generate_particles;
use crate::grid::{ActiveRuns, NodalFields, RegularGrid};
use crate::materials::Material;
use crate::model::{
    Analysis, GlobalQuantity, GlobalQuantitySpec, LeaveLimit, Model, OutputUnits, QuantityFilter,
    ShapeFunction, StrainUpdate,
};
use crate::model::{CustomTask, ParticleUpdate};
use crate::particles::ParticleSet;
use crate::scatter::ScatterPlan;
use crate::shape::{ShapeBuffers, ShapeOptions};
use crate::tasks::{AdjustTimeStepTask, PeriodicXpicTask, Task};
use crate::timing::{TimeStepControl, TimeUnit};
use crate::update::{consistent_mass_pays, ConsistentMass};

/// The method options the time step reads, resolved from the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Method {
    /// Analysis type.
    pub analysis: Analysis,
    /// Shape-function family.
    pub shape: ShapeFunction,
    /// Strain-update method.
    pub strain_update: StrainUpdate,
    /// Terms in the incremental deformation gradient.
    pub def_grad_terms: usize,
    /// Particles carry velocity gradients and extrapolate affine momenta.
    pub track_velocity_gradient: bool,
    /// CPDI truncation radius ρ in cell units (`<CPDIrcrit>`); `None` is off. Only CPDI
    /// families use it.
    pub cpdi_rcrit: Option<f64>,
}

impl Method {
    /// What the shape functions need.
    pub fn shape_options(&self) -> ShapeOptions {
        ShapeOptions {
            family: self.shape,
            cpdi_rcrit: self.cpdi_rcrit,
        }
    }
}

/// Time and step count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    /// Time at the start of the next step (an accumulated sum, as NairnMPM keeps it).
    pub time: f64,
    /// Steps done.
    pub step: u64,
    /// The time step.
    pub dt: f64,
    /// The run continues while `time <= max_time`.
    pub max_time: f64,
}

/// When the next archives are due (the run loop's schedule, `nairnmpm-behaviour.md` §5.2, §7.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArchiveSchedule {
    /// The next particle-archive time (∞ without `ArchiveTime`); AdjustTimeStep without
    /// `adjustTime` adjusts in the step that reaches it.
    pub next_particle: f64,
    /// The next global-archive time (with `GlobalArchiveTime`).
    pub next_global: f64,
}

/// What is archived and how (output layers read this).
#[derive(Debug, Clone, PartialEq)]
pub struct ArchivePlan {
    /// Global archive columns, in order, with particle filters resolved.
    pub global: Vec<ResolvedQuantity>,
    /// `GlobalArchiveTime`; `None` writes global rows with the particle archives.
    pub global_interval: Option<f64>,
    /// `ArchiveTime`; `None` archives only the first and last steps.
    pub particle_interval: Option<f64>,
    /// `ArchiveRoot`.
    pub root: String,
    /// Output unit scaling.
    pub units: OutputUnits,
}

/// A global column with its filter resolved to particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedQuantity {
    /// As the model asked for it.
    pub spec: GlobalQuantitySpec,
    /// For `pt=` filters: the 0-based particle chosen at setup.
    pub particle: Option<usize>,
}

impl ResolvedQuantity {
    /// The column name, with NairnMPM's filter suffix (` mat N`, ` pt N`).
    pub fn column_name(&self) -> String {
        let base = self.spec.quantity.name();
        match (self.spec.filter, self.particle) {
            (_, Some(p)) => format!("{base} pt {}", p + 1),
            (QuantityFilter::Material(m), _) => format!("{base} mat {}", m + 1),
            (QuantityFilter::BcId(id), _) => format!("{base} mat {id}"),
            _ => base,
        }
    }
}

/// Accumulated wall time per stage of the step.
#[derive(Debug, Clone, Default)]
pub struct StageTimers {
    /// (stage name, time), in step order.
    pub stages: Vec<(&'static str, Duration)>,
}

impl StageTimers {
    /// Adds `d` to the named stage.
    pub fn add(&mut self, name: &'static str, d: Duration) {
        match self.stages.iter_mut().find(|(n, _)| *n == name) {
            Some((_, t)) => *t += d,
            None => self.stages.push((name, d)),
        }
    }

    /// Total over all stages.
    pub fn total(&self) -> Duration {
        self.stages.iter().map(|(_, d)| *d).sum()
    }
}

/// Scratch nodal and particle vectors, reused every step.
#[derive(Debug, Clone)]
pub struct NodalScratch<D: Dim> {
    /// Grid velocity used by the current pass (after the particle update of an FMPM(k>1) step it
    /// holds v⁺(k), which USAVG−/USL− reuse).
    pub velocity: Vec<D::Vector>,
    /// Grid acceleration f/m.
    pub acceleration: Vec<D::Vector>,
    /// FMPM/XPIC increment Δv(ℓ) (empty when no order above 1 is scheduled).
    pub increment: Vec<D::Vector>,
    /// FMPM/XPIC correction Σ_p M_p S_pi Σ_j S_pj Δv_j.
    pub correction: Vec<D::Vector>,
    /// In 3D on separable windows, the loop's increment and correction as four lanes per node
    /// (the fourth zero), one 256-bit value each (the loop's `FourLaneLoop`).
    pub four_lane: [Vec<[f64; 4]>; 2],
    /// The step's consistent mass matrix for the FMPM/XPIC loop, kept on separable windows
    /// when a scheduled order pays for it (`crate::update::consistent_mass`), assembled on
    /// the steps where it does.
    pub consistent_mass: Option<ConsistentMass<D>>,
}

impl<D: Dim> NodalScratch<D> {
    /// Zeroes the fields on the nodes of `runs` (the last step's active nodes), so that they
    /// are zero on every inactive node of the new step, like the nodal fields
    /// ([`ActiveRuns`]). The correction is zero there already: every FMPM order leaves it so.
    pub fn clear_on(&mut self, runs: &ActiveRuns) {
        let zero = D::Vector::default();
        runs.update2(&mut self.velocity, &mut self.acceleration, |_, v, a| {
            (*v, *a) = (zero, zero)
        });
        if !self.increment.is_empty() {
            runs.fill(&mut self.increment, zero);
        }
        if let Some(matrix) = &mut self.consistent_mass {
            matrix.invalidate();
        }
    }
}

/// A ready-to-run simulation.
#[derive(Debug, Clone)]
pub struct Simulation<D: Dim> {
    /// Material points.
    pub particles: ParticleSet<D>,
    /// Grid geometry.
    pub grid: RegularGrid<D>,
    /// Nodal fields.
    pub nodes: NodalFields<D>,
    /// Scratch nodal velocity and acceleration.
    pub scratch: NodalScratch<D>,
    /// Shape-function buffers.
    pub shapes: ShapeBuffers<D>,
    /// Particle order for the deterministic parallel scatters, rebuilt every step.
    pub scatter: ScatterPlan,
    /// Materials.
    pub materials: Vec<Material>,
    /// Method options.
    pub method: Method,
    /// Damping coefficients and feedback state.
    pub damping: DampingState,
    /// The particle-update method of the current step (PeriodicXPIC switches it).
    pub update: ParticleUpdate,
    /// Custom tasks, in input order.
    pub tasks: Vec<Task>,
    /// Velocity BCs.
    pub bcs: GridBcs,
    /// Particle loads.
    pub loads: ParticleLoads,
    /// Gravity.
    pub gravity: D::Vector,
    /// Time and steps.
    pub clock: Clock,
    /// Restarting steps, and the record of restarts and time steps for the run report.
    pub time_control: TimeStepControl,
    /// When the next archives are due.
    pub schedule: ArchiveSchedule,
    /// Stage timers.
    pub timers: StageTimers,
    /// Particles that have left the grid so far.
    pub left_grid: usize,
    /// More than this many leaving stops the run.
    pub leave_limit: usize,
    /// Messages for the user raised during the run (particles pushed back, ...); the caller
    /// drains them.
    pub notices: Vec<String>,
    /// Archive plan.
    pub archive: ArchivePlan,
    /// Material names, in order.
    pub material_names: Vec<String>,
    /// The model's description.
    pub description: String,
}

/// Heap bytes held by a simulation, by part.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryUse {
    /// Particle arrays (and per-particle scratch).
    pub particles: usize,
    /// Shape-function buffers.
    pub shapes: usize,
    /// Nodal fields and nodal scratch.
    pub grid: usize,
}

impl MemoryUse {
    /// Total bytes.
    pub fn total(&self) -> usize {
        self.particles + self.shapes + self.grid
    }
}

/// A simulation of either dimension.
#[derive(Debug, Clone)]
pub enum AnySimulation {
    /// Plane strain or plane stress.
    D2(Simulation<D2>),
    /// 3D.
    D3(Simulation<D3>),
}

impl AnySimulation {
    /// Builds the simulation the model's analysis needs.
    pub fn new(model: &Model) -> Result<Self, ModelError> {
        if model.analysis.is_3d() {
            Ok(AnySimulation::D3(Simulation::new(model)?))
        } else {
            Ok(AnySimulation::D2(Simulation::new(model)?))
        }
    }

    /// Number of particles.
    pub fn particle_count(&self) -> usize {
        match self {
            AnySimulation::D2(s) => s.particles.len(),
            AnySimulation::D3(s) => s.particles.len(),
        }
    }
}

/// Receives archives while a simulation runs (the engine writes no files itself).
pub trait ArchiveSink<D: Dim> {
    /// A particle archive is due.
    fn particle_archive(&mut self, sim: &Simulation<D>) -> Result<(), String>;
    /// A global-archive row is due.
    fn global_row(&mut self, sim: &Simulation<D>) -> Result<(), String>;
    /// Called after every step (progress reporting).
    fn after_step(&mut self, _sim: &Simulation<D>) {}
}

/// A sink that keeps nothing (tests, benchmarks).
#[derive(Debug, Default, Clone, Copy)]
pub struct NoArchives;

impl<D: Dim> ArchiveSink<D> for NoArchives {
    fn particle_archive(&mut self, _: &Simulation<D>) -> Result<(), String> {
        Ok(())
    }
    fn global_row(&mut self, _: &Simulation<D>) -> Result<(), String> {
        Ok(())
    }
}

impl<D: Dim> Simulation<D> {
    /// Validates the model and builds particles, grid, BCs and buffers.
    pub fn new(model: &Model) -> Result<Self, ModelError> {
        let dims = if model.analysis.is_3d() { 3 } else { 2 };
        if dims != D::N {
            return Err(ModelError::invalid(
                "Analysis",
                format!("{:?} needs a {dims}D simulation", model.analysis),
            ));
        }
        let method = resolve_method(model)?;
        let mut grid = RegularGrid::<D>::new(&model.grid)?;
        if let Some(t) = &mut grid.tartan {
            if model.analysis.is_axisymmetric() {
                return Err(ModelError::Unsupported(
                    "tartan grids (<AreaOfInterest>) in axisymmetric analyses: NairnMPM allows only lCPDI there, and fmpm has no axisymmetric CPDI yet; use a regular grid".into(),
                ));
            }
            tartan_shape_allowed(method.shape)?;
            t.z_gradient_uses_y_size = model.method.tartan_z_gradient_uses_y_size;
        }
        if method.shape.is_b2()
            && (1..D::N).any(|a| (grid.h[a] - grid.h[0]).abs() > 1e-9 * grid.h[0])
        {
            return Err(ModelError::invalid(
                "GIMP type",
                format!("{:?} needs equal cell sizes on every axis", method.shape),
            ));
        }
        if model.materials.is_empty() {
            return Err(ModelError::invalid("Materials", "no <Material> is defined"));
        }
        let materials = model
            .materials
            .iter()
            .map(|m| Material::new(m, model.analysis))
            .collect::<Result<Vec<_>, _>>()?;
        for &(mat, alpha) in &model.method.damping.material_particle {
            if mat >= model.materials.len() || !alpha.is_finite() {
                return Err(ModelError::invalid(
                    "Material PDamping",
                    format!("material {} with α_p = {alpha}: expected an existing material and a finite value", mat + 1),
                ));
            }
        }
        // With velocity-gradient tracking each particle starts with the gradient of its body's
        // initial velocity field.
        let particles = generate_particles(model, &grid)?;
        if particles.is_empty() {
            return Err(ModelError::invalid(
                "MaterialPoints",
                "no material points were created",
            ));
        }
        // Tartan GIMP needs each particle to fit its cell and neighbours (CPDI does not).
        if let Some(p) = (0..particles.len())
            .filter(|_| grid.is_tartan() && method.shape == ShapeFunction::UGimp)
            .find(|&p| {
                let idx = grid.cell_indices(particles.cell[p] as usize);
                !grid.particle_fits(&idx, &particles.half_size[p])
            })
        {
            return Err(ModelError::invalid(
                "MaterialPoints",
                format!(
                    "particle {} at {:?} is too large for tartan GIMP shape functions: a \
                     particle may be no wider than its cell or either neighbour (use more \
                     points per cell or a smaller ratio)",
                    p + 1,
                    particles.position[p]
                ),
            ));
        }
        let symmetry = symmetry_planes(model, &grid)?;
        let bcs = GridBcs::new(&grid, &model.velocity_bcs, &symmetry)?;
        let loads = ParticleLoads::new(&particles, &model.particle_loads)?;
        let (dt, cfl_one_step) = time_step(model, &grid, &particles, &materials)?;
        let time_control = TimeStepControl::new(
            &model.timing,
            method.strain_update,
            grid.min_cell_size(),
            &model.output_units,
        )?;
        let mut tasks = Vec::new();
        let mut max_order = 0;
        for task in &model.custom_tasks {
            match task {
                CustomTask::AdjustTimeStep(spec) => {
                    if tasks.iter().any(|t| matches!(t, Task::AdjustTimeStep(_))) {
                        return Err(ModelError::invalid(
                            "AdjustTimeStep",
                            "Only one AdjustTimeStepTask allowed in a simulation (as in NairnMPM)",
                        ));
                    }
                    validate_adjust_time_step(spec)?;
                    tasks.push(Task::AdjustTimeStep(AdjustTimeStepTask::new(
                        *spec,
                        model.timing.cfl_factor,
                        grid.min_cell_size(),
                        TimeUnit::new(&model.output_units),
                    )));
                }
                CustomTask::PeriodicXpic(spec) => {
                    let order = spec.update.order();
                    if order == 0 || spec.update == ParticleUpdate::Flip {
                        return Err(ModelError::invalid(
                            "PeriodicXPIC",
                            "FMPMOrder or XPICOrder must be at least 1",
                        ));
                    }
                    max_order = max_order.max(order);
                    tasks.push(Task::PeriodicXpic(PeriodicXpicTask::new(
                        spec.clone(),
                        cfl_one_step,
                    )));
                }
            }
        }
        let archive = archive_plan(model, &particles)?;
        let n = particles.len();
        let leave_limit = match model.leave_limit {
            LeaveLimit::Fraction(f) => (f * n as f64) as usize,
            LeaveLimit::Count(c) => c,
        };
        let nodes = NodalFields::new(grid.node_count());
        let loop_len = |len: usize| if max_order > 1 { len } else { 0 };
        let shapes = ShapeBuffers::new(method.shape, &grid, n, model.analysis.is_axisymmetric());
        // In 3D on separable windows the loop keeps its correction in four lanes instead.
        let four_lane_loop = D::N == 3 && max_order > 1 && shapes.lines().is_some();
        let mut scratch = NodalScratch {
            velocity: vec![D::Vector::default(); grid.node_count()],
            acceleration: vec![D::Vector::default(); grid.node_count()],
            increment: vec![D::Vector::default(); loop_len(grid.node_count())],
            correction: if four_lane_loop {
                Vec::new()
            } else {
                vec![D::Vector::default(); loop_len(grid.node_count())]
            },
            consistent_mass: None,
            four_lane: [Vec::new(), Vec::new()],
        };
        let matrix_may_pay = model.custom_tasks.iter().any(|task| match task {
            CustomTask::PeriodicXpic(spec) => consistent_mass_pays(
                D::N,
                method.shape.nodes_per_axis(),
                spec.update,
                method.strain_update,
            ),
            CustomTask::AdjustTimeStep(_) => false,
        });
        if four_lane_loop {
            scratch.four_lane = std::array::from_fn(|_| vec![[0.0; 4]; grid.node_count()]);
        }
        if matrix_may_pay && shapes.lines().is_some() {
            scratch.consistent_mass = Some(ConsistentMass::new(
                method.shape.nodes_per_axis(),
                grid.node_stride.as_ref(),
                grid.node_count(),
            ));
        }
        let mut sim = Simulation {
            shapes,
            scatter: ScatterPlan::default(),
            particles,
            nodes,
            scratch,
            grid,
            materials,
            method,
            damping: DampingState::new(model.method.damping.clone(), model.materials.len()),
            update: ParticleUpdate::Flip,
            tasks,
            bcs,
            loads,
            gravity: D::from3(model.gravity),
            clock: Clock {
                time: 0.0,
                step: 0,
                dt,
                max_time: model.timing.max_time,
            },
            time_control,
            schedule: ArchiveSchedule {
                next_particle: archive.particle_interval.unwrap_or(f64::INFINITY),
                next_global: 0.0,
            },
            timers: StageTimers::default(),
            left_grid: 0,
            leave_limit,
            notices: Vec::new(),
            archive,
            material_names: model
                .materials
                .iter()
                .map(|m| m.name().to_string())
                .collect(),
            description: model.description.clone(),
        };
        // The decision for step 1 is made at setup, with t = 0 (AdjustTimeStep does nothing
        // then).
        crate::step::choose_next_method(
            &mut sim.tasks,
            &mut sim.update,
            &mut sim.notices,
            &sim.clock,
        );
        Ok(sim)
    }

    /// Runs to the end time, handing archives to `sink` on NairnMPM's schedule
    /// (`nairnmpm-behaviour.md` §5.2, §7.1): a particle archive at step 0, whenever the end time
    /// reaches the next multiple of `ArchiveTime`, and at the last step; a global row after each
    /// step whose end time is past the next multiple of `GlobalArchiveTime`, and at the last step.
    /// The last step is the first one whose end time exceeds `MaxTime`.
    ///
    /// Each step ends at t_n + Δt with the Δt it leaves in the clock: a restarted step with its
    /// reduced Δt, a step in which AdjustTimeStep ran with the new one
    /// (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.2–4.3); the archive times themselves do
    /// not depend on Δt. When a step still fails after five restarts, the unchanged state is
    /// archived as the last one at t_n + Δt (the last, reduced Δt) before the error returns, as
    /// NairnMPM does; the clock then still holds the failed step's start time.
    pub fn run(&mut self, sink: &mut dyn ArchiveSink<D>) -> Result<(), RunError> {
        let archive_err = RunError::Archive;
        sink.particle_archive(self).map_err(archive_err)?;
        if self.archive.global_interval.is_none() {
            sink.global_row(self).map_err(archive_err)?;
        }
        while self.clock.time <= self.clock.max_time {
            if let Err(e) = crate::step::step(self) {
                if matches!(e, RunError::RestartFailed { .. }) {
                    // The archives carry t_n + Δt; the clock keeps the failed step's start.
                    let start = self.clock.time;
                    self.clock.time += self.clock.dt;
                    let archived = sink
                        .particle_archive(self)
                        .and_then(|()| sink.global_row(self));
                    self.clock.time = start;
                    archived.map_err(archive_err)?;
                }
                return Err(e);
            }
            self.clock.time += self.clock.dt;
            self.time_control.record_step(self.clock.dt);
            let last = self.clock.time > self.clock.max_time;
            let next = &mut self.schedule;
            let reached = self.clock.time >= next.next_particle;
            let particle_due = last || reached;
            if let (true, Some(t)) = (reached, self.archive.particle_interval) {
                next.next_particle += t;
            }
            let global_due = match self.archive.global_interval {
                Some(interval) => {
                    let due = self.clock.time > next.next_global;
                    if due {
                        next.next_global += interval;
                    }
                    due || last
                }
                None => particle_due,
            };
            if particle_due {
                sink.particle_archive(self).map_err(archive_err)?;
            }
            if global_due {
                sink.global_row(self).map_err(archive_err)?;
            }
            sink.after_step(self);
        }
        Ok(())
    }

    /// The material of particle `p`.
    #[inline]
    pub fn material_of(&self, p: usize) -> &Material {
        &self.materials[self.particles.material[p] as usize]
    }

    /// Bytes held by particles, grid fields, scratch and shape buffers (heap capacity).
    pub fn memory_bytes(&self) -> MemoryUse {
        fn bytes<T>(v: &Vec<T>) -> usize {
            v.capacity() * std::mem::size_of::<T>()
        }
        let p = &self.particles;
        let particles = bytes(&p.position)
            + bytes(&p.initial_position)
            + bytes(&p.velocity)
            + bytes(&p.mass)
            + bytes(&p.half_size)
            + bytes(&p.thickness)
            + bytes(&p.material)
            + bytes(&p.angle0)
            + bytes(&p.cell)
            + bytes(&p.stress)
            + bytes(&p.pressure)
            + bytes(&p.def_grad)
            + bytes(&p.left_cauchy_green)
            + bytes(&p.jacobian)
            + bytes(&p.work_energy)
            + bytes(&p.temperature)
            + bytes(&p.external_force)
            + bytes(&p.velocity_gradient);
        let shapes = self.shapes.memory_bytes();
        let n = &self.nodes;
        let grid = bytes(&n.mass)
            + bytes(&n.momentum)
            + bytes(&n.momentum_copy)
            + bytes(&n.force)
            + bytes(&n.active)
            + bytes(&n.four_lane)
            + bytes(&self.scratch.velocity)
            + bytes(&self.scratch.acceleration)
            + bytes(&self.scratch.increment)
            + bytes(&self.scratch.correction)
            + bytes(&self.scratch.four_lane[0])
            + bytes(&self.scratch.four_lane[1])
            + self
                .scratch
                .consistent_mass
                .as_ref()
                .map_or(0, |m| m.memory_bytes());
        MemoryUse {
            particles,
            shapes,
            grid,
        }
    }

    /// Particle-updates per second over the stage timers.
    pub fn throughput(&self) -> f64 {
        let secs = self.timers.total().as_secs_f64();
        if secs > 0.0 {
            self.particles.len() as f64 * self.clock.step as f64 / secs
        } else {
            0.0
        }
    }
}

/// AdjustTimeStep's values must be as [`crate::model::AdjustTimeStep`] documents them.
fn validate_adjust_time_step(spec: &crate::model::AdjustTimeStep) -> Result<(), ModelError> {
    let check = |name: &str, value: Option<f64>, ok: fn(f64) -> bool, expected: &str| match value {
        Some(v) if !(v.is_finite() && ok(v)) => Err(ModelError::invalid(
            format!("AdjustTimeStep {name}"),
            format!("{v}: expected {expected}"),
        )),
        _ => Ok(()),
    };
    check("adjustTime", spec.interval, |t| t >= 0.0, "a time ≥ 0")?;
    check(
        "maxIncrease",
        spec.max_increase,
        |q| q > 0.0,
        "a fraction > 0",
    )?;
    check(
        "velocityCFL",
        spec.velocity_cfl,
        |c| c > 0.0,
        "a Courant factor > 0",
    )?;
    check(
        "verbose",
        spec.report_ratio,
        |r| r > 1.0,
        "a report ratio > 1",
    )
}

fn resolve_method(model: &Model) -> Result<Method, ModelError> {
    let m = &model.method;
    if model.analysis.is_axisymmetric()
        && !matches!(
            m.shape,
            ShapeFunction::Classic | ShapeFunction::UGimp | ShapeFunction::LCpdi
        )
    {
        let why = match m.shape {
            ShapeFunction::QCpdi => "NairnMPM: \"Axisymmetric does not allow qCPDI\"",
            ShapeFunction::B2Cpdi => "not supported yet: axisymmetric B2CPDI",
            _ => "NairnMPM has no axisymmetric B2 shape functions",
        };
        return Err(ModelError::Unsupported(format!(
            "{:?} shape functions in an axisymmetric analysis ({why}): use Classic, uGIMP or lCPDI",
            m.shape
        )));
    }
    if m.shape == ShapeFunction::Classic
        && matches!(
            m.strain_update,
            StrainUpdate::UslMinus | StrainUpdate::UsavgMinus
        )
    {
        return Err(ModelError::Unsupported(
            "Dirac (or Classic) not allowed for USL- or USAVG- methods (as in NairnMPM): use uGIMP or a B2 family, or a \"+\" method".into(),
        ));
    }
    if m.shape == ShapeFunction::QCpdi && model.analysis.is_3d() {
        return Err(ModelError::Unsupported(
            "qCPDI is not yet implemented for 3D (as in NairnMPM): use lCPDI or B2CPDI".into(),
        ));
    }
    // Only the CPDI families read the radius (NairnMPM ignores it otherwise).
    if let Some(rho) = m.cpdi_rcrit.filter(|_| m.shape.is_cpdi()) {
        if !(rho > 0.0 && rho.is_finite()) {
            return Err(ModelError::invalid(
                "CPDIrcrit",
                format!(
                    "{rho}: expected a positive radius in cell units (0 would collapse every particle domain)"
                ),
            ));
        }
    }
    let def_grad_terms = m
        .def_grad_terms
        .unwrap_or(if model.analysis.is_3d() { 1 } else { 2 });
    if def_grad_terms == 0 {
        return Err(ModelError::invalid(
            "DefGradTerms",
            "0: expected at least 1",
        ));
    }
    for (what, v) in [
        ("Damping", m.damping.grid),
        ("PDamping", m.damping.particle),
    ] {
        if !v.is_finite() {
            return Err(ModelError::invalid(
                what,
                format!("{v}: expected a finite value"),
            ));
        }
    }
    Ok(Method {
        analysis: model.analysis,
        shape: m.shape,
        strain_update: m.strain_update,
        def_grad_terms,
        track_velocity_gradient: m.track_velocity_gradient,
        cpdi_rcrit: m.cpdi_rcrit,
    })
}

/// The shape families a tartan grid allows (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.8,
/// `mpm-grid-generation.md`, Tartan Grid): uGIMP, which becomes tartan GIMP. NairnMPM rejects
/// the B2 families (they need equal cells) and builds the tartan padding for GIMP only, so
/// Classic is unsupported. lCPDI and qCPDI are allowed: they sample the grid functions of the
/// actual cells at their domain nodes (§2.8); B2CPDI is not. (Axisymmetric tartan grids are not
/// supported yet.)
fn tartan_shape_allowed(shape: ShapeFunction) -> Result<(), ModelError> {
    let why = match shape {
        ShapeFunction::UGimp => return Ok(()),
        ShapeFunction::B2Spline | ShapeFunction::B2Gimp => "needs equally sized cells",
        ShapeFunction::Classic => {
            "is not supported there (NairnMPM builds a tartan grid's padding for GIMP only)"
        }
        ShapeFunction::B2Cpdi => "needs equally sized cells",
        ShapeFunction::LCpdi | ShapeFunction::QCpdi => return Ok(()),
    };
    Err(ModelError::Unsupported(format!(
        "{shape:?} shape functions on a tartan grid (<AreaOfInterest>): {shape:?} {why}; use \
         uGIMP (<GIMP/>) or a regular grid"
    )))
}

fn symmetry_planes<D: Dim>(
    model: &Model,
    grid: &RegularGrid<D>,
) -> Result<Vec<SymmetryPlane>, ModelError> {
    let mut planes = Vec::new();
    let axis_plane = if model.analysis.is_axisymmetric() {
        axis_symmetry_plane(grid)?
    } else {
        None
    };
    for (a, axis) in model.grid.axes.iter().enumerate() {
        if a == 0 {
            if let Some(plane) = axis_plane {
                // The implied plane at r = 0 replaces any radial `symmin`.
                planes.push(plane);
            } else if let Some(c) = axis.symmetry_min {
                planes.push(SymmetryPlane::locate(grid, a, c, false)?);
            }
        } else if let Some(c) = axis.symmetry_min {
            planes.push(SymmetryPlane::locate(grid, a, c, false)?);
        }
        if let Some(c) = axis.symmetry_max {
            planes.push(SymmetryPlane::locate(grid, a, c, true)?);
        }
    }
    Ok(planes)
}

/// The symmetry plane NairnMPM implies at r = 0 when the padded grid reaches the axis: zero
/// radial velocity on the r = 0 nodes, with no reflected row for Classic and uGIMP
/// (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §3.2).
///
/// NairnMPM ignores every symmetry plane when the padded grid does not reach r = 0; that
/// silently drops a boundary condition the user asked for, so fmpm keeps the user's planes.
fn axis_symmetry_plane<D: Dim>(grid: &RegularGrid<D>) -> Result<Option<SymmetryPlane>, ModelError> {
    let (min, h) = (grid.min[0], grid.h[0]);
    if min > 0.0 {
        return Ok(None);
    }
    let k = -min / h;
    if min == 0.0 || (k - k.round()).abs() > 1e-9 * k.max(1.0) {
        return Err(ModelError::invalid(
            "Grid Horiz (r)",
            format!(
                "an axisymmetric grid that includes the origin needs r = 0 on an interior grid line; the padded grid starts at r = {min} with cells of {h}"
            ),
        ));
    }
    let mut plane = SymmetryPlane::locate(grid, 0, 0.0, false)?;
    plane.reflect = false;
    Ok(Some(plane))
}

/// Δt = min(TimeStep, C · min_p(Δx_min / c_p)) with the dilatational wave speed
/// (`nairnmpm-behaviour.md` §5.1); also returns min_p(Δx_min / c_p), the step at CFL 1.
fn time_step<D: Dim>(
    model: &Model,
    grid: &RegularGrid<D>,
    particles: &ParticleSet<D>,
    materials: &[Material],
) -> Result<(f64, f64), ModelError> {
    let c = model.timing.cfl_factor;
    if !(c > 0.0 && c.is_finite()) {
        return Err(ModelError::invalid(
            "TimeFactor",
            format!("{c}: expected a positive number"),
        ));
    }
    let mut used = vec![false; materials.len()];
    for &m in &particles.material {
        used[m as usize] = true;
    }
    let fastest = materials
        .iter()
        .zip(&used)
        .filter(|(_, u)| **u)
        .map(|(m, _)| m.wave_speed())
        .fold(0.0, f64::max);
    let cfl_one_step = grid.min_cell_size() / fastest;
    let mut dt = c * cfl_one_step;
    if let Some(user) = model.timing.time_step {
        if !(user > 0.0) {
            return Err(ModelError::invalid(
                "TimeStep",
                format!("{user}: expected > 0"),
            ));
        }
        dt = dt.min(user);
    }
    if !(model.timing.max_time >= 0.0) {
        return Err(ModelError::invalid(
            "MaxTime",
            format!("{}: expected a non-negative time", model.timing.max_time),
        ));
    }
    Ok((dt, cfl_one_step))
}

fn archive_plan<D: Dim>(
    model: &Model,
    particles: &ParticleSet<D>,
) -> Result<ArchivePlan, ModelError> {
    let mut global = Vec::new();
    for spec in &model.global_archive.quantities {
        if let QuantityFilter::Material(m) = spec.filter {
            if m >= model.materials.len() {
                return Err(ModelError::invalid(
                    format!("GlobalArchive {}", spec.quantity.name()),
                    format!("material {} does not exist", m + 1),
                ));
            }
        }
        let axis_ok = match spec.quantity {
            GlobalQuantity::Velocity(k)
            | GlobalQuantity::Displacement(k)
            | GlobalQuantity::Reaction(k) => k < D::N,
            _ => true,
        };
        if !axis_ok {
            return Err(ModelError::invalid(
                format!("GlobalArchive {}", spec.quantity.name()),
                "needs a 3D analysis",
            ));
        }
        let particle = match spec.filter {
            QuantityFilter::NearestParticle(pt) => Some(nearest_particle(particles, pt)),
            _ => None,
        };
        global.push(ResolvedQuantity {
            spec: *spec,
            particle,
        });
    }
    for (what, v) in [
        ("GlobalArchiveTime", model.global_archive.interval),
        ("ArchiveTime", model.archive_time),
    ] {
        if let Some(v) = v {
            if !(v >= 0.0) {
                return Err(ModelError::invalid(
                    what,
                    format!("{v}: expected a non-negative time"),
                ));
            }
        }
    }
    Ok(ArchivePlan {
        global,
        global_interval: model.global_archive.interval,
        particle_interval: model.archive_time.filter(|t| *t > 0.0),
        root: model.archive_root.clone(),
        units: model.output_units.clone(),
    })
}

fn nearest_particle<D: Dim>(particles: &ParticleSet<D>, pt: [f64; 3]) -> usize {
    let target = D::from3(pt);
    let mut best = (f64::INFINITY, 0);
    for (p, x) in particles.position.iter().enumerate() {
        let d: f64 = (0..D::N).map(|a| (x[a] - target[a]).powi(2)).sum();
        if d < best.0 {
            best = (d, p);
        }
    }
    best.1
}
