//! Per-particle velocity and position updates of each method, dispatched once per pass.

use crate::dim::Dim;
use crate::error::RunError;
use crate::particles::ParticleSet;
use crate::shape::ShapeBuffers;
use crate::simulation::Clock;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// One method's particle move, given Sv = Σ S v and Sa = Σ S a at the particle.
pub(crate) trait Kernel: Sync {
    /// Updates one component of x and v.
    fn apply(sv: f64, sa: f64, x: &mut f64, v: &mut f64, alpha_g: f64, alpha_p: f64, dt: f64);
}

/// FLIP (`nairnmpm-behaviour.md` §5.3 step 8, §8.5).
pub(crate) struct Flip;
/// FMPM(k), k ≥ 1.
pub(crate) struct Fmpm;
/// XPIC(k), k ≥ 1, position update as NairnMPM 19 codes it.
pub(crate) struct Xpic;

impl Kernel for Flip {
    #[inline(always)]
    fn apply(sv: f64, sa: f64, x: &mut f64, v: &mut f64, alpha_g: f64, alpha_p: f64, dt: f64) {
        let v_damp = sv - dt * sa;
        let dv = dt * (sa - (alpha_g * v_damp + alpha_p * *v));
        *x += dt * (v_damp + 0.5 * dv);
        *v += dv;
    }
}

impl Kernel for Fmpm {
    #[inline(always)]
    fn apply(sv: f64, _sa: f64, x: &mut f64, v: &mut f64, alpha_g: f64, alpha_p: f64, dt: f64) {
        let v_new = sv - (alpha_g * sv + alpha_p * *v) * dt;
        *x += 0.5 * (*v + v_new) * dt;
        *v = v_new;
    }
}

impl Kernel for Xpic {
    #[inline(always)]
    fn apply(sv: f64, _sa: f64, x: &mut f64, v: &mut f64, alpha_g: f64, alpha_p: f64, dt: f64) {
        let v_new = sv - (alpha_g * sv + alpha_p * *v) * dt;
        *x += (sv + 0.5 * (v_new - *v)) * dt;
        *v = v_new;
    }
}

/// Moves every particle with kernel `K` from nodal velocity `vel` and acceleration `acc`;
/// `alpha_p[m]` is the particle-damping coefficient of material m's particles.
#[allow(clippy::too_many_arguments)]
pub(crate) fn move_particles<D: Dim, K: Kernel>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    vel: &[D::Vector],
    acc: &[D::Vector],
    alpha_g: f64,
    alpha_p: &[f64],
    clock: &Clock,
) -> Result<(), RunError> {
    let dt = clock.dt;
    let material = &particles.material;
    // The lowest-numbered particle that went non-finite, whatever the thread count.
    let first_bad = AtomicUsize::new(usize::MAX);
    particles
        .position
        .par_iter_mut()
        .zip(particles.velocity.par_iter_mut())
        .enumerate()
        .with_min_len(256)
        .for_each(|(p, (x, v))| {
            shapes.prefetch_ahead(p);
            let mut sv = D::Vector::default();
            let mut sa = D::Vector::default();
            shapes.visit(p, |n| {
                for k in 0..D::N {
                    sv[k] += n.s * vel[n.node][k];
                    sa[k] += n.s * acc[n.node][k];
                }
            });
            let ap = alpha_p[material[p] as usize];
            for k in 0..D::N {
                K::apply(sv[k], sa[k], &mut x[k], &mut v[k], alpha_g, ap, dt);
            }
            if (0..D::N).any(|k| !x[k].is_finite() || !v[k].is_finite()) {
                first_bad.fetch_min(p, Ordering::Relaxed);
            }
        });
    match first_bad.into_inner() {
        usize::MAX => Ok(()),
        p => Err(RunError::NonFinite {
            particle: p + 1,
            quantity: "position or velocity",
            step: clock.step,
            time: clock.time,
            stage: "Update Particles",
        }),
    }
}
