//! Elements and attributes land in the right model fields (the table in the crate doc).

mod common;

use common::Xml;
use fmpm::model::{
    Axis, BodyShape, Geometry, GlobalQuantity, LeaveLimit, MaterialRegion, Model, QuantityFilter,
    Region, ShapeFunction, StrainUpdate,
};

fn body(m: &Model, k: usize) -> &fmpm::model::Body {
    match &m.regions[k] {
        MaterialRegion::Body(b) => b,
        other => panic!("{other:?}"),
    }
}

#[test]
fn no_gimp_element_means_classic_and_types_map_by_name_or_number() {
    let m = Xml::default().read().model;
    assert_eq!(m.method.shape, ShapeFunction::Classic);
    for (t, shape) in [
        ("", ShapeFunction::UGimp),
        (r#" type="GIMP""#, ShapeFunction::UGimp),
        (r#" type="1""#, ShapeFunction::UGimp),
        (r#" type="Classic""#, ShapeFunction::Classic),
        (r#" type="0""#, ShapeFunction::Classic),
        (r#" type="B2SPLINE""#, ShapeFunction::B2Spline),
        (r#" type="6""#, ShapeFunction::B2Spline),
        (r#" type="5""#, ShapeFunction::B2Gimp),
        (r#" type="lCPDI""#, ShapeFunction::LCpdi),
        (r#" type="CPDI""#, ShapeFunction::LCpdi),
        (r#" type="2""#, ShapeFunction::LCpdi),
        (r#" type="qCPDI""#, ShapeFunction::QCpdi),
        (r#" type="3""#, ShapeFunction::QCpdi),
        (r#" type="B2CPDI""#, ShapeFunction::B2Cpdi),
        (r#" type="7""#, ShapeFunction::B2Cpdi),
    ] {
        let m = Xml::default().mpm(&format!("<GIMP{t}/>")).read().model;
        assert_eq!(m.method.shape, shape, "{t}");
    }
}

#[test]
fn cpdi_rcrit_is_in_cell_units_and_negative_means_off() {
    assert_eq!(Xml::default().read().model.method.cpdi_rcrit, None);
    for (text, expect) in [("0.3", Some(0.3)), ("0", Some(0.0)), ("-1", None)] {
        let m = Xml::default()
            .mpm(r#"<GIMP type="lCPDI"/>"#)
            .mpm(&format!("<CPDIrcrit>{text}</CPDIrcrit>"))
            .read()
            .model;
        assert_eq!(m.method.cpdi_rcrit, expect, "{text}");
        assert_eq!(m.method.shape, ShapeFunction::LCpdi);
    }
}

#[test]
fn strain_update_combines_mpm_method_and_skip_post_extrapolation() {
    for (method, skip, expect) in [
        ("", false, StrainUpdate::UsavgPlus),
        ("<MPMMethod>2</MPMMethod>", true, StrainUpdate::UsavgMinus),
        ("<MPMMethod>3</MPMMethod>", false, StrainUpdate::UslPlus),
        ("<MPMMethod>3</MPMMethod>", true, StrainUpdate::UslMinus),
        ("<MPMMethod>0</MPMMethod>", false, StrainUpdate::Usf),
    ] {
        let mut xml = Xml::default().mpm(method);
        if skip {
            // Before MPMMethod on purpose: the order does not matter.
            xml = Xml::default().mpm("<SkipPostExtrapolation/>").mpm(method);
        }
        let input = xml.read();
        assert_eq!(input.model.method.strain_update, expect, "{method} {skip}");
        assert!(input.warnings.is_empty());
    }
    let input = Xml::default()
        .mpm("<MPMMethod>0</MPMMethod>")
        .mpm("<SkipPostExtrapolation/>")
        .read();
    assert_eq!(input.model.method.strain_update, StrainUpdate::Usf);
    assert_eq!(input.warnings.len(), 1);
    assert!(
        input.warnings[0].contains("no effect with USF"),
        "{:?}",
        input.warnings
    );
}

#[test]
fn header_options_fill_timing_archives_and_limits() {
    let input = Xml::default()
        .header("<Description>\n   A test\n  </Description>")
        .mpm("<TimeFactor>0.2</TimeFactor>")
        .mpm("<DefGradTerms>3</DefGradTerms>")
        .mpm("<LeaveLimit>7</LeaveLimit>")
        .mpm("<ArchiveRoot>results/a.</ArchiveRoot>")
        .mpm("<MPMArchiveOrder>iYYYYNNNNNNNYNNNNYNNNNNNY</MPMArchiveOrder>")
        .mpm("<MatlPtsPerElement>9</MatlPtsPerElement>")
        .mpm("<Damping>20</Damping>")
        .read();
    let m = input.model;
    assert_eq!(m.description, "A test");
    assert_eq!(m.timing.cfl_factor, 0.2);
    assert_eq!(m.method.def_grad_terms, Some(3));
    assert_eq!(m.leave_limit, LeaveLimit::Count(7));
    assert_eq!(m.archive_root, "results/a.");
    assert_eq!(m.points_per_cell, 9);
    assert_eq!(m.method.damping.grid, 20.0);
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
}

#[test]
fn global_archive_filters() {
    let m = Xml::default()
        .mpm(r#"<GlobalArchive type="sxy" mat="1"/>"#)
        .mpm(r#"<GlobalArchive type="exx" material="0"/>"#)
        .mpm(r#"<GlobalArchive type="reactiony" mat="-20"/>"#)
        .mpm(r#"<GlobalArchive type="dispy" pt="1, 2"/>"#)
        .mpm(r#"<GlobalArchive type="vely" mat="1" matname="A"/>"#)
        .mpm(r#"<GlobalArchive type="Work Energy"/>"#)
        .mpm(r#"<GlobalArchive type="Grid Kinetic Energy"/>"#)
        .read()
        .model;
    let q: Vec<_> = m
        .global_archive
        .quantities
        .iter()
        .map(|q| (q.quantity, q.filter))
        .collect();
    assert_eq!(
        q,
        vec![
            (GlobalQuantity::Stress(5), QuantityFilter::Material(0)),
            (GlobalQuantity::Strain(0), QuantityFilter::All),
            (GlobalQuantity::Reaction(1), QuantityFilter::BcId(-20)),
            (
                GlobalQuantity::Displacement(1),
                QuantityFilter::NearestParticle([1.0, 2.0, 0.0])
            ),
            (GlobalQuantity::Velocity(1), QuantityFilter::Material(0)),
            (GlobalQuantity::WorkEnergy, QuantityFilter::All),
            (GlobalQuantity::GridKineticEnergy, QuantityFilter::All),
        ]
    );
}

#[test]
fn body_attributes_functions_and_its_own_points_per_cell() {
    let input = Xml::default()
        .mpm("<MatlPtsPerElement>4</MatlPtsPerElement>")
        .materials(
            r#"<Material Type="1" Name="A"><rho>1</rho><E>1</E><nu>0.3</nu></Material>
  <Material Type="1" Name="B"><rho>1</rho><E>1</E><nu>0.3</nu></Material>"#,
        )
        .points(
            r#"<Body mat="1" matname="B" angle="30" thick="2" vx="1" vy="-2">
      <MatlPtsPerElement>4</MatlPtsPerElement>
      <vel0Y>x+y</vel0Y>
      <Rect xmin="9" xmax="1" ymin="1" ymax="9"/>
    </Body>
    <Body mat="1">
      <MatlPtsPerElement>16</MatlPtsPerElement>
      <Oval xmin="1" xmax="9" ymin="1" ymax="9">
        <Rect xmin="4" xmax="6" ymin="4" ymax="6"/>
      </Oval>
    </Body>
    <Hole>
      <Polygon>
        <pt x="0" y="0"/>
        <pt x="max" y="0"/>
        <pt x="0" y="max-2"/>
      </Polygon>
    </Hole>"#,
        )
        .read();
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
    let m = input.model;
    let b = body(&m, 0);
    // matname wins over mat.
    assert_eq!(b.material, 1);
    assert_eq!((b.angle, b.thickness), (30.0, Some(2.0)));
    assert_eq!(b.velocity, [1.0, -2.0, 0.0]);
    assert_eq!(b.velocity_functions[1].as_ref().unwrap().text(), "x+y");
    // The same count as the model's is no custom count.
    assert_eq!(b.points_per_cell, None);
    // Reversed limits are swapped.
    assert_eq!(
        b.shapes,
        vec![BodyShape::Region(Region::new(Geometry::Rect {
            min: [1.0, 1.0],
            max: [9.0, 9.0]
        }))]
    );
    let b = body(&m, 1);
    assert_eq!(
        (b.material, b.thickness, b.points_per_cell),
        (0, None, Some(16))
    );
    let BodyShape::Region(r) = &b.shapes[0] else {
        panic!()
    };
    assert_eq!(
        r.cutouts,
        vec![Region::new(Geometry::Rect {
            min: [4.0, 4.0],
            max: [6.0, 6.0]
        })]
    );
    let MaterialRegion::Hole(h) = &m.regions[2] else {
        panic!()
    };
    assert_eq!(
        h.shapes[0].geometry,
        Geometry::Polygon {
            points: vec![[0.0, 0.0], [10.0, 0.0], [0.0, 8.0]]
        }
    );
}

#[test]
fn grid_keywords_use_the_rounded_grid_limits() {
    let m = Xml::default()
        .mesh(
            r#"<Grid xmin="0" xmax="10.5" ymin="0" ymax="10">
      <Horiz cellsize="&cs;"/>
      <Vert cellsize="0.5"/>
    </Grid>"#,
        )
        .points(
            r#"<Body matname="A">
      <Rect xmin="min+" xmax="max-1" ymin="1" ymax="max+2"/>
    </Body>"#,
        )
        .read()
        .model;
    let BodyShape::Region(r) = &body(&m, 0).shapes[0] else {
        panic!()
    };
    // x: 0..10.5 with 1 mm cells becomes 0..11; offsets count the smallest cell (0.5 mm).
    assert_eq!(
        r.geometry,
        Geometry::Rect {
            min: [0.5, 1.0],
            max: [10.5, 11.0]
        }
    );
}

#[test]
fn three_d_shapes_points_and_boxes() {
    let m = Xml::three_d()
        .points(
            r#"<Body matname="A" vz="3">
      <Cylinder xmin="1" xmax="9" ymin="1" ymax="9" zmin="1" zmax="9" axis="y" radius="0.5"/>
      <Cylinder xmin="1" xmax="9" ymin="1" ymax="9" zmin="1" zmax="9"/>
      <PointList>
        <pt x="5" y="5" z="5"/>
        <pt x="0.1" y="0.2" z="0.3" units="cm"/>
      </PointList>
    </Body>"#,
        )
        .extra(
            r#"<GridBCs>
    <BCBox xmin="0" xmax="10" ymin="0" ymax="0.5" zmin="min" zmax="max">
      <DisBC dir="3" vel="1" id="2"/>
    </BCBox>
  </GridBCs>"#,
        )
        .read()
        .model;
    let b = body(&m, 0);
    assert_eq!(b.velocity, [0.0, 0.0, 3.0]);
    assert_eq!(
        b.shapes,
        vec![
            BodyShape::Region(Region::new(Geometry::Cylinder {
                min: [1.0; 3],
                max: [9.0; 3],
                axis: Some(Axis::Y),
                radius: 0.5
            })),
            BodyShape::Region(Region::new(Geometry::Cylinder {
                min: [1.0; 3],
                max: [9.0; 3],
                axis: None,
                radius: 1.0
            })),
            BodyShape::Points(vec![[5.0, 5.0, 5.0], [1.0, 2.0, 3.0]]),
        ]
    );
    let bc = &m.velocity_bcs[0];
    assert_eq!(bc.direction, fmpm::model::BcDirection::Z);
    assert_eq!(bc.id, 2);
    let fmpm::model::NodeSelector::Region(r) = &bc.nodes;
    assert_eq!(
        r.geometry,
        Geometry::Box {
            min: [0.0, 0.0, 0.0],
            max: [10.0, 0.5, 10.0]
        }
    );
}

#[test]
fn accepted_but_ignored_commands_warn() {
    let input = Xml::default()
        .header("<Processors>4</Processors>")
        .materials(
            r#"<Material Type="1" Name="A"><rho>1</rho><E>1</E><nu>0.3</nu><Cp>385</Cp></Material>"#,
        )
        .points(
            r#"<Body matname="A" temp="300">
      <Rect xmin="1" xmax="9" ymin="1" ymax="9"/>
    </Body>"#,
        )
        .read();
    let w = &input.warnings;
    assert_eq!(w.len(), 3, "{w:?}");
    assert!(w[0].contains("<Processors>: ignored"), "{w:?}");
    assert!(w.iter().any(|s| s.contains("<Cp>: ignored")), "{w:?}");
    assert!(
        w.iter()
            .any(|s| s.contains("attribute 'temp'") && s.contains("no thermal strains")),
        "{w:?}"
    );
    assert_eq!(body(&input.model, 0).temperature, 300.0);
}

#[test]
fn the_model_builds_a_simulation() {
    let m = Xml::default()
        .mpm("<GIMP/>")
        .extra(
            r#"<GridBCs>
    <LdRect xmin="0" xmax="0.5" ymin="min" ymax="max">
      <DisBC dir="1" disp="0" ftime="1"/>
    </LdRect>
  </GridBCs>"#,
        )
        .read()
        .model;
    let sim = fmpm::AnySimulation::new(&m).unwrap();
    let fmpm::AnySimulation::D2(s) = sim else {
        panic!()
    };
    // 8 × 8 cells of the body, 4 particles each.
    assert_eq!(s.particles.len(), 256);
}

#[test]
fn track_particle_spin_turns_on_velocity_gradient_tracking() {
    assert!(!Xml::default().read().model.method.track_velocity_gradient);
    let m = Xml::default().mpm("<TrackParticleSpin/>").read().model;
    assert!(m.method.track_velocity_gradient);
}

#[test]
fn analysis_13_is_axisymmetric() {
    let xml = Xml {
        analysis: "13",
        ..Default::default()
    };
    assert_eq!(
        xml.read().model.analysis,
        fmpm::model::Analysis::Axisymmetric
    );
}
