//! Body and hole shapes (`Rect`, `Oval`, `Polygon`, `Box`, `Sphere`, `Cylinder`) with their
//! cut-outs, and the coordinates shapes and BC shapes share (spec `nairnmpm-behaviour.md` §3.3).

use crate::coords::parse_coordinate;
use crate::mesh::GridInfo;
use crate::xml::{name, Ctx, Result};
use fmpm::model::{Axis, Geometry, Region};
use roxmltree::Node;

/// 2D body shapes.
pub(crate) const SHAPES_2D: [&str; 3] = ["Rect", "Oval", "Polygon"];
/// 3D body shapes.
pub(crate) const SHAPES_3D: [&str; 3] = ["Box", "Sphere", "Cylinder"];
/// NairnMPM shapes fmpm does not read yet.
const UNSUPPORTED_SHAPES: [&str; 6] = ["Polyhedron", "Torus", "Shell", "Line", "Arc", "BMP"];

const MIN_ATTRS: [&str; 3] = ["xmin", "ymin", "zmin"];
const MAX_ATTRS: [&str; 3] = ["xmax", "ymax", "zmax"];

/// True for any body shape element of either dimension (to give a dimension error, not an
/// unknown-element one).
pub(crate) fn is_shape(el: &str) -> bool {
    SHAPES_2D.contains(&el) || SHAPES_3D.contains(&el) || UNSUPPORTED_SHAPES.contains(&el)
}

/// Reads a coordinate attribute (number × `scale`, or a grid keyword) along `axis`.
pub(crate) fn coord(
    ctx: &Ctx,
    node: Node,
    attr: &str,
    axis: usize,
    grid: &GridInfo,
    scale: f64,
) -> Result<f64> {
    let v = ctx.req_attr(node, attr)?;
    parse_coordinate(v, grid.axes[axis], scale).map_err(|m| ctx.error(node, Some(attr), m))
}

/// Reads `xmin..xmax` (and y, z up to `dims`), swapping reversed limits and rejecting equal
/// ones, as NairnMPM's shapes do.
pub(crate) fn read_limits(
    ctx: &Ctx,
    node: Node,
    dims: usize,
    grid: &GridInfo,
    scale: f64,
) -> Result<([f64; 3], [f64; 3])> {
    let mut min = [0.0; 3];
    let mut max = [0.0; 3];
    for a in 0..dims {
        let lo = coord(ctx, node, MIN_ATTRS[a], a, grid, scale)?;
        let hi = coord(ctx, node, MAX_ATTRS[a], a, grid, scale)?;
        if lo == hi {
            return Err(ctx.error(
                node,
                Some(MAX_ATTRS[a]),
                format!(
                    "{} equals {} ({lo}); expected a shape of positive size",
                    MAX_ATTRS[a], MIN_ATTRS[a]
                ),
            ));
        }
        min[a] = lo.min(hi);
        max[a] = lo.max(hi);
    }
    Ok((min, max))
}

/// Reads a body or hole shape with its cut-outs.
pub(crate) fn read_region(ctx: &mut Ctx, node: Node, grid: &GridInfo) -> Result<Region> {
    let el = name(node);
    check_dimension(ctx, node, grid.dims)?;
    let scale = ctx.length_scale(node)?;
    let geometry = match el {
        "Rect" | "Oval" => {
            ctx.check_attributes(node, &["xmin", "xmax", "ymin", "ymax", "units"])?;
            let (min, max) = read_limits(ctx, node, 2, grid, scale)?;
            let (min, max) = ([min[0], min[1]], [max[0], max[1]]);
            if el == "Rect" {
                Geometry::Rect { min, max }
            } else {
                Geometry::Oval { min, max }
            }
        }
        "Polygon" => {
            ctx.check_attributes(node, &["units"])?;
            let mut points = Vec::new();
            for c in ctx.children(node)? {
                if name(c) == "pt" {
                    ctx.check_attributes(c, &["x", "y", "units"])?;
                    ctx.expect_empty_content(c)?;
                    let s = if c.attribute("units").is_some() {
                        ctx.length_scale(c)?
                    } else {
                        scale
                    };
                    points.push([
                        coord(ctx, c, "x", 0, grid, s)?,
                        coord(ctx, c, "y", 1, grid, s)?,
                    ]);
                }
            }
            if points.len() < 3 {
                return Err(ctx.error(
                    node,
                    None,
                    format!("expected at least 3 <pt> vertices, found {}", points.len()),
                ));
            }
            Geometry::Polygon { points }
        }
        "Box" | "Sphere" => {
            ctx.check_attributes(
                node,
                &["xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "units"],
            )?;
            let (min, max) = read_limits(ctx, node, 3, grid, scale)?;
            if el == "Box" {
                Geometry::Box { min, max }
            } else {
                Geometry::Sphere { min, max }
            }
        }
        "Cylinder" => {
            ctx.check_attributes(
                node,
                &[
                    "xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "units", "axis", "radius",
                ],
            )?;
            let (min, max) = read_limits(ctx, node, 3, grid, scale)?;
            let axis = match node.attribute("axis").map(str::trim) {
                None => None,
                Some("x" | "X" | "1") => Some(Axis::X),
                Some("y" | "Y" | "2") => Some(Axis::Y),
                Some("z" | "Z" | "3") => Some(Axis::Z),
                Some(other) => {
                    return Err(ctx.error(
                        node,
                        Some("axis"),
                        format!("expected x, y, z (or 1, 2, 3), found '{other}'"),
                    ))
                }
            };
            let radius = ctx.attr_f64(node, "radius")?.unwrap_or(1.0);
            if radius < 0.0 {
                return Err(ctx.error(
                    node,
                    Some("radius"),
                    format!("expected a relative end radius ≥ 0, found {radius}"),
                ));
            }
            Geometry::Cylinder {
                min,
                max,
                axis,
                radius,
            }
        }
        other => return Err(ctx.unsupported(node, None, format!("<{other}> shapes"))),
    };
    let mut cutouts = Vec::new();
    for c in ctx.children(node)? {
        let cn = name(c);
        if cn == "pt" && el == "Polygon" {
            continue;
        }
        if is_shape(cn) {
            cutouts.push(read_region(ctx, c, grid)?);
        } else {
            let mut expected: Vec<&str> = if grid.dims == 3 {
                SHAPES_3D.to_vec()
            } else {
                SHAPES_2D.to_vec()
            };
            if el == "Polygon" {
                expected.insert(0, "pt");
            }
            return Err(ctx.unknown_element(c, &expected));
        }
    }
    Ok(Region { geometry, cutouts })
}

/// Rejects shapes of the other dimension and shapes fmpm does not read.
fn check_dimension(ctx: &Ctx, node: Node, dims: usize) -> Result<()> {
    let el = name(node);
    if UNSUPPORTED_SHAPES.contains(&el) {
        return Err(ctx.unsupported(node, None, format!("<{el}> shapes")));
    }
    if dims == 2 && SHAPES_3D.contains(&el) {
        return Err(ctx.error(
            node,
            None,
            format!("<{el}> is a 3D shape; expected Rect, Oval or Polygon in a 2D analysis"),
        ));
    }
    if dims == 3 && SHAPES_2D.contains(&el) {
        return Err(ctx.error(
            node,
            None,
            format!("<{el}> is a 2D shape; expected Box, Sphere or Cylinder in a 3D analysis"),
        ));
    }
    Ok(())
}
