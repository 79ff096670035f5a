//! Model-building helpers shared by the validation cases (each case file is its own crate and
//! uses only part of this module).
#![allow(dead_code)]

use fmpm::function::UserFunction;
use fmpm::model::{
    AxisSpec, BcDirection, BcStyle, Body, BodyShape, CustomTask, Geometry, GridSpec, LinearElastic,
    MaterialRegion, MaterialSpec, NodeSelector, ParticleUpdate, PeriodicXpic, Region, VelocityBc,
    XpicSchedule,
};
use fmpm::{Dim, Simulation};

/// Isotropic linear elastic material (NairnMPM Type 1).
pub fn linear_elastic(name: &str, rho: f64, e: f64, nu: f64) -> MaterialSpec {
    MaterialSpec::LinearElastic(LinearElastic {
        name: name.to_string(),
        rho,
        e,
        nu,
        alpha: 0.0,
    })
}

/// A regular grid with cubic cells of side `h` over the given user limits (the engine adds
/// one border cell on each side).
pub fn grid(limits: &[(f64, f64)], h: f64) -> GridSpec {
    GridSpec::regular(
        limits
            .iter()
            .map(|&(min, max)| AxisSpec::with_cell_size(min, max, h))
            .collect(),
        1.0,
    )
}

/// A body of material `material` filling `geometry`, with a constant initial velocity.
pub fn body(material: usize, geometry: Geometry, velocity: [f64; 3]) -> MaterialRegion {
    body_with_functions(material, geometry, velocity, [None, None, None])
}

/// A body whose initial velocity components are functions of x, y, z where given.
pub fn body_with_functions(
    material: usize,
    geometry: Geometry,
    velocity: [f64; 3],
    functions: [Option<&str>; 3],
) -> MaterialRegion {
    MaterialRegion::Body(Body {
        material,
        angle: 0.0,
        thickness: None,
        velocity,
        velocity_functions: functions.map(|f| f.map(position_function)),
        temperature: 0.0,
        points_per_cell: None,
        shapes: vec![BodyShape::Region(Region::new(geometry))],
    })
}

/// A function of position x, y, z.
pub fn position_function(text: &str) -> UserFunction {
    UserFunction::parse(text, &["x", "y", "z"]).expect("test function parses")
}

/// A constant-velocity grid BC on the nodes inside `geometry`.
pub fn fixed_velocity(geometry: Geometry, direction: BcDirection, value: f64) -> VelocityBc {
    VelocityBc {
        nodes: NodeSelector::Region(Region::new(geometry)),
        direction,
        style: BcStyle::Constant { value, start: 0.0 },
        id: 0,
    }
}

/// A grid BC whose velocity is the function `text` of the node position (x, y, z) and t.
pub fn function_velocity(geometry: Geometry, direction: BcDirection, text: &str) -> VelocityBc {
    VelocityBc {
        nodes: NodeSelector::Region(Region::new(geometry)),
        direction,
        style: BcStyle::Function {
            function: UserFunction::parse(text, &["t", "x", "y", "z"])
                .expect("test function parses"),
            start: 0.0,
            time_scale: 1.0,
            length_scale: 1.0,
            value_scale: 1.0,
        },
        id: 0,
    }
}

/// The custom tasks that run `update` on every step (none for FLIP, the default).
pub fn every_step(update: ParticleUpdate) -> Vec<CustomTask> {
    match update {
        ParticleUpdate::Flip => vec![],
        update => vec![CustomTask::PeriodicXpic(PeriodicXpic {
            update,
            schedule: XpicSchedule::Steps(1),
            verbose: false,
        })],
    }
}

/// One time step, advancing the clock as [`Simulation::run`] does.
pub fn advance<D: Dim>(sim: &mut Simulation<D>) {
    fmpm::step::step(sim).expect("step runs");
    sim.clock.time += sim.clock.dt;
}

/// Σ m_p v_p.
pub fn momentum<D: Dim>(sim: &Simulation<D>) -> [f64; 3] {
    let pts = &sim.particles;
    let mut p = [0.0; 3];
    for (m, v) in pts.mass.iter().zip(&pts.velocity) {
        for k in 0..D::N {
            p[k] += m * v[k];
        }
    }
    p
}

/// Σ ½ m_p |v_p|².
pub fn kinetic_energy<D: Dim>(sim: &Simulation<D>) -> f64 {
    let pts = &sim.particles;
    pts.mass
        .iter()
        .zip(&pts.velocity)
        .map(|(m, v)| 0.5 * m * (0..D::N).map(|k| v[k] * v[k]).sum::<f64>())
        .sum()
}

/// Σ m_p w_p (the strain energy of elastic materials).
pub fn strain_energy<D: Dim>(sim: &Simulation<D>) -> f64 {
    let pts = &sim.particles;
    pts.mass
        .iter()
        .zip(&pts.work_energy)
        .map(|(m, w)| m * w)
        .sum()
}
