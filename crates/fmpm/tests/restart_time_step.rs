//! Restarting time steps (`<RestartScaling CFL="φ">s</RestartScaling>`,
//! `nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.2).
//!
//! **Rule.** After the grid forces, a step whose implied nodal travel
//! d_i = |p_i + ½ Δt f_i| Δt/m_i exceeds φ Δx_min on some active node is redone from the start
//! with Δt ← |s| Δt, at most five times; the smaller Δt is kept.
//!
//! **Free fall (analytic).** A stress-free block falling under gravity g has, in every node,
//! p/m = v = g t_n and f/m = g, so d_n = (g t_n + ½ g Δt) Δt. The test steps that recurrence
//! (restart while d_n > φ Δx_min, then t += Δt) and requires the engine to restart in exactly
//! the same steps and to use exactly the same Δt values (they are Δt₀ times powers of ½, so
//! exact; with s = 0.9 they are the same products of 0.9). Each decision of the recurrence is
//! at least 0.5 % away from the limit (measured 2.6 % and 0.59 %), so round-off in the nodal
//! sums (~1e-15) cannot flip it. The s = 0.9 case restarts one step twice.
//!
//! **Complete restore.** For an elastic block with a velocity gradient (so stress develops),
//! falling under gravity, with a line of nodes held at v_x = 0 (so the BC forces depend on Δt),
//! a run with restarting must equal, bit for bit, a run without it whose Δt is halved by hand
//! from the restarted step on (in every step, the Δt the restarted run ended it with): the
//! abandoned tries leave nothing behind, and the redone try uses the new Δt throughout. The
//! limit is put half-way between the largest nodal travel of the earlier steps and that of the
//! first step that travels farther, measured in a run without restarting from the nodal
//! fields the test sees; the first restart must come in exactly that step.

mod common;

use common::*;
use fmpm::error::RunError;
use fmpm::model::{
    Analysis, BcDirection, Geometry, Model, RestartScaling, ShapeFunction, StrainUpdate,
};
use fmpm::{ArchiveSink, Dim, ModelError, Simulation, D2, D3};

const G: f64 = 1000.0; // mm/s²
const DT0: f64 = 1e-3; // s (the user TimeStep; the CFL step is far larger)
const H: f64 = 1.0; // mm

/// A block of soft material at rest in the middle of a 1 mm grid, with gravity along −y.
fn falling_block<D: Dim>(strain_update: StrainUpdate, velocity_gradient: bool) -> Model {
    let (analysis, limits, geometry) = if D::N == 3 {
        (
            Analysis::ThreeD,
            vec![(0.0, 8.0), (0.0, 12.0), (0.0, 6.0)],
            Geometry::Box {
                min: [2.0, 6.0, 2.0],
                max: [6.0, 10.0, 4.0],
            },
        )
    } else {
        (
            Analysis::PlaneStrain,
            vec![(0.0, 10.0), (0.0, 12.0)],
            Geometry::Rect {
                min: [2.0, 6.0],
                max: [8.0, 10.0],
            },
        )
    };
    let mut m = Model::new(analysis, grid(&limits, H));
    // c ≈ 37 mm/s: the CFL step (≈ 0.014 s) is far above Δt₀.
    m.materials.push(linear_elastic("block", 1e-3, 1.0, 0.3));
    // A rotation plus shear about the block's centre: the corner moving down, which gravity
    // speeds up, travels farthest.
    let functions = match (velocity_gradient, D::N) {
        (false, _) => [None, None, None],
        (true, 3) => [Some("20*(y-8)"), Some("-10*(x-4)"), None],
        (true, _) => [Some("20*(y-8)"), Some("-10*(x-5)"), None],
    };
    m.regions
        .push(body_with_functions(0, geometry, [0.0; 3], functions));
    m.method.shape = ShapeFunction::UGimp;
    m.method.strain_update = strain_update;
    m.gravity = [0.0, -G, 0.0];
    m.timing.time_step = Some(DT0);
    m.timing.max_time = 1.0;
    m
}

fn with_restart(mut m: Model, scaling: f64, cfl: f64) -> Model {
    m.timing.restart = Some(RestartScaling { scaling, cfl });
    m
}

/// Records each step's Δt and end time, as the run loop leaves them.
#[derive(Default)]
struct StepLog {
    steps: Vec<(u64, f64, f64)>,
    particle_archives: Vec<f64>,
    global_rows: Vec<f64>,
}

impl<D: Dim> ArchiveSink<D> for StepLog {
    fn particle_archive(&mut self, sim: &Simulation<D>) -> Result<(), String> {
        self.particle_archives.push(sim.clock.time);
        Ok(())
    }
    fn global_row(&mut self, sim: &Simulation<D>) -> Result<(), String> {
        self.global_rows.push(sim.clock.time);
        Ok(())
    }
    fn after_step(&mut self, sim: &Simulation<D>) {
        self.steps
            .push((sim.clock.step, sim.clock.dt, sim.clock.time));
    }
}

/// Largest |p + ½ Δt f| Δt/m over the active nodes without velocity BCs, from the fields a
/// finished step leaves (no symmetry planes, and the update pass changes f only on BC nodes:
/// p̂ is the tested momentum and f the tested force). BC nodes travel less than their
/// neighbours, so leaving them out keeps the maximum.
fn max_travel<D: Dim>(sim: &Simulation<D>, dt: f64) -> f64 {
    let n = &sim.nodes;
    let held: Vec<usize> = sim.bcs.list.iter().map(|b| b.node as usize).collect();
    (0..n.mass.len())
        .filter(|&i| n.active[i] && !held.contains(&i))
        .map(|i| {
            let scale = dt / n.mass[i];
            let d2: f64 = (0..D::N)
                .map(|a| {
                    let d = (n.momentum_copy[i][a] + n.force[i][a] * (0.5 * dt)) * scale;
                    d * d
                })
                .sum();
            d2.sqrt()
        })
        .fold(0.0, f64::max)
}

/// The free-fall recurrence: (Δt used, restarts) for steps 1..=n.
fn free_fall_schedule(limit: f64, factor: f64, n: usize) -> Vec<(f64, u32)> {
    let (mut t, mut dt) = (0.0, DT0);
    let mut out = Vec::new();
    for _ in 0..n {
        let mut restarts = 0;
        loop {
            let d = (G * t + 0.5 * G * dt) * dt;
            assert!(
                (d - limit).abs() > 5e-3 * limit,
                "the test is ill-posed: d = {d} is within 0.5 % of the limit {limit}"
            );
            if d <= limit {
                break;
            }
            dt *= factor;
            restarts += 1;
        }
        out.push((dt, restarts));
        t += dt;
    }
    out
}

/// Steps a free-falling block with `<RestartScaling CFL="φ">scaling</RestartScaling>`, φ Δx =
/// `multiple` g Δt₀², and compares every step's Δt and restart count with the recurrence.
fn free_fall_follows_the_recurrence<D: Dim>(
    scaling: f64,
    multiple: f64,
    steps: usize,
) -> (Simulation<D>, Vec<usize>) {
    let phi = multiple * G * DT0 * DT0 / H;
    let expected = free_fall_schedule(phi * H, scaling.abs(), steps);
    let model = with_restart(
        falling_block::<D>(StrainUpdate::UslPlus, false),
        scaling,
        phi,
    );
    let mut sim = Simulation::<D>::new(&model).unwrap();
    for (k, want) in expected.iter().enumerate() {
        let before = sim.time_control.restarts;
        advance(&mut sim);
        let got = (sim.clock.dt, (sim.time_control.restarts - before) as u32);
        assert_eq!(got, *want, "step {}", k + 1);
    }
    let restarted = (0..steps).filter(|&k| expected[k].1 > 0).collect();
    (sim, restarted)
}

fn free_fall_restarts_exactly_where_the_travel_first_exceeds_the_limit<D: Dim>() {
    // φ Δx = 4.75 g Δt₀²: d = g Δt₀² (n − ½) first exceeds it in step 6; at Δt₀/2 it exceeds
    // it again in step 15.
    let (sim, restarted) = free_fall_follows_the_recurrence::<D>(-0.5, 4.75, 40);
    assert_eq!(restarted, vec![5, 14], "restarted steps (0-based)");
    assert_eq!(sim.clock.dt, 0.25 * DT0);
    assert_eq!(
        (sim.time_control.restarted_steps, sim.time_control.restarts),
        (2, 2)
    );
    // Verbose (s < 0): the first-time warning, then one line per restart.
    assert!(
        sim.notices[0].starts_with("MPM step restarted with smaller time step (first in step 6"),
        "{:?}",
        sim.notices
    );
    assert_eq!(
        &sim.notices[1..],
        [
            "# Restart #1 of time step #6 with time step 0.5 ms",
            "# Restart #1 of time step #15 with time step 0.25 ms"
        ]
    );

    // s = 0.9, φ Δx = 4.8 g Δt₀²: step 6 needs two restarts (Δt₀ · 0.9²), later steps one each.
    let (sim, restarted) = free_fall_follows_the_recurrence::<D>(0.9, 4.8, 40);
    assert_eq!(sim.time_control.restarted_steps, restarted.len() as u64);
    assert_eq!(sim.time_control.restarts, restarted.len() as u64 + 1);
    assert!(restarted.len() >= 10, "{restarted:?}");
    // s > 0 restarts silently: only the first-time warning.
    assert_eq!(sim.notices.len(), 1, "{:?}", sim.notices);
}

#[test]
fn free_fall_restarts_exactly_where_the_travel_first_exceeds_the_limit_2d() {
    free_fall_restarts_exactly_where_the_travel_first_exceeds_the_limit::<D2>();
}

#[test]
fn free_fall_restarts_exactly_where_the_travel_first_exceeds_the_limit_3d() {
    free_fall_restarts_exactly_where_the_travel_first_exceeds_the_limit::<D3>();
}

fn same_state<D: Dim>(a: &Simulation<D>, b: &Simulation<D>, step: u64) {
    let (p, q) = (&a.particles, &b.particles);
    assert_eq!(p.position, q.position, "positions after step {step}");
    assert_eq!(p.velocity, q.velocity, "velocities after step {step}");
    assert_eq!(p.stress, q.stress, "stresses after step {step}");
    assert_eq!(p.def_grad, q.def_grad, "F after step {step}");
    assert_eq!(p.work_energy, q.work_energy, "work after step {step}");
    assert_eq!(p.cell, q.cell, "cells after step {step}");
    assert_eq!(
        a.bcs.reaction, b.bcs.reaction,
        "reactions after step {step}"
    );
    assert_eq!(a.clock, b.clock, "clocks after step {step}");
}

fn restarted_step_equals_a_run_with_the_smaller_dt_from_that_step_on<D: Dim>(su: StrainUpdate) {
    let mut base = falling_block::<D>(su, true);
    let x = if D::N == 3 { 4.0 } else { 5.0 };
    let line = if D::N == 3 {
        Geometry::Box {
            min: [x - 0.1, 0.0, 0.0],
            max: [x + 0.1, 12.0, 6.0],
        }
    } else {
        Geometry::Rect {
            min: [x - 0.1, 0.0],
            max: [x + 0.1, 12.0],
        }
    };
    base.velocity_bcs
        .push(fixed_velocity(line, BcDirection::X, 0.0));
    // Nodal travel per step without restarting; the first restart is due in the first step
    // that travels farther than every earlier one (by 0.5 % at least).
    const STEPS: usize = 16;
    let mut free = Simulation::<D>::new(&base).unwrap();
    let mut travel = Vec::new();
    for _ in 0..STEPS {
        let dt = free.clock.dt;
        advance(&mut free);
        travel.push(max_travel(&free, dt));
    }
    assert!(
        free.particles
            .stress
            .iter()
            .any(|s| s.as_ref().iter().any(|v| v.abs() > 1e-3)),
        "the block must carry stress"
    );
    let k = (1..STEPS)
        .find(|&n| travel[n] > 1.005 * travel[..n].iter().cloned().fold(0.0, f64::max))
        .unwrap_or_else(|| panic!("no step travels farthest so far: {travel:?}"));
    let before = travel[..k].iter().cloned().fold(0.0, f64::max);
    let limit = 0.5 * (before + travel[k]);

    // The run by hand takes, in each step, the Δt the restarted run ended that step with.
    let mut restarted = Simulation::<D>::new(&with_restart(base.clone(), 0.5, limit / H)).unwrap();
    let mut by_hand = Simulation::<D>::new(&base).unwrap();
    for step in 1..=STEPS as u64 {
        let restarts = restarted.time_control.restarts;
        advance(&mut restarted);
        let restarted_now = restarted.time_control.restarts > restarts;
        if step <= k as u64 + 1 {
            assert_eq!(restarted_now, step == k as u64 + 1, "step {step}");
        }
        by_hand.clock.dt = restarted.clock.dt;
        advance(&mut by_hand);
        same_state(&restarted, &by_hand, step);
    }
    assert!(restarted.clock.dt <= 0.5 * DT0);
}

#[test]
fn restarted_step_equals_a_run_with_the_smaller_dt_from_that_step_on_2d() {
    for su in [StrainUpdate::UslPlus, StrainUpdate::UslMinus] {
        restarted_step_equals_a_run_with_the_smaller_dt_from_that_step_on::<D2>(su);
    }
}

#[test]
fn restarted_step_equals_a_run_with_the_smaller_dt_from_that_step_on_3d() {
    restarted_step_equals_a_run_with_the_smaller_dt_from_that_step_on::<D3>(StrainUpdate::UslPlus);
}

#[test]
fn a_sixth_failure_stops_the_run_after_archiving_the_unchanged_state() {
    // φ so small that step 1 fails at every Δt tried.
    let mut model = with_restart(
        falling_block::<D2>(StrainUpdate::UslPlus, false),
        0.5,
        1e-12,
    );
    // One step only: a step that ended instead of failing would finish the run.
    model.timing.max_time = 0.0;
    let mut sim = Simulation::<D2>::new(&model).unwrap();
    let initial = sim.particles.clone();
    let mut log = StepLog::default();
    let e = sim.run(&mut log).unwrap_err();
    let dt = DT0 / 32.0;
    assert_eq!(
        e,
        RunError::RestartFailed {
            restarts: 5,
            step: 1,
            time: 0.0,
            dt
        }
    );
    assert_eq!(
        e.to_string(),
        format!("Current time step still fails after 5 restarts (step 1, t = 0e0, last time step {dt:e})")
    );
    // Archives at t = 0 and, as the last one, at t_n + the last (reduced) Δt.
    assert_eq!(log.particle_archives, vec![0.0, dt]);
    assert_eq!(log.global_rows, vec![0.0, dt]);
    assert!(log.steps.is_empty());
    // The clock keeps the failed step's start; the particles are as they started.
    assert_eq!((sim.clock.step, sim.clock.time, sim.clock.dt), (1, 0.0, dt));
    assert_eq!(sim.particles.position, initial.position);
    assert_eq!(sim.particles.velocity, initial.velocity);
    assert_eq!(sim.particles.stress, initial.stress);
    assert_eq!(
        (sim.time_control.restarted_steps, sim.time_control.restarts),
        (1, 5)
    );
}

#[test]
fn restarting_needs_a_method_that_updates_strains_last() {
    for su in [
        StrainUpdate::Usf,
        StrainUpdate::UsavgPlus,
        StrainUpdate::UsavgMinus,
    ] {
        let model = with_restart(falling_block::<D2>(su, false), 0.5, 0.5);
        match Simulation::<D2>::new(&model) {
            Err(ModelError::Unsupported(msg)) => assert!(
                msg.starts_with("Restart option not allowed by the 'Update Strains First' task"),
                "{msg}"
            ),
            other => panic!("{su:?}: expected the USL-only error, got {other:?}"),
        }
    }
    // |s| ≤ 1e-6 is off, and then any method runs.
    let off = with_restart(falling_block::<D2>(StrainUpdate::Usf, false), 1e-7, 0.5);
    let sim = Simulation::<D2>::new(&off).unwrap();
    assert_eq!(sim.time_control.restart, None);
}

#[test]
fn a_run_without_restarts_never_changes_dt() {
    // Restarting on, but φ large: the same results as without it, bit for bit.
    let base = falling_block::<D2>(StrainUpdate::UslPlus, true);
    let mut on = Simulation::<D2>::new(&with_restart(base.clone(), -0.5, 100.0)).unwrap();
    let mut off = Simulation::<D2>::new(&base).unwrap();
    for step in 1..=20 {
        advance(&mut on);
        advance(&mut off);
        same_state(&on, &off, step);
    }
    assert_eq!(on.time_control.restarts, 0);
    assert!(on.notices.is_empty());
}
