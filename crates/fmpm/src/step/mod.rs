//! One MPM time step, in the order of NairnMPM's task list (`fmpm-algorithm-notes.md` §2.1;
//! `nairnmpm-behaviour.md` §5.3).
//!
//! 1. [`initialize`]: zero the grid, compute S_ip and G_ip at the start-of-step positions
//!    (and, for CPDI, the start-of-step domains; reused unchanged for the whole step), evaluate
//!    loads and BC values at the start time.
//! 2. [`extrapolate_mass_and_momentum`]: m_i = Σ S m_p, p_i = Σ S m_p v_p; save p̂ = p; on
//!    FMPM/XPIC steps where it pays, assemble the consistent mass matrix the loop then
//!    multiplies by ([`crate::update::ConsistentMass`]).
//! 3. [`post_extrapolation`]: zero p̂·n on symmetry-plane nodes; impose velocity BCs on p
//!    when a strain update follows (USF, USAVG±).
//! 4. [`update_strains_first`]: USF (Δt) and USAVG± (Δt/2) with v_i = p_i/m_i.
//! 5. [`extrapolate_grid_forces`]: f_i = Σ [−m_p σ̃_p·G_ip + S_ip F_p].
//! 6. [`post_force_extrapolation`]: restore p = p̂, add gravity, set BC forces (reactions);
//!    with `<RestartScaling>`, test the nodal travel: when it is too large, Δt ← |s| Δt and the
//!    step starts again at 1 ([`crate::timing`]).
//! 7. [`update_momenta`]: p⁺ = p + f Δt, re-impose the BCs.
//! 8. [`update_particles`]: FLIP, FMPM(k) or XPIC(k) velocity and position update (with damping).
//! 9. [`update_strains_last`]: USAVG± (Δt/2) and USL± (Δt), "+" re-extrapolating momenta.
//! 10. [`run_custom_tasks`]: PeriodicXPIC picks the next step's particle-update method;
//!     AdjustTimeStep sets the Δt that this step ends with and the next one uses.
//! 11. [`reset_elements`]: find each particle's new cell; stop particles that left the grid.

mod extrapolate_grid_forces;
mod extrapolate_mass_and_momentum;
mod initialize;
mod post_extrapolation;
mod post_force_extrapolation;
mod reset_elements;
mod run_custom_tasks;
mod strain_update;
mod update_momenta;
mod update_particles;
mod update_strains_first;
mod update_strains_last;

pub use extrapolate_grid_forces::extrapolate_grid_forces;
pub use extrapolate_mass_and_momentum::extrapolate_mass_and_momentum;
#[cfg(test)]
pub(crate) use extrapolate_mass_and_momentum::reextrapolate_momentum;
pub(crate) use extrapolate_mass_and_momentum::scatter_on_lines;
pub use initialize::initialize;
pub use post_extrapolation::post_extrapolation;
pub use post_force_extrapolation::{post_force_extrapolation, NodalTravel};
pub use reset_elements::reset_elements;
pub use run_custom_tasks::{choose_next_method, run_custom_tasks};
pub use update_momenta::update_momenta;
pub use update_particles::update_particles;
pub use update_strains_first::update_strains_first;
pub use update_strains_last::update_strains_last;

use crate::dim::Dim;
use crate::error::RunError;
use crate::simulation::{Simulation, StageTimers};
use crate::update::{consistent_mass_for_step, moves_reextrapolate};
use std::time::Instant;

/// Times `f` under the stage `name`.
#[inline]
fn timed<T>(timers: &mut StageTimers, name: &'static str, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    timers.add(name, start.elapsed());
    out
}

/// One time step, in the order of the NairnMPM task list; stages 1–6 run again, with the
/// smaller Δt, whenever the restart test fails.
pub fn step<D: Dim>(sim: &mut Simulation<D>) -> Result<(), RunError> {
    let Simulation {
        particles: pts,
        grid,
        nodes,
        scratch,
        shapes,
        scatter,
        materials: mats,
        method: m,
        damping,
        update: u,
        tasks,
        bcs,
        loads,
        gravity,
        clock,
        time_control: tc,
        schedule,
        timers: t,
        left_grid,
        leave_limit,
        notices,
        ..
    } = sim;
    clock.step += 1;
    for restarts in 0.. {
        let c = *clock;
        timed(t, "Initialize", || {
            initialize(
                pts, grid, nodes, scratch, shapes, scatter, bcs, loads, m, &c,
            )
        })?;
        timed(t, "Extrapolate Mass and Momentum", || {
            let matrix =
                consistent_mass_for_step(&mut scratch.consistent_mass, *u, m.strain_update);
            extrapolate_mass_and_momentum(pts, shapes, grid, scatter, nodes, matrix)
        });
        timed(t, "Post Extrapolation", || {
            post_extrapolation(nodes, bcs, m)
        });
        timed(t, "Update Strains First", || {
            update_strains_first(pts, shapes, scatter, nodes, scratch, mats, bcs, m, *u, &c)
        })?;
        timed(t, "Extrapolate Grid Forces", || {
            extrapolate_grid_forces(pts, shapes, scatter, nodes)
        });
        let travel = timed(t, "Post Force Extrapolation", || {
            post_force_extrapolation(nodes, bcs, gravity, tc.max_travel(), &c)
        });
        if travel == NodalTravel::Within {
            break;
        }
        tc.restart(restarts, clock, tasks, notices)?;
    }
    let c = *clock;
    timed(t, "Update Momenta", || update_momenta(nodes, bcs, *u, &c));
    // Under USAVG+ and USL+ the particle update's pass may also re-extrapolate the new
    // momenta, the first part of Update Strains Last (`moves_reextrapolate`).
    let reextrapolated = moves_reextrapolate(pts, shapes, m.strain_update);
    timed(t, "Update Particles", || {
        update_particles(
            pts,
            shapes,
            scatter,
            nodes,
            scratch,
            bcs,
            damping,
            *u,
            &c,
            reextrapolated,
        )
    })?;
    timed(t, "Update Strains Last", || {
        update_strains_last(
            pts,
            shapes,
            scatter,
            grid,
            nodes,
            scratch,
            mats,
            bcs,
            m,
            *u,
            &c,
            reextrapolated,
        )
    })?;
    timed(t, "Run Custom Tasks", || {
        run_custom_tasks(tasks, u, pts, mats, clock, schedule.next_particle, notices)
    });
    let c = *clock;
    timed(t, "Reset Elements", || {
        reset_elements(
            pts,
            grid,
            nodes,
            damping,
            m,
            left_grid,
            *leave_limit,
            notices,
            &c,
        )
    })
}
