//! The strain-update procedure shared by "Update Strains First" and "Update Strains Last":
//! L_p = Σ_i v_i ⊗ G_ip, Δu = L_p Δt_s, then the constitutive update of each particle.

use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::NodalFields;
use crate::lanes::{F64x4, LineVectors};
use crate::materials::{Material, PointState};
use crate::particles::ParticleSet;
use crate::shape::{with_window_width, Lines, ShapeBuffers};
use crate::simulation::Clock;
use crate::tensor_storage::{StoredDefGrad, StoredStress};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Sets `velocity` to p_i/m_i on the active nodes (zero where m_i = 0; zero already on the
/// others).
pub(crate) fn lumped_velocity<D: Dim>(nodes: &NodalFields<D>, velocity: &mut [D::Vector]) {
    nodes
        .active_runs
        .update(velocity, |i, v| *v = nodes.velocity(i));
}

/// L_p = Σ_i v_i ⊗ G_ip (3×3, zero beyond D; axisymmetric analyses add the hoop rate
/// Σ_i v_r,i (N/r)_ip as L_θθ).
///
/// On separable buffers the sum runs line by line: with a = Σ_k v_k s_k and
/// b = Σ_k v_k ds_k over a line, its part is (b s_yz, a ds_y s_z, a s_y ds_z) per velocity
/// component, two multiply-adds per component and node instead of D + 1.
#[inline(always)]
pub(crate) fn velocity_gradient<D: Dim>(
    shapes: &ShapeBuffers<D>,
    p: usize,
    velocity: &[D::Vector],
) -> [[f64; 3]; 3] {
    match (shapes.lines(), D::as_3d(velocity)) {
        (Some(lines), Some(velocity)) => velocity_gradient_3d(&lines, lines.width(), p, velocity),
        (Some(lines), None) => velocity_gradient_on_lines(&lines, lines.width(), p, velocity),
        (None, _) => velocity_gradient_listed(shapes, p, velocity),
    }
}

/// [`velocity_gradient`] on separable buffers of window width `width`, three components at a
/// time: the 2D form, and in 3D the reference the four-lane [`velocity_gradient_3d`] is held to.
#[inline(always)]
fn velocity_gradient_on_lines<D: Dim>(
    lines: &Lines<'_, D>,
    width: usize,
    p: usize,
    velocity: &[D::Vector],
) -> [[f64; 3]; 3] {
    let mut l = [[0.0; 3]; 3];
    for line in lines.of(p) {
        let (mut a, mut b) = (D::Vector::default(), D::Vector::default());
        let v_line = &velocity[line.first..line.first + width];
        let (s, ds) = (*line.s, *line.ds);
        for k in 0..width {
            let v = &v_line[k];
            for c in 0..D::N {
                a[c] += v[c] * s[k];
                b[c] += v[c] * ds[k];
            }
        }
        for c in 0..D::N {
            l[c][0] += b[c] * line.syz;
            l[c][1] += a[c] * line.dsy_sz;
            // In 2D s_y ds_z = 0: the product would only lengthen the add chain of L_c0.
            if D::N == 3 {
                l[c][2] += a[c] * line.sy_dsz;
            }
        }
    }
    l
}

/// [`velocity_gradient_on_lines`] in 3D, each node's velocity in one four-lane register
/// ([`F64x4`]): the same products and sums on the three lanes that count.
#[inline(always)]
fn velocity_gradient_3d<D: Dim>(
    lines: &Lines<'_, D>,
    width: usize,
    p: usize,
    velocity: &[[f64; 3]],
) -> [[f64; 3]; 3] {
    let zero = F64x4::splat(0.0);
    // Column j of L: Σ_lines (b, a, a) × (s_yz, ds_y s_z, s_y ds_z)_j, lanes the components.
    let mut column = [zero; 3];
    for line in lines.of(p) {
        let (mut a, mut b) = (zero, zero);
        let nodes = LineVectors::new(velocity, line.first, width);
        for k in 0..width {
            let v = nodes.node(k);
            a = a.add_product(v, F64x4::splat(line.s[k]));
            b = b.add_product(v, F64x4::splat(line.ds[k]));
        }
        column[0] = column[0].add_product(b, F64x4::splat(line.syz));
        column[1] = column[1].add_product(a, F64x4::splat(line.dsy_sz));
        column[2] = column[2].add_product(a, F64x4::splat(line.sy_dsz));
    }
    let [gx, gy, gz] = column.map(F64x4::xyz);
    std::array::from_fn(|c| [gx[c], gy[c], gz[c]])
}

/// [`velocity_gradient`] on listed buffers.
#[inline(always)]
fn velocity_gradient_listed<D: Dim>(
    shapes: &ShapeBuffers<D>,
    p: usize,
    velocity: &[D::Vector],
) -> [[f64; 3]; 3] {
    let mut l = [[0.0; 3]; 3];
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
    l
}

/// The fields one strain update may write, of one particle.
struct PointFields<'a, D: Dim> {
    stress: &'a mut D::Stress,
    pressure: &'a mut f64,
    def_grad: &'a mut D::DefGrad,
    b: &'a mut [f64; 6],
    j: &'a mut f64,
    work: &'a mut f64,
}

/// What every particle's strain update shares.
#[derive(Clone, Copy)]
pub(crate) struct StrainPass<'a, D: Dim> {
    /// The step's shape functions.
    pub shapes: &'a ShapeBuffers<D>,
    /// Grid velocity v_i.
    pub velocity: &'a [D::Vector],
    /// The materials, by index.
    pub materials: &'a [Material],
    /// Terms of the deformation-gradient series (Type 8).
    pub def_grad_terms: usize,
    /// The strain increment's time step.
    pub dt_s: f64,
    /// For error messages.
    pub clock: &'a Clock,
    /// The stage name for error messages.
    pub stage: &'static str,
}

impl<D: Dim> StrainPass<'_, D> {
    /// Δu = L_p dt_s and the constitutive update of particle `p`; false when the new stress
    /// or J is not finite.
    #[inline(always)]
    fn update_point(
        &self,
        mut du: [[f64; 3]; 3],
        material: u32,
        fields: &mut PointFields<'_, D>,
    ) -> bool {
        for row in du.iter_mut() {
            for x in row.iter_mut() {
                *x *= self.dt_s;
            }
        }
        let x = fields;
        // Each material touches only the fields it keeps (Type 1 has no B, J or P, so its J
        // stays the finite one it started with and is not read: one stream fewer).
        match &self.materials[material as usize] {
            Material::IsotropicElastic(m) => {
                m.update_stored(&du, D::tensors_mut(x.stress, x.def_grad), x.work);
                x.stress.is_finite()
            }
            other => {
                let mut st = PointState {
                    stress: x.stress.to_voigt(),
                    pressure: *x.pressure,
                    def_grad: x.def_grad.to_matrix(),
                    b: *x.b,
                    j: *x.j,
                    work: *x.work,
                };
                other.update(&du, &mut st, self.def_grad_terms);
                *x.stress = D::Stress::from_voigt(&st.stress);
                *x.pressure = st.pressure;
                *x.def_grad = D::DefGrad::from_matrix(&st.def_grad);
                *x.b = st.b;
                *x.j = st.j;
                *x.work = st.work;
                x.stress.is_finite() && x.j.is_finite()
            }
        }
    }

    /// The error for the lowest-numbered particle whose update failed, if any.
    fn outcome(&self, first_bad: AtomicUsize) -> Result<(), RunError> {
        match first_bad.into_inner() {
            usize::MAX => Ok(()),
            p => Err(RunError::NonFinite {
                particle: p + 1,
                quantity: "stress",
                step: self.clock.step,
                time: self.clock.time,
                stage: self.stage,
            }),
        }
    }

    /// Updates every particle's stress, in parallel in particle order.
    pub fn run(&self, particles: &mut ParticleSet<D>) -> Result<(), RunError> {
        // One copy of the pass per layout and, in 2D, window width: constant trip counts for
        // the gather's loops made the 2D passes 10% faster and the 3D ones 20% slower.
        let velocity = self.velocity;
        match (self.shapes.lines(), D::as_3d(velocity)) {
            (Some(lines), Some(velocity)) => self.run_with(particles, |p| {
                velocity_gradient_3d(&lines, lines.width(), p, velocity)
            }),
            (Some(lines), None) => with_window_width!(lines.width(), W => {
                self.run_with(particles, |p| velocity_gradient_on_lines(&lines, W, p, velocity))
            }),
            (None, _) => self.run_with(particles, |p| {
                velocity_gradient_listed(self.shapes, p, velocity)
            }),
        }
    }

    /// The pass with L_p from `gradient(p)`.
    #[inline(always)]
    fn run_with(
        &self,
        particles: &mut ParticleSet<D>,
        gradient: impl Fn(usize) -> [[f64; 3]; 3] + Sync,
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
        let first_bad = AtomicUsize::new(usize::MAX);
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
            .for_each(|(p, (stress, pressure, def_grad, b, j, work))| {
                let mut fields = PointFields {
                    stress,
                    pressure,
                    def_grad,
                    b,
                    j,
                    work,
                };
                self.shapes.prefetch_ahead(p);
                if !self.update_point(gradient(p), material[p], &mut fields) {
                    first_bad.fetch_min(p, Ordering::Relaxed);
                }
            });
        self.outcome(first_bad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::{three_d_lines_and_field, TENSOR_FAMILIES};

    #[test]
    fn four_lane_3d_gradient_is_the_three_component_form_bit_for_bit() {
        for family in TENSOR_FAMILIES {
            let (shapes, count, velocity) = three_d_lines_and_field(family);
            let lines = shapes.lines().unwrap();
            for p in 0..count {
                let four_lane = velocity_gradient_3d(&lines, lines.width(), p, &velocity);
                let reference = velocity_gradient_on_lines(&lines, lines.width(), p, &velocity);
                assert_eq!(
                    four_lane.map(|row| row.map(f64::to_bits)),
                    reference.map(|row| row.map(f64::to_bits)),
                    "{family:?}, particle {p}"
                );
            }
        }
    }
}
