//! `<Header>` and `<MPMHeader>`: analysis type, units, method options, timing and the global
//! archive (spec `nairnmpm-behaviour.md` §1, §4, §5.1, §7; `mpm-methods-and-simulation-timing.md`).

use crate::damping::{read_damping, read_feedback};
use crate::reader::Pending;
use crate::units::{consistent_system, Units};
use crate::xml::{name, Ctx, Result};
use fmpm::model::{
    Analysis, GlobalQuantity, GlobalQuantitySpec, LeaveLimit, Model, OutputUnits, QuantityFilter,
    RestartScaling, ShapeFunction, StrainUpdate,
};
use roxmltree::Node;

/// What `<Header>` sets.
pub(crate) struct HeaderInfo {
    pub analysis: Analysis,
    pub description: String,
    pub units: Units,
}

impl HeaderInfo {
    /// How the archives scale outputs.
    pub fn output_units(&self) -> OutputUnits {
        match &self.units.consistent {
            None => OutputUnits::Legacy,
            Some(cs) => OutputUnits::Consistent(cs.name.clone()),
        }
    }
}

const HEADER_CHILDREN: [&str; 3] = ["Description", "Analysis", "ConsistentUnits"];

/// Reads `<Header>`.
pub(crate) fn read_header(ctx: &mut Ctx, header: Node) -> Result<HeaderInfo> {
    ctx.check_attributes(header, &[])?;
    let mut analysis = None;
    let mut description = String::new();
    let mut units: Option<Units> = None;
    for c in ctx.children(header)? {
        match name(c) {
            "Description" => {
                ctx.check_attributes(c, &[])?;
                if !description.is_empty() {
                    description.push('\n');
                }
                description.push_str(ctx.text(c)?.trim());
            }
            "Analysis" => {
                if analysis.is_some() {
                    return Err(ctx.error(c, None, "a second <Analysis>; expected exactly one"));
                }
                analysis = Some(read_analysis(ctx, c)?);
            }
            "ConsistentUnits" => {
                if units.is_some() {
                    return Err(ctx.error(
                        c,
                        None,
                        "a second <ConsistentUnits>; expected at most one",
                    ));
                }
                ctx.check_attributes(c, &["length", "mass", "time"])?;
                ctx.expect_empty_content(c)?;
                let system = consistent_system(
                    c.attribute("length"),
                    c.attribute("mass"),
                    c.attribute("time"),
                )
                .map_err(|(attr, msg)| ctx.error(c, Some(attr), msg))?;
                units = Some(Units {
                    consistent: Some(system),
                });
            }
            "Processors" => {
                ctx.warn(c, None, "ignored; fmpm chooses its thread count itself");
            }
            "DevelFlag" | "RandSeed" => {
                return Err(ctx.unsupported(c, None, format!("<{}>", name(c))));
            }
            _ => return Err(ctx.unknown_element(c, &HEADER_CHILDREN)),
        }
    }
    let analysis = analysis.ok_or_else(|| {
        ctx.error(
            header,
            None,
            "missing <Analysis>; expected 10 (plane strain), 11 (plane stress) or 12 (3D)",
        )
    })?;
    Ok(HeaderInfo {
        analysis,
        description,
        units: units.unwrap_or_default(),
    })
}

fn read_analysis(ctx: &Ctx, c: Node) -> Result<Analysis> {
    Ok(match ctx.text_int(c)? {
        10 => Analysis::PlaneStrain,
        11 => Analysis::PlaneStress,
        12 => Analysis::ThreeD,
        13 => Analysis::Axisymmetric,
        n @ 0..=2 => {
            return Err(ctx.error(
                c,
                None,
                format!(
                "Analysis {n} is a NairnFEA (finite element) analysis; expected an MPM analysis: \
                     10 (plane strain), 11 (plane stress) or 12 (3D)"
            ),
            ))
        }
        n => {
            return Err(ctx.error(
                c,
                None,
                format!(
                "unknown Analysis {n}; expected 10 (plane strain), 11 (plane stress) or 12 (3D)"
            ),
            ))
        }
    })
}

/// MPMHeader elements that are read into the model.
const MPM_HEADER_CHILDREN: [&str; 25] = [
    "MaxTime",
    "TimeStep",
    "TimeFactor",
    "TransTimeFactor",
    "RestartScaling",
    "Timing",
    "ArchiveTime",
    "ArchiveRoot",
    "MPMArchiveOrder",
    "CrackArchiveOrder",
    "MPMArchive",
    "GlobalArchiveTime",
    "GlobalArchive",
    "MatlPtsPerElement",
    "GIMP",
    "CPDIrcrit",
    "MPMMethod",
    "SkipPostExtrapolation",
    "TrackParticleSpin",
    "DefGradTerms",
    "Damping",
    "PDamping",
    "FeedbackDamping",
    "PFeedbackDamping",
    "LeaveLimit",
];

/// What to say about MPMHeader commands that NairnMPM has but fmpm does not (yet).
fn mpm_header_unsupported(element: &str) -> Option<&'static str> {
    Some(match element {
        "DeleteLimit" => "<DeleteLimit> (deleting particles with non-finite values)",
        "TrackGradV" => "<TrackGradV> (use <TrackParticleSpin/> for velocity-gradient tracking)",
        "ExtrapolateRigid" => "<ExtrapolateRigid> (rigid materials)",
        "FirstArchiveTime" | "ArchiveGroup" => "archive groups and a first archive time",
        "ExactTractions" => "<ExactTractions> (traction BCs)",
        "MultiMaterialMode" => "multimaterial mode (contact)",
        "Cracks" => "cracks",
        "Diffusion" | "Poroelasticity" => "diffusion and poroelasticity",
        "StressFreeTemp" => "<StressFreeTemp> (thermal strains)",
        "TransportOnly" => "<TransportOnly>",
        _ => return None,
    })
}

/// Reads `<MPMHeader>` into the model.
pub(crate) fn read_mpm_header<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    node: Node<'a, 'i>,
    model: &mut Model,
    pending: &mut Pending<'a, 'i>,
) -> Result<()> {
    ctx.check_attributes(node, &[])?;
    let dims = if model.analysis.is_3d() { 3 } else { 2 };
    let mut method: Option<(i64, Node)> = None;
    let mut skip_post: Option<Node> = None;
    let mut seen: Vec<&str> = Vec::new();
    for c in ctx.children(node)? {
        let el = name(c);
        if matches!(
            el,
            "MaxTime"
                | "TimeStep"
                | "TimeFactor"
                | "TransTimeFactor"
                | "RestartScaling"
                | "ArchiveTime"
                | "ArchiveRoot"
                | "GlobalArchiveTime"
                | "MatlPtsPerElement"
                | "GIMP"
                | "CPDIrcrit"
                | "MPMMethod"
                | "DefGradTerms"
                | "Damping"
                | "PDamping"
                | "FeedbackDamping"
                | "PFeedbackDamping"
                | "LeaveLimit"
        ) {
            if seen.contains(&el) {
                ctx.warn(c, None, "given more than once; the last one is used");
            }
            seen.push(el);
        }
        match el {
            "MaxTime" => model.timing.max_time = time_value(ctx, c, false)?,
            "TimeStep" => model.timing.time_step = Some(time_value(ctx, c, true)?),
            "TimeFactor" => model.timing.cfl_factor = cfl(ctx, c, None)?,
            "TransTimeFactor" => model.timing.transport_factor = trans_cfl(ctx, c, None)?,
            "RestartScaling" => model.timing.restart = Some(read_restart_scaling(ctx, c)?),
            "Timing" => {
                ctx.check_attributes(c, &["CFL", "TransCFL", "step", "max", "units"])?;
                ctx.expect_empty_content(c)?;
                let scale = ctx.time_scale(c)?;
                if c.attribute("CFL").is_some() {
                    model.timing.cfl_factor = cfl(ctx, c, Some("CFL"))?;
                }
                if c.attribute("TransCFL").is_some() {
                    model.timing.transport_factor = trans_cfl(ctx, c, Some("TransCFL"))?;
                }
                if let Some(step) = ctx.attr_f64(c, "step")? {
                    if step <= 0.0 {
                        return Err(ctx.error(
                            c,
                            Some("step"),
                            format!("expected a positive time step, found {step}"),
                        ));
                    }
                    model.timing.time_step = Some(step * scale);
                }
                if let Some(max) = ctx.attr_f64(c, "max")? {
                    if max < 0.0 {
                        return Err(ctx.error(
                            c,
                            Some("max"),
                            format!("expected a non-negative time, found {max}"),
                        ));
                    }
                    model.timing.max_time = max * scale;
                }
            }
            "ArchiveTime" => model.archive_time = Some(time_value(ctx, c, false)?),
            "GlobalArchiveTime" => model.global_archive.interval = Some(time_value(ctx, c, false)?),
            "ArchiveRoot" => {
                ctx.check_attributes(c, &["unique"])?;
                if let Some(u) = c.attribute("unique") {
                    if u.trim() != "0" {
                        return Err(ctx.unsupported(
                            c,
                            Some("unique"),
                            "unique archive folders (unique=\"1\")",
                        ));
                    }
                }
                let root = ctx.text(c)?.trim().to_string();
                if root.is_empty() {
                    return Err(ctx.error(c, None, "expected an archive path such as out/run."));
                }
                model.archive_root = root;
            }
            // Output selection only: which particle quantities the archives hold.
            "MPMArchiveOrder" | "CrackArchiveOrder" | "MPMArchive" => {}
            "GlobalArchive" => read_global_archive(ctx, c, dims, model, pending)?,
            "MatlPtsPerElement" => model.points_per_cell = points_per_cell(ctx, c, dims)?,
            "GIMP" => model.method.shape = read_gimp(ctx, c)?,
            // In cell units; a negative value is NairnMPM's "off" (its default is -1).
            "CPDIrcrit" => {
                let rho = ctx.text_f64(c, &[])?;
                model.method.cpdi_rcrit = (rho >= 0.0).then_some(rho);
            }
            "MPMMethod" => {
                let m = ctx.text_int(c)?;
                if !matches!(m, 0 | 2 | 3) {
                    return Err(ctx.error(
                        c,
                        None,
                        format!(
                            "MPMMethod {m} is not a NairnMPM strain-update method; expected 0 (USF), \
                             2 (USAVG) or 3 (USL)"
                        ),
                    ));
                }
                method = Some((m, c));
            }
            "SkipPostExtrapolation" => {
                ctx.expect_empty(c)?;
                skip_post = Some(c);
            }
            // The "+PS" analyses: particles carry their velocity gradient.
            "TrackParticleSpin" => {
                ctx.expect_empty(c)?;
                model.method.track_velocity_gradient = true;
            }
            "DefGradTerms" => {
                let k = ctx.text_int(c)?;
                if k < 1 {
                    return Err(ctx.error(c, None, format!("expected at least 1 term, found {k}")));
                }
                model.method.def_grad_terms = Some(k as usize);
            }
            // A later element replaces an earlier one, constant and function together.
            "Damping" => {
                let d = &mut model.method.damping;
                (d.grid, d.grid_function) = read_damping(ctx, c)?;
            }
            "PDamping" => {
                let d = &mut model.method.damping;
                (d.particle, d.particle_function) = read_damping(ctx, c)?;
            }
            "FeedbackDamping" => model.method.damping.grid_feedback = Some(read_feedback(ctx, c)?),
            "PFeedbackDamping" => {
                model.method.damping.particle_feedback = Some(read_feedback(ctx, c)?)
            }
            "LeaveLimit" => {
                let n = ctx.text_int(c)?;
                if n < 0 {
                    return Err(ctx.error(
                        c,
                        None,
                        format!("expected a particle count ≥ 0, found {n}"),
                    ));
                }
                model.leave_limit = LeaveLimit::Count(n as usize);
            }
            "XPIC" => return Err(ctx.unsupported(
                c,
                None,
                "<XPIC> was removed from NairnMPM; schedule the PeriodicXPIC custom task instead",
            )),
            other => {
                return Err(match mpm_header_unsupported(other) {
                    Some(what) => ctx.unsupported(c, None, what),
                    None => ctx.unknown_element(c, &MPM_HEADER_CHILDREN),
                })
            }
        }
    }
    let m = method.map(|(m, _)| m).unwrap_or(2);
    model.method.strain_update = match (m, skip_post.is_some()) {
        (0, skip) => {
            if let Some(s) = skip_post.filter(|_| skip) {
                ctx.warn(s, None, "has no effect with USF (MPMMethod 0)");
            }
            StrainUpdate::Usf
        }
        (3, false) => StrainUpdate::UslPlus,
        (3, true) => StrainUpdate::UslMinus,
        (_, false) => StrainUpdate::UsavgPlus,
        (_, true) => StrainUpdate::UsavgMinus,
    };
    Ok(())
}

/// A time element (`MaxTime`, `TimeStep`, `ArchiveTime`, `GlobalArchiveTime`): seconds without
/// a `units` attribute, in every unit system.
fn time_value(ctx: &mut Ctx, c: Node, positive: bool) -> Result<f64> {
    let v = ctx.text_f64(c, &["units"])?;
    let scale = ctx.time_scale(c)?;
    if positive && v <= 0.0 {
        return Err(ctx.error(c, None, format!("expected a positive time, found {v}")));
    }
    if v < 0.0 {
        return Err(ctx.error(c, None, format!("expected a non-negative time, found {v}")));
    }
    Ok(v * scale)
}

/// A Courant factor from element text (`attr` = None) or an attribute.
fn cfl(ctx: &Ctx, c: Node, attr: Option<&str>) -> Result<f64> {
    let v = match attr {
        None => ctx.text_f64(c, &[])?,
        Some(a) => ctx.req_f64(c, a)?,
    };
    if v <= 0.0 {
        return Err(ctx.error(
            c,
            attr,
            format!("expected a positive Courant factor, found {v}"),
        ));
    }
    Ok(v)
}

/// The transport Courant factor F (`TransTimeFactor`, `Timing TransCFL`): 0 < F < 1
/// (`mpm-methods-and-simulation-timing.md`: "The entered F must be less then 1.0").
fn trans_cfl(ctx: &Ctx, c: Node, attr: Option<&str>) -> Result<f64> {
    let v = match attr {
        None => ctx.text_f64(c, &[])?,
        Some(a) => ctx.req_f64(c, a)?,
    };
    if !(v > 0.0 && v < 1.0) {
        return Err(ctx.error(
            c,
            attr,
            format!("expected a transport Courant factor between 0 and 1 (exclusive), found {v}"),
        ));
    }
    Ok(v)
}

/// `<RestartScaling CFL="φ">s</RestartScaling>`: s as given (signed; the engine resolves |s|
/// > 1 to 0.5, s < 0 to verbose and |s| ≤ 1e-6 to off), φ > 0 (default 0.5).
fn read_restart_scaling(ctx: &mut Ctx, c: Node) -> Result<RestartScaling> {
    let scaling = ctx.text_f64(c, &["CFL"])?;
    if scaling.abs() <= 1e-6 {
        ctx.warn(c, None, "|scaling| ≤ 1e-6 leaves time-step restarting off");
    } else if scaling.abs() > 1.0 {
        ctx.warn(
            c,
            None,
            format!("|{scaling}| > 1 is replaced by 0.5 (as NairnMPM does), keeping the sign"),
        );
    }
    let cfl = match ctx.attr_f64(c, "CFL")? {
        None => RestartScaling::DEFAULT_CFL,
        Some(v) if v > 0.0 => v,
        Some(v) => {
            return Err(ctx.error(
                c,
                Some("CFL"),
                format!(
                    "expected the allowed nodal travel per step as a positive fraction of the \
                     smallest cell side, found {v}"
                ),
            ))
        }
    };
    Ok(RestartScaling { scaling, cfl })
}

fn points_per_cell(ctx: &Ctx, c: Node, dims: usize) -> Result<usize> {
    let n = ctx.text_int(c)?;
    let allowed: &[i64] = if dims == 3 {
        &[1, 8, 27]
    } else {
        &[1, 4, 9, 16, 25]
    };
    if !allowed.contains(&n) {
        let list = allowed.iter().map(|v| v.to_string()).collect::<Vec<_>>();
        return Err(ctx.error(
            c,
            None,
            format!(
                "{n} points per element in {dims}D; expected one of {}",
                list.join(", ")
            ),
        ));
    }
    Ok(n as usize)
}

/// `<MatlPtsPerElement>` inside a `<Body>`.
pub(crate) fn body_points_per_cell(ctx: &Ctx, c: Node, dims: usize) -> Result<usize> {
    points_per_cell(ctx, c, dims)
}

fn read_gimp(ctx: &Ctx, c: Node) -> Result<ShapeFunction> {
    ctx.check_attributes(c, &["type"])?;
    ctx.expect_empty_content(c)?;
    let Some(t) = c.attribute("type") else {
        return Ok(ShapeFunction::UGimp);
    };
    Ok(match t.trim().to_ascii_lowercase().as_str() {
        "" | "ugimp" | "gimp" | "1" => ShapeFunction::UGimp,
        "classic" | "dirac" | "0" => ShapeFunction::Classic,
        "b2spline" | "6" => ShapeFunction::B2Spline,
        "b2gimp" | "5" => ShapeFunction::B2Gimp,
        "lcpdi" | "cpdi" | "2" => ShapeFunction::LCpdi,
        "qcpdi" | "3" => ShapeFunction::QCpdi,
        "b2cpdi" | "7" => ShapeFunction::B2Cpdi,
        "finite" | "4" => return Err(ctx.unsupported(c, Some("type"), format!("GIMP type '{t}'"))),
        _ => {
            return Err(ctx.error(
                c,
                Some("type"),
                format!(
                    "unknown GIMP type '{t}'; expected Classic (or Dirac, 0), uGIMP (or GIMP, 1), \
                     lCPDI (or CPDI, 2), qCPDI (3), B2GIMP (5), B2SPLINE (6) or B2CPDI (7)"
                ),
            ))
        }
    })
}

/// Supported global quantities, for messages.
const GLOBAL_TYPES: &str = "Kinetic Energy, Strain Energy, Work Energy, Grid Kinetic Energy, velx/y/z, sxx/syy/szz/sxy/sxz/syz, \
     exx/eyy/ezz/exy/exz/eyz, dispx/y/z, reactionx/y/z, alpha, palpha";

fn global_quantity(t: &str) -> Option<GlobalQuantity> {
    const AXES: [&str; 3] = ["x", "y", "z"];
    const VOIGT: [&str; 6] = ["xx", "yy", "zz", "yz", "xz", "xy"];
    let axis = |prefix: &str| {
        t.strip_prefix(prefix)
            .and_then(|r| AXES.iter().position(|a| *a == r))
    };
    let voigt = |prefix: &str| {
        t.strip_prefix(prefix)
            .and_then(|r| VOIGT.iter().position(|a| *a == r))
    };
    Some(match t {
        "Kinetic Energy" => GlobalQuantity::KineticEnergy,
        "Strain Energy" => GlobalQuantity::StrainEnergy,
        "Work Energy" => GlobalQuantity::WorkEnergy,
        "Grid Kinetic Energy" => GlobalQuantity::GridKineticEnergy,
        "alpha" => GlobalQuantity::GridAlpha,
        "palpha" => GlobalQuantity::ParticleAlpha,
        _ => {
            if let Some(k) = axis("vel") {
                GlobalQuantity::Velocity(k)
            } else if let Some(k) = axis("disp") {
                GlobalQuantity::Displacement(k)
            } else if let Some(k) = axis("reaction") {
                GlobalQuantity::Reaction(k)
            } else if let Some(k) = voigt("s") {
                GlobalQuantity::Stress(k)
            } else if let Some(k) = voigt("e") {
                GlobalQuantity::Strain(k)
            } else {
                return None;
            }
        }
    })
}

/// True when the quantity has a z component that only exists in 3D.
fn needs_3d(q: GlobalQuantity) -> bool {
    match q {
        GlobalQuantity::Velocity(k)
        | GlobalQuantity::Displacement(k)
        | GlobalQuantity::Reaction(k) => k == 2,
        GlobalQuantity::Stress(k) | GlobalQuantity::Strain(k) => k == 3 || k == 4,
        _ => false,
    }
}

fn read_global_archive<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    c: Node<'a, 'i>,
    dims: usize,
    model: &mut Model,
    pending: &mut Pending<'a, 'i>,
) -> Result<()> {
    ctx.check_attributes(c, &["type", "mat", "material", "matname", "pt"])?;
    ctx.expect_empty_content(c)?;
    let t = ctx.req_attr(c, "type")?;
    let Some(quantity) = global_quantity(t) else {
        let why = match t {
            "temp" | "Heat Energy" | "Entropy" | "Internal Energy" | "Helmholz Energy" => {
                " (needs heat conduction)"
            }
            "concentration" => " (needs diffusion)",
            _ => "",
        };
        return Err(ctx.unsupported(
            c,
            Some("type"),
            format!("global archive type '{t}'{why}; supported types: {GLOBAL_TYPES}"),
        ));
    };
    if dims == 2 && needs_3d(quantity) {
        return Err(ctx.error(
            c,
            Some("type"),
            format!("'{t}' needs a 3D analysis (Analysis 12)"),
        ));
    }
    let mat_attr = ["mat", "material"]
        .into_iter()
        .find(|a| c.attribute(*a).is_some());
    let mat = match mat_attr {
        Some(a) => ctx.attr_int(c, a)?.map(|m| (m, a)),
        None => None,
    };
    let matname = c.attribute("matname");
    let pt = c.attribute("pt");
    if pt.is_some() && (mat.is_some() || matname.is_some()) {
        return Err(ctx.error(
            c,
            Some("pt"),
            "both a particle (pt) and a material filter given; expected one of them",
        ));
    }
    let filter =
        match quantity {
            GlobalQuantity::GridAlpha
            | GlobalQuantity::ParticleAlpha
            | GlobalQuantity::GridKineticEnergy => {
                if let Some(a) = mat_attr.or(matname.map(|_| "matname")).or(pt.map(|_| "pt")) {
                    return Err(ctx.error(c, Some(a), format!("'{t}' takes no filter")));
                }
                QuantityFilter::All
            }
            GlobalQuantity::Reaction(_) => {
                if matname.is_some() {
                    return Err(ctx.error(
                        c,
                        Some("matname"),
                        "reactions are filtered by BC id (mat=\"ID\"), not by material name",
                    ));
                }
                if pt.is_some() {
                    return Err(ctx.error(
                        c,
                        Some("pt"),
                        "reactions are filtered by BC id (mat=\"ID\"), not by particle",
                    ));
                }
                match mat {
                    Some((id, a)) => QuantityFilter::BcId(i32::try_from(id).map_err(|_| {
                        ctx.error(c, Some(a), format!("BC id {id} is out of range"))
                    })?),
                    None => QuantityFilter::All,
                }
            }
            _ => {
                if let Some(p) = pt {
                    QuantityFilter::NearestParticle(parse_point(ctx, c, p)?)
                } else if let Some(n) = matname {
                    pending.global_names.push((
                        model.global_archive.quantities.len(),
                        n.to_string(),
                        c,
                    ));
                    QuantityFilter::All
                } else {
                    match mat {
                        None | Some((0, _)) => QuantityFilter::All,
                        Some((m, _)) if m > 0 => QuantityFilter::Material(m as usize - 1),
                        Some((m, a)) => {
                            return Err(ctx.error(
                                c,
                                Some(a),
                                format!("expected a material number ≥ 1 (0 = all), found {m}"),
                            ))
                        }
                    }
                }
            }
        };
    if let (Some((m, a)), QuantityFilter::Material(_)) = (mat, filter) {
        pending
            .global_numbers
            .push((model.global_archive.quantities.len(), m, a, c));
    }
    model
        .global_archive
        .quantities
        .push(GlobalQuantitySpec { quantity, filter });
    Ok(())
}

/// `pt="x,y[,z]"`: free-format numbers (mm).
fn parse_point(ctx: &Ctx, c: Node, text: &str) -> Result<[f64; 3]> {
    let mut v = Vec::new();
    for part in text
        .split(|ch: char| ch == ',' || ch == ';' || ch == ':' || ch.is_whitespace())
        .filter(|s| !s.is_empty())
    {
        v.push(crate::coords::parse_number(part).ok_or_else(|| {
            ctx.error(
                c,
                Some("pt"),
                format!("expected numbers \"x,y[,z]\", found '{text}'"),
            )
        })?);
    }
    match v.len() {
        2 => Ok([v[0], v[1], 0.0]),
        3 => Ok([v[0], v[1], v[2]]),
        n => Err(ctx.error(
            c,
            Some("pt"),
            format!("expected 2 or 3 coordinates \"x,y[,z]\", found {n} in '{text}'"),
        )),
    }
}
