//! "Update Momenta": p⁺ = p + f Δt, then re-impose p⁺·n = m v_BC (changing f by the same
//! amount / Δt, so f = (p⁺ − p̂)/Δt still holds). On FMPM/XPIC steps of order k > 1 this BC
//! pass is skipped: the loop enforces the BCs on every increment instead
//! (`fmpm-algorithm-notes.md` §2.1 step 7, §12.2).

use crate::bcs::GridBcs;
use crate::dim::{axpy, Dim};
use crate::grid::NodalFields;
use crate::model::ParticleUpdate;
use crate::simulation::Clock;

/// Advances nodal momenta.
#[doc(alias = "UpdateMomentaTask")]
pub fn update_momenta<D: Dim>(
    nodes: &mut NodalFields<D>,
    bcs: &GridBcs,
    update: ParticleUpdate,
    clock: &Clock,
) {
    let dt = clock.dt;
    let force = &nodes.force;
    nodes
        .active_runs
        .update(&mut nodes.momentum, |i, p| axpy::<D>(p, dt, &force[i]));
    if update.order() <= 1 {
        bcs.impose_after_update(nodes, dt);
    }
}
