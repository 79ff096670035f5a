//! B2CPDI: quadratic B-spline grid functions sampled at the corners of the deformed particle
//! domain (the corners and weights are lCPDI's, `lcpdi.rs`).
//!
//! At a domain node with natural coordinate ξ_c in its cell, the candidate nodes along each
//! axis sit at ξ_i = −3, −1, 1, 3 (node offsets −1..2 from the cell's lower node); a node is
//! used when |t| < 3 on every axis, t = ξ_c − ξ_i, with the B2 factor
//! N = (3 − t²)/4 for |t| ≤ 1 and N = (3 − |t|)²/8 for 1 < |t| < 3
//! (3 nodes per axis, 2 when ξ_c = 0 exactly). Then S_ip = Σ_c w_c N_i(x_c) and
//! ∇S_ip = Σ_c g_c N_i(x_c) (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §1.5–1.6).
//!
//! A candidate beyond the padded grid (a domain node in the outer half of a border cell) is an
//! error: the domain has left the grid.
//!
//! Steffen, Kirby & Berzins, IJNME 76, 922–948 (2008) for the B2 grid functions; Sadeghirad,
//! Brannon & Burghardt, IJNME 86, 1435–1456 (2011) for CPDI.

use super::b2spline;
use super::cpdi::{AxisSamples, DomainNodeOutside};

/// Natural coordinates of the candidate nodes relative to the cell, and their node offsets.
const CANDIDATES: [(f64, isize); 4] = [(-3.0, -1), (-1.0, 0), (1.0, 1), (3.0, 2)];

/// The B2 factors along one axis at natural coordinate `xi` in cell `cell` (of `cells` on this
/// axis, nodes 0..=cells), with node offsets scaled by `stride`.
#[inline(always)]
pub(crate) fn axis_samples(
    xi: f64,
    cell: usize,
    cells: usize,
    stride: usize,
) -> Result<AxisSamples, DomainNodeOutside> {
    let mut s = AxisSamples::default();
    for &(node, off) in &CANDIDATES {
        if let Some((n, _)) = b2spline::weight(xi - node) {
            let i = cell as isize + off;
            if i < 0 || i > cells as isize {
                return Err(DomainNodeOutside);
            }
            s.push(i as usize * stride, n);
        }
    }
    Ok(s)
}
