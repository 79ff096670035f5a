//! Input units (spec `nairnmpm-behaviour.md` §1).
//!
//! NairnMPM's default "Legacy" units are converted here to the engine's consistent mm-g-s system:
//! density g/cm³ → g/mm³ (×1e-3), moduli MPa → Pa (×1e6), BC and load start times ms → s
//! (×1e-3), per-ms rates and frequencies → per s (×1e3), loads N → µN (×1e6), the feedback
//! damping target energy µJ → nJ (×1e3). With `<ConsistentUnits>` every one of these factors
//! is 1. Two things convert in both systems, as in NairnMPM: `units` attributes on time elements
//! (to seconds) and on length elements (to mm), and the thermal expansion coefficient, which is
//! always read in ppm/K.

/// A consistent unit system chosen by `<ConsistentUnits length= mass= time=>`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ConsistentSystem {
    /// The name NairnMPM prints (`mm-g-s`, or `L-M-T` for user units).
    pub name: String,
    /// The length unit (`mm`, `m`, ..., or `L`).
    pub length: String,
    /// The time unit (`s`, `ms`, `us`, or `T`).
    pub time: String,
}

/// The unit system of the input.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub(crate) struct Units {
    /// `None` for Legacy units.
    pub consistent: Option<ConsistentSystem>,
}

impl Units {
    /// `factor` in Legacy units, 1 in consistent units.
    fn legacy(&self, factor: f64) -> f64 {
        if self.consistent.is_none() {
            factor
        } else {
            1.0
        }
    }

    /// Density: g/cm³ → g/mm³.
    pub fn density(&self) -> f64 {
        self.legacy(1e-3)
    }

    /// Moduli: MPa → Pa.
    pub fn modulus(&self) -> f64 {
        self.legacy(1e6)
    }

    /// BC and load start times (`time` attributes): ms → s.
    pub fn bc_time(&self) -> f64 {
        self.legacy(1e-3)
    }

    /// Per-BC-time rates and frequencies (style 2 slopes, style 3/4 ω): 1/ms → 1/s.
    pub fn per_bc_time(&self) -> f64 {
        self.legacy(1e3)
    }

    /// Loads: N → µN.
    pub fn force(&self) -> f64 {
        self.legacy(1e6)
    }

    /// "Alternative" energies (the feedback damping target): µJ → nJ.
    pub fn alt_energy(&self) -> f64 {
        self.legacy(1e3)
    }

    /// The thermal expansion coefficient: ppm/K → 1/K in every unit system.
    pub fn expansion(&self) -> f64 {
        1e-6
    }
}

/// Names accepted by a length `units` attribute, for messages.
pub(crate) const LENGTH_UNITS: &str = "m, cm, mm, microns, um, in, ft";

/// Names accepted by a time `units` attribute, for messages.
pub(crate) const TIME_UNITS: &str = "s, sec, ms, msec, us, microsec";

/// The factor converting a length `units` attribute to mm.
pub(crate) fn length_unit(name: &str) -> Option<f64> {
    Some(match name {
        "m" => 1e3,
        "cm" => 10.0,
        "mm" => 1.0,
        "microns" | "um" => 1e-3,
        "in" => 25.4,
        "ft" => 12.0 * 25.4,
        _ => return None,
    })
}

/// The factor converting a time `units` attribute to seconds.
pub(crate) fn time_unit(name: &str) -> Option<f64> {
    Some(match name {
        "s" | "sec" => 1.0,
        "ms" | "msec" => 1e-3,
        "us" | "microsec" => 1e-6,
        _ => return None,
    })
}

/// Builds the consistent system from `<ConsistentUnits>`'s attributes, as NairnMPM names it;
/// `Err` names the attribute that is invalid and lists what it accepts.
pub(crate) fn consistent_system(
    length: Option<&str>,
    mass: Option<&str>,
    time: Option<&str>,
) -> Result<ConsistentSystem, (&'static str, String)> {
    if length.is_none() && mass.is_none() && time.is_none() {
        return Ok(ConsistentSystem {
            name: "L-M-T".into(),
            length: "L".into(),
            time: "T".into(),
        });
    }
    let length = match length.unwrap_or("") {
        "microns" => "um",
        l @ ("km" | "m" | "dm" | "cm" | "mm" | "um" | "nm" | "L") => l,
        other => {
            return Err((
                "length",
                format!("unknown length unit '{other}'; expected one of km, m, dm, cm, mm, um, microns, nm, L"),
            ))
        }
    };
    let mass = match mass.unwrap_or("") {
        m @ ("kg" | "g" | "mg" | "ug" | "M") => m,
        other => {
            return Err((
                "mass",
                format!("unknown mass unit '{other}'; expected one of kg, g, mg, ug, M"),
            ))
        }
    };
    let time = match time.unwrap_or("") {
        "sec" => "s",
        "msec" => "ms",
        t @ ("s" | "ms" | "us" | "T") => t,
        other => {
            return Err((
                "time",
                format!("unknown time unit '{other}'; expected one of s, sec, ms, msec, us, T"),
            ))
        }
    };
    Ok(ConsistentSystem {
        name: format!("{length}-{mass}-{time}"),
        length: length.into(),
        time: time.into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn length_units_convert_to_mm() {
        assert_eq!(length_unit("m"), Some(1000.0));
        assert_eq!(length_unit("cm"), Some(10.0));
        assert_eq!(length_unit("mm"), Some(1.0));
        assert_eq!(length_unit("microns"), Some(1e-3));
        assert_eq!(length_unit("um"), Some(1e-3));
        assert_eq!(length_unit("in"), Some(25.4));
        assert!((length_unit("ft").unwrap() - 304.8).abs() < 1e-12);
        assert_eq!(length_unit("furlong"), None);
    }

    #[test]
    fn time_units_convert_to_seconds() {
        assert_eq!(time_unit("ms"), Some(1e-3));
        assert_eq!(time_unit("msec"), Some(1e-3));
        assert_eq!(time_unit("us"), Some(1e-6));
        assert_eq!(time_unit("microsec"), Some(1e-6));
        assert_eq!(time_unit("s"), Some(1.0));
        assert_eq!(time_unit("minutes"), None);
    }

    #[test]
    fn legacy_factors_vanish_in_consistent_units() {
        let legacy = Units::default();
        assert_eq!(legacy.density(), 1e-3);
        assert_eq!(legacy.modulus(), 1e6);
        assert_eq!(legacy.bc_time(), 1e-3);
        assert_eq!(legacy.per_bc_time(), 1e3);
        assert_eq!(legacy.force(), 1e6);
        assert_eq!(legacy.alt_energy(), 1e3);
        let cu = Units {
            consistent: Some(consistent_system(Some("mm"), Some("g"), Some("s")).unwrap()),
        };
        for f in [
            cu.density(),
            cu.modulus(),
            cu.bc_time(),
            cu.per_bc_time(),
            cu.force(),
            cu.alt_energy(),
        ] {
            assert_eq!(f, 1.0);
        }
        assert_eq!(cu.expansion(), legacy.expansion());
    }

    #[test]
    fn consistent_system_names_follow_nairnmpm() {
        let s = consistent_system(Some("microns"), Some("g"), Some("msec")).unwrap();
        assert_eq!(s.name, "um-g-ms");
        assert_eq!(consistent_system(None, None, None).unwrap().name, "L-M-T");
        let (attr, msg) = consistent_system(Some("mm"), Some("stone"), Some("s")).unwrap_err();
        assert_eq!(attr, "mass");
        assert!(msg.contains("'stone'"));
    }
}
