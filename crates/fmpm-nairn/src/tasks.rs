//! `<CustomTasks>`: the PeriodicXPIC task (spec `periodicxpic-custom-task.md`;
//! `fmpm-algorithm-notes.md` §7.1–7.3, §12.7) and the AdjustTimeStep task
//! (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.3). Other tasks are "not supported yet".
//!
//! ```xml
//! <CustomTasks>
//!   <Schedule name='PeriodicXPIC'>
//!     <Parameter name='FMPMOrder'>2</Parameter>
//!     <Parameter name='periodicSteps'>1</Parameter>
//!   </Schedule>
//! </CustomTasks>
//! ```
//!
//! ```xml
//! <CustomTasks>
//!   <Schedule name='AdjustTimeStep'>
//!     <Parameter name='adjustTime'>0.05</Parameter>   <!-- ms in Legacy units -->
//!     <Parameter name='maxIncrease'>0.5</Parameter>
//!   </Schedule>
//! </CustomTasks>
//! ```
//!
//! AdjustTimeStep, as NairnMPM reads it: `adjustTime` counts when ≥ 0 (ms in Legacy units,
//! the consistent time unit otherwise), `maxIncrease` and `velocityCFL` when > 0, `verbose`
//! when > 0.99 (below 1.01 it means a report ratio of 2); `checkTransportTimeStep` is read and
//! has no effect without transport. At most one AdjustTimeStep task.
//!
//! PeriodicXPIC resolution, as NairnMPM's `PeriodicXPIC::Finalize`: exactly one of `FMPMOrder` and
//! `XPICOrder` must be ≥ 1; a positive `periodicSteps` wins over the time settings, and a
//! positive `periodicCFL` wins over `periodicTime`; a value ≤ 0 means "not given". Integer
//! parameters are read as C's `%d` does (the leading integer: "2.7" is 2), with a warning when
//! that drops something.

use crate::coords::parse_number;
use crate::xml::{name, Ctx, Result};
use fmpm::model::{AdjustTimeStep, CustomTask, Model, ParticleUpdate, PeriodicXpic, XpicSchedule};
use roxmltree::Node;

/// Reads `<CustomTasks>` into [`Model::custom_tasks`].
pub(crate) fn read_custom_tasks<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    node: Node<'a, 'i>,
    model: &mut Model,
) -> Result<()> {
    ctx.check_attributes(node, &[])?;
    for c in ctx.children(node)? {
        if name(c) != "Schedule" {
            return Err(ctx.unknown_element(c, &["Schedule"]));
        }
        let task = ctx.req_attr(c, "name")?;
        if task == "AdjustTimeStep" {
            ctx.check_attributes(c, &["name"])?;
            if model
                .custom_tasks
                .iter()
                .any(|t| matches!(t, CustomTask::AdjustTimeStep(_)))
            {
                return Err(ctx.error(
                    c,
                    Some("name"),
                    "a second AdjustTimeStep task; NairnMPM allows only one",
                ));
            }
            let task = read_adjust_time_step(ctx, c)?;
            model.custom_tasks.push(CustomTask::AdjustTimeStep(task));
            continue;
        }
        if task != "PeriodicXPIC" {
            return Err(ctx.unsupported(c, Some("name"), format!("custom task {task}")));
        }
        ctx.check_attributes(c, &["name"])?;
        if model
            .custom_tasks
            .iter()
            .any(|t| matches!(t, CustomTask::PeriodicXpic(_)))
        {
            // NairnMPM would run both, the later one overriding the earlier one's choice.
            return Err(ctx.unsupported(
                c,
                Some("name"),
                "a second PeriodicXPIC task (schedule one task with one interval)",
            ));
        }
        let task = read_periodic_xpic(ctx, c)?;
        model.custom_tasks.push(CustomTask::PeriodicXpic(task));
    }
    Ok(())
}

/// PeriodicXPIC parameter names, for messages.
const PARAMETERS: &str =
    "FMPMOrder, XPICOrder, periodicSteps, periodicTime, periodicCFL, verbose, \
     DynamicConverge, periodicStepsConduction, periodicTimeConduction, periodicCFLConduction, \
     periodicStepsDiffusion#, periodicTimeDiffusion#, periodicCFLDiffusion#";

/// The transport parameters: `periodicSteps`/`Time`/`CFL` + `Conduction`, or + `Diffusion`
/// with an optional task digit (none = 0).
fn is_transport_parameter(p: &str) -> bool {
    ["periodicSteps", "periodicTime", "periodicCFL"]
        .iter()
        .filter_map(|base| p.strip_prefix(base))
        .any(|rest| {
            rest == "Conduction"
                || rest.strip_prefix("Diffusion").is_some_and(|d| {
                    d.is_empty() || (d.len() == 1 && d.as_bytes()[0].is_ascii_digit())
                })
        })
}

/// The `<Parameter name=..>` children of a `<Schedule>`, in order, with their names; anything
/// else is an error, and a name given twice is a warning (the last one is used).
fn parameters<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    schedule: Node<'a, 'i>,
) -> Result<Vec<(&'a str, Node<'a, 'i>)>> {
    let mut out: Vec<(&'a str, Node<'a, 'i>)> = Vec::new();
    for c in ctx.children(schedule)? {
        if name(c) != "Parameter" {
            return Err(ctx.unknown_element(c, &["Parameter"]));
        }
        ctx.check_attributes(c, &["name"])?;
        let p = ctx.req_attr(c, "name")?.trim();
        if out.iter().any(|(q, _)| *q == p) {
            ctx.warn(
                c,
                Some("name"),
                format!("'{p}' given more than once; the last one is used"),
            );
        }
        out.push((p, c));
    }
    Ok(out)
}

/// A parameter given: its value and the `<Parameter>` element.
type Given<'a, 'i, T> = Option<(T, Node<'a, 'i>)>;

fn read_periodic_xpic<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    schedule: Node<'a, 'i>,
) -> Result<PeriodicXpic> {
    let mut fmpm_order: Given<i64> = None;
    let mut xpic_order: Given<i64> = None;
    let mut steps: Given<i64> = None;
    let mut time: Given<f64> = None;
    let mut cfl: Given<f64> = None;
    let mut verbose = false;
    let mut transport: Option<Node> = None;
    for (p, c) in parameters(ctx, schedule)? {
        match p {
            "FMPMOrder" => fmpm_order = Some((int_parameter(ctx, c)?, c)),
            "XPICOrder" => xpic_order = Some((int_parameter(ctx, c)?, c)),
            "periodicSteps" => steps = Some((int_parameter(ctx, c)?, c)),
            // Alternative time units: ms in Legacy units, the consistent time unit otherwise
            // (NairnMPM scales it by 1e-3 in Legacy only; a <Parameter> has no `units`).
            "periodicTime" => time = Some((number_parameter(ctx, c)? * ctx.units.bc_time(), c)),
            "periodicCFL" => cfl = Some((number_parameter(ctx, c)?, c)),
            "verbose" => verbose = int_parameter(ctx, c)? != 0,
            "DynamicConverge" => {
                number_parameter(ctx, c)?;
                ctx.warn(
                    c,
                    Some("name"),
                    "DynamicConverge is ignored: NairnMPM parses it but its FMPM loop does not use it",
                );
            }
            "GridBCOption" => {
                return Err(ctx.error(
                    c,
                    Some("name"),
                    "GridBCOption was removed from NairnMPM's PeriodicXPIC task (velocity BCs now \
                     always use the incremental method); remove the parameter",
                ))
            }
            _ if is_transport_parameter(p) => {
                number_parameter(ctx, c)?;
                ctx.warn(
                    c,
                    Some("name"),
                    format!(
                        "'{p}' is read but not used: FMPM for transport (conduction, diffusion) \
                         takes effect when fmpm implements transport"
                    ),
                );
                transport = Some(c);
            }
            _ => {
                return Err(ctx.error(
                    c,
                    Some("name"),
                    format!("unknown PeriodicXPIC parameter '{p}'; expected one of {PARAMETERS}"),
                ))
            }
        }
    }

    let fmpm = fmpm_order.filter(|(k, _)| *k >= 1);
    let xpic = xpic_order.filter(|(k, _)| *k >= 1);
    let update = match (fmpm, xpic) {
        (Some((_, fc)), Some((_, xc))) => {
            let (first, second) = if fc.range().start < xc.range().start {
                (fc, xc)
            } else {
                (xc, fc)
            };
            let line = ctx.doc.text_pos_at(first.range().start).row;
            return Err(ctx.error(
                second,
                None,
                format!(
                    "PeriodicXPIC sets both FMPMOrder and XPICOrder to 1 or higher (the other one \
                     is on line {line}); expected exactly one of them"
                ),
            ));
        }
        (Some((k, _)), None) => ParticleUpdate::Fmpm { order: k as usize },
        (None, Some((k, _))) => ParticleUpdate::Xpic { order: k as usize },
        (None, None) => {
            return Err(ctx.error(
                schedule,
                None,
                "PeriodicXPIC must set FMPMOrder or XPICOrder to 1 or higher",
            ))
        }
    };

    let steps = steps.filter(|(n, _)| *n > 0);
    let cfl = cfl.filter(|(v, _)| *v > 0.0);
    let time = time.filter(|(v, _)| *v > 0.0);
    let schedule_kind = if let Some((n, _)) = steps {
        for (given, p) in [(cfl, "periodicCFL"), (time, "periodicTime")] {
            if let Some((_, ignored)) = given {
                ctx.warn(
                    ignored,
                    Some("name"),
                    format!("{p} is ignored: periodicSteps > 0 takes precedence"),
                );
            }
        }
        XpicSchedule::Steps(n as u64)
    } else if let Some((c, _)) = cfl {
        if let Some((_, t)) = time {
            ctx.warn(
                t,
                Some("name"),
                "periodicTime is ignored: periodicCFL > 0 takes precedence",
            );
        }
        XpicSchedule::Cfl(c)
    } else if let Some((t, _)) = time {
        XpicSchedule::Time(t)
    } else {
        let why = if transport.is_some() {
            " (the transport parameters given are not used until fmpm implements transport)"
        } else {
            ""
        };
        return Err(ctx.error(
            schedule,
            None,
            format!(
                "PeriodicXPIC did not activate any XPIC or FMPM calculations: expected periodicSteps, \
                 periodicCFL or periodicTime > 0{why}"
            ),
        ));
    };
    Ok(PeriodicXpic {
        update,
        schedule: schedule_kind,
        verbose,
    })
}

/// AdjustTimeStep parameter names, for messages.
const ADJUST_PARAMETERS: &str =
    "adjustTime, maxIncrease, velocityCFL, verbose, checkTransportTimeStep";

fn read_adjust_time_step<'a, 'i>(
    ctx: &mut Ctx<'a, 'i>,
    schedule: Node<'a, 'i>,
) -> Result<AdjustTimeStep> {
    let mut task = AdjustTimeStep {
        interval: None,
        max_increase: None,
        velocity_cfl: None,
        report_ratio: None,
    };
    for (p, c) in parameters(ctx, schedule)? {
        match p {
            // Alternative time units, as periodicTime.
            "adjustTime" => {
                let t = number_parameter(ctx, c)? * ctx.units.bc_time();
                task.interval = (t >= 0.0).then_some(t);
            }
            "maxIncrease" => {
                task.max_increase = Some(number_parameter(ctx, c)?).filter(|q| *q > 0.0)
            }
            "velocityCFL" => {
                task.velocity_cfl = Some(number_parameter(ctx, c)?).filter(|v| *v > 0.0)
            }
            "verbose" => {
                let v = number_parameter(ctx, c)?;
                task.report_ratio = if v <= 0.99 {
                    None
                } else if v < 1.01 {
                    Some(2.0)
                } else {
                    Some(v)
                };
            }
            "checkTransportTimeStep" => {
                int_parameter(ctx, c)?;
                ctx.warn(
                    c,
                    Some("name"),
                    "checkTransportTimeStep has no effect: fmpm has no transport time step yet",
                );
            }
            _ => {
                return Err(ctx.error(
                    c,
                    Some("name"),
                    format!(
                    "unknown AdjustTimeStep parameter '{p}'; expected one of {ADJUST_PARAMETERS}"
                ),
                ))
            }
        }
    }
    Ok(task)
}

/// A number parameter.
fn number_parameter(ctx: &Ctx, c: Node) -> Result<f64> {
    let t = ctx.text(c)?;
    parse_number(&t)
        .ok_or_else(|| ctx.error(c, None, format!("expected a number, found '{}'", t.trim())))
}

/// An integer parameter, read as C's `%d` reads it: the leading integer ("2.7" is 2, "1e3" is
/// 1). The text must still be a number; a warning says when anything after the integer is
/// dropped.
fn int_parameter(ctx: &mut Ctx, c: Node) -> Result<i64> {
    let text = ctx.text(c)?;
    let t = text.trim();
    let digits_end = t
        .char_indices()
        .skip_while(|(i, ch)| *i == 0 && (*ch == '+' || *ch == '-'))
        .find(|(_, ch)| !ch.is_ascii_digit())
        .map_or(t.len(), |(i, _)| i);
    let prefix = &t[..digits_end];
    let value = match (parse_number(t), prefix.parse::<i64>()) {
        (Some(_), Ok(v)) => v,
        _ => return Err(ctx.error(c, None, format!("expected an integer, found '{t}'"))),
    };
    if prefix.len() != t.len() {
        ctx.warn(
            c,
            None,
            format!("'{t}' is read as the integer {value} (C-style truncation, as NairnMPM does)"),
        );
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::is_transport_parameter;

    #[test]
    fn transport_parameter_names() {
        for p in [
            "periodicStepsConduction",
            "periodicTimeConduction",
            "periodicCFLConduction",
            "periodicStepsDiffusion",
            "periodicTimeDiffusion0",
            "periodicCFLDiffusion3",
        ] {
            assert!(is_transport_parameter(p), "{p}");
        }
        for p in [
            "periodicSteps",
            "periodicTimeDiffusion12",
            "periodicCFLConductionX",
            "periodicStepsDiffusionA",
        ] {
            assert!(!is_transport_parameter(p), "{p}");
        }
    }
}
