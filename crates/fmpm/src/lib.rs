//! # fmpm: a material point method engine
//!
//! Data flows one way: **input file → [`model::Model`] → [`Simulation`] → archives**. A reader
//! (such as `fmpm-nairn` for NairnMPM XML) fills a plain-data model in one consistent unit
//! system; [`Simulation::new`] validates it and builds the particles ([`particles::ParticleSet`],
//! a structure of arrays), the padded grid ([`grid::RegularGrid`], regular or tartan) with its
//! nodal fields, the velocity BCs and the shape-function buffers ([`shape::ShapeBuffers`]).
//! [`Simulation::run`] advances it to the end time and hands archives to an
//! [`ArchiveSink`]; the engine writes no files itself.
//!
//! ## The time step
//!
//! [`step::step`] runs the stages of NairnMPM's task list, each in its own module:
//! 1. [`step::initialize`]
//! 2. [`step::extrapolate_mass_and_momentum`]
//! 3. [`step::post_extrapolation`]
//! 4. [`step::update_strains_first`]
//! 5. [`step::extrapolate_grid_forces`]
//! 6. [`step::post_force_extrapolation`] (ends with the restart test of `<RestartScaling>`:
//!    a step whose nodal travel is too large starts again at 1 with a smaller Δt)
//! 7. [`step::update_momenta`]
//! 8. [`step::update_particles`]
//! 9. [`step::update_strains_last`]
//! 10. [`step::run_custom_tasks`] (PeriodicXPIC, AdjustTimeStep)
//! 11. [`step::reset_elements`]
//!
//! ## Time-step control
//!
//! Δt starts at the CFL value (or a smaller `TimeStep`). Restarting ([`timing`]) only ever
//! lowers it, in the step that needs it; the AdjustTimeStep task
//! ([`tasks::AdjustTimeStepTask`]) sets it from the particles' wave speeds and velocities at
//! its due steps, raising it by at most its `maxIncrease`. Each step ends at t_n + Δt with the
//! Δt it leaves; [`timing::TimeStepControl`] counts restarts for the run report.
//!
//! ## Dimensions
//!
//! One generic code path: types take `D: `[`Dim`] ([`D2`] for plane strain and plane stress,
//! [`D3`] for 3D). Particle tensors are 3×3 in every analysis; a 2D particle stores only the
//! entries a 2D analysis can make non-zero ([`tensor_storage`]).

#![warn(missing_docs)]
// Validation writes `!(x > 0.0)` on purpose: it rejects NaN as well as non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![deny(rustdoc::broken_intra_doc_links)]

pub mod bcs;
pub mod damping;
pub mod dim;
pub mod error;
pub mod function;
pub mod generation;
pub mod global;
pub mod grid;
pub(crate) mod lanes;
pub mod materials;
pub mod model;
pub mod particles;
pub mod prefetch;
pub mod scatter;
pub mod shape;
pub mod simulation;
pub mod step;
pub mod strain;
pub mod tasks;
pub mod tensor_storage;
pub mod timing;
pub mod update;

pub use dim::{Dim, D2, D3};
pub use error::{ModelError, RunError};
pub use model::Model;
pub use simulation::{AnySimulation, ArchiveSink, NoArchives, Simulation};
