//! The PeriodicXPIC custom task: chooses, at the end of each step, whether the next step uses
//! FMPM(k)/XPIC(k) or FLIP (`periodicxpic-custom-task.md`; `fmpm-algorithm-notes.md` §7.3, §12.7).
//!
//! Each decision starts from FLIP. Steps rule: the method runs on steps N, 2N, … (next starts
//! at N; use it on step m when m ≥ next, then next += N). Time rule (periodicTime, or periodicCFL
//! × min Δx/c): with τ = t_n + Δt, where t_n is the start time of the step just done (0 for the
//! decision made at setup), use it when τ ≥ next, then next = τ + P; so step 2 is always FLIP.
//!
//! When Δt changes (restarts, AdjustTimeStep), τ uses the step's own Δt (the one it ran with,
//! before AdjustTimeStep sets the next), and P stays as set up: periodicCFL × min(Δx/c) uses the
//! initial wave speeds and no Δt (`fmpm-algorithm-notes.md` §12.7).

use crate::model::{ParticleUpdate, PeriodicXpic, XpicSchedule};

/// PeriodicXPIC state.
#[derive(Debug, Clone)]
pub struct PeriodicXpicTask {
    /// The task as given.
    pub spec: PeriodicXpic,
    /// The time interval P for the time and CFL rules.
    pub interval: f64,
    next_step: u64,
    next_time: f64,
}

impl PeriodicXpicTask {
    /// Sets up the schedule; `cfl_one_step` is min_p(Δx_min/c_p), the time step at CFL 1.
    pub fn new(spec: PeriodicXpic, cfl_one_step: f64) -> Self {
        let (next_step, interval) = match spec.schedule {
            XpicSchedule::Steps(n) => (n, 0.0),
            XpicSchedule::Time(p) => (0, p),
            XpicSchedule::Cfl(c) => (0, c * cfl_one_step),
        };
        PeriodicXpicTask {
            spec,
            interval,
            next_step,
            next_time: interval,
        }
    }

    /// The method for step `step` (1-based), decided after the step that started at `t_n`.
    pub fn decide(&mut self, step: u64, t_n: f64, dt: f64) -> ParticleUpdate {
        let scheduled = match self.spec.schedule {
            XpicSchedule::Steps(n) => {
                let due = step >= self.next_step;
                if due {
                    self.next_step += n;
                }
                due
            }
            XpicSchedule::Time(_) | XpicSchedule::Cfl(_) => {
                let tau = t_n + dt;
                let due = tau >= self.next_time;
                if due {
                    self.next_time = tau + self.interval;
                }
                due
            }
        };
        if scheduled {
            self.spec.update
        } else {
            ParticleUpdate::Flip
        }
    }

    /// The interval line NairnMPM prints for the schedule (time in the caller's unit).
    pub fn describe_interval(&self, time_scale: f64, time_unit: &str) -> String {
        match self.spec.schedule {
            XpicSchedule::Steps(1) => "every time step".into(),
            XpicSchedule::Steps(n) => format!("{n} time steps"),
            _ => format!("{} {time_unit}", self.interval * time_scale),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(schedule: XpicSchedule) -> PeriodicXpicTask {
        PeriodicXpicTask::new(
            PeriodicXpic {
                update: ParticleUpdate::Fmpm { order: 2 },
                schedule,
                verbose: false,
            },
            1.0,
        )
    }

    /// Steps that use FMPM among 1..=n, deciding as the run loop does (t accumulates).
    fn fmpm_steps(mut t: PeriodicXpicTask, dt: f64, n: u64) -> Vec<u64> {
        let mut out = Vec::new();
        let mut time = 0.0;
        let mut start_of_last = 0.0;
        let mut update = t.decide(1, 0.0, dt);
        for step in 1..=n {
            if update != ParticleUpdate::Flip {
                out.push(step);
            }
            start_of_last = time;
            update = t.decide(step + 1, start_of_last, dt);
            time += dt;
        }
        let _ = start_of_last;
        out
    }

    #[test]
    fn steps_rule_runs_on_multiples_of_n() {
        assert_eq!(
            fmpm_steps(task(XpicSchedule::Steps(1)), 0.1, 5),
            vec![1, 2, 3, 4, 5]
        );
        assert_eq!(
            fmpm_steps(task(XpicSchedule::Steps(3)), 0.1, 10),
            vec![3, 6, 9]
        );
    }

    #[test]
    fn time_rule_skips_step_two_when_the_interval_is_below_dt() {
        // P < Δt: FMPM on step 1 and on every step from step 3 on (notes §12.7).
        assert_eq!(
            fmpm_steps(task(XpicSchedule::Time(0.05)), 0.1, 6),
            vec![1, 3, 4, 5, 6]
        );
    }

    #[test]
    fn cfl_rule_with_two_point_six_steps_runs_on_every_third_step_from_four() {
        // P = 2.6 Δt (periodicCFL 1.3 at CFL factor 0.5): steps 4, 7, 10, … (notes §12.7).
        let dt = 0.5;
        let t = PeriodicXpicTask::new(
            PeriodicXpic {
                update: ParticleUpdate::Xpic { order: 2 },
                schedule: XpicSchedule::Cfl(1.3),
                verbose: false,
            },
            1.0,
        );
        assert_eq!(fmpm_steps(t, dt, 11), vec![4, 7, 10]);
    }
}
