//! "Initialize": zero the grid and prepare the step.
//!
//! The shape functions are computed here, once, from the start-of-step positions and cells, and
//! reused by every later stage including the USAVG+/USL+ re-extrapolation. Particle loads and
//! time-dependent BC values are evaluated at the step's start time. A CPDI particle domain
//! with a node outside the grid stops the run here.

use crate::bcs::{GridBcs, ParticleLoads};
use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::{NodalFields, RegularGrid};
use crate::particles::ParticleSet;
use crate::scatter::ScatterPlan;
use crate::shape::ShapeBuffers;
use crate::simulation::{Clock, Method, NodalScratch};

/// Zeroes the nodal fields and scratch on the last step's active nodes, fills the shape
/// buffers, groups the particles for the parallel scatters, sets loads and BC values for time
/// `clock.time`.
///
/// Fails when a CPDI particle domain node has left the grid.
#[doc(alias = "Initialize")]
#[allow(clippy::too_many_arguments)]
pub fn initialize<D: Dim>(
    particles: &mut ParticleSet<D>,
    grid: &RegularGrid<D>,
    nodes: &mut NodalFields<D>,
    scratch: &mut NodalScratch<D>,
    shapes: &mut ShapeBuffers<D>,
    scatter: &mut ScatterPlan,
    bcs: &mut GridBcs,
    loads: &ParticleLoads,
    method: &Method,
    clock: &Clock,
) -> Result<(), RunError> {
    scratch.clear_on(&nodes.active_runs);
    nodes.clear();
    shapes
        .compute(method.shape_options(), grid, particles)
        .map_err(|e| RunError::DomainLeftGrid {
            particle: e.particle + 1,
            step: clock.step,
            time: clock.time,
        })?;
    // CPDI domains reach beyond the tiles' node bands: scatter those in particle order.
    scatter.build(grid, &particles.cell, method.shape.is_cpdi());
    loads.apply(particles, clock.time);
    bcs.evaluate(grid, clock.time);
    Ok(())
}
