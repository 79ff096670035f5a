//! Global-archive quantities, in the engine's consistent units (`nairnmpm-behaviour.md` §7.2).
//!
//! Sums run over the particles the filter selects; means are weighted by the current volume
//! V_p = J_p m_p/ρ0. Output layers scale the values to their archive units.

use crate::dim::Dim;
use crate::model::{GlobalQuantity, QuantityFilter};
use crate::simulation::{ResolvedQuantity, Simulation};
use crate::strain::biot_strain;
use crate::tensor_storage::{StoredDefGrad, StoredStress};

impl<D: Dim> Simulation<D> {
    /// The value of one global column now.
    pub fn global_value(&self, q: &ResolvedQuantity) -> f64 {
        let pts = &self.particles;
        let selected = |p: usize| -> bool {
            match (q.particle, q.spec.filter) {
                (Some(only), _) => p == only,
                (None, QuantityFilter::Material(m)) => pts.material[p] as usize == m,
                _ => true,
            }
        };
        let volume = |p: usize| pts.volume(p, self.material_of(p).density());
        let sum = |f: &dyn Fn(usize) -> f64| -> f64 {
            (0..pts.len()).filter(|&p| selected(p)).map(f).sum()
        };
        let mean = |f: &dyn Fn(usize) -> f64| -> f64 {
            let v = sum(&volume);
            if v > 0.0 {
                sum(&|p| volume(p) * f(p)) / v
            } else {
                0.0
            }
        };
        match q.spec.quantity {
            GlobalQuantity::KineticEnergy => sum(&|p| {
                let v = &pts.velocity[p];
                0.5 * pts.mass[p] * (0..D::N).map(|k| v[k] * v[k]).sum::<f64>()
            }),
            GlobalQuantity::StrainEnergy | GlobalQuantity::WorkEnergy => {
                sum(&|p| pts.mass[p] * pts.work_energy[p])
            }
            GlobalQuantity::Velocity(k) => mean(&|p| pts.velocity[p][k]),
            GlobalQuantity::Displacement(k) => {
                mean(&|p| pts.position[p][k] - pts.initial_position[p][k])
            }
            GlobalQuantity::Stress(k) => {
                // Σ m σ̃ / Σ V: the volume-weighted mean Cauchy stress.
                let v = sum(&volume);
                if v > 0.0 {
                    sum(&|p| pts.mass[p] * pts.stress[p].to_voigt()[k]) / v
                } else {
                    0.0
                }
            }
            GlobalQuantity::Strain(k) => mean(&|p| {
                let e = biot_strain(&pts.def_grad[p].to_matrix(), D::N == 2);
                if k >= 3 {
                    2.0 * e[k]
                } else {
                    e[k]
                }
            }),
            GlobalQuantity::Reaction(k) => match q.spec.filter {
                QuantityFilter::BcId(id) => self.bcs.total_reaction(k, |bc| bc.id == id),
                QuantityFilter::Material(id) => self.bcs.total_reaction(k, |bc| bc.id == id as i32),
                _ => self.bcs.total_reaction(k, |_| true),
            },
            // The coefficients the next step will use, at the row time (notes §12.6).
            GlobalQuantity::GridAlpha => self.damping.grid_alpha(self.clock.time),
            GlobalQuantity::ParticleAlpha => self.damping.particle_alpha(self.clock.time),
            GlobalQuantity::GridKineticEnergy => crate::damping::grid_kinetic_energy(&self.nodes).0,
        }
    }

    /// Cauchy stress of particle `p` (Voigt): ρ0 σ̃ / J.
    pub fn cauchy_stress(&self, p: usize) -> [f64; 6] {
        let rho = self.material_of(p).density();
        let j = self.particles.jacobian[p];
        let mut s = self.particles.stress[p].to_voigt();
        for v in s.iter_mut() {
            *v *= rho / j;
        }
        s
    }
}
