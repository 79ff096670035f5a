//! Custom tasks, run at the end of each step ("Run Custom Tasks").

mod adjust_time_step;
mod periodic_xpic;

pub use adjust_time_step::AdjustTimeStepTask;
pub use periodic_xpic::PeriodicXpicTask;

/// A custom task at run time.
#[derive(Debug, Clone)]
pub enum Task {
    /// PeriodicXPIC.
    PeriodicXpic(PeriodicXpicTask),
    /// AdjustTimeStep.
    AdjustTimeStep(AdjustTimeStepTask),
}
