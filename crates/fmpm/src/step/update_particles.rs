//! "Update Particles": the FLIP particle update with grid and particle damping.
//!
//! With v⁺_i = p⁺_i/m_i and a_i = f_i/m_i (`nairnmpm-behaviour.md` §5.3 step 8, §8.5):
//!
//! v_m = Σ S v⁺ − Δt Σ S a (the initial lumped velocity at the particle),
//! A = α_g v_m + α_p v_p,  Δv = Δt(Σ S a − A),
//! v_p ← v_p + Δv,  x_p ← x_p + Δt(v_m + ½Δv).
//!
//! Without damping this is x_p += Δt(Σ S v⁺ − ½Δt Σ S a), the position update NairnMPM uses.
//! Sulsky, Zhou & Schreyer, Comput. Phys. Commun. 87, 236–252 (1995) for FLIP in MPM.

use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::NodalFields;
use crate::particles::ParticleSet;
use crate::shape::ShapeBuffers;
use crate::simulation::{Clock, Method, NodalScratch};
use rayon::prelude::*;

/// Moves particles and updates their velocities.
#[doc(alias = "UpdateParticlesTask")]
pub fn update_particles<D: Dim>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    nodes: &NodalFields<D>,
    scratch: &mut NodalScratch<D>,
    method: &Method,
    clock: &Clock,
) -> Result<(), RunError> {
    let dt = clock.dt;
    scratch
        .velocity
        .par_iter_mut()
        .zip(scratch.acceleration.par_iter_mut())
        .enumerate()
        .with_min_len(1024)
        .for_each(|(i, (v, a))| {
            let m = nodes.mass[i];
            if m != 0.0 {
                for k in 0..D::N {
                    v[k] = nodes.momentum[i][k] / m;
                    a[k] = nodes.force[i][k] / m;
                }
            } else {
                *v = D::Vector::default();
                *a = D::Vector::default();
            }
        });
    let (alpha_g, alpha_p) = (method.damping.grid, method.damping.particle);
    let (vel, acc) = (&scratch.velocity, &scratch.acceleration);
    particles
        .position
        .par_iter_mut()
        .zip(particles.velocity.par_iter_mut())
        .enumerate()
        .with_min_len(256)
        .try_for_each(|(p, (x, v))| {
            let (node, s, _) = shapes.of(p);
            let mut sv = D::Vector::default();
            let mut sa = D::Vector::default();
            for (&i, &s_ip) in node.iter().zip(s) {
                let i = i as usize;
                for k in 0..D::N {
                    sv[k] += s_ip * vel[i][k];
                    sa[k] += s_ip * acc[i][k];
                }
            }
            for k in 0..D::N {
                let v_m = sv[k] - dt * sa[k];
                let damping = alpha_g * v_m + alpha_p * v[k];
                let dv = dt * (sa[k] - damping);
                v[k] += dv;
                x[k] += dt * (v_m + 0.5 * dv);
            }
            if (0..D::N).any(|k| !x[k].is_finite() || !v[k].is_finite()) {
                return Err(RunError::NonFinite {
                    particle: p + 1,
                    quantity: "position or velocity",
                    step: clock.step,
                    time: clock.time,
                    stage: "Update Particles",
                });
            }
            Ok(())
        })
}
