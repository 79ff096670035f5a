//! `<Mesh><Grid>`: the regular background grid (spec `nairnmpm-behaviour.md` §2,
//! `mpm-grid-generation.md`).

use crate::coords::AxisLimits;
use crate::xml::{name, Ctx, Result};
use fmpm::grid::RegularGrid;
use fmpm::model::{AxisCells, AxisSpec, GridSpec};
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
                return Err(ctx.unsupported(c, None, format!("tartan grid (<{}>)", name(c))))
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

    let mut axes: [Option<AxisSpec>; 3] = [None; 3];
    for c in ctx.children(g)? {
        let Some(a) = AXIS_ELEMENTS.iter().position(|n| *n == name(c)) else {
            return match name(c) {
                "AreaOfInterest" | "Border" => {
                    Err(ctx.unsupported(c, None, format!("tartan grid (<{}>)", name(c))))
                }
                _ => Err(ctx.unknown_element(c, &AXIS_ELEMENTS[..dims])),
            };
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
        axes[a] = Some(read_axis(ctx, c, a, limits[a], scale)?);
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
    let spec = GridSpec {
        axes: specs,
        thickness,
    };
    let info = grid_info(ctx, g, &spec)?;
    Ok((spec, info))
}

fn read_axis(
    ctx: &mut Ctx,
    node: Node,
    a: usize,
    (min, max): (f64, f64),
    scale: f64,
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
    // Tartan ratios only matter with <AreaOfInterest>, which is rejected; a grid without one
    // is regular whatever the ratio (mpm-grid-generation.md, Tartan Grid).
    let count = ctx.attr_int(node, COUNT_ATTRS[a])?;
    let size = ctx.attr_f64(node, "cellsize")?;
    let cells = match (count, size) {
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
    })
}

/// Uses the engine's own grid construction so that keyword limits and tolerances match the
/// grid the engine builds, to the last bit.
fn grid_info(ctx: &Ctx, g: Node, spec: &GridSpec) -> Result<GridInfo> {
    let dims = spec.axes.len();
    let (user_min, user_max, min_cell): (Vec<f64>, Vec<f64>, f64) = if dims == 3 {
        let r = RegularGrid::<D3>::new(spec).map_err(|e| ctx.error(g, None, e.to_string()))?;
        (
            r.user_min.as_ref().to_vec(),
            r.user_max.as_ref().to_vec(),
            r.min_cell_size(),
        )
    } else {
        let r = RegularGrid::<D2>::new(spec).map_err(|e| ctx.error(g, None, e.to_string()))?;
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
