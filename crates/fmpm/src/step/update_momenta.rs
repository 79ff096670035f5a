//! "Update Momenta": p⁺ = p + f Δt, then re-impose p⁺·n = m v_BC (changing f by the same
//! amount / Δt, so f = (p⁺ − p̂)/Δt still holds).

use crate::bcs::GridBcs;
use crate::dim::{axpy, Dim};
use crate::grid::NodalFields;
use crate::simulation::Clock;

/// Advances nodal momenta.
#[doc(alias = "UpdateMomentaTask")]
pub fn update_momenta<D: Dim>(nodes: &mut NodalFields<D>, bcs: &GridBcs, clock: &Clock) {
    let dt = clock.dt;
    for (p, f) in nodes.momentum.iter_mut().zip(&nodes.force) {
        axpy::<D>(p, dt, f);
    }
    bcs.impose_after_update(nodes, dt);
}
