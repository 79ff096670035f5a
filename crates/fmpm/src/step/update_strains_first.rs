//! "Update Strains First" (USF with Δt, USAVG± with Δt/2), from the BC-modified extrapolated
//! momenta: v_i = p_i/m_i, or on FMPM(k>1) steps the loop velocity v(k) seeded with it
//! (`fmpm-algorithm-notes.md` §12.3).

use super::strain_update::{lumped_velocity, StrainPass};
use crate::bcs::GridBcs;
use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::NodalFields;
use crate::materials::Material;
use crate::model::{ParticleUpdate, StrainUpdate};
use crate::particles::ParticleSet;
use crate::scatter::ScatterPlan;
use crate::shape::ShapeBuffers;
use crate::simulation::{Clock, Method, NodalScratch};
use crate::update::full_mass_loop;

/// Runs the first strain update when the method has one.
#[doc(alias = "UpdateStrainsFirstTask")]
#[allow(clippy::too_many_arguments)]
pub fn update_strains_first<D: Dim>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    plan: &ScatterPlan,
    nodes: &NodalFields<D>,
    scratch: &mut NodalScratch<D>,
    materials: &[Material],
    bcs: &mut GridBcs,
    method: &Method,
    update: ParticleUpdate,
    clock: &Clock,
) -> Result<(), RunError> {
    let dt_s = match method.strain_update {
        StrainUpdate::Usf => clock.dt,
        StrainUpdate::UsavgPlus | StrainUpdate::UsavgMinus => 0.5 * clock.dt,
        StrainUpdate::UslPlus | StrainUpdate::UslMinus => return Ok(()),
    };
    strain_pass_velocity(particles, shapes, plan, nodes, scratch, bcs, update);
    let pass = StrainPass {
        shapes,
        velocity: &scratch.velocity,
        materials,
        def_grad_terms: method.def_grad_terms,
        dt_s,
        clock,
        stage: "Update Strains First",
    };
    pass.run(particles)
}

/// Fills `scratch.velocity` with the grid velocity a strain pass uses: p/m, refined by the
/// FMPM loop on FMPM(k>1) steps (no reactions are booked in strain passes).
pub(super) fn strain_pass_velocity<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    plan: &ScatterPlan,
    nodes: &NodalFields<D>,
    scratch: &mut NodalScratch<D>,
    bcs: &mut GridBcs,
    update: ParticleUpdate,
) {
    match update {
        ParticleUpdate::Fmpm { order } if order > 1 => {
            // p/m seeds the loop's increments too: one pass forms both.
            nodes.active_runs.update2(
                &mut scratch.velocity,
                &mut scratch.increment,
                |i, v, inc| {
                    *v = nodes.velocity(i);
                    *inc = *v;
                },
            );
            full_mass_loop(
                order,
                shapes,
                plan,
                &particles.mass,
                nodes,
                bcs,
                scratch,
                None,
            );
        }
        _ => lumped_velocity(nodes, &mut scratch.velocity),
    }
}
