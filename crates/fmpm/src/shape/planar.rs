//! 2D separable windows a line of nodes per vector.
//!
//! In 2D an x line of a window holds W ≤ 4 nodes of a 2-vector nodal field: 2W ≤ 8 values,
//! one [`F64x8`] `[v0x v0y v1x v1y …]`, read with one masked load. Along a line S = s_k s_y and
//! G = (ds_k s_y, s_k ds_y), so a gather first sums the particle's lines weighted by s_y (or
//! ds_y), one multiply and one add per line for all its nodes and both components, and then
//! weights the nodes by s_k (or ds_k) once, with [`F64x8::pairs`] of the x row and one sum of
//! the even and of the odd lanes. A scatter adds s_k (c s_y) w to a line with one masked load,
//! two multiplies, one add and one masked store. The scalar forms spend two multiply-adds per
//! node and component on [f64; 2] values the compiler does not pair into vectors.
//!
//! The gathers add in another order than the per-node forms, so their results differ from
//! those by rounding (`extrapolate_grid_forces`'s and `update_particles`' line-form tests
//! bound the difference); the scatter forms each nodal term as the scalar form does.

use super::buffers::Lines;
use super::lanes::{F64x8, Lanes};
use crate::dim::{components_mut, Dim};
use crate::scatter::Disjoint;

/// The 2W values of the W nodes from node `first` on, of a 2-vector field given by its
/// components ([`crate::dim::components`]).
#[inline(always)]
fn line<const W: usize>(field: &[f64], first: usize) -> F64x8 {
    let start = 2 * first;
    match field[start..].first_chunk::<8>() {
        // Eight values loaded and the lanes beyond the line zeroed, except on the grid's last
        // nodes.
        Some(eight) => F64x8::load_first(eight, 2 * W),
        None => F64x8::load_prefix(&field[start..start + 2 * W]),
    }
}

/// Σ_i S_ip f_i at particle `p` for each of the `K` fields (given by their components), in 2D
/// on separable buffers of window width `W`.
#[inline(always)]
pub(crate) fn interpolate<D: Dim, const W: usize, const K: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    fields: [&[f64]; K],
) -> [[f64; 2]; K] {
    debug_assert_eq!(D::N, 2);
    let mut along = [F64x8::splat(0.0); K];
    for l in lines.of(p) {
        let sy = F64x8::splat(l.syz);
        for f in 0..K {
            along[f] = along[f] + line::<W>(fields[f], l.first) * sy;
        }
    }
    let s = F64x8::pairs(&lines.x_row(p).s);
    let mut out = [[0.0; 2]; K];
    for f in 0..K {
        out[f] = (along[f] * s).sum_pairs();
    }
    out
}

/// `[Σ_i v_i G_x,ip, Σ_i v_i G_y,ip]` at particle `p` (the columns of the in-plane velocity
/// gradient), in 2D on separable buffers of window width `W`; `velocity` by its components.
#[inline(always)]
pub(crate) fn gradient<D: Dim, const W: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    velocity: &[f64],
) -> [[f64; 2]; 2] {
    debug_assert_eq!(D::N, 2);
    let (mut along_sy, mut along_dsy) = (F64x8::splat(0.0), F64x8::splat(0.0));
    for l in lines.of(p) {
        let v = line::<W>(velocity, l.first);
        along_sy = along_sy + v * F64x8::splat(l.syz);
        along_dsy = along_dsy + v * F64x8::splat(l.dsy_sz);
    }
    let row = lines.x_row(p);
    [
        (along_sy * F64x8::pairs(&row.ds)).sum_pairs(),
        (along_dsy * F64x8::pairs(&row.s)).sum_pairs(),
    ]
}

/// q_i += S_ip (c w) for the nodes of particle `p`'s window, as s_k ((c s_y) w) per line, in 2D
/// on separable buffers of window width `W`.
///
/// # Safety
/// Must run inside [`crate::scatter::ScatterPlan::for_each`] with `q` over the grid's nodes,
/// so that no two particles visited at once share a node.
#[inline(always)]
pub(crate) unsafe fn spread<D: Dim, const W: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    c: f64,
    w: [f64; 2],
    q: &Disjoint<'_, D::Vector>,
) {
    debug_assert_eq!(D::N, 2);
    let (s, w) = (F64x8::pairs(&lines.x_row(p).s), F64x8::repeat_pair(w));
    for l in lines.of(p) {
        // SAFETY: the caller's contract.
        let q_line = components_mut::<D>(unsafe { q.get_line::<W>(l.first) });
        let sum = F64x8::load_prefix(q_line) + s * (w * F64x8::splat(c * l.syz));
        sum.store_prefix(q_line);
    }
}
