//! "Extrapolate Grid Forces": f_i = Σ_p [−m_p σ̃_p·G_ip + S_ip F_p].
//!
//! σ̃ is the specific stress (σ/ρ0; specific Kirchhoff for hyperelastic materials), so m_p σ̃ =
//! V_p σ. In 2D only the in-plane components enter; axisymmetric analyses add the hoop force
//! −m_p σ̃_θθ (N/r)_ip to the radial component.

use crate::dim::Dim;
use crate::grid::NodalFields;
use crate::particles::voigt::*;
use crate::particles::ParticleSet;
use crate::prefetch::prefetch;
use crate::scatter::{Disjoint, ScatterPlan};
use crate::shape::{with_window_width, ShapeBuffers, ShapeReads};
use crate::tensor_storage::StoredStress;

/// Scatters internal and particle external forces to the grid.
#[doc(alias = "GridForcesTask")]
pub fn extrapolate_grid_forces<D: Dim>(
    particles: &ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    plan: &ScatterPlan,
    nodes: &mut NodalFields<D>,
) {
    let force = Disjoint::new(&mut nodes.force);
    // −m_p σ̃_p as a full 3×3 matrix (rows and columns beyond D unused) and F_p.
    let loads = |p: usize| {
        let (m, s) = (particles.mass[p], particles.stress[p].to_voigt());
        let sigma = [
            [s[XX], s[XY], s[XZ]],
            [s[XY], s[YY], s[YZ]],
            [s[XZ], s[YZ], s[ZZ]],
        ]
        .map(|row| row.map(|x| -m * x));
        (sigma, particles.external_force[p])
    };
    let ahead = |p| {
        shapes.prefetch(p, ShapeReads::WeightsAndGradients);
        prefetch(&particles.mass, p);
        prefetch(&particles.stress, p);
        prefetch(&particles.external_force, p);
    };
    match shapes.lines() {
        // On separable buffers:
        // f_k = σm·G_k + S_k F along a line is P ds_k + Q s_k, with P = σm[:,0] s_yz and
        // Q = σm[:,1] ds_y s_z + σm[:,2] s_y ds_z + F s_yz.
        Some(lines) => {
            with_window_width!(lines.width(), W => plan.for_each_prefetching(ahead, |p| {
                let force = force.local();
                let (sigma, fp) = loads(p);
                let lines_p = lines.of::<W>(p);
                let (s, ds) = lines_p.x_row();
                for line in lines_p {
                    let (mut pk, mut qk) = (D::Vector::default(), D::Vector::default());
                    for a in 0..D::N {
                        pk[a] = sigma[a][0] * line.syz;
                        qk[a] = sigma[a][1] * line.dsy_sz + fp[a] * line.syz;
                        if D::N == 3 {
                            qk[a] += sigma[a][2] * line.sy_dsz;
                        }
                    }
                    // SAFETY: the scatter plan keeps concurrently visited particles node-disjoint.
                    let f_line = unsafe { force.get_line::<W>(line.first) };
                    for k in 0..W {
                        let mut f = f_line[k];
                        for a in 0..D::N {
                            f[a] += pk[a] * ds[k] + qk[a] * s[k];
                        }
                        f_line[k] = f;
                    }
                }
            }))
        }
        None => {
            let axisymmetric = shapes.is_axisymmetric();
            plan.for_each_prefetching(ahead, |p| {
                let force = force.local();
                let (sigma, fp) = loads(p);
                shapes.visit(p, |n| {
                    // SAFETY: the scatter plan keeps concurrently visited particles
                    // node-disjoint.
                    let f = unsafe { force.get(n.node) };
                    // f_a = S F_a + Σ_b σ_ab G_b, written with the tensor's indices.
                    #[allow(clippy::needless_range_loop)]
                    for a in 0..D::N {
                        let mut fa = n.s * fp[a];
                        for b in 0..D::N {
                            fa += sigma[a][b] * n.g[b];
                        }
                        f[a] += fa;
                    }
                    if axisymmetric {
                        // Hoop force −m σ̃_θθ (N/r)_ip on the radial component.
                        f[0] += sigma[2][2] * n.hoop;
                    }
                });
            });
        }
    }
}

#[cfg(test)]
mod tests {
    //! The line forms (3D, separable buffers) of the force scatter and of the velocity
    //! gradient against the per-node forms on listed buffers of the same particles.

    use super::*;
    use crate::dim::{D2, D3};
    use crate::model::ShapeFunction;
    use crate::shape::scattered_particles;
    use crate::step::strain_update::velocity_gradient;

    fn check<D: Dim>(family: ShapeFunction) {
        let (grid, mut pts) = scattered_particles::<D>(60);
        for last in 0..pts.len() {
            let k = last as f64;
            let mut stress = [1.0, -2.0, 0.5, 0.3 * k, -0.7, 1.1].map(|s| s * 1e3);
            if D::N == 2 {
                // No out-of-plane shears in 2D.
                (stress[YZ], stress[XZ]) = (0.0, 0.0);
            }
            pts.stress[last] = D::Stress::from_voigt(&stress);
            pts.external_force[last] = D::from3([0.3, -0.2, 0.1]);
        }
        let mut plan = ScatterPlan::default();
        plan.build(&grid, &pts.cell, false);
        let velocity: Vec<D::Vector> = (0..grid.node_count())
            .map(|i| D::from3([(i % 7) as f64 - 3.0, (i % 5) as f64 * 0.5, (i % 3) as f64]))
            .collect();
        let mut forces = Vec::new();
        let mut gradients = Vec::new();
        for separable in [true, false] {
            let mut shapes = ShapeBuffers::with_layout(family, &grid, pts.len(), false, separable);
            shapes.compute(family.into(), &grid, &pts).unwrap();
            assert_eq!(shapes.lines().is_some(), separable);
            let mut nodes = NodalFields::<D>::new(grid.node_count());
            extrapolate_grid_forces(&pts, &shapes, &plan, &mut nodes);
            forces.push(nodes.force);
            gradients.push(
                (0..pts.len())
                    .map(|p| velocity_gradient(&shapes, p, &velocity))
                    .collect::<Vec<_>>(),
            );
        }
        let scale = forces[1]
            .iter()
            .flat_map(|f| f.as_ref())
            .fold(0.0, |m: f64, x| m.max(x.abs()));
        assert!(scale > 0.0);
        for (a, b) in forces[0].iter().zip(&forces[1]) {
            for d in 0..D::N {
                assert!(
                    (a[d] - b[d]).abs() <= 1e-13 * scale,
                    "{family:?}: {a:?} vs {b:?}"
                );
            }
        }
        for (a, b) in gradients[0].iter().zip(&gradients[1]) {
            for (ra, rb) in a.iter().zip(b) {
                for (x, y) in ra.iter().zip(rb) {
                    assert!((x - y).abs() <= 1e-12, "{family:?}: {a:?} vs {b:?}");
                }
            }
        }
    }

    #[test]
    fn line_forms_match_the_per_node_forms() {
        for family in crate::shape::TENSOR_FAMILIES {
            check::<D2>(family);
            check::<D3>(family);
        }
    }
}
