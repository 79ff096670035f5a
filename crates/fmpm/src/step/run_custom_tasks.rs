//! "Run Custom Tasks": tasks that run at the end of each step. PeriodicXPIC decides here which
//! particle-update method the next step uses.

use crate::model::ParticleUpdate;
use crate::simulation::Clock;
use crate::tasks::Task;

/// Runs every custom task after step `clock.step` (which started at `clock.time`; step 0 is the
/// decision made at setup) and sets the method of the next step.
#[doc(alias = "CustomTask")]
pub fn run_custom_tasks(
    tasks: &mut [Task],
    update: &mut ParticleUpdate,
    notices: &mut Vec<String>,
    clock: &Clock,
) {
    *update = ParticleUpdate::Flip;
    for task in tasks.iter_mut() {
        match task {
            Task::PeriodicXpic(t) => {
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
}
