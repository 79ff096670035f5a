//! "Update Strains First" (USF with Δt, USAVG± with Δt/2), using the BC-modified extrapolated
//! momenta: v_i = p_i/m_i.

use super::strain_update::{lumped_velocity, strain_update};
use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::NodalFields;
use crate::materials::Material;
use crate::model::StrainUpdate;
use crate::particles::ParticleSet;
use crate::shape::ShapeBuffers;
use crate::simulation::{Clock, Method, NodalScratch};

/// Runs the first strain update when the method has one.
#[doc(alias = "UpdateStrainsFirstTask")]
#[allow(clippy::too_many_arguments)]
pub fn update_strains_first<D: Dim>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    nodes: &NodalFields<D>,
    scratch: &mut NodalScratch<D>,
    materials: &[Material],
    method: &Method,
    clock: &Clock,
) -> Result<(), RunError> {
    let dt_s = match method.strain_update {
        StrainUpdate::Usf => clock.dt,
        StrainUpdate::UsavgPlus | StrainUpdate::UsavgMinus => 0.5 * clock.dt,
        StrainUpdate::UslPlus | StrainUpdate::UslMinus => return Ok(()),
    };
    lumped_velocity(nodes, &mut scratch.velocity);
    strain_update(
        particles,
        shapes,
        &scratch.velocity,
        materials,
        method.def_grad_terms,
        dt_s,
        clock,
        "Update Strains First",
    )
}
