//! "Post Force Extrapolation": restore p = p̂ (undoing the post-extrapolation BCs except the
//! symmetry zeroing), add body forces m_i g, then set the BC forces so that p + f Δt satisfies
//! every velocity BC; the force each BC adds is its reaction.

use crate::bcs::GridBcs;
use crate::dim::{axpy, Dim};
use crate::grid::NodalFields;
use crate::simulation::Clock;

/// Restores momenta, adds gravity and imposes BC forces.
#[doc(alias = "PostForcesTask")]
pub fn post_force_extrapolation<D: Dim>(
    nodes: &mut NodalFields<D>,
    bcs: &mut GridBcs,
    gravity: &D::Vector,
    clock: &Clock,
) {
    nodes.momentum.copy_from_slice(&nodes.momentum_copy);
    if gravity.as_ref().iter().any(|g| *g != 0.0) {
        for i in 0..nodes.mass.len() {
            if nodes.active[i] {
                let m = nodes.mass[i];
                axpy::<D>(&mut nodes.force[i], m, gravity);
            }
        }
    }
    bcs.impose_on_forces(nodes, clock.dt);
}
