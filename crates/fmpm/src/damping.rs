//! Grid and particle damping at run time: the coefficients each step uses, and the feedback
//! (Nosé–Hoover-type) update.
//!
//! Damping acts only in the particle update (`crate::update`): nodal momenta and forces are
//! never damped. Both coefficients of step n are evaluated at its start time t_n:
//! α_g = α_g,simple(t_n) + α_g,fb and α_p = α_p,simple(t_n) + α_p,fb, where a material
//! `PDamping` replaces the whole α_p of its particles. After the custom tasks of step n the
//! feedback parts advance by explicit Euler from the grid kinetic energy K = Σ ½|p_i|²/m_i and
//! mass M = Σ m_i: α_fb ← clamp(α_fb + 2 g (K − K_T(t_n)) Δt/M, 0, α_max)
//! (`fmpm-algorithm-notes.md` §6, §12.6; Nairn, GIMP theory notes §2.3).

use crate::dim::{dot, Dim};
use crate::grid::NodalFields;
use crate::model::{Damping, FeedbackDamping};

/// Damping coefficients and feedback state.
#[derive(Debug, Clone, PartialEq)]
pub struct DampingState {
    /// The model's damping.
    pub spec: Damping,
    /// Feedback part of α_g (starts at 0).
    pub grid_feedback: f64,
    /// Feedback part of α_p (starts at 0).
    pub particle_feedback: f64,
    /// α_p per material for the current step (reused buffer).
    pub particle_by_material: Vec<f64>,
}

impl DampingState {
    /// Damping for `materials` materials.
    pub fn new(spec: Damping, materials: usize) -> Self {
        DampingState {
            spec,
            grid_feedback: 0.0,
            particle_feedback: 0.0,
            particle_by_material: vec![0.0; materials],
        }
    }

    /// Total grid damping at time t.
    pub fn grid_alpha(&self, t: f64) -> f64 {
        self.spec.grid_at(t) + self.grid_feedback
    }

    /// Total (global) particle damping at time t.
    pub fn particle_alpha(&self, t: f64) -> f64 {
        self.spec.particle_at(t) + self.particle_feedback
    }

    /// Fills [`Self::particle_by_material`] for a step starting at `t`.
    pub fn prepare_particle_alphas(&mut self, t: f64) {
        let global = self.particle_alpha(t);
        self.particle_by_material.fill(global);
        for &(m, alpha) in &self.spec.material_particle {
            self.particle_by_material[m] = alpha;
        }
    }

    /// The feedback update after step n (start time `t_n`, step `dt`), from the nodal momenta
    /// present now.
    pub fn update_feedback<D: Dim>(&mut self, nodes: &NodalFields<D>, t_n: f64, dt: f64) {
        if self.spec.grid_feedback.is_none() && self.spec.particle_feedback.is_none() {
            return;
        }
        let (k, m) = grid_kinetic_energy(nodes);
        if let Some(fb) = &self.spec.grid_feedback {
            self.grid_feedback = advance(fb, self.grid_feedback, k, m, t_n, dt);
        }
        if let Some(fb) = &self.spec.particle_feedback {
            self.particle_feedback = advance(fb, self.particle_feedback, k, m, t_n, dt);
        }
    }
}

fn advance(fb: &FeedbackDamping, alpha: f64, k: f64, m: f64, t_n: f64, dt: f64) -> f64 {
    if m <= 0.0 {
        return alpha;
    }
    let target = fb.target.as_ref().map_or(0.0, |f| f.at(t_n));
    let next = alpha + 2.0 * fb.gain * (k - target) * dt / m;
    if next < 0.0 {
        0.0
    } else {
        match fb.max_alpha {
            Some(max) if max > 0.0 && next > max => max,
            _ => next,
        }
    }
}

/// Grid kinetic energy Σ ½|p_i|²/m_i and total mass Σ m_i over the nodes with particles.
pub fn grid_kinetic_energy<D: Dim>(nodes: &NodalFields<D>) -> (f64, f64) {
    let mut k = 0.0;
    let mut m = 0.0;
    for i in 0..nodes.mass.len() {
        if nodes.active[i] && nodes.mass[i] > 0.0 {
            k += 0.5 * dot::<D>(&nodes.momentum[i], &nodes.momentum[i]) / nodes.mass[i];
            m += nodes.mass[i];
        }
    }
    (k, m)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feedback(max: Option<f64>) -> FeedbackDamping {
        FeedbackDamping {
            gain: 2.0,
            target: None,
            max_alpha: max,
        }
    }

    #[test]
    fn feedback_grows_with_excess_energy_and_respects_its_cap() {
        // α ← α + 2 g (K − K_T) Δt / M = 0 + 2·2·(3 − 0)·0.1/1.5 = 0.8
        assert!((advance(&feedback(None), 0.0, 3.0, 1.5, 0.0, 0.1) - 0.8).abs() < 1e-15);
        assert_eq!(advance(&feedback(Some(0.5)), 0.0, 3.0, 1.5, 0.0, 0.1), 0.5);
    }

    #[test]
    fn feedback_never_goes_negative() {
        let mut fb = feedback(None);
        fb.target = Some(crate::model::TimeFunction {
            function: crate::function::UserFunction::parse("10", &["t"]).unwrap(),
            time_scale: 1.0,
            value_scale: 1.0,
        });
        assert_eq!(advance(&fb, 0.1, 1.0, 1.0, 0.0, 1.0), 0.0);
    }

    #[test]
    fn a_material_value_replaces_the_whole_particle_coefficient() {
        let spec = Damping {
            particle: 5.0,
            material_particle: vec![(1, 2.0)],
            ..Damping::default()
        };
        let mut d = DampingState::new(spec, 2);
        d.particle_feedback = 1.0;
        d.prepare_particle_alphas(0.0);
        assert_eq!(d.particle_by_material, vec![6.0, 2.0]);
    }
}
