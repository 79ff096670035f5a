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
use crate::grid::{par_copy, par_fill, NodalFields, RegularGrid};
use crate::particles::ParticleSet;
use crate::scatter::{Disjoint, ScatterPlan};
use crate::shape::ShapeBuffers;

/// Scatters mass and momentum to the grid and saves the momentum copy.
#[doc(alias = "MassAndMomentumTask")]
pub fn extrapolate_mass_and_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    grid: &RegularGrid<D>,
    plan: &ScatterPlan,
    nodes: &mut NodalFields<D>,
) {
    scatter_momentum(particles, shapes, grid, plan, nodes, true);
    par_copy(&mut nodes.momentum_copy, &nodes.momentum);
}

/// Re-extrapolates momentum only, with the step's shape functions, keeping the masses
/// (the USAVG+/USL+ second extrapolation).
pub(crate) fn reextrapolate_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    grid: &RegularGrid<D>,
    plan: &ScatterPlan,
    nodes: &mut NodalFields<D>,
) {
    par_fill(&mut nodes.momentum, D::Vector::default());
    scatter_momentum(particles, shapes, grid, plan, nodes, false);
}

/// p_i += Σ_p S_ip m_p v_p (the affine v_p + L_p(x_i − x_p) with velocity-gradient tracking,
/// x_p = Σ_i S_ip x_i); with `with_mass` also m_i += Σ_p S_ip m_p and the active flags.
fn scatter_momentum<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    grid: &RegularGrid<D>,
    plan: &ScatterPlan,
    nodes: &mut NodalFields<D>,
    with_mass: bool,
) {
    let mass = Disjoint::new(&mut nodes.mass);
    let momentum = Disjoint::new(&mut nodes.momentum);
    let active = Disjoint::new(&mut nodes.active);
    let affine = !particles.velocity_gradient.is_empty();
    plan.for_each(|p| {
        let (mass, momentum, active) = (mass.local(), momentum.local(), active.local());
        let m_p = particles.mass[p];
        let v_p = particles.velocity[p];
        // The velocity extrapolated to node i: v_p, or the affine field at x_i.
        let affine_at = |x_p: &D::Vector, i: usize| {
            let l = &particles.velocity_gradient[p];
            let x_i = grid.node_position(i);
            let mut v = v_p;
            for a in 0..D::N {
                for b in 0..D::N {
                    v[a] += l[3 * a + b] * (x_i[b] - x_p[b]);
                }
            }
            v
        };
        let mut x_p = D::Vector::default();
        if affine {
            shapes.visit(p, |n| axpy::<D>(&mut x_p, n.s, &grid.node_position(n.node)));
        }
        // SAFETY (all three closures): the scatter plan visits particles so that no two
        // running at once share a node (see `crate::scatter`).
        match (affine, with_mass) {
            (false, true) => shapes.visit(p, |n| unsafe {
                let w = n.s * m_p;
                axpy::<D>(momentum.get(n.node), w, &v_p);
                *mass.get(n.node) += w;
                *active.get(n.node) |= n.included;
            }),
            (false, false) => shapes.visit(p, |n| unsafe {
                axpy::<D>(momentum.get(n.node), n.s * m_p, &v_p);
            }),
            (true, _) => shapes.visit(p, |n| unsafe {
                let w = n.s * m_p;
                axpy::<D>(momentum.get(n.node), w, &affine_at(&x_p, n.node));
                if with_mass {
                    *mass.get(n.node) += w;
                    *active.get(n.node) |= n.included;
                }
            }),
        }
    });
}
