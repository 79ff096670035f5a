//! The PeriodicXPIC custom task and the damping options (function, feedback and material
//! `PDamping`): the reference inputs that use them, the precedence rules, the units, and the
//! located errors (spec `periodicxpic-custom-task.md`, `damping-options.md`,
//! `fmpm-algorithm-notes.md` §6, §7, §12.6–12.7).

mod common;

use common::{expect_error, Xml};
use fmpm::model::{CustomTask, Damping, ParticleUpdate, PeriodicXpic, XpicSchedule};
use fmpm::Model;
use std::path::{Path, PathBuf};

// ---------------------------------------------------------------------------------------------
// Reference inputs

fn reference_dir() -> Option<PathBuf> {
    let dir = match std::env::var("FMPM_NAIRN_REFERENCE") {
        Ok(d) => PathBuf::from(d),
        Err(_) => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/nairn-reference"),
    };
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!(
            "SKIPPED: the NairnMPM reference cases are not here ({} does not exist; set \
             FMPM_NAIRN_REFERENCE to their folder)",
            dir.display()
        );
        None
    }
}

fn read_case(dir: &Path, case: &str) -> Model {
    let input = fmpm_nairn::read_file(&dir.join(case).join("input.xml"))
        .unwrap_or_else(|e| panic!("{case}: {e}"));
    assert!(
        input.warnings.is_empty(),
        "{case}: unexpected warnings {:?}",
        input.warnings
    );
    input.model
}

#[test]
fn reference_periodic_xpic_cases_schedule_fmpm2_and_xpic2_every_step() {
    let Some(dir) = reference_dir() else { return };
    let base = read_case(&dir, "two-disks");
    assert!(base.custom_tasks.is_empty());
    for (case, update) in [
        ("two-disks-fmpm2", ParticleUpdate::Fmpm { order: 2 }),
        ("two-disks-xpic2", ParticleUpdate::Xpic { order: 2 }),
    ] {
        let m = read_case(&dir, case);
        assert_eq!(
            m.custom_tasks,
            vec![CustomTask::PeriodicXpic(PeriodicXpic {
                update,
                schedule: XpicSchedule::Steps(1),
                verbose: false,
            })],
            "{case}"
        );
        // Everything else is the base case (the description differs by its variant line).
        let mut same = m.clone();
        same.custom_tasks.clear();
        same.description = base.description.clone();
        assert_eq!(same, base, "{case}");
    }
}

#[test]
fn reference_damping_case_maps_constant_grid_and_particle_damping() {
    let Some(dir) = reference_dir() else { return };
    let m = read_case(&dir, "two-disks-damping");
    assert_eq!(
        m.method.damping,
        Damping {
            grid: 2000.0,
            particle: 500.0,
            ..Default::default()
        }
    );
    assert!(m.custom_tasks.is_empty());
}

// ---------------------------------------------------------------------------------------------
// PeriodicXPIC

/// An input whose only custom task is a PeriodicXPIC with these parameters.
fn xpic(params: &[(&str, &str)]) -> Xml {
    let lines: Vec<String> = params
        .iter()
        .map(|(n, v)| format!("      <Parameter name='{n}'>{v}</Parameter>"))
        .collect();
    Xml::default().extra(&format!(
        "<CustomTasks>\n    <Schedule name='PeriodicXPIC'>\n{}\n    </Schedule>\n  </CustomTasks>",
        lines.join("\n")
    ))
}

fn task(input: &fmpm_nairn::NairnInput) -> &PeriodicXpic {
    match input.model.custom_tasks.as_slice() {
        [CustomTask::PeriodicXpic(t)] => t,
        other => panic!("expected one PeriodicXPIC task, found {other:?}"),
    }
}

#[test]
fn periodic_steps_wins_over_cfl_and_time() {
    let input = xpic(&[
        ("FMPMOrder", "3"),
        ("periodicTime", "0.5"),
        ("periodicCFL", "1.3"),
        ("periodicSteps", "4"),
        ("verbose", "1"),
    ])
    .read();
    assert_eq!(
        *task(&input),
        PeriodicXpic {
            update: ParticleUpdate::Fmpm { order: 3 },
            schedule: XpicSchedule::Steps(4),
            verbose: true,
        }
    );
    let w = &input.warnings;
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w.iter()
            .any(|w| w.contains("periodicCFL is ignored: periodicSteps > 0")),
        "{w:?}"
    );
    assert!(
        w.iter()
            .any(|w| w.contains("periodicTime is ignored: periodicSteps > 0")),
        "{w:?}"
    );
}

#[test]
fn periodic_cfl_wins_over_time() {
    let input = xpic(&[
        ("XPICOrder", "2"),
        ("periodicTime", "0.5"),
        ("periodicCFL", "1.3"),
    ])
    .read();
    let t = task(&input);
    assert_eq!(t.update, ParticleUpdate::Xpic { order: 2 });
    assert_eq!(t.schedule, XpicSchedule::Cfl(1.3));
    assert!(!t.verbose);
    assert_eq!(input.warnings.len(), 1, "{:?}", input.warnings);
    assert!(input.warnings[0].contains("periodicTime is ignored: periodicCFL > 0"));
}

#[test]
fn non_positive_values_count_as_not_given() {
    // periodicSteps 0 and periodicCFL -1 leave the time rule in charge, silently.
    let input = xpic(&[
        ("FMPMOrder", "1"),
        ("periodicSteps", "0"),
        ("periodicCFL", "-1"),
        ("periodicTime", "0.25"),
        ("verbose", "0"),
    ])
    .read();
    let t = task(&input);
    assert_eq!(t.update, ParticleUpdate::Fmpm { order: 1 });
    // ms in Legacy units → s.
    match t.schedule {
        XpicSchedule::Time(p) => assert!((p - 0.25e-3).abs() < 1e-18, "{p}"),
        other => panic!("{other:?}"),
    }
    assert!(!t.verbose);
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
    // An order < 1 of the other kind is allowed: it just isn't the one used.
    let input = xpic(&[
        ("FMPMOrder", "0"),
        ("XPICOrder", "4"),
        ("periodicSteps", "2"),
    ])
    .read();
    assert_eq!(task(&input).update, ParticleUpdate::Xpic { order: 4 });
}

#[test]
fn periodic_time_is_in_the_consistent_time_unit_with_consistent_units() {
    let input = xpic(&[("FMPMOrder", "2"), ("periodicTime", "0.25")])
        .header(r#"<ConsistentUnits length="mm" mass="g" time="s"/>"#)
        .read();
    assert_eq!(task(&input).schedule, XpicSchedule::Time(0.25));
}

#[test]
fn integer_parameters_truncate_like_c() {
    let input = xpic(&[
        ("FMPMOrder", "2"),
        ("periodicSteps", "2.7"),
        ("verbose", "3"),
    ])
    .read();
    let t = task(&input);
    assert_eq!(t.schedule, XpicSchedule::Steps(2));
    assert!(t.verbose);
    assert_eq!(input.warnings.len(), 1, "{:?}", input.warnings);
    let w = &input.warnings[0];
    assert!(w.contains("<Parameter>"), "{w}");
    assert!(w.contains("'2.7' is read as the integer 2"), "{w}");
    // "0.9" is 0: not active, so the CFL rule applies.
    let input = xpic(&[
        ("FMPMOrder", "2"),
        ("periodicSteps", "0.9"),
        ("periodicCFL", "2"),
    ])
    .read();
    assert_eq!(task(&input).schedule, XpicSchedule::Cfl(2.0));
}

#[test]
fn transport_and_dynamic_converge_parameters_are_read_with_a_warning() {
    let input = xpic(&[
        ("FMPMOrder", "2"),
        ("periodicSteps", "1"),
        ("periodicStepsConduction", "0.5"),
        ("periodicTimeConduction", "1"),
        ("periodicCFLConduction", "2"),
        ("periodicStepsDiffusion", "3"),
        ("periodicTimeDiffusion0", "1"),
        ("periodicCFLDiffusion1", "2"),
        ("DynamicConverge", "0.001"),
    ])
    .read();
    assert_eq!(task(&input).schedule, XpicSchedule::Steps(1));
    let w = &input.warnings;
    assert_eq!(w.len(), 7, "{w:?}");
    assert_eq!(
        w.iter()
            .filter(|w| w.contains("takes effect when fmpm implements transport"))
            .count(),
        6,
        "{w:?}"
    );
    assert!(w[6].contains("DynamicConverge is ignored"), "{w:?}");
    // They are still validated as numbers.
    let xml = xpic(&[
        ("FMPMOrder", "2"),
        ("periodicSteps", "1"),
        ("periodicCFLConduction", "fast"),
    ]);
    expect_error(
        &xml,
        "<Parameter name='periodicCFLConduction'",
        "Parameter",
        None,
        &["expected a number, found 'fast'"],
    );
}

#[test]
fn both_orders_are_an_error_at_the_second_one() {
    let xml = xpic(&[
        ("FMPMOrder", "2"),
        ("periodicSteps", "1"),
        ("XPICOrder", "2"),
    ]);
    let msg = expect_error(
        &xml,
        "<Parameter name='XPICOrder'",
        "Parameter",
        None,
        &["both FMPMOrder and XPICOrder", "expected exactly one"],
    );
    let first = common::line_of(&xml.build(), "<Parameter name='FMPMOrder'");
    assert!(msg.contains(&format!("line {first}")), "{msg}");
}

#[test]
fn no_order_is_an_error_at_the_schedule() {
    for params in [
        &[("periodicSteps", "1")][..],
        &[
            ("FMPMOrder", "0"),
            ("XPICOrder", "-1"),
            ("periodicSteps", "1"),
        ][..],
    ] {
        expect_error(
            &xpic(params),
            "<Schedule",
            "Schedule",
            None,
            &["must set FMPMOrder or XPICOrder to 1 or higher"],
        );
    }
}

#[test]
fn nothing_activated_is_an_error_at_the_schedule() {
    let msg = expect_error(
        &xpic(&[
            ("FMPMOrder", "2"),
            ("periodicSteps", "0"),
            ("periodicTime", "-1"),
        ]),
        "<Schedule",
        "Schedule",
        None,
        &["did not activate any XPIC or FMPM calculations"],
    );
    assert!(!msg.contains("transport"), "{msg}");
    // Transport settings alone do not activate mechanics FMPM, and fmpm has no transport.
    expect_error(
        &xpic(&[("FMPMOrder", "2"), ("periodicStepsConduction", "2")]),
        "<Schedule",
        "Schedule",
        None,
        &[
            "did not activate any XPIC or FMPM calculations",
            "transport parameters given are not used",
        ],
    );
}

#[test]
fn unknown_and_removed_parameters_are_errors() {
    expect_error(
        &xpic(&[("FMPMOrder", "2"), ("periodicStep", "1")]),
        "<Parameter name='periodicStep'",
        "Parameter",
        Some("name"),
        &[
            "unknown PeriodicXPIC parameter 'periodicStep'",
            "periodicSteps",
        ],
    );
    expect_error(
        &xpic(&[("FMPMOrder", "2"), ("periodicTimeDiffusion12", "1")]),
        "<Parameter name='periodicTimeDiffusion12'",
        "Parameter",
        Some("name"),
        &["unknown PeriodicXPIC parameter"],
    );
    expect_error(
        &xpic(&[("FMPMOrder", "2"), ("GridBCOption", "lumped")]),
        "<Parameter name='GridBCOption'",
        "Parameter",
        Some("name"),
        &["GridBCOption was removed"],
    );
}

#[test]
fn malformed_parameters_are_errors() {
    expect_error(
        &xpic(&[("FMPMOrder", "two"), ("periodicSteps", "1")]),
        "<Parameter name='FMPMOrder'",
        "Parameter",
        None,
        &["expected an integer, found 'two'"],
    );
    expect_error(
        &xpic(&[("FMPMOrder", "2"), ("periodicTime", "")]),
        "<Parameter name='periodicTime'",
        "Parameter",
        None,
        &["expected a number, found ''"],
    );
    // A <Parameter> has no units attribute: a time is always in the alternative time unit.
    let xml = Xml::default().extra(
        "<CustomTasks>\n    <Schedule name='PeriodicXPIC'>\n      \
         <Parameter name='FMPMOrder'>2</Parameter>\n      \
         <Parameter name='periodicTime' units='s'>1</Parameter>\n    </Schedule>\n  </CustomTasks>",
    );
    expect_error(
        &xml,
        "<Parameter name='periodicTime'",
        "Parameter",
        Some("units"),
        &["unknown attribute 'units'"],
    );
    let xml = Xml::default().extra(
        "<CustomTasks>\n    <Schedule name='PeriodicXPIC'>\n      <Order>2</Order>\n    \
         </Schedule>\n  </CustomTasks>",
    );
    expect_error(
        &xml,
        "<Order>",
        "Order",
        None,
        &["unknown element <Order> in <Schedule>", "<Parameter>"],
    );
}

#[test]
fn a_second_periodic_xpic_task_is_not_supported_yet() {
    let one =
        "<Schedule name='PeriodicXPIC'>\n      <Parameter name='FMPMOrder'>2</Parameter>\n      \
               <Parameter name='periodicSteps'>1</Parameter>\n    </Schedule>";
    let xml = Xml::default().extra(&format!(
        "<CustomTasks>\n    {one}\n    {}\n  </CustomTasks>",
        one.replace("PeriodicXPIC'", "PeriodicXPIC' ")
    ));
    expect_error(
        &xml,
        "<Schedule name='PeriodicXPIC' >",
        "Schedule",
        Some("name"),
        &["not supported yet: a second PeriodicXPIC task"],
    );
}

#[test]
fn duplicate_parameters_warn_and_the_last_is_used() {
    let input = xpic(&[
        ("FMPMOrder", "2"),
        ("periodicSteps", "1"),
        ("periodicSteps", "5"),
    ])
    .read();
    assert_eq!(task(&input).schedule, XpicSchedule::Steps(5));
    assert_eq!(input.warnings.len(), 1, "{:?}", input.warnings);
    assert!(input.warnings[0].contains("'periodicSteps' given more than once"));
}

// ---------------------------------------------------------------------------------------------
// Damping

#[test]
fn damping_functions_get_t_in_ms_and_ignore_the_number() {
    let input = Xml::default()
        .mpm(r#"<Damping function="2000*exp(-t)"/>"#)
        .mpm(r#"<PDamping function="100+t">0</PDamping>"#)
        .read();
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
    let d = &input.model.method.damping;
    let g = d.grid_function.as_ref().expect("grid function");
    assert_eq!(g.function.text(), "2000*exp(-t)");
    assert_eq!((g.time_scale, g.value_scale), (1e3, 1.0));
    let p = d.particle_function.as_ref().expect("particle function");
    assert_eq!((p.time_scale, p.value_scale), (1e3, 1.0));
    assert_eq!((d.grid, d.particle), (0.0, 0.0));
    // t = 2 ms in engine seconds.
    assert!((d.grid_at(2e-3) - 2000.0 * (-2.0f64).exp()).abs() < 1e-9);
    assert!((d.particle_at(2e-3) - 102.0).abs() < 1e-12);

    // A non-zero number next to a function is ignored, with a warning.
    let input = Xml::default()
        .mpm(r#"<Damping function="50">500</Damping>"#)
        .read();
    assert_eq!(input.model.method.damping.grid_at(1.0), 50.0);
    assert_eq!(input.warnings.len(), 1, "{:?}", input.warnings);
    assert!(input.warnings[0].contains("the number 500 is ignored"));
}

#[test]
fn feedback_damping_maps_gain_target_and_maximum() {
    let input = Xml::default()
        .mpm(r#"<FeedbackDamping target="2+t" max="5000">3.5</FeedbackDamping>"#)
        .mpm(r#"<PFeedbackDamping>0.25</PFeedbackDamping>"#)
        .read();
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
    let d = &input.model.method.damping;
    let g = d.grid_feedback.as_ref().expect("grid feedback");
    assert_eq!(g.gain, 3.5);
    assert_eq!(g.max_alpha, Some(5000.0));
    let target = g.target.as_ref().expect("target");
    assert_eq!(target.function.text(), "2+t");
    // t in ms, value µJ → nJ.
    assert_eq!((target.time_scale, target.value_scale), (1e3, 1e3));
    assert!((target.at(1e-3) - 3e3).abs() < 1e-9);
    let p = d.particle_feedback.as_ref().expect("particle feedback");
    assert_eq!(
        (p.gain, p.target.is_none(), p.max_alpha),
        (0.25, true, None)
    );
    assert!(d.grid_function.is_none() && d.particle_function.is_none());
}

#[test]
fn damping_functions_use_the_consistent_time_unit_with_consistent_units() {
    let d = Xml::default()
        .header(r#"<ConsistentUnits length="mm" mass="g" time="s"/>"#)
        .mpm(r#"<Damping function="10*t"/>"#)
        .mpm(r#"<FeedbackDamping target="t">1</FeedbackDamping>"#)
        .read()
        .model
        .method
        .damping;
    let g = d.grid_function.unwrap();
    assert_eq!((g.time_scale, g.value_scale), (1.0, 1.0));
    let t = d.grid_feedback.unwrap().target.unwrap();
    assert_eq!((t.time_scale, t.value_scale), (1.0, 1.0));
}

#[test]
fn material_pdamping_overrides_particle_damping_for_that_material() {
    let input = Xml::default()
        .mpm("<PDamping>500</PDamping>")
        .materials(
            r#"<Material Type="1" Name="A">
    <rho>1</rho>
    <E>1</E>
    <nu>0.3</nu>
  </Material>
  <Material Type="8" Name="B">
    <rho>1</rho>
    <G1>1</G1>
    <K>3</K>
    <PDamping>250</PDamping>
  </Material>
  <Material Type="1" Name="C">
    <PDamping>0</PDamping>
    <rho>1</rho>
    <E>1</E>
    <nu>0.3</nu>
  </Material>"#,
        )
        .read();
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
    let d = &input.model.method.damping;
    assert_eq!(d.particle, 500.0);
    assert_eq!(d.material_particle, vec![(1, 250.0), (2, 0.0)]);
    assert_eq!(input.model.materials.len(), 3);
}

#[test]
fn material_pdamping_function_is_an_error() {
    let xml = Xml::default().materials(
        r#"<Material Type="1" Name="A">
    <rho>1</rho>
    <E>1</E>
    <nu>0.3</nu>
    <PDamping function="100*t">0</PDamping>
  </Material>"#,
    );
    expect_error(
        &xml,
        "<PDamping",
        "PDamping",
        Some("function"),
        &["material 'A'", "constant only"],
    );
    let xml = Xml::default().materials(
        r#"<Material Type="1" Name="A">
    <rho>1</rho>
    <E>1</E>
    <nu>0.3</nu>
    <PDamping PIC="1">0</PDamping>
  </Material>"#,
    );
    expect_error(
        &xml,
        "<PDamping",
        "PDamping",
        Some("PIC"),
        &["schedule the PeriodicXPIC custom task instead"],
    );
}

#[test]
fn bad_feedback_attributes_are_errors() {
    let cases: [(&str, Option<&str>, &str); 8] = [
        (
            r#"<FeedbackDamping max="0">1</FeedbackDamping>"#,
            Some("max"),
            "expected a positive maximum feedback damping α",
        ),
        (
            r#"<PFeedbackDamping max="-5">1</PFeedbackDamping>"#,
            Some("max"),
            "expected a positive maximum feedback damping α",
        ),
        (
            r#"<FeedbackDamping max="big">1</FeedbackDamping>"#,
            Some("max"),
            "expected a number, found 'big'",
        ),
        (
            r#"<FeedbackDamping target=" ">1</FeedbackDamping>"#,
            Some("target"),
            "expected a target kinetic energy as a function of t",
        ),
        (
            r#"<FeedbackDamping target="x+1">1</FeedbackDamping>"#,
            Some("target"),
            "unknown variable 'x'",
        ),
        (
            r#"<FeedbackDamping maxAlpha="10">1</FeedbackDamping>"#,
            Some("maxAlpha"),
            "unknown attribute 'maxAlpha'; expected one of target, max",
        ),
        (
            r#"<FeedbackDamping>-1</FeedbackDamping>"#,
            None,
            "expected a feedback gain ≥ 0",
        ),
        (
            r#"<PFeedbackDamping target="t"></PFeedbackDamping>"#,
            None,
            "expected a number, found ''",
        ),
    ];
    for (element, attr, says) in cases {
        let el = element[1..].split([' ', '>']).next().unwrap();
        expect_error(
            &Xml::default().mpm(element),
            &format!("<{el}"),
            el,
            attr,
            &[says],
        );
    }
}

#[test]
fn bad_damping_functions_are_errors() {
    expect_error(
        &Xml::default().mpm(r#"<Damping function="">0</Damping>"#),
        "<Damping",
        "Damping",
        Some("function"),
        &["expected a damping coefficient as a function of t"],
    );
    expect_error(
        &Xml::default().mpm(r#"<PDamping function="10*y"/>"#),
        "<PDamping",
        "PDamping",
        Some("function"),
        &["unknown variable 'y'"],
    );
    expect_error(
        &Xml::default().mpm(r#"<Damping function="10*t">ten</Damping>"#),
        "<Damping",
        "Damping",
        None,
        &["expected a number, found 'ten'"],
    );
    expect_error(
        &Xml::default().mpm(r#"<Damping units="ms">10</Damping>"#),
        "<Damping",
        "Damping",
        Some("units"),
        &["unknown attribute 'units'; expected one of function"],
    );
}
