//! Errors: [`ModelError`] before the first step, [`RunError`] during the run.

use std::sync::atomic::{AtomicUsize, Ordering};

/// The model cannot be turned into a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// A value is out of its allowed range or inconsistent with another.
    #[error("{what}: {problem}")]
    Invalid {
        /// What the value is (names the model field and, where known, the input element).
        what: String,
        /// What is wrong and what was expected.
        problem: String,
    },
    /// A combination NairnMPM itself rejects, or one the engine does not support yet.
    #[error("{0}")]
    Unsupported(String),
}

impl ModelError {
    /// Shorthand for [`ModelError::Invalid`].
    pub fn invalid(what: impl Into<String>, problem: impl Into<String>) -> Self {
        ModelError::Invalid {
            what: what.into(),
            problem: problem.into(),
        }
    }
}

/// The run stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// A particle value became NaN or infinite.
    #[error("particle {particle} has a non-finite {quantity} at step {step} (t = {time:e}) after {stage}")]
    NonFinite {
        /// 1-based particle number.
        particle: usize,
        /// Which value.
        quantity: &'static str,
        /// Step number.
        step: u64,
        /// Time at the start of the step (internal units).
        time: f64,
        /// The stage that produced it.
        stage: &'static str,
    },
    /// Too many particles left the grid.
    #[error("{count} particles have left the grid (limit {limit}); last was particle {particle} at step {step} (t = {time:e})")]
    LeftGrid {
        /// Particles that have left so far.
        count: usize,
        /// The allowed number.
        limit: usize,
        /// 1-based number of the last particle that left.
        particle: usize,
        /// Step number.
        step: u64,
        /// Time at the start of the step.
        time: f64,
    },
    /// On a tartan grid a particle moved into a cell that is narrower than the particle, or
    /// next to one (NairnMPM: "Particle too large for Tartan GIMP shape functions").
    #[error("particle {particle} is too large for tartan GIMP shape functions at step {step} (t = {time:e}): it moved into cell {cell}, and a particle may be no wider than its cell or either neighbour; use smaller growth ratios or more particles per cell")]
    ParticleTooLarge {
        /// 1-based particle number.
        particle: usize,
        /// 1-based cell number it moved into.
        cell: usize,
        /// Step number.
        step: u64,
        /// Time at the start of the step.
        time: f64,
    },
    /// A node of a CPDI particle domain (a corner) lies outside the padded grid.
    #[error("a CPDI particle domain node of particle {particle} has left the grid at step {step} (t = {time:e})")]
    DomainLeftGrid {
        /// 1-based particle number (the lowest such particle).
        particle: usize,
        /// Step number.
        step: u64,
        /// Time at the start of the step.
        time: f64,
    },
    /// A step still failed the restart test after the most restarts allowed
    /// (`<RestartScaling>`; `nairnmpm-behaviour-cpdi-axisym-tartan.md` §4.2).
    #[error("Current time step still fails after {restarts} restarts (step {step}, t = {time:e}, last time step {dt:e})")]
    RestartFailed {
        /// Restarts done in the step.
        restarts: u32,
        /// Step number.
        step: u64,
        /// Time at the start of the step.
        time: f64,
        /// The time step of the last try.
        dt: f64,
    },
    /// An archive could not be written.
    #[error("archive: {0}")]
    Archive(String),
}

/// The lowest-numbered particle that a parallel pass flags (a non-finite result, a domain off
/// the grid): the same particle whatever the thread count or the order of the visits, so the
/// error a run stops with does not depend on them.
#[derive(Debug)]
pub(crate) struct LowestParticle(AtomicUsize);

impl Default for LowestParticle {
    fn default() -> Self {
        LowestParticle(AtomicUsize::new(usize::MAX))
    }
}

impl LowestParticle {
    /// Flags particle `p`.
    #[inline(always)]
    pub fn flag(&self, p: usize) {
        self.0.fetch_min(p, Ordering::Relaxed);
    }

    /// The lowest particle flagged, if any.
    pub fn lowest(self) -> Option<usize> {
        match self.0.into_inner() {
            usize::MAX => None,
            p => Some(p),
        }
    }
}
