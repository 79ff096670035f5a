//! Damping: `<Damping>`, `<PDamping>`, `<FeedbackDamping>` and `<PFeedbackDamping>` in
//! `<MPMHeader>`, and `<PDamping>` in a `<Material>` (spec `damping-options.md`;
//! `fmpm-algorithm-notes.md` §6.1, §6.3, §12.6).
//!
//! Units. Legacy: damping constants and `max` in 1/s (×1); functions of time get `t` in ms
//! (`time_scale` 1e3) and return 1/s (`value_scale` 1); the feedback gain is in 1/mm² (×1) and
//! its `target` returns a kinetic energy in µJ (`value_scale` 1e3, to nJ). With
//! `<ConsistentUnits>` every one of these factors is 1, including the time scale: NairnMPM §1.2
//! turns off every Legacy scaling, and the ms of a function's `t` is one of them (it is the
//! "alternative" time unit, which is the consistent time unit itself there). So in consistent
//! units `t` is in the consistent time unit, as for DisBC/LoadBC style-6 functions.

use crate::units::Units;
use crate::xml::{name, Ctx, Result};
use fmpm::function::UserFunction;
use fmpm::model::{FeedbackDamping, TimeFunction};
use roxmltree::Node;

/// The `PIC` attribute was removed from NairnMPM; say what replaced it.
fn reject_pic(ctx: &Ctx, c: Node) -> Result<()> {
    if c.attribute("PIC").is_some() {
        return Err(ctx.unsupported(
            c,
            Some("PIC"),
            format!(
                "the PIC attribute on <{}> was removed from NairnMPM; schedule the PeriodicXPIC \
                 custom task instead",
                name(c)
            ),
        ));
    }
    Ok(())
}

/// A function of t from attribute `attr`: t in ms in Legacy units.
fn time_function(
    ctx: &Ctx,
    c: Node,
    attr: &str,
    what: &str,
    value_scale: f64,
) -> Result<TimeFunction> {
    let text = c.attribute(attr).unwrap_or("");
    if text.trim().is_empty() {
        return Err(ctx.error(
            c,
            Some(attr),
            format!("expected {what} as a function of t, found an empty expression"),
        ));
    }
    let function =
        UserFunction::parse(text, &["t"]).map_err(|e| ctx.error(c, Some(attr), e.to_string()))?;
    Ok(TimeFunction {
        function,
        time_scale: ctx.units.per_bc_time(),
        value_scale,
    })
}

/// `<Damping>`/`<PDamping>` in `<MPMHeader>`: a constant (1/time), or a `function` of t, in
/// which case the element's number is ignored (it may be empty) and the constant is 0.
pub(crate) fn read_damping(ctx: &mut Ctx, c: Node) -> Result<(f64, Option<TimeFunction>)> {
    reject_pic(ctx, c)?;
    ctx.check_attributes(c, &["function"])?;
    if c.attribute("function").is_none() {
        return Ok((ctx.text_f64(c, &["function"])?, None));
    }
    let f = time_function(ctx, c, "function", "a damping coefficient", 1.0)?;
    let text = ctx.text(c)?;
    if !text.trim().is_empty() {
        let v = ctx.text_f64(c, &["function"])?;
        if v != 0.0 {
            ctx.warn(
                c,
                None,
                format!("the number {v} is ignored: the function gives the damping"),
            );
        }
    }
    Ok((0.0, Some(f)))
}

/// `<FeedbackDamping target=".." max="..">gain</FeedbackDamping>` (or `PFeedbackDamping`).
pub(crate) fn read_feedback(ctx: &mut Ctx, c: Node) -> Result<FeedbackDamping> {
    reject_pic(ctx, c)?;
    ctx.check_attributes(c, &["target", "max"])?;
    // Q⁻¹ in 1/length² (1/mm² in Legacy): no conversion.
    let gain = ctx.text_f64(c, &["target", "max"])?;
    if gain < 0.0 {
        return Err(ctx.error(
            c,
            None,
            format!("expected a feedback gain ≥ 0 (1/length²), found {gain}"),
        ));
    }
    let units: Units = ctx.units.clone();
    let target = match c.attribute("target") {
        None => None,
        Some(_) => Some(time_function(
            ctx,
            c,
            "target",
            "a target kinetic energy",
            units.alt_energy(),
        )?),
    };
    let max_alpha = match ctx.attr_f64(c, "max")? {
        None => None,
        Some(m) if m > 0.0 => Some(m),
        Some(m) => {
            return Err(ctx.error(
                c,
                Some("max"),
                format!("expected a positive maximum feedback damping α (1/time), found {m}"),
            ))
        }
    };
    Ok(FeedbackDamping {
        gain,
        target,
        max_alpha,
    })
}

/// `<PDamping>` inside a `<Material>`: a constant only (NairnMPM: "Material damping function of
/// time is not allowed").
pub(crate) fn read_material_damping(ctx: &Ctx, c: Node, material: &str) -> Result<f64> {
    reject_pic(ctx, c)?;
    if c.attribute("function").is_some() {
        return Err(ctx.error(
            c,
            Some("function"),
            format!(
                "material '{material}': a material <PDamping> takes a constant only; a function \
                 of time is only allowed in <MPMHeader>"
            ),
        ));
    }
    ctx.text_f64(c, &[])
}
