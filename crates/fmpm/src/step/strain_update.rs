//! The strain-update procedure shared by "Update Strains First" and "Update Strains Last":
//! L_p = Σ_i v_i ⊗ G_ip, Δu = L_p Δt_s, then the constitutive update of each particle.

use crate::dim::Dim;
use crate::error::{LowestParticle, RunError};
use crate::grid::NodalFields;
use crate::lanes::{
    entry_lanes, finite_lanes, quad_lanes, store_entry, store_quad, F64x4, F64x8, Lanes,
    LineVectors, Mask8, OCTET,
};
use crate::materials::{flatten, IsotropicElastic, Material, PlanarIncrement, PointState};
use crate::particles::ParticleSet;
use crate::shape::{line_nodes, with_window_width, Lines, ShapeBuffers, ShapeReads};
use crate::simulation::Clock;
use crate::tensor_storage::{
    PlanarDefGrad, PlanarStress, StoredDefGrad, StoredStress, TensorRunsMut,
};
use rayon::prelude::*;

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
        (Some(lines), Some(velocity)) => with_window_width!(lines.width(), W => {
            velocity_gradient_3d::<D, W>(&lines, p, velocity)
        }),
        (Some(lines), None) => with_window_width!(lines.width(), W => {
            velocity_gradient_on_lines::<D, W>(&lines, p, velocity)
        }),
        (None, _) => velocity_gradient_listed(shapes, p, velocity),
    }
}

/// [`velocity_gradient`] on separable buffers of window width `W`, three components at a
/// time: the 2D form, and in 3D the reference the four-lane [`velocity_gradient_3d`] is held to.
#[inline(always)]
fn velocity_gradient_on_lines<D: Dim, const W: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    velocity: &[D::Vector],
) -> [[f64; 3]; 3] {
    let mut l = [[0.0; 3]; 3];
    for line in lines.of::<W>(p) {
        let (mut a, mut b) = (D::Vector::default(), D::Vector::default());
        // SAFETY: a window line, on a nodal field.
        let v_line = unsafe { line_nodes::<_, W>(velocity, line.first) };
        let (s, ds) = (line.s, line.ds);
        for k in 0..W {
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
/// ([`F64x4`]): the same products and sums on the three lanes that count. The loops run to
/// the run-time width (= `W`): with `W` as their trip count the 3D passes were 20% slower.
#[inline(always)]
fn velocity_gradient_3d<D: Dim, const W: usize>(
    lines: &Lines<'_, D>,
    p: usize,
    velocity: &[[f64; 3]],
) -> [[f64; 3]; 3] {
    let width = lines.width();
    let zero = F64x4::splat(0.0);
    // Column j of L: Σ_lines (b, a, a) × (s_yz, ds_y s_z, s_y ds_z)_j, lanes the components.
    let mut column = [zero; 3];
    for line in lines.of::<W>(p) {
        let (mut a, mut b) = (zero, zero);
        let nodes = LineVectors::new(velocity, line.first, width);
        let (s, ds) = (line.s, line.ds);
        for k in 0..width {
            // SAFETY: k < the line's width.
            let v = unsafe { nodes.node(k) };
            a = a.add_product(v, F64x4::splat(s[k]));
            b = b.add_product(v, F64x4::splat(ds[k]));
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
        // L_ac += v_a G_c, written with the tensor's indices.
        #[allow(clippy::needless_range_loop)]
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

/// L_p of particle p, in one monomorphic form per buffer layout (and window width). A
/// trait rather than a closure: its method can be forced inline where a pass calls it in a
/// loop, which a closure's body cannot.
trait VelocityGradient: Sync {
    /// L_p.
    fn at(&self, p: usize) -> [[f64; 3]; 3];
}

/// [`velocity_gradient_3d`].
struct OnLines3d<'a, D: Dim, const W: usize> {
    lines: Lines<'a, D>,
    velocity: &'a [[f64; 3]],
}

/// [`velocity_gradient_on_lines`] on windows `W` nodes wide.
struct OnLines<'a, D: Dim, const W: usize> {
    lines: Lines<'a, D>,
    velocity: &'a [D::Vector],
}

/// [`velocity_gradient_listed`].
struct Listed<'a, D: Dim> {
    shapes: &'a ShapeBuffers<D>,
    velocity: &'a [D::Vector],
}

impl<D: Dim, const W: usize> VelocityGradient for OnLines3d<'_, D, W> {
    #[inline(always)]
    fn at(&self, p: usize) -> [[f64; 3]; 3] {
        velocity_gradient_3d::<D, W>(&self.lines, p, self.velocity)
    }
}

impl<D: Dim, const W: usize> VelocityGradient for OnLines<'_, D, W> {
    #[inline(always)]
    fn at(&self, p: usize) -> [[f64; 3]; 3] {
        velocity_gradient_on_lines::<D, W>(&self.lines, p, self.velocity)
    }
}

impl<D: Dim> VelocityGradient for Listed<'_, D> {
    #[inline(always)]
    fn at(&self, p: usize) -> [[f64; 3]; 3] {
        velocity_gradient_listed(self.shapes, p, self.velocity)
    }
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
    fn outcome(&self, first_bad: LowestParticle) -> Result<(), RunError> {
        match first_bad.lowest() {
            None => Ok(()),
            Some(p) => Err(RunError::NonFinite {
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
        // One copy of the pass per layout and window width (the type of the shape rows); in
        // 3D the gather's loops keep the run-time width as trip count: constant trip counts
        // made the 2D passes 10% faster and the 3D ones 20% slower.
        let velocity = self.velocity;
        match (self.shapes.lines(), D::as_3d(velocity)) {
            (Some(lines), Some(velocity)) => with_window_width!(lines.width(), W => {
                self.run_with(particles, OnLines3d::<D, W> { lines, velocity })
            }),
            (Some(lines), None) => with_window_width!(lines.width(), W => {
                self.run_with(particles, OnLines::<D, W> { lines, velocity })
            }),
            (None, _) => self.run_with(
                particles,
                Listed {
                    shapes: self.shapes,
                    velocity,
                },
            ),
        }
    }

    /// The pass with L_p from `gradient`, eight particles at a time, so that eight Type 1
    /// particles take their constitutive update together in eight-lane arithmetic
    /// ([`Self::update_planar_octet`], [`Self::update_solid_octet`]); other octets, and the
    /// last particles, one at a time.
    #[inline(always)]
    fn run_with(
        &self,
        particles: &mut ParticleSet<D>,
        gradient: impl VelocityGradient,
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
        let first_bad = LowestParticle::default();
        let failed = |p: usize| first_bad.flag(p);
        (
            stress.par_chunks_mut(OCTET),
            pressure.par_chunks_mut(OCTET),
            def_grad.par_chunks_mut(OCTET),
            left_cauchy_green.par_chunks_mut(OCTET),
            jacobian.par_chunks_mut(OCTET),
            work_energy.par_chunks_mut(OCTET),
        )
            .into_par_iter()
            .enumerate()
            .with_min_len(256 / OCTET)
            .for_each(|(octet, (stress, pressure, def_grad, b, j, work))| {
                let first = octet * OCTET;
                let materials = &material[first..first + stress.len()];
                if let Some(elastic) = self.octet_material(materials) {
                    let finite = match D::tensor_runs_mut(stress, def_grad) {
                        TensorRunsMut::Planar(stress, def_grad) => self
                            .update_planar_octet(elastic, &gradient, first, stress, def_grad, work),
                        TensorRunsMut::Full(stress, def_grad) => self
                            .update_solid_octet(elastic, &gradient, first, stress, def_grad, work),
                    };
                    if let Some(k) = finite.first_clear() {
                        failed(first + k);
                    }
                    return;
                }
                for (k, &m) in materials.iter().enumerate() {
                    let mut fields = PointFields {
                        stress: &mut stress[k],
                        pressure: &mut pressure[k],
                        def_grad: &mut def_grad[k],
                        b: &mut b[k],
                        j: &mut j[k],
                        work: &mut work[k],
                    };
                    if !self.update_one(&gradient, first + k, m, &mut fields) {
                        failed(first + k);
                    }
                }
            });
        self.outcome(first_bad)
    }

    /// L_p and the constitutive update of particle `p`; false when the new stress or J is not
    /// finite.
    #[inline(always)]
    fn update_one(
        &self,
        gradient: &impl VelocityGradient,
        p: usize,
        material: u32,
        fields: &mut PointFields<'_, D>,
    ) -> bool {
        self.shapes
            .prefetch_ahead(p, ShapeReads::WeightsAndGradients);
        self.update_point(gradient.at(p), material, fields)
    }

    /// The Type 1 material of a whole octet of particles that all have it, else `None`.
    #[inline(always)]
    fn octet_material(&self, materials: &[u32]) -> Option<&IsotropicElastic> {
        let (&first, rest) = materials.split_first()?;
        match &self.materials[first as usize] {
            Material::IsotropicElastic(m)
                if materials.len() == OCTET && rest.iter().all(|&x| x == first) =>
            {
                Some(m)
            }
            _ => None,
        }
    }

    /// The strain update of the eight 2D particles from `first` on, which share the Type 1
    /// material `elastic`: their L_p one by one, then Δu = L_p dt_s and
    /// [`IsotropicElastic::update_planar_lanes`] once in [`F64x8`] lanes, particle k in lane
    /// k (per particle the operations of the one-particle update, so the same bits). Lane k of
    /// the result is set when particle k's new stress is finite.
    #[inline(always)]
    fn update_planar_octet(
        &self,
        elastic: &IsotropicElastic,
        gradient: &impl VelocityGradient,
        first: usize,
        stress: &mut [PlanarStress],
        def_grad: &mut [PlanarDefGrad],
        work: &mut [f64],
    ) -> Mask8 {
        // L_xx, L_xy, L_yx, L_yy, L_zz.
        let l = self.octet_gradients(gradient, first, |l| {
            [l[0][0], l[0][1], l[1][0], l[1][1], l[2][2]]
        });
        let dt = F64x8::splat(self.dt_s);
        let [xx, xy, yx, yy] = quad_lanes(&l, 0).map(|l| l * dt);
        let du = PlanarIncrement {
            xx,
            xy,
            yx,
            yy,
            zz: entry_lanes(&l, 4) * dt,
        };
        let stress: &mut [PlanarStress; OCTET] = stress.try_into().expect(WHOLE);
        let def_grad: &mut [PlanarDefGrad; OCTET] = def_grad.try_into().expect(WHOLE);
        let mut s = quad_lanes(stress, 0);
        let [fxx, fxy, fyx, fyy] = quad_lanes(def_grad, 0);
        let mut f = [fxx, fxy, fyx, fyy, entry_lanes(def_grad, 4)];
        let work: &mut [f64; OCTET] = work.try_into().expect(WHOLE);
        let mut w = F64x8::from_array(*work);
        elastic.update_planar_lanes(&du, &mut s, &mut f, &mut w);
        store_quad(stress, 0, &s);
        store_quad(def_grad, 0, &[f[0], f[1], f[2], f[3]]);
        store_entry(def_grad, 4, f[4]);
        *work = w.to_array();
        finite_lanes(&s)
    }

    /// [`Self::update_planar_octet`] for eight 3D particles
    /// ([`IsotropicElastic::update_solid_lanes`]).
    #[inline(always)]
    fn update_solid_octet(
        &self,
        elastic: &IsotropicElastic,
        gradient: &impl VelocityGradient,
        first: usize,
        stress: &mut [[f64; 6]],
        def_grad: &mut [[f64; 9]],
        work: &mut [f64],
    ) -> Mask8 {
        let l = self.octet_gradients(gradient, first, flatten);
        let dt = F64x8::splat(self.dt_s);
        let [l0, l1, l2, l3] = quad_lanes(&l, 0).map(|l| l * dt);
        let [l4, l5, l6, l7] = quad_lanes(&l, 4).map(|l| l * dt);
        let du = [
            [l0, l1, l2],
            [l3, l4, l5],
            [l6, l7, entry_lanes(&l, 8) * dt],
        ];
        let stress: &mut [[f64; 6]; OCTET] = stress.try_into().expect(WHOLE);
        let def_grad: &mut [[f64; 9]; OCTET] = def_grad.try_into().expect(WHOLE);
        let [s0, s1, s2, s3] = quad_lanes(stress, 0);
        let mut s = [
            s0,
            s1,
            s2,
            s3,
            entry_lanes(stress, 4),
            entry_lanes(stress, 5),
        ];
        let [f0, f1, f2, f3] = quad_lanes(def_grad, 0);
        let [f4, f5, f6, f7] = quad_lanes(def_grad, 4);
        let mut f = [f0, f1, f2, f3, f4, f5, f6, f7, entry_lanes(def_grad, 8)];
        let work: &mut [f64; OCTET] = work.try_into().expect(WHOLE);
        let mut w = F64x8::from_array(*work);
        elastic.update_solid_lanes(&du, &mut s, &mut f, &mut w);
        store_quad(stress, 0, &[s[0], s[1], s[2], s[3]]);
        store_entry(stress, 4, s[4]);
        store_entry(stress, 5, s[5]);
        store_quad(def_grad, 0, &[f[0], f[1], f[2], f[3]]);
        store_quad(def_grad, 4, &[f[4], f[5], f[6], f[7]]);
        store_entry(def_grad, 8, f[8]);
        *work = w.to_array();
        finite_lanes(&s)
    }

    /// The `entries` of L_p that an update reads, of the eight particles from `first` on.
    #[inline(always)]
    fn octet_gradients<const N: usize>(
        &self,
        gradient: &impl VelocityGradient,
        first: usize,
        entries: impl Fn(&[[f64; 3]; 3]) -> [f64; N],
    ) -> [[f64; N]; OCTET] {
        let mut rows = [[0.0; N]; OCTET];
        for (k, row) in rows.iter_mut().enumerate() {
            self.shapes
                .prefetch_ahead(first + k, ShapeReads::WeightsAndGradients);
            *row = entries(&gradient.at(first + k));
        }
        rows
    }
}

/// What an octet's slices hold.
const WHOLE: &str = "an octet holds eight particles";

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::{D2, D3};
    use crate::model::{
        Analysis, LinearElastic, MaterialSpec, MooneyRivlin, ShapeFunction, UJOption,
    };
    use crate::particles::NewParticle;
    use crate::shape::{separable_lines, three_d_lines_and_field, TENSOR_FAMILIES};

    #[test]
    fn four_lane_3d_gradient_is_the_three_component_form_bit_for_bit() {
        for family in TENSOR_FAMILIES {
            let (shapes, count, velocity) = three_d_lines_and_field(family);
            let lines = shapes.lines().unwrap();
            for p in 0..count {
                let (four_lane, reference) = with_window_width!(lines.width(), W => (
                    velocity_gradient_3d::<D3, W>(&lines, p, &velocity),
                    velocity_gradient_on_lines::<D3, W>(&lines, p, &velocity),
                ));
                assert_eq!(
                    four_lane.map(|row| row.map(f64::to_bits)),
                    reference.map(|row| row.map(f64::to_bits)),
                    "{family:?}, particle {p}"
                );
            }
        }
    }

    /// Type 1 (two of them) and Type 8 materials for a 2D pass.
    fn mixed_materials(analysis: Analysis) -> Vec<Material> {
        let elastic = |name: &str, e: f64| {
            MaterialSpec::LinearElastic(LinearElastic {
                name: name.into(),
                rho: 1.5e-3,
                e,
                nu: 0.33,
                alpha: 0.0,
            })
        };
        let rubber = MaterialSpec::MooneyRivlin(MooneyRivlin {
            name: "rubber".into(),
            rho: 1e-3,
            g1: 2e5,
            g2: 0.0,
            k: 1e6,
            uj_option: UJOption::Default,
            alpha: 0.0,
        });
        [elastic("a", 1e6), elastic("b", 3e6), rubber]
            .iter()
            .map(|spec| Material::new(spec, analysis).unwrap())
            .collect()
    }

    /// Particles of `count` with varied stresses and deformation gradients, and materials by
    /// octet: whole octets of material 0, an octet that mixes 0 and 1, one of material 2.
    fn mixed_particles<D: Dim>(count: usize) -> ParticleSet<D> {
        let mut pts = ParticleSet::<D>::default();
        let planar = D::N == 2;
        for p in 0..count {
            pts.push(NewParticle {
                position: D::Vector::default(),
                velocity: D::Vector::default(),
                mass: 1.0,
                half_size: D::Vector::default(),
                thickness: 1.0,
                material: match p {
                    16..=23 => (p % 3 == 0) as u32,
                    32..=39 => 2,
                    _ => 0,
                },
                angle: 0.0,
                cell: 0,
                temperature: 0.0,
            });
            let v = |i: usize| ((p * 5 + i * 3) % 13) as f64 * 0.01 - 0.06;
            // No out-of-plane shears in 2D.
            let stress: [f64; 6] = std::array::from_fn(|c| {
                if planar && (c == 3 || c == 4) {
                    0.0
                } else {
                    1e2 * v(c)
                }
            });
            let def_grad: [f64; 9] = std::array::from_fn(|c| {
                if planar && [2, 5, 6, 7].contains(&c) {
                    0.0
                } else {
                    f64::from(u8::from(c % 4 == 0)) + 0.1 * v(6 + c)
                }
            });
            pts.stress[p] = D::Stress::from_voigt(&stress);
            pts.def_grad[p] = D::DefGrad::from_matrix(&def_grad);
            pts.work_energy[p] = v(15).abs();
        }
        pts
    }

    /// Runs the pass over [`mixed_particles`] and holds every particle to its own update
    /// through [`Material::update`], bit for bit.
    fn check_pass_against_each_particles_update<D: Dim>(
        shapes: &ShapeBuffers<D>,
        count: usize,
        velocity: &[D::Vector],
        analysis: Analysis,
    ) {
        // Seven whole octets or more, then a tail that takes the one-particle path.
        assert!(
            !count.is_multiple_of(OCTET) && count > 5 * OCTET,
            "{count} particles"
        );
        let clock = Clock {
            time: 0.0,
            step: 1,
            dt: 1e-4,
            max_time: 1.0,
        };
        let materials = mixed_materials(analysis);
        let pass = StrainPass {
            shapes,
            velocity,
            materials: &materials,
            def_grad_terms: 2,
            dt_s: 0.5 * clock.dt,
            clock: &clock,
            stage: "Update Strains First",
        };
        let mut pts = mixed_particles::<D>(count);
        let reference = mixed_particles::<D>(count);
        pass.run(&mut pts).unwrap();
        let bits = |x: &[f64]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for p in 0..count {
            let mut du = velocity_gradient(shapes, p, velocity);
            du.iter_mut().flatten().for_each(|x| *x *= pass.dt_s);
            let r = &reference;
            let mut st = PointState {
                stress: r.stress[p].to_voigt(),
                pressure: r.pressure[p],
                def_grad: r.def_grad[p].to_matrix(),
                b: r.left_cauchy_green[p],
                j: r.jacobian[p],
                work: r.work_energy[p],
            };
            materials[r.material[p] as usize].update(&du, &mut st, pass.def_grad_terms);
            let what = format!("{analysis:?}, particle {p}");
            let stress = D::Stress::from_voigt(&st.stress);
            let def_grad = D::DefGrad::from_matrix(&st.def_grad);
            assert_eq!(
                bits(pts.stress[p].as_ref()),
                bits(stress.as_ref()),
                "{what}"
            );
            assert_eq!(
                bits(pts.def_grad[p].as_ref()),
                bits(def_grad.as_ref()),
                "{what}"
            );
            assert_eq!(pts.work_energy[p].to_bits(), st.work.to_bits(), "{what}");
            assert_eq!(pts.jacobian[p].to_bits(), st.j.to_bits(), "{what}");
            assert_eq!(bits(&pts.left_cauchy_green[p]), bits(&st.b), "{what}");
        }
    }

    #[test]
    fn pass_in_octets_gives_each_particles_own_update_bit_for_bit_in_2d() {
        let (shapes, count, end) = separable_lines::<D2>(ShapeFunction::UGimp);
        let velocity: Vec<[f64; 2]> = (0..end)
            .map(|i| [(i % 7) as f64 * 30.0 - 90.0, (i % 5) as f64 * 20.0 - 40.0])
            .collect();
        for analysis in [
            Analysis::PlaneStrain,
            Analysis::PlaneStress,
            Analysis::Axisymmetric,
        ] {
            check_pass_against_each_particles_update(&shapes, count, &velocity, analysis);
        }
    }

    #[test]
    fn pass_in_octets_gives_each_particles_own_update_bit_for_bit_in_3d() {
        let (shapes, count, velocity) = three_d_lines_and_field(ShapeFunction::UGimp);
        let velocity: Vec<[f64; 3]> = velocity.iter().map(|v| v.map(|x| 30.0 * x)).collect();
        check_pass_against_each_particles_update(&shapes, count, &velocity, Analysis::ThreeD);
    }

    #[test]
    fn two_d_pass_reports_the_lowest_particle_whose_stress_is_not_finite() {
        let (shapes, count, end) = separable_lines::<D2>(ShapeFunction::UGimp);
        let velocity = vec![[1.0, -2.0]; end];
        let clock = Clock {
            time: 0.5,
            step: 7,
            dt: 1e-4,
            max_time: 1.0,
        };
        let materials = mixed_materials(Analysis::PlaneStrain);
        let pass = StrainPass {
            shapes: &shapes,
            velocity: &velocity,
            materials: &materials,
            def_grad_terms: 2,
            dt_s: clock.dt,
            clock: &clock,
            stage: "Update Strains Last",
        };
        // In a whole Type 1 octet, the mixed octet, and the one-particle tail.
        for bad in [[13, 58], [21, 45], [count - 1, count - 2]] {
            let mut pts = mixed_particles::<D2>(count);
            for p in bad {
                pts.stress[p].0[PlanarStress::XY] = f64::NAN;
            }
            match pass.run(&mut pts) {
                Err(RunError::NonFinite {
                    particle,
                    step: 7,
                    stage: "Update Strains Last",
                    ..
                }) => {
                    assert_eq!(particle, bad[0].min(bad[1]) + 1, "{bad:?}")
                }
                other => panic!("{bad:?}: {other:?}"),
            }
        }
    }
}
