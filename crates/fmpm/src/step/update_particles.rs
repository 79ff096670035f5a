//! "Update Particles": the particle velocity and position update of the step's method (FLIP,
//! FMPM(k) or XPIC(k)), with grid and particle damping. See [`crate::update`] for the
//! formulas; FLIP is Sulsky, Zhou & Schreyer, Comput. Phys. Commun. 87, 236–252 (1995).
//!
//! Under USAVG+ and USL+ in 2D (separable windows, no velocity-gradient tracking) the pass also
//! re-extrapolates the new momenta for "Update Strains Last" as it moves the particles.

use super::strain_update::velocity_gradient;
use crate::bcs::GridBcs;
use crate::damping::DampingState;
use crate::dim::Dim;
use crate::error::RunError;
use crate::grid::NodalFields;
use crate::model::ParticleUpdate;
use crate::particles::ParticleSet;
use crate::scatter::ScatterPlan;
use crate::shape::{ShapeBuffers, ShapeReads};
use crate::simulation::{Clock, NodalScratch};
use crate::update::{full_mass_loop, move_particles, Flip, Fmpm, Reextrapolation, Xpic};
use rayon::prelude::*;

/// Moves particles and updates their velocities. With `reextrapolate` (USAVG+ and USL+ on 2D
/// separable windows without velocity-gradient tracking, as `update::moves_reextrapolate`
/// decides) the same pass replaces the grid momenta with the moved particles'
/// Σ_p S_ip m_p V_p^{n+1}, the re-extrapolation that [`super::update_strains_last`] then skips.
#[doc(alias = "UpdateParticlesTask")]
#[allow(clippy::too_many_arguments)]
pub fn update_particles<D: Dim>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    plan: &ScatterPlan,
    nodes: &mut NodalFields<D>,
    scratch: &mut NodalScratch<D>,
    bcs: &mut GridBcs,
    damping: &mut DampingState,
    update: ParticleUpdate,
    clock: &Clock,
    reextrapolate: bool,
) -> Result<(), RunError> {
    let order = update.order();
    if order > 1 {
        // FMPM seeds the increments with v⁺ = p⁺/m; XPIC with the initial lumped velocity
        // v⁺ − aΔt. Both start the running total from v⁺. One pass forms v⁺, a and the seed.
        let dt = clock.dt;
        let xpic = matches!(update, ParticleUpdate::Xpic { .. });
        let NodalScratch {
            velocity,
            acceleration,
            increment,
            ..
        } = scratch;
        nodes
            .active_runs
            .update3(velocity, acceleration, increment, |i, v, a, inc| {
                (*v, *a) = updated_lumped_velocity(nodes, i);
                *inc = *v;
                if xpic {
                    for k in 0..D::N {
                        inc[k] -= a[k] * dt;
                    }
                }
            });
        full_mass_loop(
            order,
            shapes,
            plan,
            &particles.mass,
            nodes,
            bcs,
            scratch,
            Some(dt),
        );
    } else {
        let NodalScratch {
            velocity,
            acceleration,
            ..
        } = scratch;
        nodes
            .active_runs
            .update2(velocity, acceleration, |i, v, a| {
                (*v, *a) = updated_lumped_velocity(nodes, i);
            });
    }
    let alpha_g = damping.grid_alpha(clock.time);
    damping.prepare_particle_alphas(clock.time);
    let alpha_p = &damping.particle_by_material;
    let (v, a) = (&scratch.velocity, &scratch.acceleration);
    if !particles.velocity_gradient.is_empty() {
        track_velocity_gradient(particles, shapes, v);
    }
    // The momenta p⁺ have served: v⁺ and the loop's seed are formed above.
    let sink = reextrapolate.then(|| Reextrapolation::new(plan, nodes));
    let run = match update {
        ParticleUpdate::Flip => move_particles::<D, Flip>,
        ParticleUpdate::Fmpm { .. } => move_particles::<D, Fmpm>,
        ParticleUpdate::Xpic { .. } => move_particles::<D, Xpic>,
    };
    run(particles, shapes, v, a, alpha_g, alpha_p, clock, sink)
}

/// L_p = Σ_i v_i ⊗ G_ip from the grid velocity of the particle update (v⁺, or v⁺(k) on FMPM
/// steps, v* on XPIC steps). With quadratic B-splines Σ_i v_i ⊗ ∇S_ip equals APIC's B_p D_p⁻¹.
fn track_velocity_gradient<D: Dim>(
    particles: &mut ParticleSet<D>,
    shapes: &ShapeBuffers<D>,
    v: &[D::Vector],
) {
    particles
        .velocity_gradient
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(p, l)| {
            shapes.prefetch_ahead(p, ShapeReads::WeightsAndGradients);
            let grad = velocity_gradient(shapes, p, v);
            for a in 0..3 {
                for b in 0..3 {
                    l[3 * a + b] = grad[a][b];
                }
            }
        });
}

/// The lumped v⁺ = p⁺/m and a = f/m at node `i` (zero where m = 0).
#[inline(always)]
fn updated_lumped_velocity<D: Dim>(nodes: &NodalFields<D>, i: usize) -> (D::Vector, D::Vector) {
    let (mut v, mut a) = (D::Vector::default(), D::Vector::default());
    let m = nodes.mass[i];
    if m != 0.0 {
        let inv_m = 1.0 / m;
        for k in 0..D::N {
            v[k] = nodes.momentum[i][k] * inv_m;
            a[k] = nodes.force[i][k] * inv_m;
        }
    }
    (v, a)
}
