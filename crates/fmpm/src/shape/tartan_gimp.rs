//! Tartan GIMP: undeformed GIMP (uGIMP) on a grid of unequal cells.
//!
//! The linear hat of each node, averaged over a particle domain that does not deform:
//! S_i = (1/2ℓ)∫ N_i over [ξ − ℓ, ξ + ℓ], in the natural coordinates of the particle's own cell
//! (width 2), where the neighbouring cells have natural widths d0 = 2h_left/h and
//! d2 = 2h_right/h. With ∂S/∂x = G/h (G below) and ℓ the particle's natural half-width in its
//! current cell (ℓ = 2·l/h for the constant physical half-size l, spec §2.6):
//! * far-left node (ξ_i = −3), a = ℓ − ξ − 1 > 0: S = a²/(4 d0 ℓ), G = −a/(d0 ℓ)
//! * left node (−1), u = ξ + 1: u < ℓ: S = [d0(8ℓ − (ℓ + u)²) − 2(ℓ − u)²]/(8 d0 ℓ),
//!   G = [2(ℓ − u) − d0(ℓ + u)]/(2 d0 ℓ); ℓ ≤ u < 2 − ℓ: S = 1 − u/2, G = −1;
//!   otherwise S = (2 + ℓ − u)²/(8ℓ), G = −(2 + ℓ − u)/(2ℓ)
//! * right node (+1), w = ξ − 1: w < −2 + ℓ: S = (2 + ℓ + w)²/(8ℓ), G = (2 + ℓ + w)/(2ℓ);
//!   −2 + ℓ ≤ w < −ℓ: S = 1 + w/2, G = 1; otherwise
//!   S = [d2(8ℓ − (ℓ − w)²) − 2(ℓ + w)²]/(8 d2 ℓ), G = [d2(ℓ − w) − 2(ℓ + w)]/(2 d2 ℓ)
//! * far-right node (+3), a = ℓ + ξ − 1 > 0: S = a²/(4 d2 ℓ), G = a/(d2 ℓ)
//!
//! With d0 = d2 = 2 these are the regular uGIMP weights; the left and right nodes are always
//! included. S_ip is the tensor product over the axes. NairnMPM uses this form in every cell of
//! a tartan grid, and (3D) divides the z gradient by the cell's y size
//! ([`TartanAxes::z_gradient_uses_y_size`](crate::grid::TartanAxes)). A particle must be no
//! wider than its cell and its neighbours (ℓ ≤ 1, ℓ ≤ d0/2, ℓ ≤ d2/2), which
//! [`RegularGrid::particle_fits`] checks; then at most three nodes per axis are included.
//!
//! Bardenhagen & Kober, "The generalized interpolation material point method", CMES 5,
//! 477–496 (2004); `nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.8.

use super::{tensor_product, AxisWeights, ParticleDomain};
use crate::dim::Dim;
use crate::grid::{RegularGrid, TartanAxes};

/// 1D weights at natural coordinate `xi` for natural half-width `ell` ≤ 1 and neighbour
/// natural widths `d0` (left) and `d2` (right); `ds` is dS/dξ = G/2.
#[inline(always)]
pub fn axis_weights(xi: f64, ell: f64, d0: f64, d2: f64) -> AxisWeights {
    let mut w = AxisWeights::default();
    let a = ell - xi - 1.0;
    if a > 0.0 {
        w.push(-1, a * a / (4.0 * d0 * ell), -0.5 * a / (d0 * ell));
    }
    let u = xi + 1.0;
    let (s, g) = if u < ell {
        let (p, m) = (ell + u, ell - u);
        (
            (d0 * (8.0 * ell - p * p) - 2.0 * m * m) / (8.0 * d0 * ell),
            (2.0 * m - d0 * p) / (2.0 * d0 * ell),
        )
    } else if u < 2.0 - ell {
        (1.0 - 0.5 * u, -1.0)
    } else {
        let b = 2.0 + ell - u;
        (b * b / (8.0 * ell), -b / (2.0 * ell))
    };
    w.push(0, s, 0.5 * g);
    let v = xi - 1.0;
    let (s, g) = if v < -2.0 + ell {
        let b = 2.0 + ell + v;
        (b * b / (8.0 * ell), b / (2.0 * ell))
    } else if v < -ell {
        (1.0 + 0.5 * v, 1.0)
    } else {
        let (p, m) = (ell + v, ell - v);
        (
            (d2 * (8.0 * ell - m * m) - 2.0 * p * p) / (8.0 * d2 * ell),
            (d2 * m - 2.0 * p) / (2.0 * d2 * ell),
        )
    };
    w.push(1, s, 0.5 * g);
    let a = ell + xi - 1.0;
    if a > 0.0 {
        w.push(2, a * a / (4.0 * d2 * ell), 0.5 * a / (d2 * ell));
    }
    w
}

/// One particle's nodes, S and G on a tartan grid; returns the node count.
#[inline]
pub fn particle_shape<D: Dim>(
    grid: &RegularGrid<D>,
    tartan: &TartanAxes,
    particle: &ParticleDomain<'_, D>,
    nodes: &mut [u32],
    s_out: &mut [f64],
    g_out: &mut [D::Vector],
) -> usize {
    let x = particle.position;
    let idx = grid
        .cell_of(x)
        .unwrap_or_else(|| grid.cell_indices(particle.cell));
    let mut axes = [AxisWeights::default(); 3];
    let mut h = [0.0; 3];
    for a in 0..D::N {
        let xs = &grid.axis_nodes[a];
        let i = idx[a];
        let (lo, hi) = (xs[i], xs[i + 1]);
        let ha = hi - lo;
        // Particles never sit in edge cells, so both neighbours exist.
        let left = if i > 0 { lo - xs[i - 1] } else { ha };
        let right = if i + 2 < xs.len() { xs[i + 2] - hi } else { ha };
        let xi = (2.0 * x[a] - lo - hi) / ha;
        let ell = (2.0 * particle.half_size[a] / ha).min(1.0);
        axes[a] = axis_weights(xi, ell, 2.0 * left / ha, 2.0 * right / ha);
        h[a] = ha;
    }
    let mut scale = [0.0; 3];
    for a in 0..D::N {
        scale[a] = 2.0 / h[a];
    }
    if D::N == 3 && tartan.z_gradient_uses_y_size {
        scale[2] = 2.0 / h[1];
    }
    tensor_product::<D>(grid, &idx, &axes, &scale, nodes, s_out, g_out)
}
