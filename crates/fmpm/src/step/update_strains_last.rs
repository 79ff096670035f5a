//! "Update Strains Last" (USAVG± with Δt − Δt/2, USL± with Δt).
//!
//! "+" methods re-extrapolate the new particle momenta with the step's shape functions, keeping
//! the nodal masses and the active nodes, and impose the velocity BCs on them; "−" methods use
//! the updated grid velocity p⁺/m directly.

use super::extrapolate_mass_and_momentum::reextrapolate_momentum;
use super::strain_update::{lumped_velocity, strain_update};
use crate::bcs::GridBcs;
use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::NodalFields;
use crate::materials::Material;
use crate::model::StrainUpdate;
use crate::particles::ParticleSet;
use crate::shape::ShapeBuffers;
use crate::simulation::{Clock, Method, NodalScratch};

/// Runs the last strain update when the method has one.
#[doc(alias = "UpdateStrainsLastTask")]
#[allow(clippy::too_many_arguments)]
pub fn update_strains_last<D: Dim>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    nodes: &mut NodalFields<D>,
    scratch: &mut NodalScratch<D>,
    materials: &[Material],
    bcs: &GridBcs,
    method: &Method,
    clock: &Clock,
) -> Result<(), RunError> {
    let su = method.strain_update;
    let dt_s = match su {
        StrainUpdate::Usf => return Ok(()),
        StrainUpdate::UsavgPlus | StrainUpdate::UsavgMinus => clock.dt - 0.5 * clock.dt,
        StrainUpdate::UslPlus | StrainUpdate::UslMinus => clock.dt,
    };
    if su.reextrapolates() {
        reextrapolate_momentum(particles, shapes, nodes);
        bcs.impose_on_momentum(nodes);
    }
    lumped_velocity(nodes, &mut scratch.velocity);
    strain_update(
        particles,
        shapes,
        &scratch.velocity,
        materials,
        method.def_grad_terms,
        dt_s,
        clock,
        "Update Strains Last",
    )
}
