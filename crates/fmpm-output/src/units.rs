//! Output scaling from the engine's consistent units (`nairnmpm-behaviour.md` §1.3).
//!
//! The engine computes in one consistent system; for NairnMPM Legacy inputs that is mm, g, s,
//! so stress is Pa, energy nJ and force µN. Legacy archives scale time to ms, energies to J,
//! stresses to MPa, strains to % and forces to N; consistent-unit archives are unscaled
//! (strains as fractions).

use fmpm::model::{GlobalQuantity, OutputUnits};

/// Factors from internal values to archived values, with unit labels for logs and banners.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputScale {
    /// Time factor (Legacy: s → ms, 1e3).
    pub time: f64,
    /// Energy factor (Legacy: nJ → J, 1e-9).
    pub energy: f64,
    /// Stress factor (Legacy: Pa → MPa, 1e-6).
    pub stress: f64,
    /// Global-archive strain factor (Legacy: fraction → %, 100).
    pub strain: f64,
    /// Force factor (Legacy: µN → N, 1e-6).
    pub force: f64,
    /// Unit labels.
    pub labels: UnitLabels,
}

/// Names of the archived units (empty strings where the system does not say).
#[derive(Debug, Clone, PartialEq)]
pub struct UnitLabels {
    /// The unit system, as the log prints it.
    pub system: String,
    /// Archived time.
    pub time: &'static str,
    /// Length (positions, displacements).
    pub length: &'static str,
    /// Velocity.
    pub velocity: &'static str,
    /// Mass.
    pub mass: &'static str,
    /// Archived energy.
    pub energy: &'static str,
    /// Archived stress.
    pub stress: &'static str,
    /// Archived global strain.
    pub strain: &'static str,
    /// Archived force.
    pub force: &'static str,
    /// Internal time (dt, MaxTime in the log).
    pub internal_time: &'static str,
    /// Internal stress (moduli in the log).
    pub internal_stress: &'static str,
    /// Internal density.
    pub internal_density: &'static str,
}

impl OutputScale {
    /// The scaling for a model's output units.
    pub fn new(units: &OutputUnits) -> Self {
        match units {
            OutputUnits::Legacy => OutputScale {
                time: 1e3,
                energy: 1e-9,
                stress: 1e-6,
                strain: 100.0,
                force: 1e-6,
                labels: UnitLabels {
                    system: "Legacy (internal mm-g-s: stress Pa, energy nJ, force µN)".into(),
                    time: "ms",
                    length: "mm",
                    velocity: "mm/s",
                    mass: "g",
                    energy: "J",
                    stress: "MPa",
                    strain: "%",
                    force: "N",
                    internal_time: "s",
                    internal_stress: "Pa",
                    internal_density: "g/mm^3",
                },
            },
            OutputUnits::Consistent(name) => OutputScale {
                time: 1.0,
                energy: 1.0,
                stress: 1.0,
                strain: 1.0,
                force: 1.0,
                labels: UnitLabels {
                    system: format!("consistent {name} (archives unscaled)"),
                    time: "",
                    length: "",
                    velocity: "",
                    mass: "",
                    energy: "",
                    stress: "",
                    strain: "",
                    force: "",
                    internal_time: "",
                    internal_stress: "",
                    internal_density: "",
                },
            },
        }
    }

    /// The factor for one global-archive column.
    pub fn global_factor(&self, q: GlobalQuantity) -> f64 {
        match q {
            GlobalQuantity::KineticEnergy
            | GlobalQuantity::StrainEnergy
            | GlobalQuantity::WorkEnergy
            | GlobalQuantity::GridKineticEnergy => self.energy,
            GlobalQuantity::Stress(_) => self.stress,
            GlobalQuantity::Strain(_) => self.strain,
            GlobalQuantity::Reaction(_) => self.force,
            GlobalQuantity::Velocity(_)
            | GlobalQuantity::Displacement(_)
            | GlobalQuantity::GridAlpha
            | GlobalQuantity::ParticleAlpha => 1.0,
        }
    }

    /// The archived unit of one global-archive column (empty when the system does not say).
    pub fn global_unit(&self, q: GlobalQuantity) -> &'static str {
        let l = &self.labels;
        match q {
            GlobalQuantity::KineticEnergy
            | GlobalQuantity::StrainEnergy
            | GlobalQuantity::WorkEnergy
            | GlobalQuantity::GridKineticEnergy => l.energy,
            GlobalQuantity::Stress(_) => l.stress,
            GlobalQuantity::Strain(_) => l.strain,
            GlobalQuantity::Reaction(_) => l.force,
            GlobalQuantity::Velocity(_) => l.velocity,
            GlobalQuantity::Displacement(_) => l.length,
            GlobalQuantity::GridAlpha | GlobalQuantity::ParticleAlpha => {
                if l.internal_time.is_empty() {
                    ""
                } else {
                    "1/s"
                }
            }
        }
    }

    /// `value unit`, or just the value when the unit has no name.
    pub fn with_unit(value: impl std::fmt::Display, unit: &str) -> String {
        if unit.is_empty() {
            value.to_string()
        } else {
            format!("{value} {unit}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn legacy_scales_follow_the_nairnmpm_global_archive_table() {
        let s = OutputScale::new(&OutputUnits::Legacy);
        assert_eq!(s.time, 1e3);
        assert_eq!(s.global_factor(GlobalQuantity::KineticEnergy), 1e-9);
        assert_eq!(s.global_factor(GlobalQuantity::Stress(0)), 1e-6);
        assert_eq!(s.global_factor(GlobalQuantity::Strain(5)), 100.0);
        assert_eq!(s.global_factor(GlobalQuantity::Reaction(1)), 1e-6);
        assert_eq!(s.global_factor(GlobalQuantity::Velocity(0)), 1.0);
        assert_eq!(s.global_factor(GlobalQuantity::GridAlpha), 1.0);
    }

    #[test]
    fn consistent_units_are_unscaled() {
        let s = OutputScale::new(&OutputUnits::Consistent("mm-g-s".into()));
        for q in [
            GlobalQuantity::KineticEnergy,
            GlobalQuantity::Stress(0),
            GlobalQuantity::Strain(0),
            GlobalQuantity::Reaction(0),
        ] {
            assert_eq!(s.global_factor(q), 1.0);
        }
        assert_eq!(s.time, 1.0);
    }
}
