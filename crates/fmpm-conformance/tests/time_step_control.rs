//! The time-step-control runs of the spec's verification record
//! (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §5, own inputs checked against NairnMPM 19.0
//! global archives written at every step), rebuilt from the `two-disks` reference input with the
//! edits the record names, read through the XML reader and run by the engine.
//!
//! The record gives, for each run, the number of steps NairnMPM took (and for the restart runs
//! the number of restarts); those counts depend on every restart decision and every adjusted
//! Δt, so they are compared exactly:
//!
//! | run | NairnMPM |
//! |---|---|
//! | USL+, RestartScaling −0.5 CFL 0.2, AdjustTimeStep adjustTime 0.05 ms, maxIncrease 0.5, 12 ms | 905 steps, 62 restarts |
//! | same with CFL 0.1 | 1852 steps, 78 restarts |
//! | USL+, RestartScaling −0.5 CFL 0.02, adjustTime 0.1 ms, maxIncrease 0.1 | stops after 5 restarts in step 472 (471 steps); the 7th step ends at 0.0954541 + 0.0174999 ms |
//! | USAVG+, TimeStep 0.005 ms, AdjustTimeStep at archive times (0.25 ms), maxIncrease 0.5, 12 ms | 467 steps |
//! | USAVG+, E = 0.01 MPa, AdjustTimeStep 0.5 ms with velocityCFL 0.25 (20 ms) | 132 steps |
//!
//! Without the reference folder every test says so and passes.

use fmpm::{AnySimulation, ArchiveSink, RunError, Simulation, D2};
use fmpm_conformance::reference_dir;

/// The two-disks input with `edits` (text replacements) applied, or `None` without the
/// reference folder.
fn two_disks_variant(edits: &[(&str, &str)]) -> Option<String> {
    let Some(root) = reference_dir() else {
        println!("NairnMPM reference cases not found: not checked");
        return None;
    };
    let path = root.join("two-disks").join("input.xml");
    let Ok(mut xml) = std::fs::read_to_string(&path) else {
        println!("{} is absent: not checked", path.display());
        return None;
    };
    for (from, to) in edits {
        assert!(xml.contains(from), "the two-disks input lacks {from:?}");
        xml = xml.replacen(from, to, 1);
    }
    Some(xml)
}

const MAX_TIME_12: (&str, &str) = (r#"<!ENTITY maxtime "20">"#, r#"<!ENTITY maxtime "12">"#);
const GIMP: &str = "<GIMP/>";

fn with_tasks(task: &str) -> (&'static str, String) {
    (
        "</JANFEAInput>",
        format!("<CustomTasks>{task}</CustomTasks>\n</JANFEAInput>"),
    )
}

/// Each step's end time.
#[derive(Default)]
struct EndTimes(Vec<f64>);

impl ArchiveSink<D2> for EndTimes {
    fn particle_archive(&mut self, _: &Simulation<D2>) -> Result<(), String> {
        Ok(())
    }
    fn global_row(&mut self, _: &Simulation<D2>) -> Result<(), String> {
        Ok(())
    }
    fn after_step(&mut self, sim: &Simulation<D2>) {
        self.0.push(sim.clock.time);
    }
}

fn run(xml: &str) -> (Simulation<D2>, EndTimes, Result<(), RunError>) {
    let input = fmpm_nairn::read_str(xml, "two-disks variant").unwrap_or_else(|e| panic!("{e}"));
    let AnySimulation::D2(mut sim) = AnySimulation::new(&input.model).unwrap() else {
        panic!("two-disks is 2D");
    };
    let mut times = EndTimes::default();
    let result = sim.run(&mut times);
    (sim, times, result)
}

fn restart_run(cfl: &str, adjust: &str, increase: &str) -> Option<String> {
    let header = format!(
        "<GIMP/>\n    <MPMMethod>3</MPMMethod>\n    <RestartScaling CFL=\"{cfl}\">-0.5</RestartScaling>"
    );
    let tasks = with_tasks(&format!(
        "<Schedule name='AdjustTimeStep'><Parameter name='adjustTime'>{adjust}</Parameter>\
         <Parameter name='maxIncrease'>{increase}</Parameter></Schedule>"
    ));
    two_disks_variant(&[MAX_TIME_12, (GIMP, &header), (tasks.0, &tasks.1)])
}

#[test]
fn restarts_with_cfl_0_2_take_905_steps_and_62_restarts() {
    let Some(xml) = restart_run("0.2", "0.05", "0.5") else {
        return;
    };
    let (sim, _, result) = run(&xml);
    result.unwrap();
    let tc = &sim.time_control;
    println!(
        "{} steps, {} restarts in {} steps, dt {:?}",
        sim.clock.step, tc.restarts, tc.restarted_steps, tc.dt_range
    );
    assert_eq!((sim.clock.step, tc.restarts), (905, 62));
    let report = fmpm_output::log::report_text(
        &sim,
        std::time::Duration::ZERO,
        &fmpm_output::log::RunOutcome::Finished,
    );
    assert!(
        report.contains(&format!(
            "Restarted steps:  {} (62 restarts in all)",
            tc.restarted_steps
        )),
        "{report}"
    );
}

#[test]
fn restarts_with_cfl_0_1_take_1852_steps_and_78_restarts() {
    let Some(xml) = restart_run("0.1", "0.05", "0.5") else {
        return;
    };
    let (sim, _, result) = run(&xml);
    result.unwrap();
    assert_eq!((sim.clock.step, sim.time_control.restarts), (1852, 78));
}

#[test]
fn restarts_with_cfl_0_02_stop_in_step_472_after_five_restarts() {
    let Some(xml) = restart_run("0.02", "0.1", "0.1") else {
        return;
    };
    let (sim, times, result) = run(&xml);
    match result {
        Err(RunError::RestartFailed { restarts, step, .. }) => {
            assert_eq!((restarts, step), (5, 472))
        }
        other => panic!("expected the restart failure, got {other:?}"),
    }
    assert_eq!((times.0.len(), sim.clock.step), (471, 472));
    // The 7th step adjusts (t₆ + Δt ≥ 0.1 ms) and ends with the new Δt = 1.1 × 0.015909 ms.
    let t7 = times.0[6] * 1e3;
    assert!(
        (times.0[5] * 1e3 - 0.0954541).abs() < 1e-7,
        "{}",
        times.0[5]
    );
    assert!((t7 - (0.0954541 + 0.0174999)).abs() < 2e-7, "{t7}");
}

#[test]
fn adjusting_a_small_time_step_at_archive_times_takes_467_steps() {
    let tasks = with_tasks(
        "<Schedule name='AdjustTimeStep'><Parameter name='maxIncrease'>0.5</Parameter></Schedule>",
    );
    let Some(xml) = two_disks_variant(&[
        MAX_TIME_12,
        (r#"<!ENTITY atime ".5">"#, r#"<!ENTITY atime ".25">"#),
        (GIMP, "<GIMP/>\n    <TimeStep units=\"ms\">0.005</TimeStep>"),
        (tasks.0, &tasks.1),
    ]) else {
        return;
    };
    let (sim, _, result) = run(&xml);
    result.unwrap();
    assert_eq!(sim.clock.step, 467);
    // From 0.005 ms up by ×1.5 per archive step to the CFL value.
    let (lo, hi) = sim.time_control.dt_range.unwrap();
    assert!((lo * 1e3 - 0.005).abs() < 1e-12, "{lo}");
    assert!((hi * 1e3 - 0.031818046).abs() < 1e-8, "{hi}");
}

#[test]
fn soft_disks_with_velocity_cfl_take_132_steps() {
    let tasks = with_tasks(
        "<Schedule name='AdjustTimeStep'><Parameter name='adjustTime'>0.5</Parameter>\
         <Parameter name='velocityCFL'>0.25</Parameter></Schedule>",
    );
    let Some(xml) = two_disks_variant(&[
        (r#"<!ENTITY modulus "1.0">"#, r#"<!ENTITY modulus "0.01">"#),
        (tasks.0, &tasks.1),
    ]) else {
        return;
    };
    let (sim, times, result) = run(&xml);
    result.unwrap();
    assert_eq!(sim.clock.step, 132);
    // The first adjustment (step 2) goes from 0.318 ms to 0.2 ms: c* = 2500 × 0.5/0.25 mm/s.
    assert!((times.0[0] * 1e3 - 0.31818046).abs() < 1e-7);
    assert!((times.0[1] - times.0[0] - 2e-4).abs() < 1e-12);
}
