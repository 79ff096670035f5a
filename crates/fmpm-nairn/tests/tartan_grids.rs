//! `<AreaOfInterest>`, `<Border>`, `rx`/`ry`/`rz` and `style` map to a tartan grid
//! (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.1), and bad tartan input is reported at its
//! element and attribute.

mod common;

use common::{expect_error, Xml};
use fmpm::grid::RegularGrid;
use fmpm::model::{AoiRange, CellGrowth};
use fmpm::{D2, D3};

/// Spec §2.3's linear example: object −52..52 × −24..24, two areas of 16 × 16 cells, R = 1.5,
/// style 1, Border xmin 2 / xmax 1 / ymin 0 / ymax 2.
const SPEC_EXAMPLE: &str = r#"<Grid xmin="-52" xmax="52" ymin="-24" ymax="24">
      <Horiz rx="1.5" style="1" symmin="-52"/>
      <Vert/>
      <AreaOfInterest x1="-46" x2="-14" nx="16" y1="-16" y2="16" ny="16"/>
      <AreaOfInterest x1="14" x2="46" nx="16" y1="-16" y2="16" ny="16"/>
      <Border xmin="2" xmax="1" ymin="0" ymax="2"/>
    </Grid>"#;

#[test]
fn areas_of_interest_ratios_styles_and_border_map_to_the_grid_spec() {
    let input = Xml::default().mesh(SPEC_EXAMPLE).read();
    assert!(input.warnings.is_empty(), "{:?}", input.warnings);
    let g = &input.model.grid;
    assert!(g.is_tartan());
    assert_eq!(g.areas.len(), 2);
    assert_eq!(
        g.areas[1].axes,
        vec![
            AoiRange {
                start: 14.0,
                end: 46.0,
                cells: 16
            },
            AoiRange {
                start: -16.0,
                end: 16.0,
                cells: 16
            }
        ]
    );
    assert_eq!(g.axes[0].ratio, Some(1.5));
    assert_eq!(g.axes[0].style, Some(CellGrowth::Linear));
    assert_eq!((g.axes[1].ratio, g.axes[1].style), (None, None));
    assert_eq!(g.border.min, [2, 0, 1]);
    assert_eq!(g.border.max, [1, 2, 1]);
    assert_eq!(g.axes[0].symmetry_min, Some(-52.0));
    // The grid the engine builds from it: 49 × 26 cells (spec §2.3), y inheriting x's ratio
    // and style; the object limits are the keyword limits.
    let grid = RegularGrid::<D2>::new(g).unwrap();
    assert_eq!(grid.cells, [49, 26]);
    assert_eq!(
        (grid.user_min, grid.user_max),
        ([-52.0, -24.0], [52.0, 24.0])
    );
    let y = &grid.axis_nodes[1];
    assert_eq!(y[1], -24.0);
    assert!((y[2] - y[1] - 3.0).abs() < 1e-9 && (y[3] - y[2] - 8.0 / 3.0).abs() < 1e-9);
}

#[test]
fn keyword_coordinates_use_the_object_limits_and_the_smallest_cell() {
    let input = Xml::default()
        .mesh(SPEC_EXAMPLE)
        .points(
            r#"<Body matname="A">
      <Rect xmin="min" xmax="max-1" ymin="min" ymax="max"/>
    </Body>"#,
        )
        .read();
    let fmpm::model::MaterialRegion::Body(b) = &input.model.regions[0] else {
        panic!()
    };
    let fmpm::model::BodyShape::Region(r) = &b.shapes[0] else {
        panic!()
    };
    // The smallest cell is 2 (the areas' cells; the linear growth cells are larger here).
    assert_eq!(
        r.geometry,
        fmpm::model::Geometry::Rect {
            min: [-52.0, -24.0],
            max: [50.0, 24.0]
        }
    );
}

#[test]
fn cell_counts_and_sizes_are_ignored_on_a_tartan_grid_with_a_warning() {
    let input = Xml::default()
        .mesh(
            r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10">
      <Horiz nx="7"/>
      <Vert cellsize="3"/>
      <AreaOfInterest x1="2" x2="6" nx="8" y1="2" y2="6" ny="4"/>
    </Grid>"#,
        )
        .read();
    assert_eq!(input.warnings.len(), 2, "{:?}", input.warnings);
    assert!(input.warnings[0].contains("<Horiz> attribute 'nx': ignored on a tartan grid"));
    let grid = RegularGrid::<D2>::new(&input.model.grid).unwrap();
    // Inside the area: 0.5 mm cells on x, 1 mm on y.
    assert_eq!(grid.min_cell_size(), 0.5);
}

#[test]
fn a_3d_tartan_grid_reads_z_ranges_and_depth_growth() {
    let input = Xml::three_d()
        .mesh(
            r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10" zmin="-9" zmax="9">
      <Horiz/>
      <Vert ry="0.9"/>
      <Depth rz="1.3" style="0"/>
      <AreaOfInterest x1="2" x2="8" nx="4" y1="2" y2="8" ny="4" z1="-6" z2="6" nz="8"/>
      <Border zmin="0"/>
    </Grid>"#,
        )
        .read();
    let g = &input.model.grid;
    assert_eq!(g.axes[2].ratio, Some(1.3));
    assert_eq!(g.axes[2].style, Some(CellGrowth::Geometric));
    assert_eq!(g.border.min, [1, 1, 0]);
    let grid = RegularGrid::<D3>::new(g).unwrap();
    // z is spec §2.3's geometric example: 2 before, 8 inside, 2 after, border 0/1 + padding.
    assert_eq!(grid.cells[2], 1 + 2 + 8 + 2 + 2);
    assert!((grid.min_cell_size() - 1.499561).abs() < 1e-6);
}

#[test]
fn a_border_without_areas_of_interest_is_ignored_with_a_warning() {
    let input = Xml::default()
        .mesh(
            r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10">
      <Horiz cellsize="1" rx="1.2" style="1"/>
      <Vert cellsize="1"/>
      <Border xmin="3"/>
    </Grid>"#,
        )
        .read();
    assert!(!input.model.grid.is_tartan());
    assert_eq!(input.warnings.len(), 1);
    assert!(input.warnings[0].contains("<Border>"));
}

fn grid_with(children: &str) -> Xml {
    Xml::default().mesh(&format!(
        r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10">
      <Horiz/>
      <Vert/>
      {children}
    </Grid>"#
    ))
}

#[test]
fn an_area_outside_the_grid_limits_names_the_attribute() {
    let xml = grid_with(r#"<AreaOfInterest x1="-1" x2="4" nx="4" y1="0" y2="4" ny="4"/>"#);
    expect_error(
        &xml,
        "<AreaOfInterest",
        "AreaOfInterest",
        Some("x1"),
        &["below the grid's xmin (0)"],
    );
    let xml = grid_with(r#"<AreaOfInterest x1="1" x2="4" nx="4" y1="0" y2="11" ny="4"/>"#);
    expect_error(
        &xml,
        "<AreaOfInterest",
        "AreaOfInterest",
        Some("y2"),
        &["above the grid's ymax (10)"],
    );
}

#[test]
fn an_empty_or_reversed_area_is_an_error() {
    let xml = grid_with(r#"<AreaOfInterest x1="4" x2="4" nx="4" y1="0" y2="4" ny="4"/>"#);
    expect_error(
        &xml,
        "<AreaOfInterest",
        "AreaOfInterest",
        Some("x2"),
        &["expected x2 > x1"],
    );
    let xml = grid_with(r#"<AreaOfInterest x1="1" x2="4" nx="0" y1="0" y2="4" ny="4"/>"#);
    expect_error(
        &xml,
        "<AreaOfInterest",
        "AreaOfInterest",
        Some("nx"),
        &["at least one cell, found 0"],
    );
    let xml = grid_with(r#"<AreaOfInterest x1="1" x2="4" nx="3" y1="0" y2="4"/>"#);
    expect_error(
        &xml,
        "<AreaOfInterest",
        "AreaOfInterest",
        Some("ny"),
        &["missing required attribute"],
    );
    let xml = grid_with(r#"<AreaOfInterest x1="1" x2="4" nx="3" y1="0" y2="4" ny="2" z1="0"/>"#);
    expect_error(
        &xml,
        "<AreaOfInterest",
        "AreaOfInterest",
        Some("z1"),
        &["unknown attribute 'z1'"],
    );
}

#[test]
fn a_bad_style_or_border_names_the_attribute() {
    let xml = Xml::default().mesh(
        r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10">
      <Horiz style="2"/>
      <Vert/>
      <AreaOfInterest x1="1" x2="4" nx="3" y1="0" y2="4" ny="2"/>
    </Grid>"#,
    );
    expect_error(
        &xml,
        "<Horiz",
        "Horiz",
        Some("style"),
        &["expected 0 (geometric) or 1 (linear), found 2"],
    );
    let xml = grid_with(
        r#"<AreaOfInterest x1="1" x2="4" nx="3" y1="0" y2="4" ny="2"/>
      <Border ymax="-1"/>"#,
    );
    expect_error(&xml, "<Border", "Border", Some("ymax"), &["≥ 0, found -1"]);
}

#[test]
fn areas_that_merge_along_x_are_rejected_at_the_area() {
    // The two areas overlap on x (NairnMPM then corrupts the y axis, spec §2.2).
    let xml = grid_with(
        r#"<AreaOfInterest x1="1" x2="4" nx="3" y1="0" y2="2" ny="2"/>
      <AreaOfInterest x1="2" x2="5" nx="3" y1="6" y2="9" ny="3"/>"#,
    );
    expect_error(
        &xml,
        "<AreaOfInterest",
        "AreaOfInterest",
        None,
        &["AreaOfInterest 1 and 2 merge along x", "last axis"],
    );
}

#[test]
fn tartan_elements_belong_inside_the_grid() {
    let xml = Xml::default().mesh(
        r#"<Grid xmin="0" xmax="10" ymin="0" ymax="10">
      <Horiz cellsize="1"/>
      <Vert cellsize="1"/>
    </Grid>
    <AreaOfInterest x1="1" x2="4" nx="3" y1="0" y2="4" ny="2"/>"#,
    );
    expect_error(
        &xml,
        "<AreaOfInterest",
        "AreaOfInterest",
        None,
        &["belongs inside <Grid>"],
    );
}
