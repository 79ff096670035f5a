//! The plain-data model: everything a simulation needs, in the engine's consistent units.
//!
//! A reader (for example `fmpm-nairn` for NairnMPM XML) fills a [`Model`]; [`crate::Simulation`]
//! validates it and builds particles, grid and buffers from it. The model holds no file format
//! and no unit conversion: every number is already in the one consistent system the run uses
//! (NairnMPM Legacy inputs become mm, g, s; stresses in Pa = g/(mm s²)).

mod archive;
mod bcs;
mod geometry;
mod grid;
mod materials;
mod method;
mod regions;
mod tasks;

pub use archive::{
    GlobalArchiveSpec, GlobalQuantity, GlobalQuantitySpec, OutputUnits, QuantityFilter,
};
pub use bcs::{BcDirection, BcStyle, NodeSelector, ParticleLoad, VelocityBc};
pub use geometry::{Axis, Geometry, Region};
pub use grid::{AoiRange, AreaOfInterest, AxisCells, AxisSpec, Border, CellGrowth, GridSpec};
pub use materials::{LinearElastic, MaterialSpec, MooneyRivlin, UJOption};
pub use method::{
    Analysis, Damping, FeedbackDamping, MethodOptions, RestartScaling, ShapeFunction, StrainUpdate,
    TimeFunction, Timing,
};
pub use regions::{Body, BodyShape, Hole, MaterialRegion};
pub use tasks::{AdjustTimeStep, CustomTask, ParticleUpdate, PeriodicXpic, XpicSchedule};

/// Everything that defines a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Analysis type (NairnMPM `<Analysis>`).
    pub analysis: Analysis,
    /// Free-text description, restated in the run log.
    pub description: String,
    /// The background grid.
    pub grid: GridSpec,
    /// Materials, in the order the input defines them (1-based in archives).
    pub materials: Vec<MaterialSpec>,
    /// Bodies and holes, in input order (the order decides which body fills a slot).
    pub regions: Vec<MaterialRegion>,
    /// Material points per cell, total (NairnMPM `MatlPtsPerElement`; 4 in 2D, 8 in 3D).
    pub points_per_cell: usize,
    /// Method options: shape functions, strain update, damping.
    pub method: MethodOptions,
    /// Time step and end time.
    pub timing: Timing,
    /// Grid velocity boundary conditions, in input order.
    pub velocity_bcs: Vec<VelocityBc>,
    /// Particle loads (`ParticleBCs` `LoadBC`).
    pub particle_loads: Vec<ParticleLoad>,
    /// Constant body acceleration (`Gravity`), length/time².
    pub gravity: [f64; 3],
    /// What the global archive records and when.
    pub global_archive: GlobalArchiveSpec,
    /// Particle archive interval (`ArchiveTime`), in time units; `None` archives only the
    /// first and last steps.
    pub archive_time: Option<f64>,
    /// Where archives go, relative to the output folder (`ArchiveRoot`, e.g. `out/run.`).
    pub archive_root: String,
    /// Largest fraction of particles allowed to leave the grid before the run stops
    /// (NairnMPM default 1%; `LeaveLimit` gives a count).
    pub leave_limit: LeaveLimit,
    /// How outputs are scaled (Legacy or consistent units).
    pub output_units: OutputUnits,
    /// Custom tasks, run at the end of each step in this order.
    pub custom_tasks: Vec<CustomTask>,
}

/// When particles that leave the grid stop the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LeaveLimit {
    /// More than this fraction of all particles (NairnMPM default: 0.01).
    Fraction(f64),
    /// More than this many particles (`<LeaveLimit>`).
    Count(usize),
}

impl Model {
    /// A model with NairnMPM's defaults and nothing in it, for readers and tests to fill.
    pub fn new(analysis: Analysis, grid: GridSpec) -> Self {
        let points_per_cell = if analysis.is_3d() { 8 } else { 4 };
        Model {
            analysis,
            description: String::new(),
            grid,
            materials: Vec::new(),
            regions: Vec::new(),
            points_per_cell,
            method: MethodOptions::default(),
            timing: Timing::default(),
            velocity_bcs: Vec::new(),
            particle_loads: Vec::new(),
            gravity: [0.0; 3],
            global_archive: GlobalArchiveSpec::default(),
            archive_time: None,
            archive_root: "out/run.".to_string(),
            leave_limit: LeaveLimit::Fraction(0.01),
            output_units: OutputUnits::Legacy,
            custom_tasks: Vec::new(),
        }
    }
}
