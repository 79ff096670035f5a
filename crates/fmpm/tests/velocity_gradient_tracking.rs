//! Velocity-gradient tracking (`<TrackParticleSpin/>`): with FMPM(1) every step and B2SPLINE it
//! is APIC (Jiang et al., "The affine particle-in-cell method", ACM TOG 34(4), 51 (2015)).
//!
//! A disk spinning rigidly, v = ω × (x − x_c), with no BCs. The velocity field is linear, and
//! quadratic B-splines reproduce linear fields, so APIC's affine transfer carries it through the
//! grid unchanged, and the total energy (kinetic plus the strain energy of the disk's elastic
//! response to the centripetal acceleration) is kept. Plain PIC (FMPM(1) without tracking) keeps
//! only the lumped projection and dissipates nearly all of the spin. Measured: total energy after
//! 200 steps relative to its initial value.

mod common;

use common::every_step;
use fmpm::function::UserFunction;
use fmpm::model::*;
use fmpm::{Simulation, D2};

fn spinning_disk(track: bool, update: ParticleUpdate) -> f64 {
    let mut m = Model::new(
        Analysis::PlaneStrain,
        GridSpec::regular(
            vec![
                AxisSpec::with_cell_size(-12.0, 12.0, 1.0),
                AxisSpec::with_cell_size(-12.0, 12.0, 1.0),
            ],
            1.0,
        ),
    );
    m.materials.push(MaterialSpec::LinearElastic(LinearElastic {
        name: "disk".into(),
        rho: 1.5e-3,
        e: 1e6,
        nu: 0.3,
        alpha: 0.0,
    }));
    let omega = 50.0; // rad/s: rim speed 400 mm/s, about 1% of the wave speed
    m.regions.push(MaterialRegion::Body(Body {
        material: 0,
        angle: 0.0,
        thickness: None,
        velocity: [0.0; 3],
        velocity_functions: [
            Some(UserFunction::parse(&format!("-{omega}*y"), &["x", "y", "z"]).unwrap()),
            Some(UserFunction::parse(&format!("{omega}*x"), &["x", "y", "z"]).unwrap()),
            None,
        ],
        temperature: 0.0,
        points_per_cell: None,
        shapes: vec![BodyShape::Region(Region::new(Geometry::Oval {
            min: [-8.0, -8.0],
            max: [8.0, 8.0],
        }))],
    }));
    m.method.shape = ShapeFunction::B2Spline;
    m.method.track_velocity_gradient = track;
    m.custom_tasks = every_step(update);
    let mut sim = Simulation::<D2>::new(&m).unwrap();
    let ke = |sim: &Simulation<D2>| {
        let p = &sim.particles;
        (0..p.len())
            .map(|k| {
                0.5 * p.mass[k] * (p.velocity[k][0].powi(2) + p.velocity[k][1].powi(2))
                    + p.mass[k] * p.work_energy[k]
            })
            .sum::<f64>()
    };
    let k0 = ke(&sim);
    for _ in 0..200 {
        fmpm::step::step(&mut sim).unwrap();
        sim.clock.time += sim.clock.dt;
    }
    ke(&sim) / k0
}

#[test]
fn apic_keeps_a_rigid_spin_that_pic_dissipates() {
    let pic = spinning_disk(false, ParticleUpdate::Fmpm { order: 1 });
    let apic = spinning_disk(true, ParticleUpdate::Fmpm { order: 1 });
    let flip = spinning_disk(false, ParticleUpdate::Flip);
    println!("energy after 200 steps / initial: PIC {pic:.5}, APIC {apic:.5}, FLIP {flip:.5}");
    assert!((apic - 1.0).abs() < 1e-3, "APIC must keep the spin: {apic}");
    assert!(pic < 0.1, "PIC must lose the spin: {pic}");
    assert!((flip - 1.0).abs() < 1e-3, "FLIP keeps the energy: {flip}");
}
