//! What the global archive records.

/// A global quantity (NairnMPM `<GlobalArchive type=..>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GlobalQuantity {
    /// Σ ½ m |v|².
    KineticEnergy,
    /// Σ m (w − w_res).
    StrainEnergy,
    /// Σ m w.
    WorkEnergy,
    /// Volume-weighted mean velocity component.
    Velocity(usize),
    /// Volume-weighted mean Cauchy stress, Voigt index (xx, yy, zz, yz, xz, xy).
    Stress(usize),
    /// Volume-weighted mean Biot strain, Voigt index (shears engineering).
    Strain(usize),
    /// Volume-weighted mean displacement component.
    Displacement(usize),
    /// Total reaction force on the velocity BCs, component.
    Reaction(usize),
    /// Σ ½|p_i|²/m_i over the nodes, from the momenta the step left on the grid.
    GridKineticEnergy,
    /// Grid damping coefficient in use.
    GridAlpha,
    /// Particle damping coefficient in use.
    ParticleAlpha,
}

impl GlobalQuantity {
    /// The column name NairnMPM writes (before any filter suffix).
    pub fn name(self) -> String {
        const AXES: [&str; 3] = ["x", "y", "z"];
        const VOIGT: [&str; 6] = ["xx", "yy", "zz", "yz", "xz", "xy"];
        match self {
            GlobalQuantity::KineticEnergy => "Kinetic Energy".into(),
            GlobalQuantity::StrainEnergy => "Strain Energy".into(),
            GlobalQuantity::WorkEnergy => "Work Energy".into(),
            GlobalQuantity::Velocity(k) => format!("vel{}", AXES[k]),
            GlobalQuantity::Stress(k) => format!("s{}", VOIGT[k]),
            GlobalQuantity::Strain(k) => format!("e{}", VOIGT[k]),
            GlobalQuantity::Displacement(k) => format!("disp{}", AXES[k]),
            GlobalQuantity::Reaction(k) => format!("reaction{}", AXES[k]),
            GlobalQuantity::GridKineticEnergy => "Grid Kinetic Energy".into(),
            GlobalQuantity::GridAlpha => "alpha".into(),
            GlobalQuantity::ParticleAlpha => "palpha".into(),
        }
    }
}

/// A restriction of a global quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum QuantityFilter {
    /// All non-rigid particles (all BCs for reactions).
    All,
    /// One material, 0-based (`mat`/`matname`); for reactions, the BC id.
    Material(usize),
    /// For reactions: BCs with this id (`mat=ID`).
    BcId(i32),
    /// The particle nearest to this point at setup (`pt="x,y[,z]"`).
    NearestParticle([f64; 3]),
}

/// One column of the global archive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlobalQuantitySpec {
    /// The quantity.
    pub quantity: GlobalQuantity,
    /// Its filter.
    pub filter: QuantityFilter,
}

/// The global archive request.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GlobalArchiveSpec {
    /// Columns in input order.
    pub quantities: Vec<GlobalQuantitySpec>,
    /// Interval (`GlobalArchiveTime`, time units); `None` writes a row with each particle
    /// archive (t = 0 included).
    pub interval: Option<f64>,
}

/// How archives scale the consistent internal units for output.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum OutputUnits {
    /// NairnMPM Legacy units: time ms, energy J, stress MPa, strain %, force N (inputs mm-g-s).
    Legacy,
    /// A consistent system, written unscaled; the name is for the log (e.g. "mm-g-s").
    Consistent(String),
}
