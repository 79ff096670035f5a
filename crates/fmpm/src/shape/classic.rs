//! Classic (Dirac) MPM: linear grid shape functions evaluated at the particle point.
//!
//! S_i(ξ) = ½(1 + ξ_i ξ) along each axis, for the cell's own nodes only, which are always
//! included (even with S = 0). Sulsky, Chen & Schreyer, CMAME 118, 179–196 (1994);
//! `nairnmpm-behaviour.md` §4.

/// (s, ds/dξ) for the node at natural coordinate `node` (±1).
#[inline(always)]
pub fn weight(xi: f64, node: f64) -> (f64, f64) {
    (0.5 * (1.0 + node * xi), 0.5 * node)
}
