//! Boundary conditions and loads.

use super::geometry::Region;
use crate::function::UserFunction;

/// Direction of a velocity BC or load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BcDirection {
    /// x (`dir="1"`)
    X,
    /// y (`dir="2"`)
    Y,
    /// z (`dir="3"`)
    Z,
}

impl BcDirection {
    /// Axis index 0, 1, 2.
    pub fn axis(self) -> usize {
        match self {
            BcDirection::X => 0,
            BcDirection::Y => 1,
            BcDirection::Z => 2,
        }
    }
}

/// How a BC value varies in time (NairnMPM `style`). Times are in time units; `t` in functions
/// is given in the unit the reader chose (NairnMPM: ms since `start`), see [`BcStyle::Function`].
#[derive(Debug, Clone, PartialEq)]
pub enum BcStyle {
    /// 1: `value` for t ≥ start; inactive before.
    Constant {
        /// Value.
        value: f64,
        /// Start time.
        start: f64,
    },
    /// 2: `slope·(t − start)` for t ≥ start; inactive before.
    Linear {
        /// Slope (value per time).
        slope: f64,
        /// Start time.
        start: f64,
    },
    /// 3: `amplitude·sin(ω t)`, active from t = 0.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency (1/time).
        omega: f64,
    },
    /// 4: `amplitude·cos(ω t)`, active from t = 0.
    Cosine {
        /// Amplitude.
        amplitude: f64,
        /// Angular frequency (1/time).
        omega: f64,
    },
    /// 6: `scale·f(t_f, x, y, z)` with `t_f = (t − start)·time_scale`, active from t = 0 and 0
    /// before `start`. The scales carry the units of the function's variables and result.
    Function {
        /// The function.
        function: UserFunction,
        /// Start time.
        start: f64,
        /// Multiplies engine time (since `start`) to give the function's `t`.
        time_scale: f64,
        /// Multiplies engine positions to give the function's `x, y, z`.
        length_scale: f64,
        /// Multiplies the function's result to give the BC value.
        value_scale: f64,
    },
}

impl BcStyle {
    /// The value at time `t` and position `x`, or `None` while the BC is inactive.
    pub fn value_at(&self, t: f64, x: [f64; 3]) -> Option<f64> {
        match self {
            BcStyle::Constant { value, start } => (t >= *start).then_some(*value),
            BcStyle::Linear { slope, start } => (t >= *start).then(|| slope * (t - start)),
            BcStyle::Sine { amplitude, omega } => Some(amplitude * (omega * t).sin()),
            BcStyle::Cosine { amplitude, omega } => Some(amplitude * (omega * t).cos()),
            BcStyle::Function {
                function,
                start,
                time_scale,
                length_scale,
                value_scale,
            } => {
                if t < *start {
                    return Some(0.0);
                }
                let args = crate::function::FunctionArgs {
                    t: (t - start) * time_scale,
                    x: x[0] * length_scale,
                    y: x[1] * length_scale,
                    z: x[2] * length_scale,
                    dt: 0.0,
                };
                Some(value_scale * function.eval(&args))
            }
        }
    }

    /// True when the value depends on position (it must then be evaluated per node/particle).
    pub fn depends_on_position(&self) -> bool {
        matches!(self, BcStyle::Function { .. })
    }
}

/// Which grid nodes a velocity BC acts on.
#[derive(Debug, Clone, PartialEq)]
pub enum NodeSelector {
    /// Nodes inside a region (`BCLine`, `LdRect`, `BCBox`, `BCShape`).
    Region(Region),
}

/// A grid velocity BC (`DisBC` inside a node selector).
#[derive(Debug, Clone, PartialEq)]
pub struct VelocityBc {
    /// Selected nodes.
    pub nodes: NodeSelector,
    /// Direction of the prescribed velocity.
    pub direction: BcDirection,
    /// Prescribed velocity (length/time) in time.
    pub style: BcStyle,
    /// BC id for the reaction filter (`id`, default 0).
    pub id: i32,
}

/// A particle force (`LoadBC` inside `ParticleBCs`).
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleLoad {
    /// Particles selected by their initial positions.
    pub particles: Region,
    /// Direction of the force.
    pub direction: BcDirection,
    /// Force (mass·length/time²) in time, per particle.
    pub style: BcStyle,
    /// `<net/>`: the force is divided among the selected particles.
    pub net: bool,
}
