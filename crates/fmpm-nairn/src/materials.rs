//! `<Material Type=.. Name=..>`: Type 1 (isotropic linear elastic) and Type 8 (Mooney–Rivlin)
//! (spec `nairnmpm-behaviour.md` §6).

use crate::damping::read_material_damping;
use crate::xml::{name, Ctx, Result};
use fmpm::model::{LinearElastic, MaterialSpec, MooneyRivlin, UJOption};
use roxmltree::Node;

/// Transport properties that have no effect without a transport analysis (which is rejected
/// elsewhere); they are accepted with a warning so mechanical inputs that carry them still read.
const TRANSPORT_PROPERTIES: [&str; 6] = ["kCond", "Cp", "Cv", "D", "csat", "beta"];

/// Reads one material, with its `<PDamping>` constant (1/time) when it has one.
pub(crate) fn read_material(ctx: &mut Ctx, node: Node) -> Result<(MaterialSpec, Option<f64>)> {
    let mut damping: Option<f64> = None;
    let spec = read_spec(ctx, node, &mut damping)?;
    Ok((spec, damping))
}

fn read_spec(ctx: &mut Ctx, node: Node, damping: &mut Option<f64>) -> Result<MaterialSpec> {
    ctx.check_attributes(node, &["Type", "Name"])?;
    let ty = ctx.attr_int(node, "Type")?.ok_or_else(|| {
        ctx.error(
            node,
            Some("Type"),
            "missing required attribute (the material type number)",
        )
    })?;
    let mat_name = node.attribute("Name").map(str::to_string).ok_or_else(|| {
        ctx.error(
            node,
            Some("Name"),
            "missing required attribute (every material needs a Name)",
        )
    })?;
    let allowed: &[&str] = match ty {
        1 => &["rho", "E", "nu", "G", "alpha", "largeRotation"],
        8 => &[
            "rho",
            "G1",
            "G2",
            "K",
            "E",
            "nu",
            "UJOption",
            "alpha",
            "IdealRubber",
            "ArtificialVisc",
        ],
        n => {
            return Err(ctx.unsupported(
                node,
                Some("Type"),
                format!("material Type {n} ({mat_name})"),
            ))
        }
    };
    let mut props: Vec<(&str, f64, Node)> = Vec::new();
    for c in ctx.children(node)? {
        let el = name(c);
        if el == "color" {
            continue;
        }
        if TRANSPORT_PROPERTIES.contains(&el) {
            ctx.text_f64(c, &[])?;
            ctx.warn(
                c,
                None,
                "ignored: fmpm does no heat conduction or diffusion yet",
            );
            continue;
        }
        if el == "PDamping" {
            // Replaces the whole α_p of this material's particles, feedback part included.
            let v = read_material_damping(ctx, c, &mat_name)?;
            if damping.is_some() {
                ctx.warn(c, None, "given more than once; the last one is used");
            }
            *damping = Some(v);
            continue;
        }
        if !allowed.contains(&el) {
            return Err(if matches!(el, "matDamping" | "Friction") {
                ctx.unsupported(c, None, format!("material property <{el}> ({mat_name})"))
            } else {
                ctx.error(
                    c,
                    None,
                    format!(
                        "unknown property <{el}> for material '{mat_name}' (Type {ty}); expected one of {}",
                        allowed.join(", ")
                    ),
                )
            });
        }
        let v = ctx.text_f64(c, &[])?;
        if props.iter().any(|(n, _, _)| *n == el) {
            ctx.warn(c, None, "given more than once; the last one is used");
            props.retain(|(n, _, _)| *n != el);
        }
        props.push((el, v, c));
    }
    let get = |p: &str| {
        props
            .iter()
            .find(|(n, _, _)| *n == p)
            .map(|(_, v, c)| (*v, *c))
    };
    let missing = |p: &str, hint: &str| {
        ctx.error(
            node,
            None,
            format!("material '{mat_name}' (Type {ty}) is missing required property <{p}>{hint}"),
        )
    };
    let units = ctx.units.clone();
    let (rho, rho_node) = get("rho").ok_or_else(|| missing("rho", ""))?;
    if rho <= 0.0 {
        return Err(ctx.error(
            rho_node,
            None,
            format!("expected a positive density, found {rho}"),
        ));
    }
    let rho = rho * units.density();
    let modulus = units.modulus();
    let off_flag = |p: &str, what: &str| -> Result<()> {
        if let Some((v, c)) = get(p) {
            if v != 0.0 {
                return Err(ctx.unsupported(c, None, format!("{what} ({mat_name})")));
            }
        }
        Ok(())
    };
    match ty {
        1 => {
            off_flag("largeRotation", "largeRotation=1 for Type 1")?;
            let e = get("E");
            let nu = get("nu");
            let g = get("G");
            let (e, nu) = match (e, nu, g) {
                (Some(_), Some(_), Some((_, gc))) => {
                    return Err(ctx.error(
                        gc,
                        None,
                        format!(
                        "material '{mat_name}': E, nu and G all given; expected only two of them"
                    ),
                    ))
                }
                (Some((e, _)), Some((nu, _)), None) => (e, nu),
                (Some((e, _)), None, Some((g, _))) => (e, e / (2.0 * g) - 1.0),
                (None, Some((nu, _)), Some((g, _))) => (2.0 * g * (1.0 + nu), nu),
                (None, _, _) => return Err(missing("E", " (give two of E, nu, G)")),
                (_, None, _) => return Err(missing("nu", " (give two of E, nu, G)")),
            };
            check_elastic(ctx, node, &mat_name, e, nu)?;
            Ok(MaterialSpec::LinearElastic(LinearElastic {
                name: mat_name,
                rho,
                e: e * modulus,
                nu,
                alpha: get("alpha").map(|(v, _)| v).unwrap_or(40.0) * units.expansion(),
            }))
        }
        _ => {
            off_flag("IdealRubber", "IdealRubber")?;
            off_flag("ArtificialVisc", "artificial viscosity")?;
            let g2 = get("G2").map(|(v, _)| v).unwrap_or(0.0);
            let (g1, k) = match (get("E"), get("nu")) {
                (Some((e, ec)), Some((nu, _))) => {
                    if let Some((_, c)) = get("G1").or(get("K")) {
                        return Err(ctx.error(
                            c,
                            None,
                            format!(
                                "material '{mat_name}': give either E and nu, or G1 and K, not both"
                            ),
                        ));
                    }
                    check_elastic(ctx, ec, &mat_name, e, nu)?;
                    (e / (2.0 * (1.0 + nu)) - g2, e / (3.0 * (1.0 - 2.0 * nu)))
                }
                (Some(_), None) => return Err(missing("nu", " (E and nu go together)")),
                (None, Some(_)) => return Err(missing("E", " (E and nu go together)")),
                (None, None) => {
                    let (g1, _) = get("G1").ok_or_else(|| missing("G1", " (or give E and nu)"))?;
                    let (k, kc) = get("K").ok_or_else(|| missing("K", " (or give E and nu)"))?;
                    if k <= 0.0 {
                        return Err(ctx.error(
                            kc,
                            None,
                            format!("expected a positive bulk modulus, found {k}"),
                        ));
                    }
                    (g1, k)
                }
            };
            let uj_option = match get("UJOption") {
                None => UJOption::Default,
                Some((v, c)) => match v {
                    0.0 => UJOption::Default,
                    1.0 => UJOption::Quadratic,
                    2.0 => UJOption::LogSquared,
                    _ => {
                        return Err(ctx.error(
                            c,
                            None,
                            format!("expected UJOption 0, 1 or 2, found {v}"),
                        ))
                    }
                },
            };
            Ok(MaterialSpec::MooneyRivlin(MooneyRivlin {
                name: mat_name,
                rho,
                g1: g1 * modulus,
                g2: g2 * modulus,
                k: k * modulus,
                uj_option,
                alpha: get("alpha").map(|(v, _)| v).unwrap_or(0.0) * units.expansion(),
            }))
        }
    }
}

fn check_elastic(ctx: &Ctx, node: Node, mat_name: &str, e: f64, nu: f64) -> Result<()> {
    if e <= 0.0 {
        return Err(ctx.error(
            node,
            None,
            format!("material '{mat_name}': expected a positive Young's modulus, found E = {e}"),
        ));
    }
    if !(nu > -1.0 && nu < 0.5) {
        return Err(ctx.error(
            node,
            None,
            format!("material '{mat_name}': expected −1 < nu < 0.5, found nu = {nu}"),
        ));
    }
    Ok(())
}
