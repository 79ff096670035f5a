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

/// The AdjustTimeStep custom task: a new Δt from the particles' wave speeds and velocities
/// in the steps that are due (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.3). The values are
/// resolved as NairnMPM resolves its parameters (a parameter ≤ 0 counts as not given, except
/// `adjustTime`, which counts when ≥ 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdjustTimeStep {
    /// `adjustTime` T (time units, ≥ 0): adjust in the step with t_n + Δt ≥ next, where next
    /// starts at T and then grows by T. `None`: adjust in the steps that write a particle
    /// archive (t_n + Δt ≥ the next `ArchiveTime`).
    pub interval: Option<f64>,
    /// `maxIncrease` q > 0: the new Δt is at most (1 + q) Δt. `None`: no cap.
    pub max_increase: Option<f64>,
    /// `velocityCFL` c_v > 0: a particle's speed |v| counts as the wave speed |v| C/c_v when
    /// that exceeds its material's. `None`: |v| itself counts.
    pub velocity_cfl: Option<f64>,
    /// `verbose` report ratio r > 1: a notice each time Δt has changed by more than the factor
    /// r since the last one (NairnMPM: v ≤ 0.99 is not verbose, v < 1.01 means r = 2).
    /// `None`: no notices.
    pub report_ratio: Option<f64>,
}

/// A custom task (`<CustomTasks><Schedule name=..>`), run at the end of each step in order.
#[derive(Debug, Clone, PartialEq)]
pub enum CustomTask {
    /// PeriodicXPIC.
    PeriodicXpic(PeriodicXpic),
    /// AdjustTimeStep (at most one).
    AdjustTimeStep(AdjustTimeStep),
}
