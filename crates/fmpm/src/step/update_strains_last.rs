//! "Update Strains Last" (USAVG± with Δt − Δt/2, USL± with Δt).
//!
//! "+" methods re-extrapolate the new particle momenta with the step's shape functions, keeping
//! the nodal masses and the active nodes, impose the velocity BCs on them and (on FMPM(k>1)
//! steps) run the loop; "−" methods use the updated lumped velocity p⁺/m, or on FMPM(k>1) steps
//! reuse v⁺(k) from the particle update (`fmpm-algorithm-notes.md` §12.3).
//!
//! In 2D on separable windows without velocity-gradient tracking the re-extrapolation is summed
//! by the particle update's own pass, as each particle moves (the same sums in the same order:
//! it saves a pass over the shape functions); this stage then starts from the BCs.

use super::extrapolate_mass_and_momentum::reextrapolate_momentum;
use super::strain_update::{lumped_velocity, StrainPass};
use super::update_strains_first::strain_pass_velocity;
use crate::bcs::GridBcs;
use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::{NodalFields, RegularGrid};
use crate::materials::Material;
use crate::model::{ParticleUpdate, StrainUpdate};
use crate::particles::ParticleSet;
use crate::scatter::ScatterPlan;
use crate::shape::ShapeBuffers;
use crate::simulation::{Clock, Method, NodalScratch};

/// Runs the last strain update when the method has one. `reextrapolated`: the particle
/// update's pass has already replaced the grid momenta with the moved particles' (see
/// [`super::update_particles`]).
#[doc(alias = "UpdateStrainsLastTask")]
#[allow(clippy::too_many_arguments)]
pub fn update_strains_last<D: Dim>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    plan: &ScatterPlan,
    grid: &RegularGrid<D>,
    nodes: &mut NodalFields<D>,
    scratch: &mut NodalScratch<D>,
    materials: &[Material],
    bcs: &mut GridBcs,
    method: &Method,
    update: ParticleUpdate,
    clock: &Clock,
    reextrapolated: bool,
) -> Result<(), RunError> {
    let su = method.strain_update;
    let dt_s = match su {
        StrainUpdate::Usf => return Ok(()),
        StrainUpdate::UsavgPlus | StrainUpdate::UsavgMinus => clock.dt - 0.5 * clock.dt,
        StrainUpdate::UslPlus | StrainUpdate::UslMinus => clock.dt,
    };
    let fmpm_loop = matches!(update, ParticleUpdate::Fmpm { order } if order > 1);
    if su.reextrapolates() {
        if !reextrapolated {
            reextrapolate_momentum(particles, shapes, grid, plan, nodes);
        }
        bcs.impose_on_momentum(nodes);
        strain_pass_velocity(particles, shapes, plan, nodes, scratch, bcs, update);
    } else if !fmpm_loop {
        lumped_velocity(nodes, &mut scratch.velocity);
    }
    let pass = StrainPass {
        shapes,
        velocity: &scratch.velocity,
        materials,
        def_grad_terms: method.def_grad_terms,
        dt_s,
        clock,
        stage: "Update Strains Last",
    };
    pass.run(particles)
}
