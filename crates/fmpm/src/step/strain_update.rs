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

/// L_p = Σ_i v_i ⊗ G_ip (3×3, zero beyond D; axisymmetric analyses add the hoop rate
/// Σ_i v_r,i (N/r)_ip as L_θθ).
///
/// In 3D on separable buffers the sum runs line by line: with a = Σ_k v_k s_k and
/// b = Σ_k v_k ds_k over a line, its part is (b s_yz, a ds_y s_z, a s_y ds_z) per velocity
/// component, two multiply-adds per component and node instead of three. In 2D the direct
/// form is as fast.
#[inline(always)]
pub(crate) fn velocity_gradient<D: Dim>(
    shapes: &ShapeBuffers<D>,
    p: usize,
    velocity: &[D::Vector],
) -> [[f64; 3]; 3] {
    let mut l = [[0.0; 3]; 3];
    match shapes.lines().filter(|_| D::N == 3) {
        Some(lines) => lines.visit(p, |line| {
            let (mut a, mut b) = (D::Vector::default(), D::Vector::default());
            for k in 0..line.width {
                let v = &velocity[line.first + k];
                for c in 0..D::N {
                    a[c] += v[c] * line.s[k];
                    b[c] += v[c] * line.ds[k];
                }
            }
            for c in 0..D::N {
                l[c][0] += b[c] * line.syz;
                l[c][1] += a[c] * line.dsy_sz;
                l[c][2 % D::N] += a[c] * line.sy_dsz;
            }
        }),
        None => {
            let axisymmetric = shapes.is_axisymmetric();
            shapes.visit(p, |n| {
                let v = &velocity[n.node];
                for a in 0..D::N {
                    for c in 0..D::N {
                        l[a][c] += v[a] * n.g[c];
                    }
                }
                if axisymmetric {
                    l[2][2] += v[0] * n.hoop;
                }
            });
        }
    }
    l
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
            let mut du = velocity_gradient(shapes, p, velocity);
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
