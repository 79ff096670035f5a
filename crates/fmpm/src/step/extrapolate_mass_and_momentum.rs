//! "Extrapolate Mass and Momentum": m_i = Σ_p S_ip m_p, p_i = Σ_p S_ip m_p v_p.
//!
//! A node is active when at least one particle includes it (Classic includes the cell's nodes
//! even where S = 0). The momentum is then copied to p̂, which post-force extrapolation restores.
//!
//! With velocity-gradient tracking the particle velocity is extrapolated as the affine field
//! v_p + L_p(x_i − x_p) (Jiang et al., "The affine particle-in-cell method", ACM TOG 34(4), 51
//! (2015); Wallstedt & Guilkey, CMES 19, 223–232 (2007)). x_p is taken as Σ_i S_ip x_i, which
//! every family reproduces exactly, so the re-extrapolation after the particles moved still uses
//! the start-of-step position the S belong to.

use crate::dim::{axpy, Dim};
use crate::grid::{NodalFields, RegularGrid};
use crate::particles::ParticleSet;
use crate::shape::ShapeBuffers;

/// Scatters mass and momentum to the grid and saves the momentum copy.
#[doc(alias = "MassAndMomentumTask")]
pub fn extrapolate_mass_and_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    grid: &RegularGrid<D>,
    nodes: &mut NodalFields<D>,
) {
    if !particles.velocity_gradient.is_empty() {
        for p in 0..particles.len() {
            let (node, s, _) = shapes.of(p);
            for (&i, &s_ip) in node.iter().zip(s) {
                let i = i as usize;
                nodes.mass[i] += s_ip * particles.mass[p];
                nodes.active[i] = true;
            }
        }
        affine_momentum(particles, shapes, grid, nodes);
        nodes.momentum_copy.copy_from_slice(&nodes.momentum);
        return;
    }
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
    grid: &RegularGrid<D>,
    nodes: &mut NodalFields<D>,
) {
    nodes.momentum.fill(D::Vector::default());
    if !particles.velocity_gradient.is_empty() {
        affine_momentum(particles, shapes, grid, nodes);
        return;
    }
    for p in 0..particles.len() {
        let (node, s, _) = shapes.of(p);
        let m_p = particles.mass[p];
        let v_p = particles.velocity[p];
        for (&i, &s_ip) in node.iter().zip(s) {
            axpy::<D>(&mut nodes.momentum[i as usize], s_ip * m_p, &v_p);
        }
    }
}

/// p_i += Σ_p S_ip m_p (v_p + L_p(x_i − x_p)), with x_p = Σ_i S_ip x_i.
fn affine_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    grid: &RegularGrid<D>,
    nodes: &mut NodalFields<D>,
) {
    for p in 0..particles.len() {
        let (node, s, _) = shapes.of(p);
        let mut x_p = D::Vector::default();
        for (&i, &s_ip) in node.iter().zip(s) {
            axpy::<D>(&mut x_p, s_ip, &grid.node_position(i as usize));
        }
        let m_p = particles.mass[p];
        let l = &particles.velocity_gradient[p];
        for (&i, &s_ip) in node.iter().zip(s) {
            let x_i = grid.node_position(i as usize);
            let mut v = particles.velocity[p];
            for a in 0..D::N {
                for b in 0..D::N {
                    v[a] += l[3 * a + b] * (x_i[b] - x_p[b]);
                }
            }
            axpy::<D>(&mut nodes.momentum[i as usize], s_ip * m_p, &v);
        }
    }
}
