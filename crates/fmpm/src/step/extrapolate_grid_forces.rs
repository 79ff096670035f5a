//! "Extrapolate Grid Forces": f_i = Σ_p [−m_p σ̃_p·G_ip + S_ip F_p].
//!
//! σ̃ is the specific stress (σ/ρ0; specific Kirchhoff for hyperelastic materials), so m_p σ̃ =
//! V_p σ. In 2D only the in-plane components enter; axisymmetric analyses add the hoop force
//! −m_p σ̃_θθ (N/r)_ip to the radial component.

use crate::dim::Dim;
use crate::grid::NodalFields;
use crate::particles::voigt::*;
use crate::particles::ParticleSet;
use crate::scatter::{Disjoint, ScatterPlan};
use crate::shape::ShapeBuffers;

/// Scatters internal and particle external forces to the grid.
#[doc(alias = "GridForcesTask")]
pub fn extrapolate_grid_forces<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    plan: &ScatterPlan,
    nodes: &mut NodalFields<D>,
) {
    let force = Disjoint::new(&mut nodes.force);
    let axisymmetric = shapes.is_axisymmetric();
    plan.for_each(|p| {
        let m = particles.mass[p];
        let sig = &particles.stress[p];
        let fp = particles.external_force[p];
        shapes.visit(p, |n| {
            let (s_ip, g_ip) = (n.s, &n.g);
            // SAFETY: the scatter plan keeps concurrently visited particles node-disjoint.
            let f = unsafe { force.get(n.node) };
            if D::N == 2 {
                f[0] += -m * (sig[XX] * g_ip[0] + sig[XY] * g_ip[1]) + s_ip * fp[0];
                f[1] += -m * (sig[XY] * g_ip[0] + sig[YY] * g_ip[1]) + s_ip * fp[1];
                if axisymmetric {
                    // Hoop force −m σ̃_θθ (N/r)_ip on the radial component.
                    f[0] -= m * sig[ZZ] * n.hoop;
                }
            } else {
                let z = 2 % D::N;
                f[0] +=
                    -m * (sig[XX] * g_ip[0] + sig[XY] * g_ip[1] + sig[XZ] * g_ip[z]) + s_ip * fp[0];
                f[1] +=
                    -m * (sig[XY] * g_ip[0] + sig[YY] * g_ip[1] + sig[YZ] * g_ip[z]) + s_ip * fp[1];
                f[z] +=
                    -m * (sig[XZ] * g_ip[0] + sig[YZ] * g_ip[1] + sig[ZZ] * g_ip[z]) + s_ip * fp[z];
            }
        });
    });
}
