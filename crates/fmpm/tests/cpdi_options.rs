//! CPDI options and their limits, through `Simulation`: the combinations NairnMPM rejects,
//! `CPDIrcrit` values, a run in which truncation never triggers against one in which it always
//! does, and a particle domain that leaves the grid (`nairnmpm-behaviour-cpdi-axisym-tartan.md`
//! §1.1, §1.3, §1.5).

mod common;

use common::*;
use fmpm::model::{Analysis, AxisSpec, Geometry, GridSpec, Model, ShapeFunction};
use fmpm::{Dim, ModelError, RunError, Simulation, D2, D3};

const E: f64 = 1.0e6;
const RHO: f64 = 1.5e-3;

/// Two 4 × 4 mm blocks on 1 mm cells, 4 (8) points per cell, closing at ±400 mm/s.
fn two_blocks<D: Dim>(shape: ShapeFunction) -> Model {
    let (analysis, limits) = if D::N == 3 {
        (
            Analysis::ThreeD,
            vec![(-8.0, 8.0), (-4.0, 4.0), (-4.0, 4.0)],
        )
    } else {
        (Analysis::PlaneStrain, vec![(-8.0, 8.0), (-4.0, 4.0)])
    };
    let mut model = Model::new(analysis, grid(&limits, 1.0));
    model.materials.push(linear_elastic("block", RHO, E, 0.3));
    model.method.shape = shape;
    let block = |x0: f64| {
        if D::N == 3 {
            Geometry::Box {
                min: [x0, -2.0, -2.0],
                max: [x0 + 4.0, 2.0, 2.0],
            }
        } else {
            Geometry::Rect {
                min: [x0, -2.0],
                max: [x0 + 4.0, 2.0],
            }
        }
    };
    model.regions.push(body(0, block(-4.5), [400.0, 0.0, 0.0]));
    model.regions.push(body(0, block(0.5), [-400.0, 0.0, 0.0]));
    model
}

#[test]
fn qcpdi_is_rejected_in_3d() {
    match Simulation::<D3>::new(&two_blocks::<D3>(ShapeFunction::QCpdi)) {
        Err(ModelError::Unsupported(msg)) => assert!(msg.contains("qCPDI"), "{msg}"),
        other => panic!("expected Unsupported, got {other:?}"),
    }
    assert!(Simulation::<D2>::new(&two_blocks::<D2>(ShapeFunction::QCpdi)).is_ok());
    assert!(Simulation::<D3>::new(&two_blocks::<D3>(ShapeFunction::LCpdi)).is_ok());
    assert!(Simulation::<D3>::new(&two_blocks::<D3>(ShapeFunction::B2Cpdi)).is_ok());
}

#[test]
fn b2cpdi_needs_equal_cell_sizes() {
    let mut model = two_blocks::<D2>(ShapeFunction::B2Cpdi);
    model.grid = GridSpec::regular(
        vec![
            AxisSpec::with_cell_size(-8.0, 8.0, 1.0),
            AxisSpec::with_cell_size(-4.0, 4.0, 0.5),
        ],
        1.0,
    );
    match Simulation::<D2>::new(&model) {
        Err(ModelError::Invalid { what, problem }) => {
            assert_eq!(what, "GIMP type");
            assert!(problem.contains("B2Cpdi") && problem.contains("equal cell sizes"));
        }
        other => panic!("expected Invalid, got {other:?}"),
    }
    model.method.shape = ShapeFunction::LCpdi;
    assert!(Simulation::<D2>::new(&model).is_ok());
}

#[test]
fn cpdi_rcrit_must_be_a_positive_number_of_cells() {
    for bad in [0.0, -0.5, f64::NAN, f64::INFINITY] {
        let mut model = two_blocks::<D2>(ShapeFunction::LCpdi);
        model.method.cpdi_rcrit = Some(bad);
        match Simulation::<D2>::new(&model) {
            Err(ModelError::Invalid { what, .. }) => assert_eq!(what, "CPDIrcrit"),
            other => panic!("rcrit {bad}: expected Invalid, got {other:?}"),
        }
    }
    let mut model = two_blocks::<D2>(ShapeFunction::LCpdi);
    model.method.cpdi_rcrit = Some(0.3);
    let sim = Simulation::<D2>::new(&model).expect("0.3 is valid");
    assert_eq!(sim.method.cpdi_rcrit, Some(0.3));
    // Other families ignore it, as NairnMPM does.
    let mut model = two_blocks::<D2>(ShapeFunction::UGimp);
    model.method.cpdi_rcrit = Some(0.0);
    assert!(Simulation::<D2>::new(&model).is_ok());
}

/// Positions and stresses after 40 steps of the block impact.
fn impact<D: Dim>(shape: ShapeFunction, rcrit: Option<f64>) -> Vec<f64> {
    let mut model = two_blocks::<D>(shape);
    model.method.cpdi_rcrit = rcrit;
    let mut sim = Simulation::<D>::new(&model).expect("model is valid");
    for _ in 0..40 {
        advance(&mut sim);
    }
    let pts = &sim.particles;
    (0..pts.len())
        .flat_map(|p| {
            let mut v: Vec<f64> = pts.position[p].as_ref().to_vec();
            v.extend_from_slice(pts.stress[p].as_ref());
            v
        })
        .collect()
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn truncation_acts_only_on_half_diagonals_longer_than_rcrit() {
    // Half-size 0.25 mm on 1 mm cells: undeformed half-diagonals of 0.354 h (2D) and 0.433 h
    // (3D). The impact compresses the blocks by a few percent, so ρ = 0.5 never truncates
    // (results identical to no truncation, as the spec found for the disk impact), while
    // ρ = 0.3 (2D) and 0.4 (3D) truncate every particle from the first step.
    for shape in [
        ShapeFunction::LCpdi,
        ShapeFunction::QCpdi,
        ShapeFunction::B2Cpdi,
    ] {
        let plain = impact::<D2>(shape, None);
        assert_eq!(impact::<D2>(shape, Some(0.5)), plain, "{shape:?}");
        let cut = max_difference(&impact::<D2>(shape, Some(0.3)), &plain);
        eprintln!("2D {shape:?}: rcrit 0.3 changed positions and stresses by up to {cut:.3e}");
        assert!(cut > 1e-6, "{shape:?}: rcrit 0.3 changed nothing");
    }
    for shape in [ShapeFunction::LCpdi, ShapeFunction::B2Cpdi] {
        let plain = impact::<D3>(shape, None);
        assert_eq!(impact::<D3>(shape, Some(0.5)), plain, "3D {shape:?}");
        let cut = max_difference(&impact::<D3>(shape, Some(0.4)), &plain);
        eprintln!("3D {shape:?}: rcrit 0.4 changed positions and stresses by up to {cut:.3e}");
        assert!(cut > 1e-6, "3D {shape:?}: rcrit 0.4 changed nothing");
    }
}

#[test]
fn a_particle_domain_outside_the_grid_stops_the_run() {
    let mut sim = Simulation::<D2>::new(&two_blocks::<D2>(ShapeFunction::LCpdi)).unwrap();
    // A 100-fold stretch along x puts particle 7's corners 25 mm either side: outside the grid.
    sim.particles.def_grad[6].0[0] = 100.0;
    match fmpm::step::step(&mut sim) {
        Err(RunError::DomainLeftGrid {
            particle,
            step,
            time,
        }) => {
            assert_eq!((particle, step, time), (7, 1, 0.0));
        }
        other => panic!("expected DomainLeftGrid, got {other:?}"),
    }
    let msg = fmpm::step::step(&mut sim).unwrap_err().to_string();
    assert!(
        msg.contains("CPDI particle domain node of particle 7 has left the grid"),
        "{msg}"
    );
}
