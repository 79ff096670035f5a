//! The AdjustTimeStep custom task (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.3).
//!
//! **Rule.** In each due step, after the particle update, Δt_new = min_p min(C Δx_min/c_p*,
//! (1 + q) Δt) with c_p* = max(c_p, |v_p| C/c_v) (c_v = C without `velocityCFL`); it takes effect
//! at once, so the step that computed it ends at t_n + Δt_new. Due: t_n + Δt ≥ the next
//! particle-archive time (no `adjustTime`), or t_n + Δt ≥ next with next = T, 2T, … (an
//! accumulated sum).
//!
//! **Cases.** A block translating at constant velocity carries no stress, so every particle has
//! the same c_p* and the rule reduces to a recurrence the test steps alongside the engine,
//! comparing every step's Δt and end time exactly:
//! - the spec's own numbers (TwoDisks material, 2 mm cells, C = 0.5, TimeStep 0.005 ms,
//!   maxIncrease 0.5, ArchiveTime 0.25 ms): Δt rises ×1.5 at each archive step, 0.0075, 0.01125,
//!   0.016875, 0.0253125 ms, then holds the CFL value 0.031818 ms; the verbose task (v = 1, a
//!   report ratio of 2) reports 2.25X twice;
//! - a soft block faster than its wave speed, with velocityCFL 0.25 and adjustTime 0.1 ms:
//!   Δt doubles (maxIncrease 1) at each due step until it reaches c_v Δx/|v| (closed form).

mod common;

use common::*;
use fmpm::model::{AdjustTimeStep, Analysis, CustomTask, Geometry, Model, ShapeFunction};
use fmpm::{ArchiveSink, Dim, ModelError, Simulation, D2, D3};

/// Each step's (Δt it ended with, end time, x of particle 0).
#[derive(Default)]
struct StepLog {
    steps: Vec<(f64, f64, f64)>,
}

impl<D: Dim> ArchiveSink<D> for StepLog {
    fn particle_archive(&mut self, _: &Simulation<D>) -> Result<(), String> {
        Ok(())
    }
    fn global_row(&mut self, _: &Simulation<D>) -> Result<(), String> {
        Ok(())
    }
    fn after_step(&mut self, sim: &Simulation<D>) {
        self.steps
            .push((sim.clock.dt, sim.clock.time, sim.particles.position[0][0]));
    }
}

/// A block translating at `v` (mm/s), in a grid of `h` mm cells.
fn moving_block<D: Dim>(e: f64, rho: f64, h: f64, v: [f64; 3], task: AdjustTimeStep) -> Model {
    let (analysis, limits, geometry) = if D::N == 3 {
        (
            Analysis::ThreeD,
            vec![(0.0, 40.0), (0.0, 12.0), (0.0, 8.0)],
            Geometry::Box {
                min: [2.0, 2.0, 2.0],
                max: [8.0, 6.0, 6.0],
            },
        )
    } else {
        (
            Analysis::PlaneStrain,
            vec![(0.0, 40.0), (0.0, 12.0)],
            Geometry::Rect {
                min: [2.0, 2.0],
                max: [10.0, 6.0],
            },
        )
    };
    let mut m = Model::new(analysis, grid(&limits, h));
    m.materials.push(linear_elastic("block", rho, e, 0.33));
    m.regions.push(body(0, geometry, v));
    m.method.shape = ShapeFunction::UGimp;
    m.custom_tasks.push(CustomTask::AdjustTimeStep(task));
    m
}

/// The recurrence: steps (Δt ended with, end time) while t ≤ max_time, adjusting to
/// min(limit, (1 + q) Δt) in due steps.
fn recurrence(
    dt0: f64,
    max_time: f64,
    limit: f64,
    q: f64,
    mut due: impl FnMut(f64, f64) -> bool,
) -> Vec<(f64, f64)> {
    let (mut t, mut dt) = (0.0, dt0);
    let mut out = Vec::new();
    while t <= max_time {
        if due(t, dt) {
            dt = limit.min((1.0 + q) * dt);
        }
        t += dt;
        out.push((dt, t));
    }
    out
}

fn spec_sequence_at_archive_steps<D: Dim>() {
    let task = AdjustTimeStep {
        interval: None,
        max_increase: Some(0.5),
        velocity_cfl: None,
        report_ratio: Some(2.0),
    };
    // TwoDisks: E = 1 MPa, ν = 0.33, ρ = 1.5 g/cm³, 2 mm cells, 2500 mm/s.
    let mut model = moving_block::<D>(1e6, 1.5e-3, 2.0, [2500.0, 0.0, 0.0], task);
    model.timing.time_step = Some(5e-6);
    model.timing.max_time = 2e-3;
    model.archive_time = Some(2.5e-4);
    let mut sim = Simulation::<D>::new(&model).unwrap();
    let c = sim.materials[0].wave_speed();
    let cfl_step = (0.5 * 2.0) / c;
    assert!((cfl_step - 3.1818046e-5).abs() < 1e-12, "{cfl_step}");

    let mut log = StepLog::default();
    sim.run(&mut log).unwrap();

    let mut next_archive = 2.5e-4;
    let mut due_steps = Vec::new();
    let mut k = 0;
    let expected = recurrence(5e-6, 2e-3, cfl_step, 0.5, |t, dt| {
        k += 1;
        // Due when the step reaches the next archive time; it then archives too (Δt only
        // grows here, so the end time t + Δt_new reaches it as well).
        let due = t + dt >= next_archive;
        if due {
            due_steps.push(k);
            next_archive += 2.5e-4;
        }
        due
    });
    let got: Vec<(f64, f64)> = log.steps.iter().map(|&(dt, t, _)| (dt, t)).collect();
    assert_eq!(got, expected);

    // The spec's values (ms), then the CFL step.
    let mut changes: Vec<f64> = vec![5e-6];
    for &(dt, _) in &got {
        if dt != *changes.last().unwrap() {
            changes.push(dt);
        }
    }
    let spec = [0.005, 0.0075, 0.01125, 0.016875, 0.0253125];
    for (dt, ms) in changes.iter().zip(spec) {
        assert!((dt * 1e3 - ms).abs() < 1e-15, "{changes:?}");
    }
    assert_eq!(changes.len(), 6, "{changes:?}");
    assert_eq!(changes[5], cfl_step);
    assert_eq!(sim.clock.dt, cfl_step);
    // maxIncrease holds in every step.
    let mut previous = 5e-6;
    for &(dt, _) in &got {
        assert!(dt <= 1.5 * previous * (1.0 + 1e-15));
        previous = dt;
    }
    // The first adjusting step was integrated with the old Δt but ends at t_n + Δt_new.
    let first = due_steps[0] - 1;
    let (dt_new, t_end, x_end) = log.steps[first];
    let (_, t_start, x_start) = log.steps[first - 1];
    assert_eq!(dt_new, 5e-6 * 1.5);
    assert_eq!(t_end, t_start + dt_new);
    assert!(((x_end - x_start) - 2500.0 * 5e-6).abs() < 1e-12);
    // Verbose: changes of more than 2X since the last report.
    let step_of = |dt: f64| got.iter().position(|&(d, _)| d == dt).unwrap() + 1;
    assert_eq!(
        sim.notices,
        [
            format!(
                "# Step: {}: time step changed 2.25X to 0.01125 ms",
                step_of(changes[2])
            ),
            format!(
                "# Step: {}: time step changed 2.25X to 0.0253125 ms",
                step_of(changes[4])
            ),
        ]
    );
}

#[test]
fn max_increase_raises_a_small_time_step_at_archive_steps_to_the_cfl_value_2d() {
    spec_sequence_at_archive_steps::<D2>();
}

#[test]
fn max_increase_raises_a_small_time_step_at_archive_steps_to_the_cfl_value_3d() {
    spec_sequence_at_archive_steps::<D3>();
}

fn velocity_limit_at_interval_steps<D: Dim>() {
    const T: f64 = 1e-4;
    const V: f64 = 300.0;
    let task = AdjustTimeStep {
        interval: Some(T),
        max_increase: Some(1.0),
        velocity_cfl: Some(0.25),
        report_ratio: Some(1.5),
    };
    // ρ = 1e-3, E chosen so that c ≈ 100 mm/s < |v| C/c_v = 600 mm/s; v = (0.6, 0.8) V, so
    // that the speed is the Euclidean norm (Σ|v_a| would be 1.4 V).
    let mut model = moving_block::<D>(7.4, 1e-3, 1.0, [0.6 * V, 0.8 * V, 0.0], task);
    model.timing.time_step = Some(1e-5);
    model.timing.max_time = 1e-2;
    let mut sim = Simulation::<D>::new(&model).unwrap();
    let c = sim.materials[0].wave_speed();
    assert!(c > 80.0 && c < 120.0, "{c}");
    let speed = ((0.6 * V) * (0.6 * V) + (0.8 * V) * (0.8 * V)).sqrt();
    let limit = (0.5 * 1.0) / (speed / (0.25 / 0.5));
    assert!((limit - 0.25 * 1.0 / V).abs() < 1e-15 * limit);

    let mut log = StepLog::default();
    sim.run(&mut log).unwrap();
    let mut next = T;
    let expected = recurrence(1e-5, 1e-2, limit, 1.0, |t, dt| {
        let due = t + dt >= next;
        if due {
            next += T;
        }
        due
    });
    let got: Vec<(f64, f64)> = log.steps.iter().map(|&(dt, t, _)| (dt, t)).collect();
    assert_eq!(got, expected);
    assert_eq!(sim.clock.dt, limit);
    // 1e-5 doubled six times is 6.4e-4 < limit = 8.33e-4 < 1.28e-3: seven changes; the six
    // doublings exceed the report ratio 1.5 and are reported with the velocity remark, the last
    // change (1.30208X) is not.
    assert_eq!(sim.notices.len(), 6, "{:?}", sim.notices);
    let remark = " (some velocities exceed wave speed)";
    assert!(sim.notices[0].ends_with(&format!("time step changed 2X to 0.02 ms{remark}")));
    assert!(sim.notices[5].ends_with(&format!("time step changed 2X to 0.64 ms{remark}")));
}

#[test]
fn velocity_cfl_caps_the_time_step_of_fast_particles_at_interval_steps_2d() {
    velocity_limit_at_interval_steps::<D2>();
}

#[test]
fn velocity_cfl_caps_the_time_step_of_fast_particles_at_interval_steps_3d() {
    velocity_limit_at_interval_steps::<D3>();
}

#[test]
fn only_one_adjust_time_step_task_and_valid_parameters() {
    let task = AdjustTimeStep {
        interval: None,
        max_increase: None,
        velocity_cfl: None,
        report_ratio: None,
    };
    let mut model = moving_block::<D2>(1e6, 1.5e-3, 2.0, [0.0; 3], task);
    model.custom_tasks.push(CustomTask::AdjustTimeStep(task));
    let e = Simulation::<D2>::new(&model).unwrap_err();
    assert!(
        e.to_string()
            .contains("Only one AdjustTimeStepTask allowed"),
        "{e}"
    );
    for bad in [
        AdjustTimeStep {
            interval: Some(-1.0),
            ..task
        },
        AdjustTimeStep {
            max_increase: Some(0.0),
            ..task
        },
        AdjustTimeStep {
            velocity_cfl: Some(f64::NAN),
            ..task
        },
        AdjustTimeStep {
            report_ratio: Some(0.5),
            ..task
        },
    ] {
        let model = moving_block::<D2>(1e6, 1.5e-3, 2.0, [0.0; 3], bad);
        match Simulation::<D2>::new(&model) {
            Err(ModelError::Invalid { what, .. }) => {
                assert!(what.starts_with("AdjustTimeStep "), "{what}")
            }
            other => panic!("{bad:?}: {other:?}"),
        }
    }
}
