//! "Run Custom Tasks": tasks that run at the end of each step. PeriodicXPIC decides here which
//! particle-update method the next step uses; AdjustTimeStep sets the next Δt.
//!
//! As in NairnMPM, every task first prepares with the step's Δt (PeriodicXPIC's time rule and
//! AdjustTimeStep's due test both read t_n + Δt), and only then do the tasks calculate, so a
//! Δt that AdjustTimeStep changes is never seen by another task's schedule in the same step
//! (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.3).

use crate::dim::Dim;
use crate::materials::Material;
use crate::model::ParticleUpdate;
use crate::particles::ParticleSet;
use crate::simulation::Clock;
use crate::tasks::Task;

/// Runs every custom task after step `clock.step` (which started at `clock.time`), sets the
/// method of the next step and, when AdjustTimeStep is due, `clock.dt`.
#[doc(alias = "CustomTask")]
#[doc(alias = "RunCustomTasksTask")]
pub fn run_custom_tasks<D: Dim>(
    tasks: &mut [Task],
    update: &mut ParticleUpdate,
    particles: &ParticleSet<D>,
    materials: &[Material],
    clock: &mut Clock,
    next_particle_archive: f64,
    notices: &mut Vec<String>,
) {
    choose_next_method(tasks, update, notices, clock);
    for task in tasks.iter_mut() {
        if let Task::AdjustTimeStep(t) = task {
            t.prepare(clock, next_particle_archive);
        }
    }
    for task in tasks.iter_mut() {
        if let Task::AdjustTimeStep(t) = task {
            t.adjust(particles, materials, clock, notices);
        }
    }
}

/// PeriodicXPIC's part: the method of step `clock.step + 1`, decided after the step that
/// started at `clock.time` (step 0 is the decision made at setup, the only task work done
/// then).
pub fn choose_next_method(
    tasks: &mut [Task],
    update: &mut ParticleUpdate,
    notices: &mut Vec<String>,
    clock: &Clock,
) {
    *update = ParticleUpdate::Flip;
    for task in tasks.iter_mut() {
        if let Task::PeriodicXpic(t) = task {
            let next = clock.step + 1;
            let chosen = t.decide(next, clock.time, clock.dt);
            if chosen != ParticleUpdate::Flip {
                *update = chosen;
                if t.spec.verbose {
                    notices.push(format!("# Use {} in step {next}", chosen.describe()));
                }
            }
        }
    }
}
