//! `<Mesh><Grid>`: the regular or tartan background grid (spec `nairnmpm-behaviour.md` §2,
//! `nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.1, `mpm-grid-generation.md`).
//!
//! A `<Grid>` with at least one `<AreaOfInterest>` child is tartan: its limits are the object
//! limits, `nx`/`cellsize` on the axes are ignored (a warning when given), `rx`/`ry`/`rz` and
//! `style` (0 geometric, 1 linear) set each axis's growth, and `<Border>` the extra cells.

use crate::coords::AxisLimits;
use crate::xml::{name, Ctx, Result};
use fmpm::grid::RegularGrid;
use fmpm::model::{AoiRange, AreaOfInterest, AxisCells, AxisSpec, Border, CellGrowth, GridSpec};
use fmpm::{D2, D3};
use roxmltree::Node;

/// What later elements need from the grid: the limits keywords refer to and the smallest cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GridInfo {
    /// 2 or 3.
    pub dims: usize,
    /// Per-axis user limits after cell-size rounding, and the smallest cell side.
    pub axes: [AxisLimits; 3],
    /// Smallest cell side (mm).
    pub min_cell: f64,
}

impl GridInfo {
    /// The default BC tolerance: 0.1 × smallest cell side (spec §2.2, §8.2).
    pub fn tolerance(&self) -> f64 {
        0.1 * self.min_cell
    }
}

const AXIS_ELEMENTS: [&str; 3] = ["Horiz", "Vert", "Depth"];
const COUNT_ATTRS: [&str; 3] = ["nx", "ny", "nz"];
const RATIO_ATTRS: [&str; 3] = ["rx", "ry", "rz"];
const MIN_ATTRS: [&str; 3] = ["xmin", "ymin", "zmin"];
const MAX_ATTRS: [&str; 3] = ["xmax", "ymax", "zmax"];
const AOI_START: [&str; 3] = ["x1", "y1", "z1"];
const AOI_END: [&str; 3] = ["x2", "y2", "z2"];

/// Reads `<Mesh>`.
pub(crate) fn read_mesh(ctx: &mut Ctx, mesh: Node, dims: usize) -> Result<(GridSpec, GridInfo)> {
    ctx.check_attributes(mesh, &["output"])?;
    let mut grid = None;
    for c in ctx.children(mesh)? {
        match name(c) {
            "Grid" => {
                if grid.is_some() {
                    return Err(ctx.error(c, None, "a second <Grid>; expected exactly one"));
                }
                grid = Some(read_grid(ctx, c, dims)?);
            }
            "NodeList" | "ElementList" | "Nodes" | "Elements" => {
                return Err(ctx.unsupported(
                    c,
                    None,
                    format!("explicit mesh <{}>; use a generated <Grid>", name(c)),
                ))
            }
            "AreaOfInterest" | "Border" => {
                return Err(ctx.error(c, None, format!("<{}> belongs inside <Grid>", name(c))))
            }
            _ => return Err(ctx.unknown_element(c, &["Grid"])),
        }
    }
    grid.ok_or_else(|| ctx.error(mesh, None, "no <Grid> inside <Mesh>; expected one"))
}

fn read_grid(ctx: &mut Ctx, g: Node, dims: usize) -> Result<(GridSpec, GridInfo)> {
    let mut allowed = vec!["xmin", "xmax", "ymin", "ymax", "thickness", "units", "type"];
    if dims == 3 {
        allowed.extend(["zmin", "zmax"]);
    } else {
        for a in ["zmin", "zmax"] {
            if g.attribute(a).is_some() {
                return Err(ctx.error(
                    g,
                    Some(a),
                    "z limits are only allowed in 3D analyses (Analysis 12)",
                ));
            }
        }
    }
    ctx.check_attributes(g, &allowed)?;
    if g.attribute("type").is_some() {
        return Err(ctx.unsupported(
            g,
            Some("type"),
            "grid element types (the grid always uses linear elements)",
        ));
    }
    let scale = ctx.length_scale(g)?;
    let mut limits = [(0.0, 0.0); 3];
    for a in 0..dims {
        let lo = ctx.req_f64(g, MIN_ATTRS[a])? * scale;
        let hi = ctx.req_f64(g, MAX_ATTRS[a])? * scale;
        if lo == hi {
            return Err(ctx.error(
                g,
                Some(MAX_ATTRS[a]),
                format!(
                    "{} equals {} ({lo}); expected a grid of positive size",
                    MAX_ATTRS[a], MIN_ATTRS[a]
                ),
            ));
        }
        // NairnMPM swaps reversed limits.
        limits[a] = (lo.min(hi), lo.max(hi));
    }
    let thickness = match ctx.attr_f64(g, "thickness")? {
        Some(_) if dims == 3 => {
            ctx.warn(g, Some("thickness"), "ignored in 3D analyses");
            1.0
        }
        Some(t) if t > 0.0 => t * scale,
        Some(t) => {
            return Err(ctx.error(
                g,
                Some("thickness"),
                format!("expected a positive thickness, found {t}"),
            ))
        }
        None => 1.0,
    };

    let children = ctx.children(g)?;
    let tartan = children.iter().any(|c| name(*c) == "AreaOfInterest");
    let mut axes: [Option<AxisSpec>; 3] = [None; 3];
    let mut areas = Vec::new();
    let mut border: Option<Border> = None;
    for c in children {
        let Some(a) = AXIS_ELEMENTS.iter().position(|n| *n == name(c)) else {
            match name(c) {
                "AreaOfInterest" => areas.push(read_area(ctx, c, dims, &limits, scale)?),
                "Border" => {
                    if border.is_some() {
                        return Err(ctx.error(c, None, "a second <Border>; expected one"));
                    }
                    border = Some(read_border(ctx, c, dims)?);
                }
                _ => {
                    let mut expected = AXIS_ELEMENTS[..dims].to_vec();
                    expected.extend(["AreaOfInterest", "Border"]);
                    return Err(ctx.unknown_element(c, &expected));
                }
            }
            continue;
        };
        if a >= dims {
            return Err(ctx.error(
                c,
                None,
                "<Depth> is only allowed in 3D analyses (Analysis 12)",
            ));
        }
        if axes[a].is_some() {
            return Err(ctx.error(c, None, format!("a second <{}>; expected one", name(c))));
        }
        axes[a] = Some(read_axis(ctx, c, a, limits[a], scale, tartan)?);
    }
    let mut specs = Vec::with_capacity(dims);
    for (a, axis) in axes.iter().take(dims).enumerate() {
        specs.push(axis.ok_or_else(|| {
            ctx.error(
                g,
                None,
                format!(
                    "missing <{}> child; expected one per axis",
                    AXIS_ELEMENTS[a]
                ),
            )
        })?);
    }
    if let (Some(_), false) = (border, tartan) {
        let b = g
            .children()
            .find(|c| c.is_element() && name(*c) == "Border")
            .unwrap_or(g);
        ctx.warn(
            b,
            None,
            "ignored: a <Border> only applies to a tartan grid (with <AreaOfInterest>)",
        );
    }
    let spec = GridSpec {
        axes: specs,
        thickness,
        areas,
        border: border.unwrap_or_default(),
    };
    let info = grid_info(ctx, g, &spec)?;
    Ok((spec, info))
}

/// `<AreaOfInterest x1 x2 nx y1 y2 ny [z1 z2 nz]>`: lengths in the grid's units; the range must
/// lie inside the object limits (spec §2.1).
fn read_area(
    ctx: &mut Ctx,
    node: Node,
    dims: usize,
    limits: &[(f64, f64); 3],
    scale: f64,
) -> Result<AreaOfInterest> {
    let mut allowed = Vec::new();
    for a in 0..dims {
        allowed.extend([AOI_START[a], AOI_END[a], COUNT_ATTRS[a]]);
    }
    ctx.check_attributes(node, &allowed)?;
    ctx.expect_empty_content(node)?;
    let mut axes = Vec::with_capacity(dims);
    for a in 0..dims {
        let start = ctx.req_f64(node, AOI_START[a])? * scale;
        let end = ctx.req_f64(node, AOI_END[a])? * scale;
        let n = ctx.attr_int(node, COUNT_ATTRS[a])?.ok_or_else(|| {
            ctx.error(
                node,
                Some(COUNT_ATTRS[a]),
                "missing required attribute (a number of cells)",
            )
        })?;
        let (lo, hi) = limits[a];
        if n < 1 {
            return Err(ctx.error(
                node,
                Some(COUNT_ATTRS[a]),
                format!("expected at least one cell, found {n}"),
            ));
        }
        if end <= start {
            return Err(ctx.error(
                node,
                Some(AOI_END[a]),
                format!(
                    "{} = {end} is not above {} = {start}; expected {} > {}",
                    AOI_END[a], AOI_START[a], AOI_END[a], AOI_START[a]
                ),
            ));
        }
        if start < lo {
            return Err(ctx.error(
                node,
                Some(AOI_START[a]),
                format!(
                    "{} = {start} is below the grid's {} ({lo}); expected the area inside the grid limits",
                    AOI_START[a], MIN_ATTRS[a]
                ),
            ));
        }
        if end > hi {
            return Err(ctx.error(
                node,
                Some(AOI_END[a]),
                format!(
                    "{} = {end} is above the grid's {} ({hi}); expected the area inside the grid limits",
                    AOI_END[a], MAX_ATTRS[a]
                ),
            ));
        }
        axes.push(AoiRange {
            start,
            end,
            cells: n as usize,
        });
    }
    Ok(AreaOfInterest { axes })
}

/// `<Border xmin xmax ymin ymax [zmin zmax]>`: extra cells per side (integers ≥ 0, default 1).
fn read_border(ctx: &mut Ctx, node: Node, dims: usize) -> Result<Border> {
    let mut allowed = Vec::new();
    for a in 0..dims {
        allowed.extend([MIN_ATTRS[a], MAX_ATTRS[a]]);
    }
    ctx.check_attributes(node, &allowed)?;
    ctx.expect_empty_content(node)?;
    let mut b = Border::default();
    for a in 0..dims {
        for (attr, slot) in [(MIN_ATTRS[a], &mut b.min[a]), (MAX_ATTRS[a], &mut b.max[a])] {
            match ctx.attr_int(node, attr)? {
                None => {}
                Some(k) if k >= 0 => *slot = k as usize,
                Some(k) => {
                    return Err(ctx.error(
                        node,
                        Some(attr),
                        format!("expected a number of cells ≥ 0, found {k}"),
                    ))
                }
            }
        }
    }
    Ok(b)
}

fn read_axis(
    ctx: &mut Ctx,
    node: Node,
    a: usize,
    (min, max): (f64, f64),
    scale: f64,
    tartan: bool,
) -> Result<AxisSpec> {
    ctx.check_attributes(
        node,
        &[
            COUNT_ATTRS[a],
            "cellsize",
            "symmin",
            "symmax",
            RATIO_ATTRS[a],
            "style",
        ],
    )?;
    // Ratio and style only matter on a tartan grid; a grid without <AreaOfInterest> is regular
    // whatever they say (mpm-grid-generation.md, Tartan Grid), but they are still checked.
    let ratio = ctx.attr_f64(node, RATIO_ATTRS[a])?;
    let style = match ctx.attr_int(node, "style")? {
        None => None,
        Some(0) => Some(CellGrowth::Geometric),
        Some(1) => Some(CellGrowth::Linear),
        Some(k) => {
            return Err(ctx.error(
                node,
                Some("style"),
                format!("expected 0 (geometric) or 1 (linear), found {k}"),
            ))
        }
    };
    let count = ctx.attr_int(node, COUNT_ATTRS[a])?;
    let size = ctx.attr_f64(node, "cellsize")?;
    let cells = match (count, size) {
        _ if tartan => {
            if count.is_some() || size.is_some() {
                let attr = if count.is_some() {
                    COUNT_ATTRS[a]
                } else {
                    "cellsize"
                };
                ctx.warn(
                    node,
                    Some(attr),
                    "ignored on a tartan grid: the areas of interest set the cells",
                );
            }
            AxisCells::Count(1)
        }
        (Some(_), Some(_)) => {
            return Err(ctx.error(
                node,
                Some("cellsize"),
                format!(
                    "both {} and cellsize given; expected one of them",
                    COUNT_ATTRS[a]
                ),
            ))
        }
        (Some(n), None) if n > 0 => AxisCells::Count(n as usize),
        (Some(n), None) => {
            return Err(ctx.error(
                node,
                Some(COUNT_ATTRS[a]),
                format!("expected a positive number of cells, found {n}"),
            ))
        }
        (None, Some(c)) if c > 0.0 => AxisCells::Size(c * scale),
        (None, Some(c)) => {
            return Err(ctx.error(
                node,
                Some("cellsize"),
                format!("expected a positive cell size, found {c}"),
            ))
        }
        (None, None) => {
            return Err(ctx.error(
                node,
                None,
                format!(
                    "missing {} or cellsize; expected one of them",
                    COUNT_ATTRS[a]
                ),
            ))
        }
    };
    Ok(AxisSpec {
        min,
        max,
        cells,
        symmetry_min: ctx.attr_f64(node, "symmin")?.map(|v| v * scale),
        symmetry_max: ctx.attr_f64(node, "symmax")?.map(|v| v * scale),
        ratio,
        style,
    })
}

/// Uses the engine's own grid construction so that keyword limits and tolerances match the
/// grid the engine builds, to the last bit.
fn grid_info(ctx: &Ctx, g: Node, spec: &GridSpec) -> Result<GridInfo> {
    let dims = spec.axes.len();
    let err = |e: fmpm::ModelError| ctx.error(engine_error_node(g, &e), None, e.to_string());
    let (user_min, user_max, min_cell): (Vec<f64>, Vec<f64>, f64) = if dims == 3 {
        let r = RegularGrid::<D3>::new(spec).map_err(err)?;
        (
            r.user_min.as_ref().to_vec(),
            r.user_max.as_ref().to_vec(),
            r.min_cell_size(),
        )
    } else {
        let r = RegularGrid::<D2>::new(spec).map_err(err)?;
        (
            r.user_min.as_ref().to_vec(),
            r.user_max.as_ref().to_vec(),
            r.min_cell_size(),
        )
    };
    let mut axes = [AxisLimits {
        min: 0.0,
        max: 0.0,
        cell: min_cell,
    }; 3];
    for a in 0..dims {
        axes[a].min = user_min[a];
        axes[a].max = user_max[a];
    }
    Ok(GridInfo {
        dims,
        axes,
        min_cell,
    })
}

/// The element an engine grid error is about: the k-th `<AreaOfInterest>` when the message
/// starts with "AreaOfInterest k", else the `<Grid>`.
fn engine_error_node<'a, 'i>(g: Node<'a, 'i>, e: &fmpm::ModelError) -> Node<'a, 'i> {
    let text = e.to_string();
    let k = text
        .strip_prefix("AreaOfInterest ")
        .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|d| d.parse::<usize>().ok());
    k.and_then(|k| {
        g.children()
            .filter(|c| c.is_element() && name(*c) == "AreaOfInterest")
            .nth(k.checked_sub(1)?)
    })
    .unwrap_or(g)
}
