//! The AdjustTimeStep custom task: a new Δt, in the steps that are due, from the particles'
//! wave speeds and velocities after the step's update (`nairnmpm-behaviour-cpdi-axisym-tartan.md`
//! §4.3–4.4; `mpm-input-files.md`, "Custom Tasks").
//!
//! **When.** With "Run Custom Tasks" (after the second strain update, before the element
//! reset), the task first checks, with the step's Δt, whether it is due: with `adjustTime` T
//! when t_n + Δt ≥ next (next starts at T, then next += T, an accumulated sum); without it when
//! t_n + Δt reaches the next particle-archive time (the step writes a particle archive).
//!
//! **New step.**
//!
//! Δt_new = min_p min(C Δx_min / c_p*, (1 + q) Δt),  c_p* = max(c_p, |v_p| C / c_v),
//!
//! over the (non-rigid) particles, with C the `TimeFactor`, c_p the material's dilatational
//! wave speed (constant for the Type 1 and Type 8 laws), |v_p| the particle speed (the
//! Euclidean norm of the velocity after this step's update), c_v the `velocityCFL` (C when not
//! given, so that c_p* = max(c_p, |v_p|)) and q the `maxIncrease` (no cap when not given). A
//! transport time step, once fmpm has transport, caps it as well. The user `TimeStep` is no
//! limit here. (Summing |v_a| instead of the Euclidean norm changes the spec's soft-disk case
//! from its 132 steps to 156.)
//!
//! **Effect.** Δt_new replaces Δt at once: the step that computed it was integrated with the
//! old Δt but ends at t_n + Δt_new, and the element reset after it uses Δt_new too.

use crate::dim::Dim;
use crate::materials::Material;
use crate::model::AdjustTimeStep;
use crate::particles::ParticleSet;
use crate::simulation::Clock;
use crate::timing::{format_g, TimeUnit};

/// AdjustTimeStep state.
#[derive(Debug, Clone)]
#[doc(alias = "AdjustTimeStep")]
pub struct AdjustTimeStepTask {
    /// The task as given.
    pub spec: AdjustTimeStep,
    /// C Δx_min.
    cfl_cell: f64,
    /// c_v / C: the particle speed is divided by this (1 without `velocityCFL`).
    velocity_scale: f64,
    /// The next adjustment time of the `adjustTime` rule.
    next: f64,
    /// Whether this step adjusts.
    due: bool,
    /// Δt at the last verbose report (or the last outside change).
    last_reported: Option<f64>,
    /// The transport step that also caps Δt_new (∞: fmpm has no transport yet).
    transport_step: f64,
    time_unit: TimeUnit,
}

impl AdjustTimeStepTask {
    /// Sets up the task for a run with Courant factor `cfl` and smallest cell side
    /// `min_cell_size`.
    pub fn new(spec: AdjustTimeStep, cfl: f64, min_cell_size: f64, time_unit: TimeUnit) -> Self {
        AdjustTimeStepTask {
            spec,
            cfl_cell: cfl * min_cell_size,
            velocity_scale: spec.velocity_cfl.map_or(1.0, |cv| cv / cfl),
            next: spec.interval.unwrap_or(0.0),
            due: false,
            last_reported: None,
            transport_step: f64::INFINITY,
            time_unit,
        }
    }

    /// Decides, with the step's Δt (`clock` as the step left it), whether this step adjusts.
    pub fn prepare(&mut self, clock: &Clock, next_particle_archive: f64) {
        let end = clock.time + clock.dt;
        self.due = match self.spec.interval {
            Some(interval) => {
                let due = end >= self.next;
                if due {
                    self.next += interval;
                }
                due
            }
            None => end >= next_particle_archive,
        };
    }

    /// When due, sets `clock.dt` to the new time step; a verbose task adds a notice when Δt
    /// has changed by more than its report ratio.
    pub fn adjust<D: Dim>(
        &mut self,
        particles: &ParticleSet<D>,
        materials: &[Material],
        clock: &mut Clock,
        notices: &mut Vec<String>,
    ) {
        if !self.due {
            return;
        }
        let last = *self.last_reported.get_or_insert(clock.dt);
        let cap = self
            .spec
            .max_increase
            .map_or(f64::INFINITY, |q| (1.0 + q) * clock.dt);
        let mut dt = f64::INFINITY;
        let mut velocity_limited = false;
        for (v, &m) in particles.velocity.iter().zip(&particles.material) {
            let mut c = materials[m as usize].wave_speed();
            let speed = (0..D::N).map(|a| v[a] * v[a]).sum::<f64>().sqrt() / self.velocity_scale;
            if speed > c {
                c = speed;
                velocity_limited = true;
            }
            dt = dt.min((self.cfl_cell / c).min(cap));
        }
        if !dt.is_finite() {
            return;
        }
        clock.dt = dt.min(self.transport_step);
        if let Some(r) = self.spec.report_ratio {
            let ratio = clock.dt / last;
            if ratio > r || ratio < 1.0 / r {
                notices.push(format!(
                    "# Step: {}: time step changed {}X to {}{}",
                    clock.step,
                    format_g(ratio),
                    self.time_unit.format(clock.dt),
                    if velocity_limited {
                        " (some velocities exceed wave speed)"
                    } else {
                        ""
                    }
                ));
                self.last_reported = Some(clock.dt);
            }
        }
    }

    /// Δt was changed outside the task (a restart): verbose reports count from it.
    pub fn time_step_changed(&mut self, dt: f64) {
        self.last_reported = Some(dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn task(interval: Option<f64>) -> AdjustTimeStepTask {
        AdjustTimeStepTask::new(
            AdjustTimeStep {
                interval,
                max_increase: Some(0.5),
                velocity_cfl: None,
                report_ratio: None,
            },
            0.5,
            2.0,
            TimeUnit::new(&crate::model::OutputUnits::Legacy),
        )
    }

    fn clock(time: f64, dt: f64) -> Clock {
        Clock {
            time,
            step: 1,
            dt,
            max_time: 1.0,
        }
    }

    #[test]
    fn interval_rule_accumulates_the_next_time() {
        let mut t = task(Some(0.25));
        let mut due = Vec::new();
        let mut time = 0.0;
        for _ in 0..10 {
            t.prepare(&clock(time, 0.1), f64::INFINITY);
            due.push(t.due);
            time += 0.1;
        }
        let steps: Vec<usize> = due
            .iter()
            .enumerate()
            .filter(|(_, d)| **d)
            .map(|(k, _)| k + 1)
            .collect();
        let mut expected = Vec::new();
        let (mut next, mut time) = (0.25, 0.0);
        for k in 1..=10 {
            if time + 0.1 >= next {
                expected.push(k);
                next += 0.25;
            }
            time += 0.1;
        }
        assert_eq!(steps, expected);
        // The steps ending at 0.3, 0.5 and 0.8 are the first to reach 0.25, 0.5 and 0.75.
        assert_eq!(&steps[..3], &[3, 5, 8]);
    }

    #[test]
    fn archive_rule_is_due_when_the_step_reaches_the_next_particle_archive() {
        let mut t = task(None);
        t.prepare(&clock(0.2, 0.1), 0.3);
        assert!(t.due);
        t.prepare(&clock(0.1, 0.1), 0.3);
        assert!(!t.due);
    }
}
