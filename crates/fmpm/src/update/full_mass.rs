//! The FMPM(k)/XPIC(k) loop: the revised (2026) recursion for the k-term approximation of the
//! full mass matrix inverse.
//!
//! v(k) = Σ_{ℓ=1}^{k} Δv(ℓ), Δv(ℓ) = Δv(ℓ−1) − S⁺S Δv(ℓ−1), with
//! (S⁺S Δv)_i = Σ_p (M_p S_pi/m_i) Σ_j S_pj Δv_j computed node → particle → node.
//! Every increment ℓ ≥ 2 is zeroed in each constrained direction before it is added and before
//! it feeds order ℓ+1, so constrained nodes keep their prescribed velocity exactly for any k; in
//! the particle pass the removed momentum is booked as BC reaction (§5, §12.4 of
//! `fmpm-algorithm-notes.md`).

use crate::bcs::GridBcs;
use crate::dim::{axpy, Dim};
use crate::grid::NodalFields;
use crate::shape::ShapeBuffers;
use rayon::prelude::*;

/// Runs orders 2..=`order` of the loop. On entry `increment` holds Δv(1) and `total` the
/// running sum; on exit `total` holds the result. `particle_w` and `correction` are scratch.
/// `reaction_dt` is `Some(Δt)` in the particle pass, where zeroed momentum counts as reaction.
#[allow(clippy::too_many_arguments)]
pub(crate) fn full_mass_loop<D: Dim>(
    order: usize,
    shapes: &ShapeBuffers<D>,
    particle_mass: &[f64],
    nodes: &NodalFields<D>,
    bcs: &mut GridBcs,
    increment: &mut [D::Vector],
    total: &mut [D::Vector],
    particle_w: &mut [D::Vector],
    correction: &mut [D::Vector],
    reaction_dt: Option<f64>,
) {
    for _ in 2..=order {
        // w_p = Σ_j S_pj Δv_j
        let inc: &[D::Vector] = increment;
        particle_w
            .par_iter_mut()
            .enumerate()
            .with_min_len(512)
            .for_each(|(p, w)| {
                let (node, s, _) = shapes.of(p);
                let mut sum = D::Vector::default();
                for (&j, &s_pj) in node.iter().zip(s) {
                    axpy::<D>(&mut sum, s_pj, &inc[j as usize]);
                }
                *w = sum;
            });
        // q_i = Σ_p M_p S_pi w_p (divided by m_i below); serial for a fixed summation order.
        correction.fill(D::Vector::default());
        for (p, w) in particle_w.iter().enumerate() {
            let (node, s, _) = shapes.of(p);
            let m_p = particle_mass[p];
            for (&i, &s_pi) in node.iter().zip(s) {
                axpy::<D>(&mut correction[i as usize], m_p * s_pi, w);
            }
        }
        for i in 0..increment.len() {
            if nodes.active[i] && nodes.mass[i] != 0.0 {
                let inv_m = 1.0 / nodes.mass[i];
                axpy::<D>(&mut increment[i], -inv_m, &correction[i]);
            }
        }
        bcs.zero_increment(nodes, increment, reaction_dt);
        for (t, dv) in total.iter_mut().zip(increment.iter()) {
            axpy::<D>(t, 1.0, dv);
        }
    }
}
