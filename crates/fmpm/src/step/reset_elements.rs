//! "Reset Elements": find each particle's new cell.
//!
//! A particle that enters a border ("edge") cell or leaves the grid has left the grid. As in
//! NairnMPM it is pushed back into its previous cell by bisecting between its new position and
//! x − Δt v; the run stops once more particles have left than the leave limit allows.
//! With CPDI the particle's centre decides here too; its domain nodes may lie in the border
//! ring, and one outside the grid stops the run in "Initialize".
//! As in NairnMPM, the feedback-damping coefficients are advanced first, from the nodal momenta
//! the step leaves on the grid.
//!
//! On a tartan grid a particle keeps its physical size when it changes cells (its natural
//! half-width becomes ℓ·h_old/h_new, `nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.6, which the
//! shape functions get from the constant half-size), and the run stops if it no longer fits
//! tartan GIMP (no wider than its new cell and either neighbour, §2.8).

use crate::damping::DampingState;
use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::NodalFields;
use crate::grid::RegularGrid;
use crate::model::ShapeFunction;
use crate::particles::ParticleSet;
use crate::shape::{interior_cells_batch, BATCH};
use crate::simulation::Clock;
use crate::simulation::Method;
use rayon::prelude::*;

/// Updates particle cells; returns an error when too many particles have left the grid.
#[doc(alias = "ResetElementsTask")]
#[allow(clippy::too_many_arguments)]
pub fn reset_elements<D: Dim>(
    particles: &mut ParticleSet<D>,
    grid: &RegularGrid<D>,
    nodes: &NodalFields<D>,
    damping: &mut DampingState,
    method: &Method,
    left_grid: &mut usize,
    leave_limit: usize,
    notices: &mut Vec<String>,
    clock: &Clock,
) -> Result<(), RunError> {
    damping.update_feedback(nodes, clock.time, clock.dt);
    // In axisymmetry a particle at r ≤ 0 has left the grid too.
    let axisymmetric = method.analysis.is_axisymmetric();
    // Tartan GIMP needs a particle to fit its new cell and its neighbours (CPDI does not).
    let check_fit = grid.is_tartan() && method.shape == ShapeFunction::UGimp;
    // The regular grid's lookup inlined: through `cell_of` it stayed a call per particle.
    let tartan = grid.is_tartan();
    let cell_of = |x: &D::Vector| {
        if tartan {
            grid.cell_of(x)
        } else {
            grid.regular_cell_of(x)
        }
    };
    // Particle p's new cell, or the event when it left (or, on a tartan grid, no longer fits
    // its new cell): it then keeps its old cell and is handled below, in particle order.
    let relocate = |p: usize, cell: &mut u32| {
        let (x, half) = (&particles.position[p], &particles.half_size[p]);
        match cell_of(x).filter(|c| !(grid.is_edge_cell(c) || (axisymmetric && x[0] <= 0.0))) {
            Some(c) => {
                let new = grid.cell_number(&c) as u32;
                if check_fit && new != *cell && !grid.particle_fits(&c, half) {
                    return Some((p, Some(new)));
                }
                *cell = new;
                None
            }
            None => Some((p, None)),
        }
    };
    // New cells in parallel, eight particles at a time on regular grids (with vector
    // divisions: the stage 50–60% faster); a group with a particle in the border ring or outside
    // the grid goes particle by particle.
    let position = &particles.position;
    let events: Vec<(usize, Option<u32>)> = particles
        .cell
        .par_chunks_mut(BATCH)
        .enumerate()
        .with_min_len(128)
        .flat_map_iter(|(k, cells)| {
            let first = k * BATCH;
            let batch = (!tartan && cells.len() == BATCH)
                .then(|| interior_cells_batch(grid, &position[first..first + BATCH], axisymmetric))
                .flatten();
            let mut events = Vec::new();
            match batch {
                Some(numbers) => cells.copy_from_slice(&numbers),
                None => events.extend(
                    cells
                        .iter_mut()
                        .enumerate()
                        .filter_map(|(i, cell)| relocate(first + i, cell)),
                ),
            }
            events
        })
        .collect();
    for (p, too_large) in events {
        if let Some(cell) = too_large {
            return Err(RunError::ParticleTooLarge {
                particle: p + 1,
                cell: cell as usize + 1,
                step: clock.step,
                time: clock.time,
            });
        }
        *left_grid += 1;
        if *left_grid > leave_limit {
            return Err(RunError::LeftGrid {
                count: *left_grid,
                limit: leave_limit,
                particle: p + 1,
                step: clock.step,
                time: clock.time,
            });
        }
        push_back(particles, grid, p, clock.dt);
        notices.push(format!(
            "particle {} left the grid at step {} (t = {:e}); pushed back into its cell ({} of {} allowed)",
            p + 1,
            clock.step,
            clock.time,
            *left_grid,
            leave_limit
        ));
    }
    Ok(())
}

/// Moves particle `p` back into its previous cell along the segment to x − Δt v.
fn push_back<D: Dim>(particles: &mut ParticleSet<D>, grid: &RegularGrid<D>, p: usize, dt: f64) {
    let previous = particles.cell[p] as usize;
    let inside = |y: &D::Vector| grid.cell_of(y).map(|c| grid.cell_number(&c)) == Some(previous);
    let mut outer = particles.position[p];
    let mut inner = outer;
    for k in 0..D::N {
        inner[k] -= dt * particles.velocity[p][k];
    }
    if !inside(&inner) {
        // Fall back to the centre of the previous cell.
        let idx = grid.cell_indices(previous);
        let origin = grid.cell_origin(&idx);
        for k in 0..D::N {
            inner[k] = origin[k] + 0.5 * grid.cell_size(k, idx[k]);
        }
    }
    for _ in 0..30 {
        let mut mid = inner;
        for k in 0..D::N {
            mid[k] = 0.5 * (inner[k] + outer[k]);
        }
        if inside(&mid) {
            inner = mid;
        } else {
            outer = mid;
        }
    }
    particles.position[p] = inner;
}
