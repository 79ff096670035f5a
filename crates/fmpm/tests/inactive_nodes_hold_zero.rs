//! The nodal passes visit only the active nodes (`fmpm::grid::ActiveRuns`), which is right only
//! while every nodal field and scratch array is zero on every other node. A body crossing the
//! grid changes the active set every few steps; after every step each array must hold +0 (the
//! bits of 0.0) off the active runs, and the runs must be those of the active flags.

mod common;

use common::{advance, body, every_step, grid, linear_elastic};
use fmpm::model::*;
use fmpm::{Dim, Simulation, D2, D3};

/// One disk (sphere) moving fast across the grid under gravity, with `update`.
fn moving_body(dims: usize, update: ParticleUpdate) -> Model {
    let (analysis, limits, geometry) = if dims == 2 {
        let disk = Geometry::Oval {
            min: [3.0, 3.0],
            max: [11.0, 11.0],
        };
        (Analysis::PlaneStrain, vec![(0.0, 30.0), (0.0, 16.0)], disk)
    } else {
        let sphere = Geometry::Sphere {
            min: [3.0, 2.0, 2.0],
            max: [8.0, 7.0, 7.0],
        };
        let limits = vec![(0.0, 20.0), (0.0, 10.0), (0.0, 10.0)];
        (Analysis::ThreeD, limits, sphere)
    };
    let mut m = Model::new(analysis, grid(&limits, 1.0));
    m.materials.push(linear_elastic("a", 1.5e-3, 1e6, 0.3));
    m.regions.push(body(0, geometry, [8_000.0, 2_000.0, 0.0]));
    m.gravity = [0.0, -9.81e6, 0.0];
    m.method.shape = ShapeFunction::UGimp;
    m.custom_tasks = every_step(update);
    m
}

fn check<D: Dim>(update: ParticleUpdate) {
    let mut sim = Simulation::<D>::new(&moving_body(D::N, update)).unwrap();
    let mut changes = 0;
    let mut last_active = Vec::new();
    for step in 0..40 {
        advance(&mut sim);
        let (nodes, scratch) = (&sim.nodes, &sim.scratch);
        let active: Vec<usize> = nodes.active_runs.nodes().collect();
        let flagged: Vec<usize> = (0..nodes.active.len())
            .filter(|&i| nodes.active[i])
            .collect();
        assert_eq!(
            active, flagged,
            "step {step}: runs differ from the active flags"
        );
        changes += usize::from(active != last_active);
        last_active = active;
        let zero = |v: &[f64]| v.iter().all(|x| x.to_bits() == 0);
        let vectors = [
            ("momentum", &nodes.momentum),
            ("momentum copy", &nodes.momentum_copy),
            ("force", &nodes.force),
            ("velocity", &scratch.velocity),
            ("acceleration", &scratch.acceleration),
            ("increment", &scratch.increment),
            ("correction", &scratch.correction),
        ];
        for i in (0..nodes.active.len()).filter(|&i| !nodes.active[i]) {
            assert_eq!(nodes.mass[i].to_bits(), 0, "step {step}: mass at node {i}");
            for (name, field) in &vectors {
                if let Some(v) = field.get(i) {
                    assert!(zero(v.as_ref()), "step {step}: {name} {v:?} at node {i}");
                }
            }
        }
    }
    // The body crossed cells: the active set changed at many steps.
    assert!(changes > 10, "{changes} changes of the active set");
}

#[test]
fn fields_are_zero_off_the_active_nodes_with_flip_in_2d_and_3d() {
    check::<D2>(ParticleUpdate::Flip);
    check::<D3>(ParticleUpdate::Flip);
}

#[test]
fn fields_are_zero_off_the_active_nodes_with_fmpm_and_xpic() {
    check::<D2>(ParticleUpdate::Fmpm { order: 2 });
    check::<D2>(ParticleUpdate::Xpic { order: 2 });
    check::<D3>(ParticleUpdate::Fmpm { order: 2 });
}
