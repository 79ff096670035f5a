//! Custom tasks, run at the end of each step ("Run Custom Tasks").

mod periodic_xpic;

pub use periodic_xpic::PeriodicXpicTask;

/// A custom task at run time.
#[derive(Debug, Clone)]
pub enum Task {
    /// PeriodicXPIC.
    PeriodicXpic(PeriodicXpicTask),
}
