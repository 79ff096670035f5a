//! The strain-update procedure shared by "Update Strains First" and "Update Strains Last":
//! L_p = Σ_i v_i ⊗ G_ip, Δu = L_p Δt_s, then the constitutive update of each particle.

use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::NodalFields;
use crate::materials::{Material, PointState};
use crate::particles::ParticleSet;
use crate::shape::ShapeBuffers;
use crate::simulation::Clock;
use rayon::prelude::*;

/// Fills `velocity` with p_i/m_i (zero where m_i = 0).
pub(crate) fn lumped_velocity<D: Dim>(nodes: &NodalFields<D>, velocity: &mut [D::Vector]) {
    velocity
        .par_iter_mut()
        .enumerate()
        .with_min_len(1024)
        .for_each(|(i, v)| *v = nodes.velocity(i));
}

/// Updates every particle's stress with grid velocity `v_i` over `dt_s`.
pub(crate) fn strain_update<D: Dim>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    velocity: &[D::Vector],
    materials: &[Material],
    def_grad_terms: usize,
    dt_s: f64,
    clock: &Clock,
    stage: &'static str,
) -> Result<(), RunError> {
    let ParticleSet {
        material,
        stress,
        pressure,
        def_grad,
        left_cauchy_green,
        jacobian,
        work_energy,
        ..
    } = particles;
    let axisymmetric = shapes.is_axisymmetric();
    (
        stress.par_iter_mut(),
        pressure.par_iter_mut(),
        def_grad.par_iter_mut(),
        left_cauchy_green.par_iter_mut(),
        jacobian.par_iter_mut(),
        work_energy.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .with_min_len(256)
        .try_for_each(|(p, (stress, pressure, f, b, j, w))| {
            let mut du = [[0.0; 3]; 3];
            shapes.visit(p, |n| {
                let v = &velocity[n.node];
                for a in 0..D::N {
                    for c in 0..D::N {
                        du[a][c] += v[a] * n.g[c];
                    }
                }
                if axisymmetric {
                    // Hoop rate Σ_i v_r,i (N/r)_ip.
                    du[2][2] += v[0] * n.hoop;
                }
            });
            for row in du.iter_mut() {
                for x in row.iter_mut() {
                    *x *= dt_s;
                }
            }
            // Each material touches only the fields it keeps (Type 1 has no B, J or P).
            match &materials[material[p] as usize] {
                Material::IsotropicElastic(m) => m.update_fields(&du, stress, f, w),
                other => {
                    let mut st = PointState {
                        stress: *stress,
                        pressure: *pressure,
                        def_grad: *f,
                        b: *b,
                        j: *j,
                        work: *w,
                    };
                    other.update(&du, &mut st, def_grad_terms);
                    *stress = st.stress;
                    *pressure = st.pressure;
                    *f = st.def_grad;
                    *b = st.b;
                    *j = st.j;
                    *w = st.work;
                }
            }
            if stress.iter().any(|s| !s.is_finite()) || !j.is_finite() {
                return Err(RunError::NonFinite {
                    particle: p + 1,
                    quantity: "stress",
                    step: clock.step,
                    time: clock.time,
                    stage,
                });
            }
            Ok(())
        })
}
