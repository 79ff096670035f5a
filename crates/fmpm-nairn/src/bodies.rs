//! `<MaterialPoints>`: bodies and holes (spec `nairnmpm-behaviour.md` §3).

use crate::header::body_points_per_cell;
use crate::mesh::GridInfo;
use crate::reader::{MatRef, Pending};
use crate::shapes::{coord, is_shape, read_region, SHAPES_2D, SHAPES_3D};
use crate::xml::{name, Ctx, Result};
use fmpm::function::UserFunction;
use fmpm::model::{Body, BodyShape, Hole, MaterialRegion, Model};
use roxmltree::Node;

/// Reads `<MaterialPoints>`.
pub(crate) fn read_material_points<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    node: Node<'a, 'i>,
    grid: &GridInfo,
    model: &mut Model,
    pending: &mut Pending<'a, 'i>,
) -> Result<()> {
    ctx.check_attributes(node, &[])?;
    for c in ctx.children(node)? {
        match name(c) {
            "Body" => {
                let body = read_body(ctx, c, grid, model.regions.len(), pending)?;
                model.regions.push(MaterialRegion::Body(body));
            }
            "Hole" => {
                let hole = read_hole(ctx, c, grid)?;
                model.regions.push(MaterialRegion::Hole(hole));
            }
            "PointList" => {
                return Err(ctx.unsupported(
                    c,
                    None,
                    "explicit material points (<PointList> of <mp>) outside a <Body>; put \
                     <PointList><pt/></PointList> inside a <Body>",
                ))
            }
            "BMPRegion" | "BMP" => {
                return Err(ctx.unsupported(c, None, "bodies from images"));
            }
            _ => return Err(ctx.unknown_element(c, &["Body", "Hole"])),
        }
    }
    Ok(())
}

const VEL0: [&str; 3] = ["vel0X", "vel0Y", "vel0Z"];

fn read_body<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    node: Node<'a, 'i>,
    grid: &GridInfo,
    index: usize,
    pending: &mut Pending<'a, 'i>,
) -> Result<Body> {
    ctx.check_attributes(
        node,
        &[
            "mat", "matname", "angle", "thick", "vx", "vy", "vz", "temp", "conc", "wtconc",
        ],
    )?;
    let dims = grid.dims;
    // NairnMPM: matname wins over mat.
    let material = if let Some(n) = node.attribute("matname") {
        MatRef::Name(n.to_string())
    } else if let Some(m) = ctx.attr_int(node, "mat")? {
        MatRef::Number(m)
    } else {
        return Err(ctx.error(
            node,
            None,
            "missing the material: expected a mat=\"N\" or matname=\"...\" attribute",
        ));
    };
    pending.body_materials.push((index, material, node));
    for a in ["conc", "wtconc"] {
        if let Some(v) = ctx.attr_f64(node, a)? {
            if v != 0.0 {
                return Err(ctx.unsupported(node, Some(a), "initial concentrations (diffusion)"));
            }
        }
    }
    let thickness = match ctx.attr_f64(node, "thick")? {
        Some(_) if dims == 3 => {
            ctx.warn(node, Some("thick"), "ignored in 3D analyses");
            None
        }
        Some(t) if t > 0.0 => Some(t),
        Some(t) => {
            return Err(ctx.error(
                node,
                Some("thick"),
                format!("expected a positive thickness, found {t}"),
            ))
        }
        None => None,
    };
    let mut velocity = [0.0; 3];
    for (k, a) in ["vx", "vy", "vz"].into_iter().enumerate() {
        velocity[k] = ctx.attr_f64(node, a)?.unwrap_or(0.0);
    }
    if dims == 2 && velocity[2] != 0.0 {
        ctx.warn(node, Some("vz"), "ignored in 2D analyses");
        velocity[2] = 0.0;
    }
    let temperature = ctx.attr_f64(node, "temp")?.unwrap_or(0.0);
    if temperature != 0.0 {
        ctx.warn(
            node,
            Some("temp"),
            "kept for the archives only: fmpm models no thermal strains yet",
        );
    }
    let mut body = Body {
        material: 0,
        angle: ctx.attr_f64(node, "angle")?.unwrap_or(0.0),
        thickness,
        velocity,
        velocity_functions: [None, None, None],
        temperature,
        points_per_cell: None,
        shapes: Vec::new(),
    };
    for c in ctx.children(node)? {
        let el = name(c);
        if let Some(k) = VEL0.iter().position(|v| *v == el) {
            if k >= dims {
                return Err(ctx.error(c, None, "<vel0Z> is only allowed in 3D analyses"));
            }
            before_shapes(ctx, c, &body)?;
            ctx.check_attributes(c, &[])?;
            let text = ctx.text(c)?;
            let f = UserFunction::parse(&text, &["x", "y", "z"])
                .map_err(|e| ctx.error(c, None, format!("{e}")))?;
            body.velocity_functions[k] = Some(f);
        } else if el == "MatlPtsPerElement" {
            before_shapes(ctx, c, &body)?;
            let n = body_points_per_cell(ctx, c, dims)?;
            pending.body_ppc.push((index, n));
        } else if el == "PointList" {
            body.shapes
                .push(BodyShape::Points(read_point_list(ctx, c, grid)?));
        } else if is_shape(el) {
            body.shapes
                .push(BodyShape::Region(read_region(ctx, c, grid)?));
        } else if matches!(el, "RotateX" | "RotateY" | "RotateZ" | "Unrotate") {
            return Err(ctx.unsupported(c, None, "rotated bodies (<RotateX/Y/Z>)"));
        } else {
            let mut expected: Vec<&str> = if dims == 3 {
                SHAPES_3D.to_vec()
            } else {
                SHAPES_2D.to_vec()
            };
            expected.extend(["PointList", "MatlPtsPerElement"]);
            expected.extend(&VEL0[..dims]);
            return Err(ctx.unknown_element(c, &expected));
        }
    }
    if body.shapes.is_empty() {
        ctx.warn(node, None, "has no shapes, so it creates no particles");
    }
    Ok(body)
}

/// NairnMPM fills a shape when it is read, so settings after a shape would not apply to it.
fn before_shapes(ctx: &Ctx, c: Node, body: &Body) -> Result<()> {
    if body.shapes.is_empty() {
        Ok(())
    } else {
        Err(ctx.error(
            c,
            None,
            format!(
                "<{}> after a shape; expected it before the body's shapes",
                name(c)
            ),
        ))
    }
}

fn read_hole(ctx: &mut Ctx, node: Node, grid: &GridInfo) -> Result<Hole> {
    ctx.check_attributes(node, &[])?;
    let mut shapes = Vec::new();
    for c in ctx.children(node)? {
        let el = name(c);
        if is_shape(el) {
            shapes.push(read_region(ctx, c, grid)?);
        } else if el == "MatlPtsPerElement" {
            return Err(ctx.error(c, None, "<MatlPtsPerElement> cannot be used in a <Hole>"));
        } else {
            let expected = if grid.dims == 3 { SHAPES_3D } else { SHAPES_2D };
            return Err(ctx.unknown_element(c, &expected));
        }
    }
    Ok(Hole { shapes })
}

/// `<PointList units=..><pt x= y= [z=]/>...</PointList>` inside a body: one particle per point.
fn read_point_list(ctx: &mut Ctx, node: Node, grid: &GridInfo) -> Result<Vec<[f64; 3]>> {
    ctx.check_attributes(node, &["units"])?;
    let scale = ctx.length_scale(node)?;
    let mut points = Vec::new();
    for c in ctx.children(node)? {
        if name(c) != "pt" {
            return Err(ctx.unknown_element(c, &["pt"]));
        }
        let mut allowed = vec!["x", "y", "units"];
        if grid.dims == 3 {
            allowed.push("z");
        }
        ctx.check_attributes(c, &allowed)?;
        ctx.expect_empty_content(c)?;
        let s = if c.attribute("units").is_some() {
            ctx.length_scale(c)?
        } else {
            scale
        };
        let mut p = [0.0; 3];
        for (a, attr) in ["x", "y", "z"].into_iter().enumerate().take(grid.dims) {
            p[a] = coord(ctx, c, attr, a, grid, s)?;
        }
        points.push(p);
    }
    if points.is_empty() {
        return Err(ctx.error(node, None, "expected at least one <pt>"));
    }
    Ok(points)
}
