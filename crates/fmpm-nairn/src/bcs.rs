//! `<GridBCs>`, `<ParticleBCs>` and `<Gravity>` (spec `nairnmpm-behaviour.md` §8).

use crate::coords::parse_number;
use crate::mesh::GridInfo;
use crate::shapes::{coord, read_limits};
use crate::xml::{name, Ctx, Result};
use fmpm::function::UserFunction;
use fmpm::model::{
    BcDirection, BcStyle, Geometry, Model, NodeSelector, ParticleLoad, Region, VelocityBc,
};
use roxmltree::Node;

/// Reads a BC shape element (`BCLine`, `LdRect`, `BCBox`) into a region.
fn read_bc_shape(ctx: &mut Ctx, node: Node, grid: &GridInfo) -> Result<Region> {
    let el = name(node);
    let three = grid.dims == 3;
    match (el, three) {
        ("BCLine" | "LdRect", true) => {
            return Err(ctx.error(
                node,
                None,
                format!("<{el}> is only allowed in 2D analyses; expected <BCBox> in 3D"),
            ))
        }
        ("BCBox", false) => {
            return Err(ctx.error(
                node,
                None,
                "<BCBox> is only allowed in 3D analyses; expected <BCLine> or <LdRect> in 2D",
            ))
        }
        _ => {}
    }
    let scale = ctx.length_scale(node)?;
    let geometry = match el {
        "BCLine" => {
            ctx.check_attributes(node, &["x1", "y1", "x2", "y2", "tolerance", "units"])?;
            let p1 = [
                coord(ctx, node, "x1", 0, grid, scale)?,
                coord(ctx, node, "y1", 1, grid, scale)?,
            ];
            let p2 = [
                coord(ctx, node, "x2", 0, grid, scale)?,
                coord(ctx, node, "y2", 1, grid, scale)?,
            ];
            let tolerance = match node.attribute("tolerance") {
                None => grid.tolerance(),
                Some(t) => {
                    let t = t.trim();
                    let (v, cells) = match t.strip_prefix('*') {
                        Some(k) => (parse_number(k), true),
                        None => (parse_number(t), false),
                    };
                    match v {
                        Some(v) if v >= 0.0 && cells => v * grid.min_cell,
                        Some(v) if v >= 0.0 => v * scale,
                        _ => {
                            return Err(ctx.error(
                                node,
                                Some("tolerance"),
                                format!(
                                    "expected a distance ≥ 0 or '*k' (k smallest cell sides), found '{t}'"
                                ),
                            ))
                        }
                    }
                }
            };
            Geometry::Line { p1, p2, tolerance }
        }
        "LdRect" => {
            ctx.check_attributes(node, &["xmin", "xmax", "ymin", "ymax", "units"])?;
            let (min, max) = read_limits(ctx, node, 2, grid, scale)?;
            Geometry::Rect {
                min: [min[0], min[1]],
                max: [max[0], max[1]],
            }
        }
        _ => {
            ctx.check_attributes(
                node,
                &["xmin", "xmax", "ymin", "ymax", "zmin", "zmax", "units"],
            )?;
            let (min, max) = read_limits(ctx, node, 3, grid, scale)?;
            Geometry::Box { min, max }
        }
    };
    Ok(Region::new(geometry))
}

fn bc_shape_names(dims: usize) -> &'static [&'static str] {
    if dims == 3 {
        &["BCBox"]
    } else {
        &["BCLine", "LdRect"]
    }
}

/// BC shapes NairnMPM has and fmpm does not read yet.
fn unsupported_bc_shape(el: &str) -> bool {
    matches!(el, "BCArc" | "BCPt" | "BCShape" | "BCSphere" | "BCCylinder")
}

/// The BC shapes (`BCLine`, `LdRect`, `BCBox`) inside a `<GridBCs>` or `<ParticleBCs>` block,
/// each with its region; other children are errors (`unsupported` names the block's own
/// unsupported commands).
fn bc_shapes<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    node: Node<'a, 'i>,
    grid: &GridInfo,
    unsupported: fn(&str) -> Option<String>,
) -> Result<Vec<(Node<'a, 'i>, Region)>> {
    ctx.check_attributes(node, &[])?;
    let mut out = Vec::new();
    for shape in ctx.children(node)? {
        let el = name(shape);
        if matches!(el, "BCLine" | "LdRect" | "BCBox") {
            out.push((shape, read_bc_shape(ctx, shape, grid)?));
        } else if unsupported_bc_shape(el) {
            return Err(ctx.unsupported(shape, None, format!("<{el}> BC shapes")));
        } else if let Some(what) = unsupported(el) {
            return Err(ctx.unsupported(shape, None, what));
        } else {
            return Err(ctx.unknown_element(shape, bc_shape_names(grid.dims)));
        }
    }
    Ok(out)
}

/// Reads `<GridBCs>`.
pub(crate) fn read_grid_bcs<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    node: Node<'a, 'i>,
    grid: &GridInfo,
    model: &mut Model,
) -> Result<()> {
    let others =
        |el: &str| (el == "DisplacementBCs").then(|| "BCs on explicit node numbers".to_string());
    for (shape, region) in bc_shapes(ctx, node, grid, others)? {
        for c in ctx.children(shape)? {
            match name(c) {
                "DisBC" => {
                    let (direction, style, id) = read_dis_bc(ctx, c, grid.dims)?;
                    model.velocity_bcs.push(VelocityBc {
                        nodes: NodeSelector::Region(region.clone()),
                        direction,
                        style,
                        id,
                    });
                }
                "TempBC" => {
                    return Err(ctx.unsupported(c, None, "temperature BCs (heat conduction)"))
                }
                "ConcBC" => return Err(ctx.unsupported(c, None, "concentration BCs (diffusion)")),
                _ => return Err(ctx.unknown_element(c, &["DisBC"])),
            }
        }
    }
    Ok(())
}

/// `dir`: 1, 2 (or 3 in 3D); skewed directions are not supported.
fn direction(ctx: &Ctx, c: Node, dims: usize) -> Result<BcDirection> {
    let d = ctx.attr_int(c, "dir")?.ok_or_else(|| {
        ctx.error(
            c,
            Some("dir"),
            "missing required attribute (1 = x, 2 = y, 3 = z)",
        )
    })?;
    match d {
        1 => Ok(BcDirection::X),
        2 => Ok(BcDirection::Y),
        3 if dims == 3 => Ok(BcDirection::Z),
        12 | 13 | 23 | 123 => {
            Err(ctx.unsupported(c, Some("dir"), format!("skewed BC direction {d}")))
        }
        _ => Err(ctx.error(
            c,
            Some("dir"),
            format!(
                "expected {} in a {dims}D analysis, found {d}",
                if dims == 3 { "1, 2 or 3" } else { "1 or 2" }
            ),
        )),
    }
}

/// The time variation of a DisBC or LoadBC (`style`, `time`/`ftime`, `function`). `value` is
/// the value attribute and its name, in input units; `value_scale` converts input values (and
/// a function's result) to model units.
fn bc_style(
    ctx: &mut Ctx,
    c: Node,
    value: Option<(f64, &str)>,
    value_scale: f64,
) -> Result<BcStyle> {
    let units = ctx.units.clone();
    let style = ctx.attr_int(c, "style")?.unwrap_or(1);
    let time_attr = ["time", "ftime"]
        .into_iter()
        .find(|a| c.attribute(*a).is_some());
    let time = match time_attr {
        Some(a) => ctx.req_f64(c, a)?,
        None => 0.0,
    };
    let v = value.map(|(v, _)| v).unwrap_or(0.0);
    let has_function = c.attribute("function").is_some();
    if has_function && style != 6 {
        ctx.warn(
            c,
            Some("function"),
            format!("ignored: only style 6 uses a function (this BC has style {style})"),
        );
    }
    Ok(match style {
        1 => BcStyle::Constant {
            value: v * value_scale,
            start: time * units.bc_time(),
        },
        2 => BcStyle::Linear {
            slope: v * value_scale * units.per_bc_time(),
            start: time * units.bc_time(),
        },
        3 | 4 => {
            let amplitude = v * value_scale;
            let omega = time * units.per_bc_time();
            if style == 3 {
                BcStyle::Sine { amplitude, omega }
            } else {
                BcStyle::Cosine { amplitude, omega }
            }
        }
        6 => {
            let text = ctx.req_attr(c, "function")?;
            let function = UserFunction::parse(text, &["t", "x", "y", "z"])
                .map_err(|e| ctx.error(c, Some("function"), e.to_string()))?;
            if let Some((v, a)) = value {
                if v != 0.0 {
                    ctx.warn(c, Some(a), "ignored: a style 6 BC takes its value from the function");
                }
            }
            BcStyle::Function {
                function,
                start: time * units.bc_time(),
                // Functions see t in ms in Legacy units (spec §1.1).
                time_scale: units.per_bc_time(),
                length_scale: 1.0,
                value_scale,
            }
        }
        5 => return Err(ctx.unsupported(c, Some("style"), "silent BCs (style 5)")),
        _ => {
            return Err(ctx.error(
                c,
                Some("style"),
                format!(
                    "expected 1 (constant), 2 (linear), 3 (sine), 4 (cosine) or 6 (function), found {style}"
                ),
            ))
        }
    })
}

fn read_dis_bc(ctx: &mut Ctx, c: Node, dims: usize) -> Result<(BcDirection, BcStyle, i32)> {
    ctx.check_attributes(
        c,
        &[
            "dir", "style", "vel", "disp", "time", "ftime", "function", "id", "angle",
        ],
    )?;
    ctx.expect_empty_content(c)?;
    if c.attribute("angle").is_some() {
        return Err(ctx.unsupported(c, Some("angle"), "skewed velocity BCs"));
    }
    let direction = direction(ctx, c, dims)?;
    let value_attr = ["vel", "disp"]
        .into_iter()
        .find(|a| c.attribute(*a).is_some());
    let value = match value_attr {
        Some(a) => Some((ctx.req_f64(c, a)?, a)),
        None => None,
    };
    // A DisBC value is a velocity (mm/s in Legacy units): no conversion.
    let style = bc_style(ctx, c, value, 1.0)?;
    let id = match ctx.attr_int(c, "id")? {
        None => 0,
        Some(id) => i32::try_from(id)
            .map_err(|_| ctx.error(c, Some("id"), format!("BC id {id} is out of range")))?,
    };
    Ok((direction, style, id))
}

/// Reads `<ParticleBCs>`.
pub(crate) fn read_particle_bcs<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    node: Node<'a, 'i>,
    grid: &GridInfo,
    model: &mut Model,
) -> Result<()> {
    let others =
        |el: &str| matches!(el, "LoadBCs" | "Damage" | "InitialDamage").then(|| format!("<{el}>"));
    for (shape, region) in bc_shapes(ctx, node, grid, others)? {
        let mut net = false;
        for c in ctx.children(shape)? {
            match name(c) {
                "LoadBC" => {
                    let (direction, style) = read_load_bc(ctx, c, grid.dims)?;
                    model.particle_loads.push(ParticleLoad {
                        particles: region.clone(),
                        direction,
                        style,
                        net,
                    });
                }
                // As in NairnMPM, <net/> and <perParticle/> apply to the loads after them.
                "net" => {
                    ctx.expect_empty(c)?;
                    net = true;
                }
                "perParticle" => {
                    ctx.expect_empty(c)?;
                    net = false;
                }
                "TractionBC" => return Err(ctx.unsupported(c, None, "traction BCs")),
                "HeatFluxBC" => {
                    return Err(ctx.unsupported(c, None, "heat flux BCs (heat conduction)"))
                }
                "ConcFluxBC" => {
                    return Err(ctx.unsupported(c, None, "concentration flux BCs (diffusion)"))
                }
                _ => return Err(ctx.unknown_element(c, &["LoadBC", "net", "perParticle"])),
            }
        }
    }
    Ok(())
}

fn read_load_bc(ctx: &mut Ctx, c: Node, dims: usize) -> Result<(BcDirection, BcStyle)> {
    ctx.check_attributes(
        c,
        &["dir", "style", "load", "value", "time", "ftime", "function"],
    )?;
    ctx.expect_empty_content(c)?;
    let direction = direction(ctx, c, dims)?;
    let style_no = ctx.attr_int(c, "style")?.unwrap_or(1);
    let value_attr = ["load", "value"]
        .into_iter()
        .find(|a| c.attribute(*a).is_some());
    let value = match value_attr {
        Some(a) => Some((ctx.req_f64(c, a)?, a)),
        None if style_no != 6 => {
            return Err(ctx.error(
                c,
                Some("load"),
                format!(
                "missing required attribute (the force, N in Legacy units) for style {style_no}"
            ),
            ))
        }
        None => None,
    };
    let force = ctx.units.force();
    let style = bc_style(ctx, c, value, force)?;
    Ok((direction, style))
}

/// Reads `<Gravity>`.
pub(crate) fn read_gravity(
    ctx: &mut Ctx,
    node: Node,
    dims: usize,
    model: &mut Model,
) -> Result<()> {
    ctx.check_attributes(node, &[])?;
    for c in ctx.children(node)? {
        let el = name(c);
        let k = match el {
            "BodyXForce" => 0,
            "BodyYForce" => 1,
            "BodyZForce" => 2,
            "GridBodyXForce" | "GridBodyYForce" | "GridBodyZForce" => {
                return Err(ctx.unsupported(c, None, "grid body forces as functions"))
            }
            _ => {
                return Err(
                    ctx.unknown_element(c, &["BodyXForce", "BodyYForce", "BodyZForce"][..dims])
                )
            }
        };
        // Accelerations (mm/s² in Legacy units): no conversion.
        let g = ctx.text_f64(c, &[])?;
        if k >= dims && g != 0.0 {
            return Err(ctx.error(c, None, "a z acceleration in a 2D analysis"));
        }
        model.gravity[k] = g;
    }
    Ok(())
}
