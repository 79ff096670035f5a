//! Unit conversions (spec `nairnmpm-behaviour.md` §1): Legacy inputs become mm-g-s, ConsistentUnits
//! turns the Legacy factors off, and time `units` attributes convert to seconds in both.

mod common;

use common::Xml;
use fmpm::model::{
    AxisCells, BcStyle, BodyShape, Geometry, MaterialRegion, MaterialSpec, Model, NodeSelector,
    OutputUnits, UJOption,
};

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
}

fn material(m: &Model, k: usize) -> &MaterialSpec {
    &m.materials[k]
}

const BCS: &str = r#"<GridBCs>
    <BCLine x1="0" y1="0" x2="0" y2="10">
      <DisBC dir="1" style="1" vel="5" time="2"/>
      <DisBC dir="1" style="2" vel="3" time="1"/>
      <DisBC dir="2" style="3" vel="2" time="0.5"/>
      <DisBC dir="2" style="4" vel="2" time="0.5"/>
      <DisBC dir="2" style="6" function="20*sin(3*t)+y" time="1" id="-4"/>
    </BCLine>
  </GridBCs>
  <ParticleBCs>
    <LdRect xmin="8" xmax="9" ymin="1" ymax="9">
      <LoadBC dir="1" style="1" load="2"/>
      <net/>
      <LoadBC dir="1" style="2" load="1" time="3"/>
      <LoadBC dir="2" style="6" function="t"/>
    </LdRect>
  </ParticleBCs>
  <Gravity>
    <BodyYForce>-9810</BodyYForce>
  </Gravity>"#;

fn styles(m: &Model) -> Vec<BcStyle> {
    m.velocity_bcs.iter().map(|b| b.style.clone()).collect()
}

#[test]
fn legacy_units_convert_density_moduli_and_expansion() {
    let m = Xml::default()
        .materials(
            r#"<Material Type="1" Name="A"><rho>1.5</rho><E>2</E><G>0.8</G></Material>
  <Material Type="8" Name="B"><rho>1</rho><E>3</E><nu>0.25</nu><G2>0.1</G2><UJOption>2</UJOption></Material>
  <Material Type="8" Name="C"><rho>1</rho><G1>1</G1><K>2</K><alpha>10</alpha></Material>"#,
        )
        .read()
        .model;
    let MaterialSpec::LinearElastic(a) = material(&m, 0) else {
        panic!()
    };
    assert!(close(a.rho, 1.5e-3));
    assert_eq!(a.e, 2e6);
    // nu = E/(2G) − 1.
    assert!(close(a.nu, 2.0 / 1.6 - 1.0));
    // Type 1 alpha defaults to 40 ppm/K.
    assert!(close(a.alpha, 40e-6));
    let MaterialSpec::MooneyRivlin(b) = material(&m, 1) else {
        panic!()
    };
    // G1 = E/(2(1+ν)) − G2, K = E/(3(1−2ν)), in MPa → Pa.
    assert!(close(b.g1, (3.0 / 2.5 - 0.1) * 1e6));
    assert!(close(b.g2, 0.1e6));
    assert!(close(b.k, 3.0 / 1.5 * 1e6));
    assert_eq!(b.uj_option, UJOption::LogSquared);
    assert_eq!(b.alpha, 0.0);
    let MaterialSpec::MooneyRivlin(c) = material(&m, 2) else {
        panic!()
    };
    assert_eq!((c.g1, c.g2, c.k), (1e6, 0.0, 2e6));
    assert!(close(c.alpha, 10e-6));
}

#[test]
fn legacy_bc_times_are_ms_and_loads_are_newtons() {
    let input = Xml::default().extra(BCS).read();
    let m = input.model;
    let s = styles(&m);
    assert_eq!(
        s[0],
        BcStyle::Constant {
            value: 5.0,
            start: 2e-3
        }
    );
    // A slope in mm/s per ms becomes mm/s².
    assert_eq!(
        s[1],
        BcStyle::Linear {
            slope: 3e3,
            start: 1e-3
        }
    );
    // `time` is ω in 1/ms for sine and cosine.
    assert_eq!(
        s[2],
        BcStyle::Sine {
            amplitude: 2.0,
            omega: 500.0
        }
    );
    assert_eq!(
        s[3],
        BcStyle::Cosine {
            amplitude: 2.0,
            omega: 500.0
        }
    );
    let BcStyle::Function {
        start,
        time_scale,
        length_scale,
        value_scale,
        ..
    } = &s[4]
    else {
        panic!("{:?}", s[4])
    };
    assert_eq!(
        (*start, *time_scale, *length_scale, *value_scale),
        (1e-3, 1e3, 1.0, 1.0)
    );
    // At 2 ms the function sees t = 1 ms since its start.
    let v = s[4].value_at(2e-3, [0.0, 1.5, 0.0]).unwrap();
    assert!(close(v, 20.0 * 3f64.sin() + 1.5));
    assert_eq!(m.velocity_bcs[4].id, -4);

    let loads = &m.particle_loads;
    assert_eq!(loads.len(), 3);
    assert_eq!(
        loads[0].style,
        BcStyle::Constant {
            value: 2e6,
            start: 0.0
        }
    );
    // N/ms → µN/s.
    assert_eq!(
        loads[1].style,
        BcStyle::Linear {
            slope: 1e9,
            start: 3e-3
        }
    );
    let BcStyle::Function {
        time_scale,
        value_scale,
        ..
    } = &loads[2].style
    else {
        panic!()
    };
    assert_eq!((*time_scale, *value_scale), (1e3, 1e6));
    // <net/> applies to the loads after it, as in NairnMPM.
    let net: Vec<bool> = loads.iter().map(|l| l.net).collect();
    assert_eq!(net, vec![false, true, true]);
    assert_eq!(
        loads[0].particles.geometry,
        Geometry::Rect {
            min: [8.0, 1.0],
            max: [9.0, 9.0]
        }
    );
    assert_eq!(m.gravity, [0.0, -9810.0, 0.0]);
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
}

#[test]
fn time_elements_are_seconds_without_a_units_attribute() {
    let m = Xml {
        mpm: String::new(),
        ..Default::default()
    }
    .mpm(r#"<MaxTime>0.5</MaxTime>"#)
    .mpm(r#"<TimeStep units="us">3</TimeStep>"#)
    .mpm(r#"<ArchiveTime units="msec">2</ArchiveTime>"#)
    .mpm(r#"<GlobalArchiveTime units="microsec">7</GlobalArchiveTime>"#)
    .read()
    .model;
    assert_eq!(m.timing.max_time, 0.5);
    assert!(close(m.timing.time_step.unwrap(), 3e-6));
    assert!(close(m.archive_time.unwrap(), 2e-3));
    assert!(close(m.global_archive.interval.unwrap(), 7e-6));

    let m = Xml {
        mpm: String::new(),
        ..Default::default()
    }
    .mpm(r#"<Timing CFL="0.25" step="0.01" max="3" units="ms"/>"#)
    .read()
    .model;
    assert_eq!(m.timing.cfl_factor, 0.25);
    assert!(close(m.timing.time_step.unwrap(), 1e-5));
    assert!(close(m.timing.max_time, 3e-3));
}

#[test]
fn consistent_units_turn_off_every_legacy_factor() {
    let input = Xml::default()
        .header(r#"<ConsistentUnits length="mm" mass="g" time="s"/>"#)
        .materials(r#"<Material Type="1" Name="A"><rho>1.5e-3</rho><E>1e6</E><nu>0.33</nu><alpha>60</alpha></Material>"#)
        .extra(BCS)
        .read();
    let m = input.model;
    assert_eq!(m.output_units, OutputUnits::Consistent("mm-g-s".into()));
    let MaterialSpec::LinearElastic(a) = material(&m, 0) else {
        panic!()
    };
    assert_eq!((a.rho, a.e), (1.5e-3, 1e6));
    // alpha is read in ppm/K in every unit system.
    assert!(close(a.alpha, 60e-6));
    let s = styles(&m);
    assert_eq!(
        s[0],
        BcStyle::Constant {
            value: 5.0,
            start: 2.0
        }
    );
    assert_eq!(
        s[1],
        BcStyle::Linear {
            slope: 3.0,
            start: 1.0
        }
    );
    assert_eq!(
        s[2],
        BcStyle::Sine {
            amplitude: 2.0,
            omega: 0.5
        }
    );
    let BcStyle::Function {
        time_scale,
        value_scale,
        ..
    } = &s[4]
    else {
        panic!()
    };
    assert_eq!((*time_scale, *value_scale), (1.0, 1.0));
    assert_eq!(
        m.particle_loads[0].style,
        BcStyle::Constant {
            value: 2.0,
            start: 0.0
        }
    );
    // units="ms" on MaxTime still converts to seconds.
    assert!(close(m.timing.max_time, 1e-3));
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
}

#[test]
fn consistent_time_units_other_than_seconds_warn_about_units_attributes() {
    let input = Xml::default()
        .header(r#"<ConsistentUnits length="mm" mass="g" time="ms"/>"#)
        .read();
    assert!(close(input.model.timing.max_time, 1e-3));
    assert_eq!(input.warnings.len(), 1, "{:?}", input.warnings);
    assert!(
        input.warnings[0].contains("converts to seconds")
            && input.warnings[0].contains("<MaxTime> attribute 'units'"),
        "{}",
        input.warnings[0]
    );
    assert_eq!(
        input.model.output_units,
        OutputUnits::Consistent("mm-g-ms".into())
    );
}

#[test]
fn length_units_scale_numbers_but_not_grid_keywords() {
    let m = Xml::default()
        .mesh(
            r#"<Grid xmin="0" xmax="1" ymin="0" ymax="1" thickness="0.2" units="cm">
      <Horiz cellsize="0.1" symmin="0"/>
      <Vert ny="10" symmax="1"/>
    </Grid>"#,
        )
        .points(
            r#"<Body matname="A">
      <Rect xmin="0.001" xmax="max" ymin="min+1" ymax="0.009" units="m"/>
    </Body>"#,
        )
        .extra(
            r#"<GridBCs>
    <BCLine x1="0" y1="0" x2="0" y2="1" units="cm" tolerance="0.05">
      <DisBC dir="1" vel="0"/>
    </BCLine>
    <BCLine x1="max" y1="0" x2="max" y2="max" tolerance="*2">
      <DisBC dir="1" vel="0"/>
    </BCLine>
  </GridBCs>"#,
        )
        .read()
        .model;
    let [x, y] = [&m.grid.axes[0], &m.grid.axes[1]];
    assert_eq!((x.min, x.max, x.cells), (0.0, 10.0, AxisCells::Size(1.0)));
    assert_eq!((y.max, y.cells), (10.0, AxisCells::Count(10)));
    assert_eq!((x.symmetry_min, y.symmetry_max), (Some(0.0), Some(10.0)));
    assert_eq!(m.grid.thickness, 2.0);
    let MaterialRegion::Body(b) = &m.regions[0] else {
        panic!()
    };
    let BodyShape::Region(r) = &b.shapes[0] else {
        panic!()
    };
    assert_eq!(
        r.geometry,
        Geometry::Rect {
            min: [1.0, 1.0],
            max: [10.0, 9.0]
        }
    );
    let tol = |k: usize| {
        let NodeSelector::Region(r) = &m.velocity_bcs[k].nodes;
        match r.geometry {
            Geometry::Line { tolerance, p1, .. } => (tolerance, p1),
            ref g => panic!("{g:?}"),
        }
    };
    assert!(close(tol(0).0, 0.5));
    assert!(close(tol(1).0, 2.0));
    assert_eq!(tol(1).1, [10.0, 0.0]);
}
