//! The same results for any thread count: an impact run with 1, 2 and 3 worker threads must
//! leave every particle bit-for-bit identical (positions, velocities, stresses, F, energies),
//! for FLIP and FMPM, in 2D and 3D. The scatters to the grid follow a fixed tile order
//! (`fmpm::scatter`) and every other stage is per particle or per node.

mod common;

use common::every_step;
use fmpm::model::*;
use fmpm::{Dim, Simulation, D2, D3};

/// Two bodies about to collide; `height` is the 2D grid's height (20 or, for scatter tiles that
/// span the grid along x, 44).
fn impact_model(dims: usize, update: ParticleUpdate, height: f64) -> Model {
    // Cells small enough for more particles than the scatter runs serially for, so that the
    // parallel colour passes are what is compared.
    let h = if dims == 2 { 0.3 } else { 0.5 };
    let axis = |lo: f64, hi: f64| AxisSpec::with_cell_size(lo, hi, h);
    let (analysis, axes) = if dims == 2 {
        (
            Analysis::PlaneStrain,
            vec![axis(0.0, 40.0), axis(0.0, height)],
        )
    } else {
        (
            Analysis::ThreeD,
            vec![axis(0.0, 24.0), axis(0.0, 12.0), axis(0.0, 12.0)],
        )
    };
    let mut m = Model::new(analysis, GridSpec::regular(axes, 1.0));
    m.materials.push(MaterialSpec::LinearElastic(LinearElastic {
        name: "a".into(),
        rho: 1.5e-3,
        e: 1e6,
        nu: 0.3,
        alpha: 0.0,
    }));
    let (hi_x, hi) = if dims == 2 {
        (40.0, height)
    } else {
        (24.0, 12.0)
    };
    for (k, (lo, up, v)) in [
        (2.0, hi_x / 2.0 - 1.0, 3000.0),
        (hi_x / 2.0, hi_x - 2.0, -2000.0),
    ]
    .iter()
    .enumerate()
    {
        let geometry = if dims == 2 {
            Geometry::Oval {
                min: [*lo, 2.0],
                max: [*up, hi - 2.0],
            }
        } else {
            Geometry::Sphere {
                min: [*lo, 2.0, 2.0],
                max: [*up, hi - 2.0, hi - 2.0],
            }
        };
        m.regions.push(MaterialRegion::Body(Body {
            material: 0,
            angle: 0.0,
            thickness: None,
            velocity: [*v, 100.0 * k as f64, 0.0],
            velocity_functions: [None, None, None],
            temperature: 0.0,
            points_per_cell: None,
            shapes: vec![BodyShape::Region(Region::new(geometry))],
        }));
    }
    m.method.shape = ShapeFunction::UGimp;
    m.custom_tasks = every_step(update);
    m
}

/// Every particle value after `steps` steps, as bits.
fn state_bits<D: Dim>(model: &Model, threads: usize, steps: usize) -> Vec<u64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut sim = Simulation::<D>::new(model).unwrap();
        assert!(
            sim.particles.len() >= fmpm::scatter::SERIAL_BELOW,
            "{} particles: the scatters would run serially",
            sim.particles.len()
        );
        for _ in 0..steps {
            fmpm::step::step(&mut sim).unwrap();
            sim.clock.time += sim.clock.dt;
        }
        let p = &sim.particles;
        let mut bits = Vec::new();
        for k in 0..p.len() {
            bits.extend(p.position[k].as_ref().iter().map(|x| x.to_bits()));
            bits.extend(p.velocity[k].as_ref().iter().map(|x| x.to_bits()));
            bits.extend(p.stress[k].as_ref().iter().map(|x| x.to_bits()));
            bits.extend(p.def_grad[k].as_ref().iter().map(|x| x.to_bits()));
            bits.push(p.work_energy[k].to_bits());
        }
        bits
    })
}

fn check<D: Dim>(update: ParticleUpdate) {
    check_model::<D>(&impact_model(D::N, update, 20.0), update);
}

fn check_model<D: Dim>(model: &Model, update: ParticleUpdate) {
    let one = state_bits::<D>(model, 1, 60);
    for threads in [2, 3] {
        let other = state_bits::<D>(model, threads, 60);
        let first = one.iter().zip(&other).position(|(a, b)| a != b);
        assert!(
            first.is_none(),
            "{}D {}: {threads} threads differ from 1 at value {first:?}",
            D::N,
            update.describe()
        );
    }
}

#[test]
fn flip_results_are_identical_for_one_two_and_three_threads_in_2d() {
    check::<D2>(ParticleUpdate::Flip);
}

#[test]
fn fmpm_results_are_identical_for_one_two_and_three_threads_in_2d() {
    check::<D2>(ParticleUpdate::Fmpm { order: 3 });
}

#[test]
fn flip_results_are_identical_for_one_two_and_three_threads_in_3d() {
    check::<D3>(ParticleUpdate::Flip);
}

/// FMPM(`order`) on the impact model, which assembles the consistent mass matrix exactly when
/// `matrix` says, after `check_grid` has looked at the simulation.
fn check_fmpm<D: Dim>(
    height: f64,
    order: usize,
    matrix: bool,
    check_grid: impl Fn(&Simulation<D>),
) {
    let update = ParticleUpdate::Fmpm { order };
    let model = impact_model(D::N, update, height);
    let sim = Simulation::<D>::new(&model).unwrap();
    check_grid(&sim);
    assert_eq!(
        sim.scratch.consistent_mass.is_some(),
        matrix,
        "FMPM({order})"
    );
    check_model::<D>(&model, update);
}

#[test]
fn fmpm_results_are_identical_for_one_two_and_three_threads_in_3d() {
    // FMPM(2) runs the loop through the particles, FMPM(4) with the assembled consistent mass
    // matrix, whose 3D products run in slabs of z-planes.
    for order in [2, 4] {
        check_fmpm::<D3>(20.0, order, order == 4, |_| {});
    }
}

#[test]
fn results_are_identical_for_one_two_and_three_threads_with_tiles_spanning_the_grid() {
    use fmpm::scatter::{MIN_STRIPS_PER_COLOUR, TILE};
    // FMPM(2) runs the loop through the particles, FMPM(3) with the assembled consistent
    // mass matrix (`fmpm::update::ConsistentMass`): both scatter in the plan's order.
    for order in [2, 3] {
        check_fmpm::<D2>(44.0, order, order == 3, |sim| {
            assert!(
                sim.grid.cells[1].div_ceil(TILE).div_ceil(2) >= MIN_STRIPS_PER_COLOUR,
                "the grid is too short for tiles that span it"
            );
        });
    }
}
