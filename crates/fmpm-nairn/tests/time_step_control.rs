//! Time-step control in the input: `<RestartScaling CFL="φ">s</RestartScaling>`,
//! `<TransTimeFactor>` (and `Timing TransCFL`), and the AdjustTimeStep custom task, mapped to
//! the model, with located errors (spec `nairnmpm-behaviour-cpdi-axisym-tartan.md` §4,
//! `mpm-methods-and-simulation-timing.md`).

mod common;

use common::{expect_error, Xml};
use fmpm::model::{AdjustTimeStep, CustomTask, RestartScaling};
use fmpm::{AnySimulation, ModelError};

// ---------------------------------------------------------------------------------------------
// RestartScaling

#[test]
fn restart_scaling_keeps_the_signed_factor_and_the_cfl_attribute() {
    let m = Xml::default()
        .mpm(r#"<RestartScaling CFL="0.2">-0.5</RestartScaling>"#)
        .read();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert_eq!(
        m.model.timing.restart,
        Some(RestartScaling {
            scaling: -0.5,
            cfl: 0.2
        })
    );
    // Without CFL, φ = 0.5; without the element, restarting is off.
    let m = Xml::default()
        .mpm("<RestartScaling>0.25</RestartScaling>")
        .read();
    assert_eq!(
        m.model.timing.restart,
        Some(RestartScaling {
            scaling: 0.25,
            cfl: 0.5
        })
    );
    assert_eq!(Xml::default().read().model.timing.restart, None);
}

#[test]
fn restart_scaling_warns_when_it_is_off_or_replaced_by_one_half() {
    let m = Xml::default()
        .mpm("<RestartScaling>-3</RestartScaling>")
        .read();
    assert_eq!(m.model.timing.restart.unwrap().scaling, -3.0);
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    assert!(
        m.warnings[0].contains("<RestartScaling>: |-3| > 1 is replaced by 0.5"),
        "{:?}",
        m.warnings
    );
    let m = Xml::default()
        .mpm("<RestartScaling>0</RestartScaling>")
        .read();
    assert!(m.warnings[0].contains("leaves time-step restarting off"));
}

#[test]
fn restart_scaling_errors_name_the_element_and_attribute() {
    let xml = Xml::default().mpm(r#"<RestartScaling CFL="0">0.5</RestartScaling>"#);
    expect_error(
        &xml,
        "<RestartScaling",
        "RestartScaling",
        Some("CFL"),
        &["positive fraction of the smallest cell side, found 0"],
    );
    let xml = Xml::default().mpm("<RestartScaling>half</RestartScaling>");
    expect_error(
        &xml,
        "<RestartScaling",
        "RestartScaling",
        None,
        &["expected a number, found 'half'"],
    );
    let xml = Xml::default().mpm(r#"<RestartScaling cfl="0.2">0.5</RestartScaling>"#);
    expect_error(
        &xml,
        "<RestartScaling",
        "RestartScaling",
        Some("cfl"),
        &["CFL"],
    );
}

#[test]
fn restarting_with_a_method_that_updates_strains_first_stops_before_step_one() {
    // The default method is USAVG+.
    let m = Xml::default()
        .mpm("<RestartScaling>0.5</RestartScaling>")
        .read();
    match AnySimulation::new(&m.model) {
        Err(ModelError::Unsupported(msg)) => assert!(
            msg.starts_with("Restart option not allowed by the 'Update Strains First' task"),
            "{msg}"
        ),
        other => panic!("expected the USL-only error, got {other:?}"),
    }
    let m = Xml::default()
        .mpm("<MPMMethod>3</MPMMethod>\n    <RestartScaling>0.5</RestartScaling>")
        .read();
    assert!(AnySimulation::new(&m.model).is_ok());
}

// ---------------------------------------------------------------------------------------------
// TransTimeFactor

#[test]
fn trans_time_factor_and_timing_trans_cfl_set_the_transport_factor() {
    assert_eq!(Xml::default().read().model.timing.transport_factor, 0.5);
    let m = Xml::default()
        .mpm("<TransTimeFactor>0.25</TransTimeFactor>")
        .read();
    assert_eq!(m.model.timing.transport_factor, 0.25);
    let m = Xml::default()
        .mpm(r#"<Timing CFL="0.3" TransCFL="0.9"/>"#)
        .read();
    assert_eq!(
        (m.model.timing.cfl_factor, m.model.timing.transport_factor),
        (0.3, 0.9)
    );
}

#[test]
fn trans_time_factor_must_lie_between_zero_and_one() {
    for v in ["1.5", "1", "0", "-0.2"] {
        let xml = Xml::default().mpm(&format!("<TransTimeFactor>{v}</TransTimeFactor>"));
        expect_error(
            &xml,
            "<TransTimeFactor>",
            "TransTimeFactor",
            None,
            &["between 0 and 1 (exclusive)"],
        );
    }
    let xml = Xml::default().mpm(r#"<Timing TransCFL="2"/>"#);
    expect_error(&xml, "<Timing", "Timing", Some("TransCFL"), &["found 2"]);
}

// ---------------------------------------------------------------------------------------------
// AdjustTimeStep

/// An input whose only custom task is an AdjustTimeStep with these parameters.
fn adjust(params: &[(&str, &str)]) -> Xml {
    let lines: Vec<String> = params
        .iter()
        .map(|(n, v)| format!("      <Parameter name='{n}'>{v}</Parameter>"))
        .collect();
    Xml::default().extra(&format!(
        "<CustomTasks>\n    <Schedule name='AdjustTimeStep'>\n{}\n    </Schedule>\n  </CustomTasks>",
        lines.join("\n")
    ))
}

fn task(input: &fmpm_nairn::NairnInput) -> AdjustTimeStep {
    match input.model.custom_tasks.as_slice() {
        [CustomTask::AdjustTimeStep(t)] => *t,
        other => panic!("expected one AdjustTimeStep task, found {other:?}"),
    }
}

#[test]
fn adjust_time_step_maps_every_parameter_with_adjust_time_in_ms() {
    let input = adjust(&[
        ("adjustTime", "0.05"),
        ("maxIncrease", "0.5"),
        ("velocityCFL", "0.25"),
        ("verbose", "3"),
    ])
    .read();
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
    let t = task(&input);
    assert!((t.interval.unwrap() - 5e-5).abs() < 1e-20, "{t:?}");
    assert_eq!(
        (t.max_increase, t.velocity_cfl, t.report_ratio),
        (Some(0.5), Some(0.25), Some(3.0))
    );
    // No parameters: at particle-archive steps, no cap, |v| itself, not verbose.
    assert_eq!(
        task(&adjust(&[]).read()),
        AdjustTimeStep {
            interval: None,
            max_increase: None,
            velocity_cfl: None,
            report_ratio: None,
        }
    );
}

#[test]
fn adjust_time_step_resolves_values_as_nairnmpm_does() {
    // adjustTime counts from 0 up; maxIncrease and velocityCFL only when positive.
    let t = task(
        &adjust(&[
            ("adjustTime", "0"),
            ("maxIncrease", "0"),
            ("velocityCFL", "-1"),
        ])
        .read(),
    );
    assert_eq!(
        (t.interval, t.max_increase, t.velocity_cfl),
        (Some(0.0), None, None)
    );
    assert_eq!(task(&adjust(&[("adjustTime", "-1")]).read()).interval, None);
    // verbose: ≤ 0.99 off, below 1.01 a report ratio of 2, else itself.
    for (v, ratio) in [
        ("0", None),
        ("0.99", None),
        ("1", Some(2.0)),
        ("1.005", Some(2.0)),
        ("1.5", Some(1.5)),
    ] {
        assert_eq!(
            task(&adjust(&[("verbose", v)]).read()).report_ratio,
            ratio,
            "{v}"
        );
    }
}

#[test]
fn adjust_time_in_consistent_units_is_not_scaled() {
    let input = adjust(&[("adjustTime", "0.05")])
        .header(r#"<ConsistentUnits length="mm" mass="g" time="s"/>"#)
        .read();
    assert_eq!(task(&input).interval, Some(0.05));
}

#[test]
fn check_transport_time_step_is_read_with_a_warning() {
    let input = adjust(&[("checkTransportTimeStep", "1")]).read();
    assert_eq!(input.warnings.len(), 1);
    assert!(input.warnings[0].contains("checkTransportTimeStep has no effect"));
}

#[test]
fn adjust_time_step_runs_beside_periodic_xpic() {
    let input = Xml::default()
        .extra(
            "<CustomTasks>\n    <Schedule name='PeriodicXPIC'>\n      <Parameter name='FMPMOrder'>2</Parameter>\n      \
             <Parameter name='periodicSteps'>1</Parameter>\n    </Schedule>\n    <Schedule name='AdjustTimeStep'/>\n  </CustomTasks>",
        )
        .read();
    assert!(matches!(
        input.model.custom_tasks.as_slice(),
        [CustomTask::PeriodicXpic(_), CustomTask::AdjustTimeStep(_)]
    ));
    assert!(AnySimulation::new(&input.model).is_ok());
}

#[test]
fn adjust_time_step_errors_name_the_parameter() {
    let xml = adjust(&[("maxIncrease", "lots")]);
    expect_error(
        &xml,
        "<Parameter name='maxIncrease'>",
        "Parameter",
        None,
        &["expected a number, found 'lots'"],
    );
    let xml = adjust(&[("adjustInterval", "0.1")]);
    expect_error(
        &xml,
        "<Parameter name='adjustInterval'>",
        "Parameter",
        Some("name"),
        &[
            "unknown AdjustTimeStep parameter 'adjustInterval'",
            "adjustTime, maxIncrease, velocityCFL, verbose",
        ],
    );
    let xml = Xml::default().extra(
        "<CustomTasks>\n    <Schedule name='AdjustTimeStep'/>\n    <Schedule name='AdjustTimeStep' />\n  </CustomTasks>",
    );
    expect_error(
        &xml,
        "<Schedule name='AdjustTimeStep' />",
        "Schedule",
        Some("name"),
        &["a second AdjustTimeStep task; NairnMPM allows only one"],
    );
}
