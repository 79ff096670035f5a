//! The reader: parses the document, reads `<Header>` and `<Mesh>` first (everything else needs
//! the units and the grid), then the other sections in file order, and finally resolves the
//! references that may point forward (material names: `<Material>`s follow `<MaterialPoints>`).

use crate::bcs::{read_gravity, read_grid_bcs, read_particle_bcs};
use crate::bodies::read_material_points;
use crate::error::ReadError;
use crate::header::{read_header, read_mpm_header};
use crate::materials::read_material;
use crate::mesh::read_mesh;
use crate::tasks::read_custom_tasks;
use crate::units::Units;
use crate::xml::{name, Ctx, Result};
use crate::NairnInput;
use fmpm::model::{MaterialRegion, MaterialSpec, Model, QuantityFilter};
use roxmltree::{Document, Node, ParsingOptions};

/// A body's material as written.
pub(crate) enum MatRef {
    /// `mat="N"`, 1-based.
    Number(i64),
    /// `matname="..."`.
    Name(String),
}

/// References resolved after the whole file is read.
#[derive(Default)]
pub(crate) struct Pending<'a, 'i> {
    /// (region index, material, `<Body>`).
    pub body_materials: Vec<(usize, MatRef, Node<'a, 'i>)>,
    /// (region index, the body's own points per cell).
    pub body_ppc: Vec<(usize, usize)>,
    /// (quantity index, material name, `<GlobalArchive>`).
    pub global_names: Vec<(usize, String, Node<'a, 'i>)>,
    /// (quantity index, 1-based material number, attribute, `<GlobalArchive>`).
    pub global_numbers: Vec<(usize, i64, &'static str, Node<'a, 'i>)>,
}

const TOP_LEVEL: [&str; 9] = [
    "Header",
    "MPMHeader",
    "Mesh",
    "MaterialPoints",
    "Material",
    "GridBCs",
    "ParticleBCs",
    "Gravity",
    "CustomTasks",
];

/// Parses `xml` and reads it into a model.
pub(crate) fn read(xml: &str, file: &str) -> std::result::Result<NairnInput, ReadError> {
    let options = ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = Document::parse_with_options(xml, options).map_err(|e| {
        let pos = e.pos();
        ReadError {
            file: file.to_string(),
            line: pos.row,
            column: pos.col,
            element: None,
            attribute: None,
            message: format!("invalid XML: {e}"),
        }
    })?;
    let mut ctx = Ctx {
        file,
        doc: &doc,
        warnings: Vec::new(),
        units: Units::default(),
    };
    let model = read_document(&mut ctx)?;
    Ok(NairnInput {
        model,
        warnings: ctx.warnings,
    })
}

fn read_document<'a, 'i>(ctx: &mut Ctx<'a, 'i>) -> Result<Model> {
    let root = ctx.doc.root_element();
    if name(root) != "JANFEAInput" {
        return Err(ctx.error(
            root,
            None,
            format!(
                "the root element is <{}>; expected <JANFEAInput>",
                name(root)
            ),
        ));
    }
    ctx.check_attributes(root, &["version"])?;
    let top = ctx.children(root)?;
    let single = |el: &str| -> Result<Option<Node<'a, 'i>>> {
        let mut found = top.iter().filter(|c| name(**c) == el);
        let first = found.next().copied();
        if let Some(second) = found.next() {
            return Err(ctx.error(*second, None, format!("a second <{el}>; expected one")));
        }
        Ok(first)
    };
    let header = single("Header")?
        .ok_or_else(|| ctx.error(root, None, "missing <Header> (with the <Analysis> type)"))?;
    let mpm_header = single("MPMHeader")?;
    let mesh = single("Mesh")?;

    let info = read_header(ctx, header)?;
    ctx.units = info.units.clone();
    let dims = if info.analysis.is_3d() { 3 } else { 2 };
    reject_transport(ctx, &top, mpm_header)?;
    let mesh = mesh.ok_or_else(|| {
        ctx.error(
            root,
            None,
            "missing <Mesh> with a <Grid>; expected the background grid",
        )
    })?;
    let (spec, grid) = read_mesh(ctx, mesh, dims)?;

    let mut model = Model::new(info.analysis, spec);
    model.description = info.description.clone();
    model.output_units = info.output_units();
    let mut pending = Pending::default();
    // MatlPtsPerElement in MPMHeader decides the default for bodies, so read it first.
    if let Some(h) = mpm_header {
        read_mpm_header(ctx, h, &mut model, &mut pending)?;
    }
    let mut materials: Vec<(MaterialSpec, Node)> = Vec::new();
    for c in top {
        match name(c) {
            "Header" | "Mesh" | "MPMHeader" => {}
            "MaterialPoints" => read_material_points(ctx, c, &grid, &mut model, &mut pending)?,
            "Material" => {
                let (m, damping) = read_material(ctx, c)?;
                if let Some((_, first)) = materials.iter().find(|(o, _)| o.name() == m.name()) {
                    let line = ctx.doc.text_pos_at(first.range().start).row;
                    return Err(ctx.error(
                        c,
                        Some("Name"),
                        format!(
                            "a second material named '{}' (the first is on line {line}); expected unique names",
                            m.name()
                        ),
                    ));
                }
                if let Some(alpha) = damping {
                    // The material's 0-based index: its place among the <Material>s.
                    model
                        .method
                        .damping
                        .material_particle
                        .push((materials.len(), alpha));
                }
                materials.push((m, c));
            }
            "GridBCs" => read_grid_bcs(ctx, c, &grid, &mut model)?,
            "ParticleBCs" => read_particle_bcs(ctx, c, &grid, &mut model)?,
            "Gravity" => read_gravity(ctx, c, dims, &mut model)?,
            "CustomTasks" => read_custom_tasks(ctx, c, &mut model)?,
            "CrackList" | "Cracks" => return Err(ctx.unsupported(c, None, "cracks")),
            "Thermal" => return Err(ctx.unsupported(c, None, "heat conduction (<Thermal>)")),
            _ => return Err(ctx.unknown_element(c, &TOP_LEVEL)),
        }
    }
    model.materials = materials.into_iter().map(|(m, _)| m).collect();
    resolve(ctx, &mut model, pending)?;
    Ok(model)
}

/// Heat conduction and diffusion change the whole analysis; say so before anything else in
/// the file can fail on one of their commands.
fn reject_transport(ctx: &Ctx, top: &[Node], mpm_header: Option<Node>) -> Result<()> {
    if let Some(t) = top.iter().find(|c| name(**c) == "Thermal") {
        return Err(ctx.unsupported(*t, None, "heat conduction (<Thermal>)"));
    }
    if let Some(h) = mpm_header {
        for c in h.children().filter(|c| c.is_element()) {
            match name(c) {
                "Diffusion" => return Err(ctx.unsupported(c, None, "diffusion (<Diffusion>)")),
                "Poroelasticity" => {
                    return Err(ctx.unsupported(c, None, "poroelasticity (<Poroelasticity>)"))
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// Resolves material references now that every `<Material>` is known.
fn resolve(ctx: &Ctx, model: &mut Model, pending: Pending) -> Result<()> {
    let names: Vec<String> = model
        .materials
        .iter()
        .map(|m| m.name().to_string())
        .collect();
    let list = || {
        if names.is_empty() {
            "no <Material> is defined".to_string()
        } else {
            let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
            format!("defined materials: {}", quoted.join(", "))
        }
    };
    let by_name = |n: &str| names.iter().position(|m| m == n);
    for (index, mat, node) in pending.body_materials {
        let material = match mat {
            MatRef::Name(n) => by_name(&n).ok_or_else(|| {
                ctx.error(
                    node,
                    Some("matname"),
                    format!("no material named '{n}'; {}", list()),
                )
            })?,
            MatRef::Number(m) if m >= 1 && (m as usize) <= names.len() => m as usize - 1,
            MatRef::Number(m) => {
                return Err(ctx.error(
                    node,
                    Some("mat"),
                    format!(
                        "material {m} does not exist; expected 1 to {} ({})",
                        names.len(),
                        list()
                    ),
                ))
            }
        };
        if let MaterialRegion::Body(b) = &mut model.regions[index] {
            b.material = material;
        }
    }
    for (index, n) in pending.body_ppc {
        if let MaterialRegion::Body(b) = &mut model.regions[index] {
            b.points_per_cell = (n != model.points_per_cell).then_some(n);
        }
    }
    for (index, n, node) in pending.global_names {
        let m = by_name(&n).ok_or_else(|| {
            ctx.error(
                node,
                Some("matname"),
                format!("no material named '{n}'; {}", list()),
            )
        })?;
        model.global_archive.quantities[index].filter = QuantityFilter::Material(m);
    }
    for (_, m, attr, node) in pending.global_numbers {
        if m as usize > names.len() {
            return Err(ctx.error(
                node,
                Some(attr),
                format!(
                    "material {m} does not exist; expected 0 (all) to {} ({})",
                    names.len(),
                    list()
                ),
            ));
        }
    }
    Ok(())
}
