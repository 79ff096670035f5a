//! One tiny input per kind of error in the BC, load, gravity, custom-task and transport
//! sections: each message must name the file, line, element and attribute, and say what was
//! expected.

mod common;

use common::{expect_error, Xml};

const BC_LINE: &str = r#"<GridBCs>
    <BCLine x1="0" y1="0" x2="0" y2="10">
      DISBC
    </BCLine>
  </GridBCs>"#;

fn with_dis_bc(bc: &str) -> Xml {
    Xml::default().extra(&BC_LINE.replace("DISBC", bc))
}

#[test]
fn skewed_bc_directions_are_not_supported_yet() {
    let xml = with_dis_bc(r#"<DisBC dir="12" vel="0"/>"#);
    expect_error(
        &xml,
        "<DisBC",
        "DisBC",
        Some("dir"),
        &["not supported yet: skewed BC direction 12"],
    );
}

#[test]
fn z_direction_in_2d() {
    let xml = with_dis_bc(r#"<DisBC dir="3" vel="0"/>"#);
    expect_error(
        &xml,
        "<DisBC",
        "DisBC",
        Some("dir"),
        &["expected 1 or 2 in a 2D analysis, found 3"],
    );
}

#[test]
fn unknown_bc_style() {
    let xml = with_dis_bc(r#"<DisBC dir="1" style="7" vel="0"/>"#);
    expect_error(
        &xml,
        "<DisBC",
        "DisBC",
        Some("style"),
        &["expected 1 (constant), 2 (linear)", "6 (function), found 7"],
    );
}

#[test]
fn bc_function_with_bad_syntax() {
    let xml = with_dis_bc(r#"<DisBC dir="1" style="6" function="sin(t"/>"#);
    expect_error(
        &xml,
        "<DisBC",
        "DisBC",
        Some("function"),
        &["invalid expression 'sin(t'"],
    );
}

#[test]
fn function_style_needs_a_function() {
    let xml = with_dis_bc(r#"<DisBC dir="1" style="6"/>"#);
    expect_error(
        &xml,
        "<DisBC",
        "DisBC",
        Some("function"),
        &["missing required attribute"],
    );
}

#[test]
fn temperature_bcs_are_not_supported_yet() {
    let xml = with_dis_bc(r#"<TempBC value="300" style="1"/>"#);
    expect_error(
        &xml,
        "<TempBC",
        "TempBC",
        None,
        &["not supported yet: temperature BCs"],
    );
}

#[test]
fn bc_shape_of_the_wrong_dimension() {
    let xml = Xml::three_d().extra(&BC_LINE.replace("DISBC", r#"<DisBC dir="1" vel="0"/>"#));
    expect_error(
        &xml,
        "<BCLine",
        "BCLine",
        None,
        &["only allowed in 2D analyses", "<BCBox> in 3D"],
    );
}

#[test]
fn bad_bc_tolerance() {
    let xml = Xml::default().extra(
        r#"<GridBCs>
    <BCLine x1="0" y1="0" x2="0" y2="10" tolerance="*x">
      <DisBC dir="1" vel="0"/>
    </BCLine>
  </GridBCs>"#,
    );
    expect_error(
        &xml,
        "<BCLine",
        "BCLine",
        Some("tolerance"),
        &["'*k' (k smallest cell sides), found '*x'"],
    );
}

#[test]
fn load_bc_needs_a_load() {
    let xml = Xml::default().extra(
        r#"<ParticleBCs>
    <LdRect xmin="8" xmax="9" ymin="1" ymax="9">
      <LoadBC dir="1" style="1"/>
    </LdRect>
  </ParticleBCs>"#,
    );
    expect_error(
        &xml,
        "<LoadBC",
        "LoadBC",
        Some("load"),
        &["missing required attribute", "style 1"],
    );
}

#[test]
fn traction_bcs_are_not_supported_yet() {
    let xml = Xml::default().extra(
        r#"<ParticleBCs>
    <LdRect xmin="8" xmax="9" ymin="1" ymax="9">
      <TractionBC dir="1" face="2" style="1" stress="1"/>
    </LdRect>
  </ParticleBCs>"#,
    );
    expect_error(
        &xml,
        "<TractionBC",
        "TractionBC",
        None,
        &["not supported yet: traction BCs"],
    );
}

#[test]
fn grid_body_force_functions_are_not_supported_yet() {
    let xml =
        Xml::default().extra("<Gravity>\n    <GridBodyXForce>t</GridBodyXForce>\n  </Gravity>");
    expect_error(
        &xml,
        "<GridBodyXForce>",
        "GridBodyXForce",
        None,
        &["not supported yet: grid body forces"],
    );
}

#[test]
fn custom_tasks_other_than_periodic_xpic_are_not_supported_yet() {
    let xml =
        Xml::default().extra("<CustomTasks>\n    <Schedule name='VTKArchive'/>\n  </CustomTasks>");
    expect_error(
        &xml,
        "<Schedule",
        "Schedule",
        Some("name"),
        &["not supported yet: custom task VTKArchive"],
    );
}

#[test]
fn heat_conduction_is_not_supported_yet() {
    let xml = Xml::default().extra("<Thermal>\n    <Conduction/>\n  </Thermal>");
    expect_error(
        &xml,
        "<Thermal>",
        "Thermal",
        None,
        &["not supported yet: heat conduction"],
    );
}
