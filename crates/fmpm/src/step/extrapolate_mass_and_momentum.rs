//! "Extrapolate Mass and Momentum": m_i = Σ_p S_ip m_p, p_i = Σ_p S_ip m_p v_p.
//!
//! A node is active when at least one particle includes it (Classic includes the cell's nodes
//! even where S = 0). The momentum is then copied to p̂, which post-force extrapolation restores.

use crate::dim::{axpy, Dim};
use crate::grid::NodalFields;
use crate::particles::ParticleSet;
use crate::shape::ShapeBuffers;

/// Scatters mass and momentum to the grid and saves the momentum copy.
#[doc(alias = "MassAndMomentumTask")]
pub fn extrapolate_mass_and_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    nodes: &mut NodalFields<D>,
) {
    for p in 0..particles.len() {
        let (node, s, _) = shapes.of(p);
        let m_p = particles.mass[p];
        let v_p = particles.velocity[p];
        for (&i, &s_ip) in node.iter().zip(s) {
            let i = i as usize;
            let w = s_ip * m_p;
            nodes.mass[i] += w;
            axpy::<D>(&mut nodes.momentum[i], w, &v_p);
            nodes.active[i] = true;
        }
    }
    nodes.momentum_copy.copy_from_slice(&nodes.momentum);
}

/// Re-extrapolates momentum only, with the step's shape functions, keeping the masses
/// (the USAVG+/USL+ second extrapolation).
pub(crate) fn reextrapolate_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    nodes: &mut NodalFields<D>,
) {
    nodes.momentum.fill(D::Vector::default());
    for p in 0..particles.len() {
        let (node, s, _) = shapes.of(p);
        let m_p = particles.mass[p];
        let v_p = particles.velocity[p];
        for (&i, &s_ip) in node.iter().zip(s) {
            axpy::<D>(&mut nodes.momentum[i as usize], s_ip * m_p, &v_p);
        }
    }
}
