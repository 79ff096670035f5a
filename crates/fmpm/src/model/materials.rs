//! Material properties as given (in consistent units), before the engine derives its
//! constants.

/// A material definition (`<Material Type=..>`).
#[derive(Debug, Clone, PartialEq)]
pub enum MaterialSpec {
    /// NairnMPM Type 1, isotropic linear elastic (hypoelastic, small strain).
    LinearElastic(LinearElastic),
    /// NairnMPM Type 8, Mooney–Rivlin (neo-Hookean when G2 = 0).
    MooneyRivlin(MooneyRivlin),
}

impl MaterialSpec {
    /// The material's name.
    pub fn name(&self) -> &str {
        match self {
            MaterialSpec::LinearElastic(m) => &m.name,
            MaterialSpec::MooneyRivlin(m) => &m.name,
        }
    }

    /// Reference density ρ0 (mass/length³).
    pub fn density(&self) -> f64 {
        match self {
            MaterialSpec::LinearElastic(m) => m.rho,
            MaterialSpec::MooneyRivlin(m) => m.rho,
        }
    }
}

/// Isotropic linear elasticity: Young's modulus and Poisson's ratio.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearElastic {
    /// Name (`Name` attribute).
    pub name: String,
    /// Density ρ0 (mass/length³).
    pub rho: f64,
    /// Young's modulus E (pressure).
    pub e: f64,
    /// Poisson's ratio ν.
    pub nu: f64,
    /// Thermal expansion coefficient (1/K); unused until transport.
    pub alpha: f64,
}

/// Which volumetric energy U(J) a Mooney–Rivlin material uses (`UJOption`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UJOption {
    /// U = (K/2)((J² − 1)/2 − ln J) (default, 0).
    Default,
    /// U = (K/2)(J − 1)² (1).
    Quadratic,
    /// U = (K/2)(ln J)² (2).
    LogSquared,
}

/// Mooney–Rivlin hyperelasticity.
#[derive(Debug, Clone, PartialEq)]
pub struct MooneyRivlin {
    /// Name.
    pub name: String,
    /// Density ρ0 (mass/length³).
    pub rho: f64,
    /// First shear modulus G1 (pressure).
    pub g1: f64,
    /// Second shear modulus G2 (pressure; 0 = neo-Hookean).
    pub g2: f64,
    /// Bulk modulus K (pressure).
    pub k: f64,
    /// Volumetric energy form.
    pub uj_option: UJOption,
    /// Thermal expansion coefficient (1/K); unused until transport.
    pub alpha: f64,
}
