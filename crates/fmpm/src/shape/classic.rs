//! Classic (Dirac) MPM: linear grid shape functions evaluated at the particle point.
//!
//! S_i(ξ) = ½(1 + ξ_i ξ) along each axis, for the cell's own nodes only, which are always
//! included (even with S = 0). Sulsky, Chen & Schreyer, CMAME 118, 179–196 (1994);
//! `nairnmpm-behaviour.md` §4.

use crate::lanes::Lanes;

/// (s, ds/dξ) for the node at natural coordinate `node` (±1), of one particle or eight.
#[inline(always)]
pub fn weight<L: Lanes>(xi: L, node: L) -> (L, L) {
    let c = L::splat;
    (c(0.5) * (c(1.0) + node * xi), c(0.5) * node)
}
