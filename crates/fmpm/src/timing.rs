//! Time-step control: restarting a step whose nodal travel is too large (`<RestartScaling>`),
//! and what the run report says about the time steps used
//! (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.1–4.4; `mpm-methods-and-simulation-timing.md`,
//! "Theory: MPM Time Step" and "Restarting Time Steps").
//!
//! **Initial step.** Δt₀ = min(TimeStep, C Δx_min/c_max, F Δx_min²/(2κ_max)), with C the
//! `TimeFactor`, c_max the largest dilatational wave speed and F the `TransTimeFactor`; the
//! transport term exists only with a transport task, which fmpm does not have yet, so F is
//! validated and kept but does not change Δt₀.
//!
//! **Restarting.** After the grid forces and their BCs ("Post Force Extrapolation"), each
//! active node's implied displacement over the step is
//!
//! d_i = |p_i + ½ Δt f_i| Δt / m_i = |v_i Δt + ½ a_i Δt²|,
//!
//! with the restored momentum p_i, the total force f_i after the BC force pass and the mass
//! m_i. If any d_i > φ Δx_min the step is abandoned and redone from "Initialize" at the same
//! start time with Δt ← |s| Δt; the smaller Δt is kept for later steps. A step may be restarted
//! five times; a sixth failure stops the run ([`RunError::RestartFailed`]). Only USL± can
//! restart: there no strain update runs before the test, so nothing on the particles has
//! changed when a step is abandoned, and redoing it needs no saved particle state (the
//! particle loads and BC values it sets are re-evaluated at the same time).

use crate::error::{ModelError, RunError};
use crate::model::{OutputUnits, StrainUpdate, Timing};
use crate::simulation::Clock;
use crate::tasks::Task;

/// Restarts allowed in one step before the run stops (NairnMPM's limit).
pub const MAX_RESTARTS: u32 = 5;

/// The unit NairnMPM prints times in: ms for Legacy units, the consistent time unit otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeUnit {
    /// Multiplies engine time (Legacy: 1e3, s → ms).
    pub scale: f64,
    /// The unit's name.
    pub label: &'static str,
}

impl TimeUnit {
    /// The unit for archives written in `units`.
    pub fn new(units: &OutputUnits) -> Self {
        match units {
            OutputUnits::Legacy => TimeUnit {
                scale: 1e3,
                label: "ms",
            },
            OutputUnits::Consistent(_) => TimeUnit {
                scale: 1.0,
                label: "time units",
            },
        }
    }

    /// `t` with six significant digits and the unit, as NairnMPM prints times.
    pub fn format(&self, t: f64) -> String {
        format!("{} {}", format_g(t * self.scale), self.label)
    }
}

/// A number with six significant digits, trailing zeros dropped (C++'s default `cout`).
pub fn format_g(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let exponent = x.abs().log10().floor() as i32;
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if (-5..6).contains(&exponent) {
        trim(format!("{:.*}", (5 - exponent).max(0) as usize, x))
    } else {
        let s = format!("{x:.5e}");
        match s.split_once('e') {
            Some((mantissa, e)) => format!("{}e{e}", trim(mantissa.to_string())),
            None => s,
        }
    }
}

/// Restarting as the simulation applies it (resolved from [`crate::model::RestartScaling`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Restart {
    /// |s|: Δt ← |s| Δt at each restart.
    pub factor: f64,
    /// A notice for every restart (s < 0).
    pub verbose: bool,
    /// φ, the allowed travel in units of the smallest cell side.
    pub cfl: f64,
    /// φ Δx_min (length).
    pub max_travel: f64,
}

/// Restart settings and the time-step record of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeStepControl {
    /// Restarting; `None` when off.
    pub restart: Option<Restart>,
    /// Steps restarted at least once (NairnMPM's end-of-run warning count: "occurred on N time
    /// steps").
    pub restarted_steps: u64,
    /// Restarts in all (a step restarted three times counts three).
    pub restarts: u64,
    /// Smallest and largest Δt of the steps run so far (`None` before the first step).
    pub dt_range: Option<(f64, f64)>,
    /// The unit notices print times in.
    pub time_unit: TimeUnit,
}

impl TimeStepControl {
    /// Validates `TransTimeFactor` and `<RestartScaling>`; restarting needs USL+ or USL−.
    pub fn new(
        timing: &Timing,
        strain_update: StrainUpdate,
        min_cell_size: f64,
        units: &OutputUnits,
    ) -> Result<Self, ModelError> {
        let f = timing.transport_factor;
        if !(f > 0.0 && f < 1.0) {
            return Err(ModelError::invalid(
                "TransTimeFactor",
                format!("{f}: expected a transport Courant factor with 0 < F < 1"),
            ));
        }
        let restart = match timing.restart {
            Some(r) if r.is_on() => {
                if !r.scaling.is_finite() {
                    return Err(ModelError::invalid(
                        "RestartScaling",
                        format!("{}: expected a finite scaling factor", r.scaling),
                    ));
                }
                if !(r.cfl > 0.0 && r.cfl.is_finite()) {
                    return Err(ModelError::invalid(
                        "RestartScaling CFL",
                        format!("{}: expected a positive fraction of a cell", r.cfl),
                    ));
                }
                if !matches!(
                    strain_update,
                    StrainUpdate::UslPlus | StrainUpdate::UslMinus
                ) {
                    return Err(ModelError::Unsupported(format!(
                        "Restart option not allowed by the 'Update Strains First' task (as in \
                         NairnMPM, <RestartScaling> needs USL+ or USL- (MPMMethod 3); this model \
                         uses {})",
                        strain_update.describe()
                    )));
                }
                Some(Restart {
                    factor: r.factor(),
                    verbose: r.verbose(),
                    cfl: r.cfl,
                    max_travel: r.cfl * min_cell_size,
                })
            }
            _ => None,
        };
        Ok(TimeStepControl {
            restart,
            restarted_steps: 0,
            restarts: 0,
            dt_range: None,
            time_unit: TimeUnit::new(units),
        })
    }

    /// φ Δx_min when restarting is on.
    pub fn max_travel(&self) -> Option<f64> {
        self.restart.map(|r| r.max_travel)
    }

    /// The step `clock.step` failed the travel test after `done` restarts: scale Δt for the
    /// next try, or stop the run when it has had [`MAX_RESTARTS`]. The AdjustTimeStep task
    /// hears of the change (its verbose ratio counts from the restarted Δt).
    pub fn restart(
        &mut self,
        done: u32,
        clock: &mut Clock,
        tasks: &mut [Task],
        notices: &mut Vec<String>,
    ) -> Result<(), RunError> {
        let Some(rule) = self.restart else {
            return Ok(());
        };
        if done == 0 {
            if self.restarted_steps == 0 {
                notices.push(format!(
                    "MPM step restarted with smaller time step (first in step {}; the run report \
                     counts the restarted steps)",
                    clock.step
                ));
            }
            self.restarted_steps += 1;
        }
        if done >= MAX_RESTARTS {
            return Err(RunError::RestartFailed {
                restarts: done,
                step: clock.step,
                time: clock.time,
                dt: clock.dt,
            });
        }
        self.restarts += 1;
        clock.dt *= rule.factor;
        for task in tasks.iter_mut() {
            if let Task::AdjustTimeStep(t) = task {
                t.time_step_changed(clock.dt);
            }
        }
        if rule.verbose {
            notices.push(format!(
                "# Restart #{} of time step #{} with time step {}",
                done + 1,
                clock.step,
                self.time_unit.format(clock.dt)
            ));
        }
        Ok(())
    }

    /// Records the Δt of a finished step.
    pub fn record_step(&mut self, dt: f64) {
        self.dt_range = Some(match self.dt_range {
            None => (dt, dt),
            Some((lo, hi)) => (lo.min(dt), hi.max(dt)),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::RestartScaling;

    fn control(scaling: f64, su: StrainUpdate) -> Result<TimeStepControl, ModelError> {
        let timing = Timing {
            restart: Some(RestartScaling { scaling, cfl: 0.2 }),
            ..Timing::default()
        };
        TimeStepControl::new(&timing, su, 2.0, &OutputUnits::Legacy)
    }

    #[test]
    fn scaling_sign_is_verbosity_and_large_factors_become_one_half() {
        let r = control(-0.25, StrainUpdate::UslPlus)
            .unwrap()
            .restart
            .unwrap();
        assert_eq!((r.factor, r.verbose, r.max_travel), (0.25, true, 0.4));
        let r = control(3.0, StrainUpdate::UslMinus)
            .unwrap()
            .restart
            .unwrap();
        assert_eq!((r.factor, r.verbose), (0.5, false));
        let r = control(-1.5, StrainUpdate::UslMinus)
            .unwrap()
            .restart
            .unwrap();
        assert_eq!((r.factor, r.verbose), (0.5, true));
        assert_eq!(control(1e-7, StrainUpdate::UslPlus).unwrap().restart, None);
    }

    #[test]
    fn restarting_is_rejected_for_methods_that_update_strains_first() {
        for su in [
            StrainUpdate::Usf,
            StrainUpdate::UsavgPlus,
            StrainUpdate::UsavgMinus,
        ] {
            let e = control(0.5, su).unwrap_err().to_string();
            assert!(
                e.starts_with("Restart option not allowed by the 'Update Strains First' task"),
                "{e}"
            );
        }
        // Off (|s| ≤ 1e-6) is never an error.
        assert!(control(0.0, StrainUpdate::Usf).is_ok());
    }

    #[test]
    fn transport_factor_must_lie_between_zero_and_one() {
        for f in [0.0, 1.0, -0.5, f64::NAN] {
            let timing = Timing {
                transport_factor: f,
                ..Timing::default()
            };
            let e = TimeStepControl::new(&timing, StrainUpdate::Usf, 1.0, &OutputUnits::Legacy);
            assert!(
                e.unwrap_err().to_string().starts_with("TransTimeFactor"),
                "{f}"
            );
        }
    }

    #[test]
    fn sixth_failure_of_a_step_stops_the_run() {
        let mut c = control(-0.5, StrainUpdate::UslPlus).unwrap();
        let mut clock = Clock {
            time: 1.0,
            step: 7,
            dt: 1.0,
            max_time: 2.0,
        };
        let mut notices = Vec::new();
        for done in 0..MAX_RESTARTS {
            c.restart(done, &mut clock, &mut [], &mut notices).unwrap();
        }
        assert_eq!(clock.dt, 0.5f64.powi(5));
        let e = c.restart(MAX_RESTARTS, &mut clock, &mut [], &mut notices);
        assert_eq!(
            e,
            Err(RunError::RestartFailed {
                restarts: 5,
                step: 7,
                time: 1.0,
                dt: 0.03125
            })
        );
        assert_eq!((c.restarted_steps, c.restarts), (1, 5));
        assert_eq!(notices.len(), 6, "{notices:?}");
        assert_eq!(
            notices[1],
            "# Restart #1 of time step #7 with time step 500 ms"
        );
        assert_eq!(
            notices[5],
            "# Restart #5 of time step #7 with time step 31.25 ms"
        );
    }

    #[test]
    fn format_g_keeps_six_significant_digits() {
        assert_eq!(format_g(0.0159090231), "0.015909");
        assert_eq!(format_g(1.5), "1.5");
        assert_eq!(format_g(31.818046), "31.818");
        assert_eq!(format_g(2.0), "2");
        assert_eq!(format_g(1.234567e-7), "1.23457e-7");
        assert_eq!(format_g(123456789.0), "1.23457e8");
    }
}
