//! "Post Extrapolation": symmetry-plane zeroing of the momentum copy, and velocity BCs on p
//! when a strain update follows (USF, USAVG±).

use crate::bcs::GridBcs;
use crate::dim::Dim;
use crate::grid::NodalFields;
use crate::simulation::Method;

/// Zeroes p̂·n on symmetry-plane nodes (all methods), then imposes the velocity BCs on p when
/// the strain is updated first (`nairnmpm-behaviour.md` §5.3 step 3).
#[doc(alias = "PostExtrapolationTask")]
pub fn post_extrapolation<D: Dim>(nodes: &mut NodalFields<D>, bcs: &GridBcs, method: &Method) {
    bcs.zero_symmetry_copy(nodes);
    if method.strain_update.updates_first() {
        bcs.impose_on_momentum(nodes);
    }
}
