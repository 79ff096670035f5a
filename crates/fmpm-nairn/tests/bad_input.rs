//! One tiny input per kind of error: each message must name the file, line, element and
//! attribute, and say what was expected.

mod common;

use common::{expect_error, line_of, Xml};

#[test]
fn invalid_xml_reports_the_parser_position() {
    let text = Xml::default().build().replace("</Header>", "</Headr>");
    let e = fmpm_nairn::read_str(&text, "test.xml").unwrap_err();
    assert_eq!(e.file, "test.xml");
    assert_eq!(e.line, line_of(&text, "</Headr>"));
    assert!(e.to_string().contains("invalid XML"), "{e}");
}

#[test]
fn unknown_entity_is_an_xml_error() {
    let text = Xml::default()
        .build()
        .replace(r#"xmax="10" ymin"#, r#"xmax="&big;" ymin"#);
    let e = fmpm_nairn::read_str(&text, "test.xml").unwrap_err();
    assert_eq!(e.line, line_of(&text, "&big;"), "{e}");
    assert!(e.to_string().contains("big"), "{e}");
}

#[test]
fn io_errors_name_the_file_with_line_zero() {
    let path = std::path::Path::new("/nonexistent/dir/input.xml");
    let e = fmpm_nairn::read_file(path).unwrap_err();
    assert_eq!(e.line, 0);
    assert_eq!(e.file, path.display().to_string());
    let msg = e.to_string();
    assert!(
        msg.starts_with("/nonexistent/dir/input.xml: cannot read the file"),
        "{msg}"
    );
}

#[test]
fn the_root_must_be_janfeainput() {
    let text = "<?xml version='1.0'?>\n<NairnInput/>\n";
    let e = fmpm_nairn::read_str(text, "test.xml").unwrap_err();
    assert_eq!((e.line, e.element.as_deref()), (2, Some("NairnInput")));
    assert!(e.to_string().contains("expected <JANFEAInput>"), "{e}");
}

#[test]
fn unknown_top_level_element_lists_the_sections() {
    let xml = Xml::default().extra("<Gravityy/>");
    expect_error(
        &xml,
        "<Gravityy/>",
        "Gravityy",
        None,
        &[
            "unknown element <Gravityy> in <JANFEAInput>",
            "<Gravity>",
            "<GridBCs>",
        ],
    );
}

#[test]
fn unknown_mpm_header_element_lists_the_commands() {
    let xml = Xml::default().mpm("<MaxTimes>1</MaxTimes>");
    expect_error(
        &xml,
        "<MaxTimes>",
        "MaxTimes",
        None,
        &[
            "unknown element <MaxTimes> in <MPMHeader>",
            "expected one of",
            "<MaxTime>",
        ],
    );
}

#[test]
fn unknown_attribute_lists_the_accepted_ones() {
    let xml = Xml::default().points(
        r#"<Body matname="A" colour="red">
      <Rect xmin="1" xmax="9" ymin="1" ymax="9"/>
    </Body>"#,
    );
    expect_error(
        &xml,
        "colour=",
        "Body",
        Some("colour"),
        &["unknown attribute 'colour'", "matname", "vx"],
    );
}

#[test]
fn attribute_that_is_not_a_number() {
    let xml = Xml::default().points(
        r#"<Body matname="A" vx="fast">
      <Rect xmin="1" xmax="9" ymin="1" ymax="9"/>
    </Body>"#,
    );
    expect_error(
        &xml,
        "vx=",
        "Body",
        Some("vx"),
        &["expected a number, found 'fast'"],
    );
}

#[test]
fn element_text_that_is_not_a_number() {
    let xml = Xml::default().mpm("<TimeStep>soon</TimeStep>");
    expect_error(
        &xml,
        "<TimeStep>",
        "TimeStep",
        None,
        &["expected a number, found 'soon'"],
    );
}

#[test]
fn missing_analysis() {
    let text = Xml::default()
        .build()
        .replace("<Analysis>10</Analysis>", "");
    let e = fmpm_nairn::read_str(&text, "test.xml").unwrap_err();
    assert_eq!(e.line, line_of(&text, "<Header>"));
    assert_eq!(e.element.as_deref(), Some("Header"));
    assert!(e.to_string().contains("missing <Analysis>"), "{e}");
    assert!(e.to_string().contains("12 (3D)"), "{e}");
}

#[test]
fn fea_analysis_is_rejected() {
    let xml = Xml {
        analysis: "1",
        ..Default::default()
    };
    expect_error(
        &xml,
        "<Analysis>",
        "Analysis",
        None,
        &["NairnFEA", "expected an MPM analysis"],
    );
}

#[test]
fn bad_consistent_units() {
    let xml = Xml::default().header(r#"<ConsistentUnits length="mm" mass="stone" time="s"/>"#);
    expect_error(
        &xml,
        "<ConsistentUnits",
        "ConsistentUnits",
        Some("mass"),
        &["unknown mass unit 'stone'", "kg, g"],
    );
}

#[test]
fn missing_grid() {
    let xml = Xml::default().mesh("");
    expect_error(&xml, "<Mesh", "Mesh", None, &["no <Grid> inside <Mesh>"]);
}

#[test]
fn explicit_meshes_are_not_supported_yet() {
    let xml = Xml::default().mesh("<NodeList/>");
    expect_error(
        &xml,
        "<NodeList",
        "NodeList",
        None,
        &["not supported yet: explicit mesh"],
    );
}

#[test]
fn depth_is_forbidden_in_2d() {
    let xml = Xml::default().mesh(
        r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10">
      <Horiz cellsize="1"/>
      <Vert cellsize="1"/>
      <Depth cellsize="1"/>
    </Grid>"#,
    );
    expect_error(&xml, "<Depth", "Depth", None, &["only allowed in 3D"]);
}

#[test]
fn depth_is_required_in_3d() {
    let xml = Xml::three_d().mesh(
        r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10" zmin="0" zmax="10">
      <Horiz cellsize="1"/>
      <Vert cellsize="1"/>
    </Grid>"#,
    );
    expect_error(&xml, "<Grid", "Grid", None, &["missing <Depth>"]);
}

#[test]
fn cell_count_and_size_together() {
    let xml = Xml::default().mesh(
        r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10">
      <Horiz nx="10" cellsize="1"/>
      <Vert cellsize="1"/>
    </Grid>"#,
    );
    expect_error(
        &xml,
        "<Horiz",
        "Horiz",
        Some("cellsize"),
        &["both nx and cellsize given"],
    );
}

#[test]
fn unknown_length_unit() {
    let xml = Xml::default().mesh(
        r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10" units="yards">
      <Horiz cellsize="1"/>
      <Vert cellsize="1"/>
    </Grid>"#,
    );
    expect_error(
        &xml,
        "<Grid",
        "Grid",
        Some("units"),
        &["unknown length unit 'yards'", "cm, mm"],
    );
}

#[test]
fn unknown_time_unit() {
    let xml = Xml::default().mpm(r#"<ArchiveTime units="fortnights">1</ArchiveTime>"#);
    expect_error(
        &xml,
        "<ArchiveTime",
        "ArchiveTime",
        Some("units"),
        &["unknown time unit 'fortnights'", "ms, msec"],
    );
}

#[test]
fn unknown_material_name_lists_the_defined_materials() {
    let xml = Xml::default().points(
        r#"<Body matname="Steel">
      <Rect xmin="1" xmax="9" ymin="1" ymax="9"/>
    </Body>"#,
    );
    expect_error(
        &xml,
        "<Body",
        "Body",
        Some("matname"),
        &["no material named 'Steel'", "defined materials: 'A'"],
    );
}

#[test]
fn material_number_out_of_range() {
    let xml = Xml::default().points(
        r#"<Body mat="2">
      <Rect xmin="1" xmax="9" ymin="1" ymax="9"/>
    </Body>"#,
    );
    expect_error(
        &xml,
        "<Body",
        "Body",
        Some("mat"),
        &["material 2 does not exist", "expected 1 to 1"],
    );
}

#[test]
fn body_without_a_material() {
    let xml = Xml::default().points(
        r#"<Body vx="1">
      <Rect xmin="1" xmax="9" ymin="1" ymax="9"/>
    </Body>"#,
    );
    expect_error(&xml, "<Body", "Body", None, &["mat=\"N\" or matname"]);
}

#[test]
fn material_missing_a_required_property() {
    let xml = Xml::default().materials(
        r#"<Material Type="1" Name="A">
    <rho>1</rho>
    <nu>0.3</nu>
  </Material>"#,
    );
    expect_error(
        &xml,
        "<Material Type",
        "Material",
        None,
        &[
            "material 'A' (Type 1) is missing required property <E>",
            "two of E, nu, G",
        ],
    );
}

#[test]
fn mooney_rivlin_missing_bulk_modulus() {
    let xml = Xml::default().materials(
        r#"<Material Type="8" Name="A">
    <rho>1</rho>
    <G1>1</G1>
  </Material>"#,
    );
    expect_error(
        &xml,
        "<Material Type",
        "Material",
        None,
        &["missing required property <K>"],
    );
}

#[test]
fn all_three_elastic_constants() {
    let xml = Xml::default().materials(
        r#"<Material Type="1" Name="A">
    <rho>1</rho>
    <E>1</E>
    <nu>0.3</nu>
    <G>0.4</G>
  </Material>"#,
    );
    expect_error(
        &xml,
        "<G>",
        "G",
        None,
        &["E, nu and G all given", "only two"],
    );
}

#[test]
fn unknown_material_property() {
    let xml = Xml::default().materials(
        r#"<Material Type="1" Name="A">
    <rho>1</rho>
    <E>1</E>
    <nu>0.3</nu>
    <yield>5</yield>
  </Material>"#,
    );
    expect_error(
        &xml,
        "<yield>",
        "yield",
        None,
        &[
            "unknown property <yield> for material 'A' (Type 1)",
            "rho, E, nu",
        ],
    );
}

#[test]
fn unsupported_material_type() {
    let xml =
        Xml::default().materials(r#"<Material Type="9" Name="Plastic"><rho>1</rho></Material>"#);
    expect_error(
        &xml,
        "<Material Type",
        "Material",
        Some("Type"),
        &["not supported yet: material Type 9 (Plastic)"],
    );
}

#[test]
fn duplicate_material_names() {
    let xml = Xml::default().materials(
        r#"<Material Type="1" Name="A"><rho>1</rho><E>1</E><nu>0.3</nu></Material>
  <Material Type="1" Name="A"><rho>2</rho><E>1</E><nu>0.3</nu></Material>"#,
    );
    let text = xml.build();
    let second = text.rfind("<Material").unwrap();
    let e = fmpm_nairn::read_str(&text, "test.xml").unwrap_err();
    assert_eq!(
        e.line,
        text[..second].matches('\n').count() as u32 + 1,
        "{e}"
    );
    assert!(e.to_string().contains("a second material named 'A'"), "{e}");
}

#[test]
fn rect_with_equal_limits() {
    let xml = Xml::default().points(
        r#"<Body matname="A">
      <Rect xmin="1" xmax="9" ymin="4" ymax="4"/>
    </Body>"#,
    );
    expect_error(
        &xml,
        "<Rect",
        "Rect",
        Some("ymax"),
        &["ymax equals ymin (4)", "positive size"],
    );
}

#[test]
fn polygon_needs_three_points() {
    let xml = Xml::default().points(
        r#"<Body matname="A">
      <Polygon>
        <pt x="1" y="1"/>
        <pt x="5" y="1"/>
      </Polygon>
    </Body>"#,
    );
    expect_error(
        &xml,
        "<Polygon",
        "Polygon",
        None,
        &["expected at least 3 <pt> vertices, found 2"],
    );
}

#[test]
fn shape_of_the_wrong_dimension() {
    let xml = Xml::default().points(
        r#"<Body matname="A">
      <Sphere xmin="1" xmax="9" ymin="1" ymax="9" zmin="1" zmax="9"/>
    </Body>"#,
    );
    expect_error(
        &xml,
        "<Sphere",
        "Sphere",
        None,
        &["<Sphere> is a 3D shape", "Rect, Oval or Polygon"],
    );
}

#[test]
fn bad_grid_keyword_coordinate() {
    let xml = Xml::default().points(
        r#"<Body matname="A">
      <Rect xmin="1" xmax="maximum" ymin="1" ymax="9"/>
    </Body>"#,
    );
    expect_error(
        &xml,
        "<Rect",
        "Rect",
        Some("xmax"),
        &[
            "expected min or max optionally followed by +k or -k",
            "'maximum'",
        ],
    );
}

#[test]
fn velocity_function_after_a_shape() {
    let xml = Xml::default().points(
        r#"<Body matname="A">
      <Rect xmin="1" xmax="9" ymin="1" ymax="9"/>
      <vel0X>x</vel0X>
    </Body>"#,
    );
    expect_error(
        &xml,
        "<vel0X>",
        "vel0X",
        None,
        &["expected it before the body's shapes"],
    );
}

#[test]
fn velocity_function_with_an_unknown_variable() {
    let xml = Xml::default().points(
        r#"<Body matname="A">
      <vel0Y>2*t</vel0Y>
      <Rect xmin="1" xmax="9" ymin="1" ymax="9"/>
    </Body>"#,
    );
    expect_error(
        &xml,
        "<vel0Y>",
        "vel0Y",
        None,
        &["unknown variable 't'", "allowed: x, y, z"],
    );
}

#[test]
fn points_per_element_not_in_the_list() {
    let xml = Xml::default().mpm("<MatlPtsPerElement>5</MatlPtsPerElement>");
    expect_error(
        &xml,
        "<MatlPtsPerElement>",
        "MatlPtsPerElement",
        None,
        &["5 points per element in 2D", "1, 4, 9, 16, 25"],
    );
}

#[test]
fn hole_with_its_own_points_per_element() {
    let xml = Xml::default().points(
        r#"<Hole>
      <MatlPtsPerElement>9</MatlPtsPerElement>
    </Hole>"#,
    );
    expect_error(
        &xml,
        "<MatlPtsPerElement>",
        "MatlPtsPerElement",
        None,
        &["cannot be used in a <Hole>"],
    );
}

#[test]
fn finite_gimp_is_not_supported_yet_and_unknown_types_list_the_choices() {
    let xml = Xml::default().mpm(r#"<GIMP type="Finite"/>"#);
    expect_error(
        &xml,
        "<GIMP",
        "GIMP",
        Some("type"),
        &["not supported yet: GIMP type 'Finite'"],
    );
    let xml = Xml::default().mpm(r#"<GIMP type="quadratic"/>"#);
    expect_error(
        &xml,
        "<GIMP",
        "GIMP",
        Some("type"),
        &[
            "unknown GIMP type 'quadratic'",
            "B2GIMP (5)",
            "lCPDI (or CPDI, 2)",
            "B2CPDI (7)",
        ],
    );
}

#[test]
fn cpdi_rcrit_must_be_a_number() {
    let xml = Xml::default().mpm("<CPDIrcrit>wide</CPDIrcrit>");
    expect_error(
        &xml,
        "<CPDIrcrit>",
        "CPDIrcrit",
        None,
        &["expected a number, found 'wide'"],
    );
}

#[test]
fn mpm_method_one_is_rejected() {
    let xml = Xml::default().mpm("<MPMMethod>1</MPMMethod>");
    expect_error(
        &xml,
        "<MPMMethod>",
        "MPMMethod",
        None,
        &["MPMMethod 1", "expected 0 (USF), 2 (USAVG) or 3 (USL)"],
    );
}

#[test]
fn pic_damping_was_removed() {
    let xml = Xml::default().mpm(r#"<Damping PIC="0.5">0</Damping>"#);
    expect_error(
        &xml,
        "<Damping",
        "Damping",
        Some("PIC"),
        &[
            "not supported yet",
            "removed",
            "schedule the PeriodicXPIC custom task instead",
        ],
    );
}

#[test]
fn xpic_command_was_removed() {
    let xml = Xml::default().mpm(r#"<XPIC order="2"/>"#);
    expect_error(
        &xml,
        "<XPIC",
        "XPIC",
        None,
        &[
            "not supported yet",
            "schedule the PeriodicXPIC custom task instead",
        ],
    );
}

#[test]
fn unknown_global_archive_type() {
    let xml = Xml::default().mpm(r#"<GlobalArchive type="Potential Energy"/>"#);
    expect_error(
        &xml,
        "<GlobalArchive",
        "GlobalArchive",
        Some("type"),
        &[
            "not supported yet: global archive type 'Potential Energy'",
            "Kinetic Energy",
        ],
    );
}

#[test]
fn reactions_are_filtered_by_bc_id_not_material_name() {
    let xml = Xml::default().mpm(r#"<GlobalArchive type="reactionx" matname="A"/>"#);
    expect_error(
        &xml,
        "<GlobalArchive",
        "GlobalArchive",
        Some("matname"),
        &["filtered by BC id"],
    );
}

#[test]
fn z_quantities_need_3d() {
    let xml = Xml::default().mpm(r#"<GlobalArchive type="velz"/>"#);
    expect_error(
        &xml,
        "<GlobalArchive",
        "GlobalArchive",
        Some("type"),
        &["'velz' needs a 3D analysis"],
    );
}

#[test]
fn stray_text_in_a_section() {
    let xml = Xml::default().mpm("oops");
    expect_error(
        &xml,
        "<MPMHeader>",
        "MPMHeader",
        None,
        &["unexpected text 'oops'", "only child elements"],
    );
}
