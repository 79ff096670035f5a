//! Particle-update methods and custom tasks.

/// How particles are updated from the grid in a step (`fmpm-algorithm-notes.md` §4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParticleUpdate {
    /// Standard FLIP.
    Flip,
    /// FMPM(k): grid velocities from a k-term approximation of the full mass matrix inverse;
    /// FMPM(1) is PIC.
    Fmpm {
        /// Order k ≥ 1.
        order: usize,
    },
    /// XPIC(k), for comparison.
    Xpic {
        /// Order k ≥ 1.
        order: usize,
    },
}

impl ParticleUpdate {
    /// The order k (0 for FLIP).
    pub fn order(self) -> usize {
        match self {
            ParticleUpdate::Flip => 0,
            ParticleUpdate::Fmpm { order } | ParticleUpdate::Xpic { order } => order,
        }
    }

    /// NairnMPM's name, e.g. "FMPM(2)".
    pub fn describe(self) -> String {
        match self {
            ParticleUpdate::Flip => "FLIP".into(),
            ParticleUpdate::Fmpm { order } => format!("FMPM({order})"),
            ParticleUpdate::Xpic { order } => format!("XPIC({order})"),
        }
    }
}

/// When PeriodicXPIC switches to FMPM/XPIC for mechanics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum XpicSchedule {
    /// Every N steps (`periodicSteps`).
    Steps(u64),
    /// At a time interval (`periodicTime`, time units).
    Time(f64),
    /// At periodicCFL × min(Δx/c) (`periodicCFL`).
    Cfl(f64),
}

/// The PeriodicXPIC custom task (`periodicxpic-custom-task.md`).
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicXpic {
    /// The method used on scheduled steps (`FMPMOrder` or `XPICOrder`).
    pub update: ParticleUpdate,
    /// When.
    pub schedule: XpicSchedule,
    /// Print a line for each step that uses FMPM/XPIC.
    pub verbose: bool,
}

/// A custom task (`<CustomTasks><Schedule name=..>`), run at the end of each step in order.
#[derive(Debug, Clone, PartialEq)]
pub enum CustomTask {
    /// PeriodicXPIC.
    PeriodicXpic(PeriodicXpic),
}
