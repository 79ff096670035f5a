//! "Initialize": zero the grid and prepare the step.
//!
//! The shape functions are computed here, once, from the start-of-step positions and cells, and
//! reused by every later stage including the USAVG+/USL+ re-extrapolation. Particle loads and
//! time-dependent BC values are evaluated at the step's start time.

use crate::bcs::{GridBcs, ParticleLoads};
use crate::dim::Dim;
use crate::grid::{NodalFields, RegularGrid};
use crate::particles::ParticleSet;
use crate::scatter::ScatterPlan;
use crate::shape::ShapeBuffers;
use crate::simulation::{Clock, Method};

/// Zeroes nodal fields, fills the shape buffers, groups the particles for the parallel
/// scatters, sets loads and BC values for time `clock.time`.
#[doc(alias = "Initialize")]
#[allow(clippy::too_many_arguments)]
pub fn initialize<D: Dim>(
    particles: &mut ParticleSet<D>,
    grid: &RegularGrid<D>,
    nodes: &mut NodalFields<D>,
    shapes: &mut ShapeBuffers<D>,
    scatter: &mut ScatterPlan,
    bcs: &mut GridBcs,
    loads: &ParticleLoads,
    method: &Method,
    clock: &Clock,
) {
    nodes.clear();
    shapes.compute(method.shape, grid, particles);
    scatter.build(grid, &particles.cell);
    loads.apply(particles, clock.time);
    bcs.evaluate(grid, clock.time);
}
